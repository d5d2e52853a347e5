# Snakemake 7 profile for a Slurm cluster: one sbatch job per rule instance (per scene), with the
# threads, memory and run time the Snakefile gives each rule. Use it from the repository root on a
# node that shares the file system with the compute nodes:
#   snakemake -s workflow/Snakefile --profile workflow/profiles/slurm --config preset=tauagent count=300
# Adjust `partition` (or add --account) for your site.
cluster: "mkdir -p logs/slurm && sbatch --parsable --job-name=pb-{rule} --cpus-per-task={threads} --mem={resources.mem_mb} --time={resources.runtime} --output=logs/slurm/{rule}-%j.out"
cluster-cancel: "scancel"
jobs: 100
latency-wait: 120
restart-times: 2
keep-going: true
rerun-incomplete: true
printshellcmds: true
default-resources:
  - mem_mb=2000
  - runtime=60
