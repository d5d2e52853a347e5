// The Snakemake workflow's local path (label "slow"): two quick scenes rendered and simulated by
// `snakemake --cores 2`, the manifest verified; a rerun does nothing; the Slurm profile passes a
// dry run (nothing is submitted).
#include <gtest/gtest.h>

#include "run_command.h"

#include <array>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "phasebench/core/atomic_file.h"
#include "phasebench/core/image_io.h"

namespace fs = std::filesystem;

namespace {
const auto& sh = phasebench::testing::run_shell;
}  // namespace

TEST(Workflow, LocalSnakemakeRendersAndSimulatesEveryScene) {
  ASSERT_EQ(sh("command -v snakemake").code, 0) << "snakemake is not installed (scripts/install-deps.sh)";
  const fs::path d = fs::temp_directory_path() / ("pb_workflow_" + std::to_string(::getpid()));
  fs::remove_all(d);
  const std::string src = PHASEBENCH_SOURCE_DIR;
  const std::string base = "cd " + src + " && snakemake -s workflow/Snakefile --cores 2 --config preset=quick count=2 out=" +
                           d.string() + " phasebench=" + PHASEBENCH_BINARY;
  auto r = sh(base);
  ASSERT_EQ(r.code, 0) << r.out;
  for (const char* scene : {"quick-0000", "quick-0001"}) {
    for (const char* f : {"rgb.exr", "depth.exr", "meta.json"}) EXPECT_TRUE(fs::exists(d / "render/items" / scene / f)) << scene << f;
    for (const char* f : {"raw.png", "aif.exr", "psi.exr", "meta.json"}) EXPECT_TRUE(fs::exists(d / "sim" / scene / f)) << scene << f;
    EXPECT_EQ(phasebench::read_image(d / "sim" / scene / "raw.png").channels, 1);
  }
  const auto v = nlohmann::json::parse(phasebench::read_text_file(d / "render-verify.json"));
  EXPECT_TRUE(v["problems"].empty()) << v.dump();
  EXPECT_GT(v["files_checked"].get<int>(), 8);
  const auto m = nlohmann::json::parse(phasebench::read_text_file(d / "render/manifest.json"));
  EXPECT_EQ(m["splits"]["train"].size(), 2u);  // scenes 0 and 1: 7 of every 10 indices train
  r = sh(base);  // everything is up to date
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("Nothing to be done"), std::string::npos) << r.out;
  // The Slurm profile parses and plans the same jobs (dry run: no sbatch needed).
  r = sh("cd " + src + " && snakemake -s workflow/Snakefile --profile workflow/profiles/slurm -n --config preset=quick count=3 out=" +
         (d / "slurm").string() + " phasebench=" + PHASEBENCH_BINARY);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("render_scene"), std::string::npos) << r.out;
  fs::remove_all(d);
}
