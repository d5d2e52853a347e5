#!/usr/bin/env python3
"""Checks the README's figures against the committed reports they come from: each CHECK is a
sentence fragment of the README (a regular expression whose groups are the numbers as printed), the
report file and the values there, and a tolerance of the printed precision. Exit 1 naming every
figure that disagrees or that the README no longer states (so a changed report forces the README to
follow, and a README number without its report is not possible for the figures listed here).
  scripts/check-readme-numbers.py"""
import json, os, re, sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def load(rel):
    return json.load(open(os.path.join(ROOT, rel)))


def lb_entry(lb, dataset, method):
    for e in lb["entries"]:
        if e["dataset"] == dataset and e["method"] == method:
            return e
    raise KeyError(f"{dataset}/{method}")


def lbm(dataset, method, metric):
    return lambda: lb_entry(load("reports/leaderboard/leaderboard.json"), dataset, method)["metrics"][metric]["mean"]


def lbt(dataset, method):
    return lambda: lb_entry(load("reports/leaderboard/leaderboard.json"), dataset, method)["seconds_per_megapixel"]["mean"]


TABLE2 = "kodak-uniform-psi8-table2"  # thesis-table2 in linear light, the Table-2 condition until 2026-12-24


def t2_rows(report, dataset=None):
    """The Table-2 rows of reproduce sparse / lista under thesis-table2 (linear light), or the named dataset's."""
    return load(f"reports/{report}/notes.json")["table2_by_dataset"][dataset or TABLE2]["rows"]


def t2(report, method, metric, key="mean", dataset=None):
    def f():
        v = t2_rows(report, dataset)[method][metric]
        return v[key] if isinstance(v, dict) else v
    return f


def t2_psnr_ci(report, method, dataset=None):
    """A Table-2 row's PSNR mean and the two ends of its 95 % interval (three value functions)."""
    return [t2(report, method, "psnr_db", dataset=dataset)] + [
        (lambda i: (lambda: t2(report, method, "psnr_db", "ci95", dataset)()[i]))(i) for i in (0, 1)]


KOWA = "kodak-uniform-psi8"  # thesis-kowa in linear light, kept beside the Table-2 condition


def max_fixed_gap(dataset):
    """reports/lista: the largest |PSNR(fixed point) - PSNR(float)| over the models of a Table-2 condition."""
    rows = t2_rows("lista", dataset)
    return max(abs(rows[k]["psnr_db"]["mean"] - rows[k[:-len("-fixed")]]["psnr_db"]["mean"]) for k in rows if k.endswith("-fixed"))


def strip(report, method, psi):
    def f():
        bins = load(f"reports/{report}/notes.json")["fig36_strips"][method]["per_strip_interior"]
        return next(b for b in bins if b["psi"] == psi)[
            "psnr_db" if "psnr_db" in bins[0] else "mad_psi"]
    return f


def gbench(report, prefix):
    """Real time in ms of the Google Benchmark run whose name starts with prefix (reports/REPORT/bench_REPORT.json)."""
    def f():
        for b in load(f"reports/{report}/bench_{report}.json")["benchmarks"]:
            if b["name"].startswith(prefix):
                assert b["time_unit"] == "ms", b["time_unit"]
                return b["real_time"]
        raise KeyError(prefix)
    return f


def gbench_file(rel, name):
    """Real time in ms of the Google Benchmark row named exactly `name` in the JSON file rel."""
    def f():
        for b in load(rel)["benchmarks"]:
            if b["name"] == name:
                assert b["time_unit"] == "ms", b["time_unit"]
                return b["real_time"]
        raise KeyError(name)
    return f


def startup(name):
    return lambda: load("reports/startup/times.json")["seconds"][name]["median"]


def fcn(model, key):
    return lambda: load(f"models/fcn/{model}/validation/evaluation.json")[key]


def comparison(report):
    """A scripts/fcn-compare-masks.py report: models.LABEL.path... of REPORT."""
    def model(label, *path):
        def f():
            v = load(report)["models"][label]
            for k in path:
                v = v[k]
            return v
        return f
    return model


masks = comparison("reports/fcn/mask_comparison.json")  # the three shipped models (60 scenes)
cmp180 = comparison("reports/fcn/compare-180/comparison.json")  # --out reports/fcn/compare-180: the 180-scene retrain
shs = comparison("reports/fcn/shift-and-stitch/comparison.json")  # fcn evaluate --shifts 2 against one pass
cft = comparison("reports/fcn/continuous-finetune/comparison.json")  # the continuous stage's variants
fp = comparison("reports/fcn/flat-prior/comparison.json")  # fcn evaluate --prior flat against the training prior
cftx = comparison("reports/fcn/compare-ft/comparison.json")  # both masks with the longer continuous stage
ccl = comparison("reports/fcn/class-loss/comparison.json")  # the class loss in the continuous stage against learned60-ft-180
ccm = comparison("reports/fcn/class-loss-masks/comparison.json")  # the class-map models (class loss 0.25) of both masks
sh300 = comparison("reports/fcn/shipped-on-300/comparison.json")
c300 = comparison("reports/fcn/compare-300/comparison.json")  # learned60-ft-300 against learned60-ft-180, same held-out scenes  # the shipped models on the 300-scene set's held-out scenes


def percent(g):
    """A fraction figure printed in %."""
    return lambda: 100 * g()


def ccm_pair(a, b, *path):
    """A --pair A:B figure of reports/fcn/class-loss-masks: B's MAD change against A."""
    def f():
        v = next(p for p in load("reports/fcn/class-loss-masks/comparison.json")["pairs"] if p["a"] == a and p["b"] == b)["change_percent"]
        for k in path:
            v = v[k]
        return v
    return f


C180 = ("fixed-180", "learned60-180", "fixed-60", "learned-60", "joint-180")  # the README table's column order
CH180 = "change_vs_fixed-180_percent"


def fcn_mask(model, key, i):
    """A shipped FCN model's phase mask (its camera.json): ring radii or phases."""
    return lambda: load(f"models/fcn/{model}/camera.json")["mask"][key][i]


def curve(contexts, key, report="reports/fcn/learning_curve.json"):
    """A learning curve written by scripts/fcn-learning-curve.py (--out DIR), in percent."""
    return lambda: 100 * next(p for p in load(report)["points"] if p["train_contexts"] == contexts)[key]


def psi_sweep(report, dataset, method, *path):
    """A uniform-Psi sweep's leaderboard entry, reports/fcn/REPORT/leaderboard.json (scripts/fcn-psi-sweep.py)."""
    def f():
        v = lb_entry(load(f"reports/fcn/{report}/leaderboard.json"), dataset, method)
        for k in path:
            v = v[k]
        return v
    return f


def sweep_fcn(method, *path):
    return psi_sweep("kodak-sweep", "kodak-psi-sweep", method, *path)


def sweep_fcn_psi(method, psi):
    return lambda: next(b["mad_psi"] for b in sweep_fcn(method, "by_psi")() if b["psi"] == psi)


def held_out_row(cmp, row_md, label, reference):
    """One README table row of held-out scores from a scripts/fcn-compare-masks.py report, in the column
    order MAD [95 %] | change vs the reference [95 %] (— on the reference's own row) | discrete top-1 / +-1
    | MAPE | MAD textureless; row_md is the row's first cell as the README prints it."""
    ref = label == reference
    change = f"change_vs_{reference}_percent"
    return (r"\| " + re.escape(row_md) + r" \| ([\d.]+) \[([\d.]+), ([\d.]+)\] \| "
            + (r"— " if ref else r"([+−-][\d.]+) % \[([+−-][\d.]+), ([+−-][\d.]+)\] ") + r"\| ([\d.]+) % / ([\d.]+) % \| ([\d.]+) % \| ([\d.]+) \|",
            [cmp(label, "mad_psi_continuous"), cmp(label, "mad_psi_ci95", 0), cmp(label, "mad_psi_ci95", 1)]
            + ([] if ref else [cmp(label, change, "mean"), cmp(label, change, "ci95", 0), cmp(label, change, "ci95", 1)])
            + [lambda: 100 * cmp(label, "top1")(), lambda: 100 * cmp(label, "within1")(), cmp(label, "mape_percent_continuous"),
               cmp(label, "mad_psi_textureless")],
            [0.0005, 0.005, 0.005] + ([] if ref else [0.05] * 3) + [0.05, 0.05, 0.05, 0.005])


RS, RSL = "render180-heldout-psi-sweep", "render180-heldout-psi-sweep-learned60"  # the render sweep's two cameras


def render_sweep_pct(dataset, method, key):
    """Top-1 / +-1 (percent) of the held-out render sweep (reports/fcn/render-sweep)."""
    return lambda: 100 * psi_sweep("render-sweep", dataset, method, "metrics", key, "mean")()


def render_sweep_class_top1(dataset, method, psi):
    """Top-1 (percent) at one true Psi: the render sweep's confusion-matrix diagonal."""
    def f():
        c = psi_sweep("render-sweep", dataset, method, "confusion")()
        row = c["rows_true_columns_estimated"][psi - c["psi_first_class"]]
        return 100 * row[psi - c["psi_first_class"]] / sum(row)
    return f


def render_set(key):
    return lambda: load("reports/render/tauagent24/notes.json")["summary"][key]


def render300(first=0, last=299):
    """The 300-scene set's scenes (reports/render/tauagent300), those numbered first..last."""
    return [s for s in load("reports/render/tauagent300/notes.json")["scenes"] if first <= int(s["scene"][-4:]) <= last]


def r300_stat(field, stat, first=0, last=299, scale=1.0):
    """A statistic of one per-scene field ("seconds.total_with_io", "post.black_fraction", ...) over scenes first..last."""
    def f():
        v = []
        for s in render300(first, last):
            x = s
            for k in field.split("."):
                x = x[k]
            v.append(scale * x)
        v.sort()
        return {"mean": sum(v) / len(v), "median": v[len(v) // 2], "min": v[0], "max": v[-1],
                "le40": sum(1 for x in v if x <= 40), "gt10": sum(1 for x in v if x > 10), "n": len(v)}[stat]
    return f


def denoise_sweep(row, field, report="reports/render/denoise/results.json"):
    return lambda: load(report)["settings"][row][field]["all"]


def shift_row(dataset, method, metric):
    for r in load("reports/render/point-sampling-shift/shift.json")["rows"]:
        if (r["dataset"], r["method"], r["metric"]) == (dataset, method, metric):
            return r
    raise KeyError(f"{dataset}/{method}/{metric}")


def shift_rows(metric, restoration=False):
    """The changes of one metric over the shift's rows (restoration: PSNR rows but the ceiling's)."""
    return [r["change"] for r in load("reports/render/point-sampling-shift/shift.json")["rows"]
            if r["metric"] == metric and not (restoration and r["method"] == "diffraction-ceiling")]


def cross_truth(frames, reference, field):
    """reports/render/noise/cross_truth.json: one kind of frame against one reference (all pixels, or the finest texture band)."""
    def f():
        for r in load("reports/render/noise/cross_truth.json")["results"]:
            if r["frames"] == frames and r["reference"] == reference:
                return r["check"]["texture_power"][0]["texture_power_ratio"] if field == "texture0" else r["check"]["all"][field]
        raise KeyError(frames + "/" + reference)
    return f


def render_noise(key, region=None):
    def f():
        v = load("reports/render/noise/noise.json")[key]
        return v if region is None else v[region]
    return f


def sweep(pitch, ref_nm, noise, metric, key="mean", index=None, encoding="srgb"):
    def f():
        for r in load("reports/table2-conditions/sweep.json")["rows"]:
            if (r["pixel_pitch_um"], r["psi_reference_wavelength_nm"], r["awgn_sigma_dn"], r.get("photo_encoding", "srgb")) == (pitch, ref_nm, noise, encoding):
                v = r[metric][key]
                return v if index is None else v[index]
        raise KeyError(f"sweep row {pitch} um {ref_nm} nm {noise} DN")
    return f


VALUES = "kodak-uniform-psi8-values"  # thesis-kowa with the photographs' values as intensities
VTOL = [0.005, 0.005, 0.005, 0.0005, 0.0005, 0.0005]
GTOL = [0.005, 0.005, 0.005, 0.005, 0.0005, 0.0005, 0.0005]


def values_sweep_row(pitch):
    """A value-space raw row of the Table-2 sweep: PSNR mean and interval, SSIM mean RGB / luma / volume."""
    return ([sweep(pitch, 450, 3, "psnr_db", encoding="values")] +
            [sweep(pitch, 450, 3, "psnr_db", "ci95", i, "values") for i in (0, 1)] +
            [sweep(pitch, 450, 3, m, encoding="values") for m in ("ssim", "ssim_luma", "ssim_volume")])



def paired_value(pair, i):
    """A paired difference of reports/table2-conditions/values/paired.json: its mean (i None) or CI end i."""
    def f():
        d = load("reports/table2-conditions/values/paired.json")["pairs"][pair]
        return d["mean"] if i is None else d["ci95"][i]
    return f

def values_table_row(method):
    """reports/lista's value-space Table-2 row: PSNR and interval, gain over the raw, three SSIMs."""
    gain = lambda: t2("lista", method, "psnr_db", dataset=VALUES)() - t2("lista", "raw-demosaiced", "psnr_db", dataset=VALUES)()
    return t2_psnr_ci("lista", method, VALUES) + [gain] + [t2("lista", method, m, dataset=VALUES) for m in ("ssim", "ssim_luma", "ssim_volume")]


def values_board_row(method):
    """The same from the table2-values suite's leaderboard (reports/table2-conditions/values)."""
    board = lambda: load("reports/table2-conditions/values/leaderboard.json")
    m = lambda: lb_entry(board(), VALUES, method)["metrics"]
    return ([lambda: m()["psnr_db"]["mean"], lambda: m()["psnr_db"]["ci95"][0], lambda: m()["psnr_db"]["ci95"][1],
             lambda: m()["psnr_db"]["mean"] - lb_entry(board(), VALUES, "raw-demosaiced")["metrics"]["psnr_db"]["mean"]] +
            [(lambda k: lambda: m()[k]["mean"])(k) for k in ("ssim", "ssim_luma", "ssim_volume")])


def t2c(dataset, method, metric, ci=None):
    """reports/table2-conditions' mean of a metric, or with ci=0/1 the ends of its 95 % interval."""
    def f():
        m = lb_entry(load("reports/table2-conditions/leaderboard/leaderboard.json"), dataset, method)["metrics"][metric]
        return m["mean"] if ci is None else m["ci95"][ci]
    return f


# (README fragment with one group per number, [value functions], tolerance per number)
def speed(scene, key):
    return lambda: load("reports/imaging/speed/notes.json")["scenes"][scene][key]


def size_speed(model, quarter_mp):
    """Best time in seconds of BM_RealDepthSize (model 0 linear, 1 occlusion, 2 low-rank) at a size."""
    def get():
        runs = [b["real_time"] for b in load("reports/imaging/speed/bench_imaging_size.json")["benchmarks"]
                if b.get("run_type") != "aggregate" and b["run_name"].startswith(f"BM_RealDepthSize/model:{model}/quarter_mp:{quarter_mp}/")]
        return min(runs) / 1000.0
    return get


def grouped(g, scene, key, threads=1):
    """reports/imaging/speed/bench_imaging_grouped.json: a BM_RealDepthGrouped counter, its time (ms) or
    its time over the linear model's (BM_RealDepth, automatic algorithm) at the same thread count."""
    def get():
        rows = load("reports/imaging/speed/bench_imaging_grouped.json")["benchmarks"]
        row = next(r for r in rows if r["name"].startswith(f"BM_RealDepthGrouped/group_bins:{g}/threads:{threads}/scene:{scene}/"))
        lin = next(r for r in rows if r["name"].startswith(f"BM_RealDepth/occlusion:0/algorithm:0/threads:{threads}/scene:{scene}/"))
        return row["real_time"] / lin["real_time"] if key == "ratio" else row[key]
    return get


def pt60(label, key):
    """reports/fcn/point-sampled-60: a model's continuous MAD (mad, lo, hi) or its change against the
    reference, as printed (negated where the README writes the minus sign itself)."""
    def get():
        m = load("reports/fcn/point-sampled-60/comparison.json")["models"][label]
        ch = m.get("change_vs_fixed-60-pt_percent", {})
        return {"mad": lambda: m["mad_psi_continuous"], "lo": lambda: m["mad_psi_ci95"][0], "hi": lambda: m["mad_psi_ci95"][1],
                "neg_change": lambda: -ch["mean"], "neg_change_lo": lambda: -ch["ci95"][0], "change_hi": lambda: ch["ci95"][1]}[key]()
    return get


def ltd(pair, key="mean_db", index=None):
    """reports/lista/training-data: a paired difference's mean or an end of its interval."""
    def get():
        v = load("reports/lista/training-data/notes.json")["paired_differences"][pair][key]
        return v if index is None else v[index]
    return get


def rep(report, dataset, method, metric="psnr_db"):
    return lambda: lb_entry(load(f"reports/{report}/leaderboard.json"), dataset, method)["metrics"][metric]["mean"]


def board_ci(report, dataset, method, metric="psnr_db"):
    """A leaderboard's mean and the two ends of its 95 % interval (three value functions)."""
    e = lambda: lb_entry(load(f"reports/{report}/leaderboard.json"), dataset, method)["metrics"][metric]
    return [lambda: e()["mean"], lambda: e()["ci95"][0], lambda: e()["ci95"][1]]


def paired(report_file, pair, i=None):
    """A paired difference of a paired-difference.py --json file: its mean (i None) or CI end i."""
    def f():
        d = load(report_file)["pairs"][pair]
        return d["mean"] if i is None else d["ci95"][i]
    return f


PT_DT = "reports/sparse-dictionary-training/paired.json"
PT_WT = "reports/lista/table2-warm-transposed/paired.json"


def paired3(report_file, pair):
    return [paired(report_file, pair), paired(report_file, pair, 0), paired(report_file, pair, 1)]


def sparse_row(method, dataset=VALUES):
    """reports/sparse's Table-2 row: PSNR and interval, three SSIMs, seconds per image."""
    return t2_psnr_ci("sparse", method, dataset) + [t2("sparse", method, m, dataset=dataset) for m in ("ssim", "ssim_luma", "ssim_volume", "seconds_per_image")]


def by_psi(report, dataset, method, psi, metric="psnr_db"):
    def f():
        for b in lb_entry(load(f"reports/{report}/leaderboard.json"), dataset, method)["by_psi"]:
            if abs(b["psi"] - psi) < 1e-6:
                return b[metric]
        raise KeyError(f"{method} Psi {psi}")
    return f


def held_out(method, key="held_out_mean_psnr_db"):
    return lambda: load("reports/sparse-decoder/ridge/held_out.json")["methods"][method][key]


CHECKS = [
    # OMP's dictionary size (reports/sparse-dictionary-size; issue 16).
    (r"the shipped recipe \(256 trained, 192 kept\) scores\n([\d.]+) dB, 512 → 384 scores ([\d.]+) at 2× the time, and keeping every atom loses \(256 → 256: ([\d.]+), 512 → 512: ([\d.]+)\)",
     [rep("sparse-dictionary-size", "heldout2-set", m) for m in ("omp-256-192", "omp-512-384", "omp-256-256", "omp-512-512")],
     [0.005] * 4),
    # OMP's learned decoder (reports/sparse-decoder; issue 16).
    (r"\(held-out mean ([\d.]+) to ([\d.]+) dB against ([\d.]+)\) and gains at most\n([\d.]+) dB on the six it trained on; on the 16 Kodak images \(`configs/suites/omp-decoder-kodak.json`, ridge 1e-3\)\nit scores ([\d.]+) against ([\d.]+) dB under thesis-table2 and ([\d.]+) against ([\d.]+) on thesis-kowa",
     [held_out("dec-r0.001"), held_out("dec-r1.0"), held_out("omp"),
      lambda: max(held_out(m, "trained_on_mean_psnr_db")() for m in ("dec-r0.001", "dec-r0.01", "dec-r0.1", "dec-r0.3", "dec-r1.0"))
      - held_out("omp", "trained_on_mean_psnr_db")(),
      rep("sparse-decoder/kodak", "kodak-uniform-psi8-table2", "omp-decoder"), rep("sparse-decoder/kodak", "kodak-uniform-psi8-table2", "omp"),
      rep("sparse-decoder/kodak", "kodak-uniform-psi8", "omp-decoder"), rep("sparse-decoder/kodak", "kodak-uniform-psi8", "omp")],
     [0.005, 0.0051, 0.005, 0.006] + [0.005] * 4),
    # OMP's error target (reports/sparse-error-target; issue 16).
    (r"the default gain 1.15 scores ([\d.]+) dB, 0.8 and 1.6 score\n([\d.]+) and ([\d.]+), 0.5 and 2.5 score ([\d.]+) and ([\d.]+), and 16 atoms at 1.15 score ([\d.]+)\.",
     [rep("sparse-error-target", "natural-uniform-psi8-table2", m) for m in
      ("omp-g1.15", "omp-g0.8", "omp-g1.6", "omp-g0.5", "omp-g2.5", "omp-g1.15-a16")],
     [0.005] * 6),
    # The blind-deblurring row (reports/blind-baseline; issue 16).
    (r"images at Ψ = 8\): ([\d.]+) \[[\d., ]+\] dB / ([\d.]+) against the raw's ([\d.]+) / ([\d.]+) \(the thesis: 24.57 / 0.68\);\nthe same camera with the mask: ([\d.]+) against (\d+\.\d+)",
     [rep("blind-baseline", "kodak-uniform-psi8-table2-clear", "blind-deconvolution"),
      rep("blind-baseline", "kodak-uniform-psi8-table2-clear", "blind-deconvolution", "ssim"),
      rep("blind-baseline", "kodak-uniform-psi8-table2-clear", "demosaic"), rep("blind-baseline", "kodak-uniform-psi8-table2-clear", "demosaic", "ssim"),
      rep("blind-baseline", "kodak-uniform-psi8-table2", "blind-deconvolution"), rep("blind-baseline", "kodak-uniform-psi8-table2", "demosaic")],
     [0.005, 0.0005, 0.005, 0.0005, 0.005, 0.005]),
    (r"with the clear aperture ([\d.]+) \[[\d., ]+\] dB /\n([\d.]+) against the raw's ([\d.]+) / ([\d.]+) \(Wiener told Ψ ([\d.]+), hyper-Laplacian told Ψ ([\d.]+)\), through\nthesis-kowa's mask ([\d.]+) against (\d+\.\d+)",
     [rep("blind-baseline", "kodak-uniform-psi8-clear", "blind-deconvolution"), rep("blind-baseline", "kodak-uniform-psi8-clear", "blind-deconvolution", "ssim"),
      rep("blind-baseline", "kodak-uniform-psi8-clear", "demosaic"), rep("blind-baseline", "kodak-uniform-psi8-clear", "demosaic", "ssim"),
      rep("blind-baseline", "kodak-uniform-psi8-clear", "wiener-psi"), rep("blind-baseline", "kodak-uniform-psi8-clear", "hyper-laplacian-psi-map"),
      rep("blind-baseline", "kodak-uniform-psi8", "blind-deconvolution"), rep("blind-baseline", "kodak-uniform-psi8", "demosaic")],
     [0.005, 0.0005, 0.005, 0.0005, 0.005, 0.005, 0.005, 0.005]),
    # Depth of field of every restoration method (reports/dof; issue 16).
    (r"Mean over the 60 items\n\[95 % interval\]: raw ([\d.]+) \[[\d., ]+\], Wiener told Ψ ([\d.]+), OMP blind ([\d.]+), OMP told Ψ ([\d.]+),\nLISTA T = 4 / T = 8 blind ([\d.]+) / ([\d.]+), hyper-Laplacian told Ψ ([\d.]+) \[[\d., ]+\], the diffraction\nceiling (\d+\.\d+)",
     [rep("dof", "kodak-dof", m) for m in ("demosaic", "wiener-psi", "omp-blind", "omp-told-psi", "lista-t4", "lista-t8",
                                           "hyper-laplacian-psi-map", "diffraction-ceiling")], [0.005] * 8),
    (r"\(`t8-psi8`\) is the method that is good at Ψ = 8 and bad at Ψ = 0: ([\d.]+) dB at 8, ([\d.]+) at 0, below the raw\n\(([\d.]+)\)",
     [by_psi("dof", "kodak-dof", "lista-t8-psi8", 8), by_psi("dof", "kodak-dof", "lista-t8-psi8", 0), by_psi("dof", "kodak-dof", "demosaic", 0)],
     [0.05] * 3),
    (r"Table-2 condition until 2026-12-23, whose raw PSNR matches: ([\d.]+) against 22\.63 dB\) the LISTA models made\nfor it score T = 4 ([\d.]+) dB / ([\d.]+), T = 8 ([\d.]+) \(since 2026-12-25 started from the trained T = 4, both on transposed pairs\), blind OMP ([\d.]+); the diffraction ceiling there is ([\d.]+) dB",
     [lbm("kodak-uniform-psi8-table2", "demosaic", "psnr_db"), lbm("kodak-uniform-psi8-table2", "lista-t4-table2", "psnr_db"),
      lbm("kodak-uniform-psi8-table2", "lista-t4-table2", "ssim"), lbm("kodak-uniform-psi8-table2", "lista-t8-table2", "psnr_db"),
      lbm("kodak-uniform-psi8-table2", "omp-blind", "psnr_db"), lbm("kodak-uniform-psi8-table2", "diffraction-ceiling", "psnr_db")],
     [0.005, 0.005, 0.0005, 0.005, 0.005, 0.005]),
    # LISTA's training data (issue 16; scripts/lista-training-data.py).
    (r"gains T = 4 \+([\d.]+) \[\+([\d.]+), \+([\d.]+)\] dB and T = 8 \+([\d.]+) \[\+([\d.]+), \+([\d.]+)\] dB over the same recipe on\nthe natural images alone, on (\d+) of 16 images",
     [ltd("lista-t4-renders60 - lista-t4-natural"), ltd("lista-t4-renders60 - lista-t4-natural", "ci95", 0),
      ltd("lista-t4-renders60 - lista-t4-natural", "ci95", 1), ltd("lista-t8-renders60 - lista-t8-natural"),
      ltd("lista-t8-renders60 - lista-t8-natural", "ci95", 0), ltd("lista-t8-renders60 - lista-t8-natural", "ci95", 1),
      ltd("lista-t4-renders60 - lista-t4-natural", "better_items")], [0.005] * 6 + [0]),
    (r"scores −([\d.]+) \[−([\d.]+),\n−([\d.]+)\] dB against the 60 at all of theirs\. T = 8 was still no better than T = 4 with that recipe \(−([\d.]+) \[−([\d.]+), −([\d.]+)\]",
     [lambda: -ltd("lista-t4-renders180 - lista-t4-renders60")(), lambda: -ltd("lista-t4-renders180 - lista-t4-renders60", "ci95", 0)(),
      lambda: -ltd("lista-t4-renders180 - lista-t4-renders60", "ci95", 1)(), lambda: -ltd("lista-t8-renders60 - lista-t4-renders60")(),
      lambda: -ltd("lista-t8-renders60 - lista-t4-renders60", "ci95", 0)(), lambda: -ltd("lista-t8-renders60 - lista-t4-renders60", "ci95", 1)()],
     [0.005] * 6),
    # Coded-image speed (issue 19; scripts/imaging-speed-summary.py).
    (r"\| SciPy per-bin bounding box \| ([\d.]+) \| ([\d.]+) \| ([\d.]+) \| ([\d.]+) \| ([\d.]+) \|",
     [speed(s, "scipy_1") for s in ("outdoor", "indoor", "jittered", "yard", "kitchen")], [0.005] * 5),
    (r"\| linear, low-rank 1e-4 \| ([\d.]+) \| ([\d.]+) \| ([\d.]+) \| ([\d.]+) \| ([\d.]+) \|",
     [speed(s, "lowrank_1") for s in ("outdoor", "indoor", "jittered", "yard", "kitchen")], [0.005] * 5),
    (r"\| occlusion \(tiles\) \| ([\d.]+) \| ([\d.]+) \| ([\d.]+) \| ([\d.]+) \| ([\d.]+) \|",
     [speed(s, "occlusion_1") for s in ("outdoor", "indoor", "jittered", "yard", "kitchen")], [0.005] * 5),
    (r"is ([\d.]+)–([\d.]+)× the SciPy\s+peer on all five real maps",
     [speed("outdoor", "speedup_lowrank_1"), speed("jittered", "speedup_lowrank_1")], [0.05] * 2),
    (r"met by the low-rank path on all five maps \(([\d.]+)–([\d.]+)× at 1 thread",
     [speed("outdoor", "speedup_lowrank_1"), speed("jittered", "speedup_lowrank_1")], [0.05] * 2),
    (r"at 0\.25 / 0\.5 / 1 / 2 / 4 MP: exact linear\n([\d.]+) / ([\d.]+) / ([\d.]+) / ([\d.]+) / ([\d.]+) s, low-rank 1e-4 ([\d.]+) / ([\d.]+) / ([\d.]+) / ([\d.]+) / ([\d.]+) s, occlusion\n([\d.]+) / ([\d.]+) / ([\d.]+) / ([\d.]+) / ([\d.]+) s",
     [size_speed(m, q) for m in (0, 2, 1) for q in (1, 2, 4, 8, 16)], [0.005] * 15),
    (r"\| raw input, demosaiced \(OpenCV edge-aware\) \| ([\d.]+) \[([\d.]+), ([\d.]+)\] \| ([\d.]+) \| ([\d.]+) \[([\d.]+), ([\d.]+)\] \| ([\d.]+) \|",
     t2_psnr_ci("sparse", "raw-demosaiced") + [t2("sparse", "raw-demosaiced", "ssim")]
     + t2_psnr_ci("sparse", "raw-demosaiced", KOWA) + [t2("sparse", "raw-demosaiced", "ssim", dataset=KOWA)],
     [0.005, 0.005, 0.005, 0.0005] * 2),
    (r"\| OMP blind, Ψ ∈ \{0, 4, 8\} \| ([\d.]+) \[([\d.]+), ([\d.]+)\] \| ([\d.]+) \| ([\d.]+) \[([\d.]+), ([\d.]+)\] \| ([\d.]+) \| ([\d.]+) \|",
     t2_psnr_ci("sparse", "omp-blind") + [t2("sparse", "omp-blind", "ssim")]
     + t2_psnr_ci("sparse", "omp-blind", KOWA) + [t2("sparse", "omp-blind", "ssim", dataset=KOWA), t2("sparse", "omp-blind", "seconds_per_image")],
     [0.005, 0.005, 0.005, 0.0005] * 2 + [0.005]),
    (r"\| OMP told Ψ = 8 \| ([\d.]+) \[[\d., ]+\] \| ([\d.]+) \| ([\d.]+) \[[\d., ]+\] \| ([\d.]+) \| ([\d.]+) \|",
     [t2("sparse", "omp-told-psi", "psnr_db"), t2("sparse", "omp-told-psi", "ssim"),
      t2("sparse", "omp-told-psi", "psnr_db", dataset=KOWA), t2("sparse", "omp-told-psi", "ssim", dataset=KOWA),
      t2("sparse", "omp-told-psi", "seconds_per_image")], [0.005, 0.0005, 0.005, 0.0005, 0.005]),
    (r"the raw row matches the thesis's to ([\d.]+) dB, but our OMP\s+gains \+([\d.]+) dB / \+([\d.]+) SSIM over it where the thesis gains \+3\.2 dB / \+0\.21 \(thesis-kowa: \+([\d.]+) dB\s+/ \+([\d.]+)\)",
     [lambda: abs(t2("sparse", "raw-demosaiced", "psnr_db")() - 22.63),
      lambda: t2("sparse", "omp-blind", "psnr_db")() - t2("sparse", "raw-demosaiced", "psnr_db")(),
      lambda: t2("sparse", "omp-blind", "ssim")() - t2("sparse", "raw-demosaiced", "ssim")(),
      lambda: t2("sparse", "omp-blind", "psnr_db", dataset=KOWA)() - t2("sparse", "raw-demosaiced", "psnr_db", dataset=KOWA)(),
      lambda: t2("sparse", "omp-blind", "ssim", dataset=KOWA)() - t2("sparse", "raw-demosaiced", "ssim", dataset=KOWA)()],
     [0.005, 0.005, 0.005, 0.005, 0.005]),
    (r"Knowing Ψ barely helps \(\+([\d.]+) dB\)",
     [lambda: t2("sparse", "omp-told-psi", "psnr_db")() - t2("sparse", "omp-blind", "psnr_db")()], [0.005]),
    (r"\| raw input, demosaiced \| ([\d.]+) \| ([\d.]+) \| \| ([\d.]+) \| ([\d.]+) \| \|",
     [t2("lista", "raw-demosaiced", "psnr_db"), t2("lista", "raw-demosaiced", "ssim"),
      t2("lista", "raw-demosaiced", "psnr_db", dataset=KOWA), t2("lista", "raw-demosaiced", "ssim", dataset=KOWA)], [0.005, 0.0005] * 2),
    (r"\| OMP blind, Ψ ∈ \{0, 4, 8\} \| ([\d.]+) \| ([\d.]+) \| ([\d.]+) \| ([\d.]+) \| ([\d.]+) \| ([\d.]+) \|",
     [t2("lista", "omp-blind", "psnr_db"), t2("lista", "omp-blind", "ssim"), t2("lista", "omp-blind", "seconds_per_image"),
      t2("lista", "omp-blind", "psnr_db", dataset=KOWA), t2("lista", "omp-blind", "ssim", dataset=KOWA),
      t2("lista", "omp-blind", "seconds_per_image", dataset=KOWA)], [0.005, 0.0005, 0.0005] * 2),
    *[(rf"\| LISTA T = {t}, trained at Ψ = 8 \(K = 128\){label} \| {b}([\d.]+){b} \[([\d.]+), ([\d.]+)\] \| {b}([\d.]+){b} \| {bt}([\d.]+){bt} \| ([\d.]+) \[([\d.]+), ([\d.]+)\] \| ([\d.]+) \| ([\d.]+) \|",
       t2_psnr_ci("lista", f"lista-t{t}-table2") + [t2("lista", f"lista-t{t}-table2", "ssim"), t2("lista", f"lista-t{t}-table2", "seconds_per_image")]
       + t2_psnr_ci("lista", f"lista-t{t}-psi8", KOWA)
       + [t2("lista", f"lista-t{t}-psi8", "ssim", dataset=KOWA), t2("lista", f"lista-t{t}-psi8", "seconds_per_image", dataset=KOWA)],
       [0.005, 0.005, 0.005, 0.0005, 0.0005] * 2)
      for t, label, b, bt in ((4, "", "", r"\*\*"), (8, r", started from T = 4 \(thesis-table2\)", r"\*\*", ""))],  # bold: the best PSNR and time
    (r"\| LISTA T = 4 / T = 8, blind \(Ψ 0…8, K = 192\) \| \| \| \| ([\d.]+) / ([\d.]+) \| ([\d.]+) / ([\d.]+) \| ([\d.]+) / ([\d.]+) \|",
     [t2("lista", "lista-t4-blind", "psnr_db", dataset=KOWA), t2("lista", "lista-t8-blind", "psnr_db", dataset=KOWA),
      t2("lista", "lista-t4-blind", "ssim", dataset=KOWA), t2("lista", "lista-t8-blind", "ssim", dataset=KOWA),
      t2("lista", "lista-t4-blind", "seconds_per_image", dataset=KOWA), t2("lista", "lista-t8-blind", "seconds_per_image", dataset=KOWA)],
     [0.005, 0.005, 0.0005, 0.0005, 0.0005, 0.0005]),
    (r"\| LISTA T = 4, 4:2:2 YCbCr output \| \| \| \| ([\d.]+) \| ([\d.]+) \| ([\d.]+) \|",
     [t2("lista", "lista-t4-psi8-ycbcr", "psnr_db", dataset=KOWA), t2("lista", "lista-t4-psi8-ycbcr", "ssim", dataset=KOWA),
      t2("lista", "lista-t4-psi8-ycbcr", "seconds_per_image", dataset=KOWA)], [0.005, 0.0005, 0.0005]),
    (r"\| 16-bit fixed point, every model \| within ([\d.]+) dB of float \| \| \(emulation\) \| within ([\d.]+) dB",
     [lambda: max_fixed_gap(None), lambda: max_fixed_gap(KOWA)], [0.0001, 0.0001]),
    (r"\*\*T = 8 above T = 4\*\*: ([\d.]+) against ([\d.]+) dB,\n\+([\d.]+) \[\+([\d.]+), \+([\d.]+)\] paired over the 16 images \((\d+) of 16; `reports/lista/paired-table2\.json`; the thesis: \+0\.30\),\ngains of \+([\d.]+) and \+([\d.]+) dB over the raw against the thesis's \+3\.53 and \+3\.23; T = 4 is ([\d.]+) dB below the\nthesis's PSNR and T = 8 ([\d.]+) dB below its\. SSIM is 0\.10 below the thesis's\. T = 4 runs at ([\d.]+) s",
     [t2("lista", "lista-t8-table2", "psnr_db"), t2("lista", "lista-t4-table2", "psnr_db")]
     + paired3("reports/lista/paired-table2.json", "lista-t8-table2:lista-t4-table2")
     + [lambda: load("reports/lista/paired-table2.json")["pairs"]["lista-t8-table2:lista-t4-table2"]["better"],
        lambda: t2("lista", "lista-t8-table2", "psnr_db")() - t2("lista", "raw-demosaiced", "psnr_db")(),
        lambda: t2("lista", "lista-t4-table2", "psnr_db")() - t2("lista", "raw-demosaiced", "psnr_db")(),
        lambda: 25.86 - t2("lista", "lista-t4-table2", "psnr_db")(), lambda: 26.16 - t2("lista", "lista-t8-table2", "psnr_db")(),
        t2("lista", "lista-t4-table2", "seconds_per_image")],
     [0.005, 0.005] + [0.0005] * 3 + [0] + [0.005] * 4 + [0.0005]),
    (r"blind OMP 21\.04 dB against raw 19\.30 dB, better on every strip\n\(interiors, 16 px from the strip borders: ([\d.]+) / ([\d.]+) / ([\d.]+) / ([\d.]+) / ([\d.]+) dB",
     [strip("sparse", "omp-blind", p) for p in (0, 2, 4, 6, 8)], [0.005] * 5),
    (r"MAD ([\d.]+) Ψ overall \(([\d.]+) and ([\d.]+) on the Ψ = 2, 4 strips, ([\d.]+) on the smooth Ψ = 8 face\)",
     [lambda: load("reports/sparse/notes.json")["fig36_strips"]["sparse-depth"]["whole"]["mean"],
      strip("sparse", "sparse-depth", 2), strip("sparse", "sparse-depth", 4), strip("sparse", "sparse-depth", 8)], [0.005] * 4),
    (r"LISTA T = 8 blind ([\d.]+) / ([\d.]+) / ([\d.]+) / ([\d.]+) / ([\d.]+)\n\(whole frame",
     [strip("lista", "lista-t8-blind", p) for p in (0, 2, 4, 6, 8)], [0.005] * 5),
    # The reference leaderboard's summary.
    (r"T = 8 trained at Ψ = 8: ([\d.]+) dB / ([\d.]+) SSIM at ([\d.]+) s/MP; the blind T = 4: ([\d.]+) dB at ([\d.]+) s/MP",
     [lbm("kodak-uniform-psi8", "lista-t8-psi8", "psnr_db"), lbm("kodak-uniform-psi8", "lista-t8-psi8", "ssim"),
      lbt("kodak-uniform-psi8", "lista-t8-psi8"), lbm("kodak-uniform-psi8", "lista-t4", "psnr_db"), lbt("kodak-uniform-psi8", "lista-t4")],
     [0.05, 0.0005, 0.005, 0.05, 0.005]),
    (r"blind OMP \(([\d.]+) dB / ([\d.]+), ([\d.]+) s/MP; ([\d.]+) dB with the predicted patch DC and two DC back-projection steps,\n`omp-blind-dcbp`, since 2026-12-24, which gains on every set but the clear-aperture one, −([\d.]+) dB\), Wiener told the true Ψ \(([\d.]+) / ([\d.]+)\) and the demosaiced raw\n\(([\d.]+) / ([\d.]+)\)",
     [lbm("kodak-uniform-psi8", "omp-blind", "psnr_db"), lbm("kodak-uniform-psi8", "omp-blind", "ssim"), lbt("kodak-uniform-psi8", "omp-blind"),
      lbm("kodak-uniform-psi8", "omp-blind-dcbp", "psnr_db"),
      lambda: lbm("kodak-uniform-psi8-clear", "omp-blind", "psnr_db")() - lbm("kodak-uniform-psi8-clear", "omp-blind-dcbp", "psnr_db")(),
      lbm("kodak-uniform-psi8", "wiener-psi", "psnr_db"), lbm("kodak-uniform-psi8", "wiener-psi", "ssim"),
      lbm("kodak-uniform-psi8", "demosaic", "psnr_db"), lbm("kodak-uniform-psi8", "demosaic", "ssim")],
     [0.05, 0.0005, 0.05, 0.05, 0.005, 0.05, 0.0005, 0.05, 0.0005]),
    (r"Sparse depth reads Ψ to MAD ([\d.]+) on Kodak\nat Ψ = 8 and ([\d.]+) on the planes scenes, but only ([\d.]+) on the rendered scenes \(a constant guess: ([\d.]+)\)\.",
     [lbm("kodak-uniform-psi8", "sparse-depth", "mad_psi"), lbm("kodak-planes", "sparse-depth", "mad_psi"),
      lbm("render-quick", "sparse-depth", "mad_psi"), lbm("render-quick", "constant-psi", "mad_psi")], [0.05] * 4),
    (r"the planes scenes \(MAD ([\d.]+) against ([\d.]+); 0.84 before the fine-tune\) but not at a uniform Ψ = 8 \(([\d.]+) against ([\d.]+);",
     [lbm("kodak-planes", "fcn-fixed-mask", "mad_psi"), lbm("kodak-planes", "sparse-depth", "mad_psi"),
      lbm("kodak-uniform-psi8", "fcn-fixed-mask", "mad_psi"), lbm("kodak-uniform-psi8", "sparse-depth", "mad_psi")], [0.05] * 4),
    (r"the FCN reads Ψ to MAD ([\d.]+) \(fixed mask; ([\d.]+) discrete / ([\d.]+)\ncontinuous with the learned mask",
     [lbm("render-quick", "fcn-fixed-mask", "mad_psi"), lbm("render-quick-fcn", "fcn-discrete", "mad_psi"), lbm("render-quick-fcn", "fcn", "mad_psi")],
     [0.05] * 3),
    # The point-sampling shift of the rendered leaderboard rows (reports/render/point-sampling-shift/shift.json).
    (r"restoration PSNR ([\d.]+)–([\d.]+) dB lower and SSIM ([\d.]+)–([\d.]+) lower, the diffraction\nceiling ([\d.]+) dB lower \(([\d.]+) → ([\d.]+) dB\), the raw input ([\d.]+) dB",
     [lambda: -max(shift_rows("psnr_db", restoration=True)), lambda: -min(shift_rows("psnr_db", restoration=True)),
      lambda: -max(shift_rows("ssim")), lambda: -min(shift_rows("ssim")),
      lambda: -shift_row("render-quick", "diffraction-ceiling", "psnr_db")["change"],
      lambda: shift_row("render-quick", "diffraction-ceiling", "psnr_db")["committed"],
      lambda: shift_row("render-quick", "diffraction-ceiling", "psnr_db")["point_sampled"],
      lambda: -shift_row("render-quick", "demosaic", "psnr_db")["change"]], [0.005] * 8),
    (r"learned mask ([\d.]+) → ([\d.]+), fixed ([\d.]+) → ([\d.]+): the blur cues",
     [lambda: shift_row("render-quick-fcn", "fcn", "mad_psi")["committed"], lambda: shift_row("render-quick-fcn", "fcn", "mad_psi")["point_sampled"],
      lambda: shift_row("render-quick", "fcn-fixed-mask", "mad_psi")["committed"],
      lambda: shift_row("render-quick", "fcn-fixed-mask", "mad_psi")["point_sampled"]], [0.0005] * 4),
    # The aggregation window (scripts/aggregation-window.sh -> reports/sparse-aggregation-window/leaderboard.json).
    (r"OMP ([\d.]+) → ([\d.]+) dB at σ 2.5 px \(1.5 px: ([\d.]+)\), LISTA T = 4 ([\d.]+) → ([\d.]+) and T = 8 ([\d.]+) → ([\d.]+) at\nσ 2 px",
     [(lambda m: lambda: lb_entry(load("reports/sparse-aggregation-window/leaderboard.json"), "heldout2-set", m)["metrics"]["psnr_db"]["mean"])(m)
      for m in ("omp-w0", "omp-w2.5", "omp-w1.5", "t4-table2-w0", "t4-table2-w2", "t8-table2-w0", "t8-table2-w2")], [0.005] * 7),
    # The rendered set and its noise (scripts/render-summary.py, scripts/render-noise-report.sh).
    (r"\*\*([\d.]+) s per frame on average\*\* \(([\d.]+)–([\d.]+) s",
     [render_set("seconds_total_mean"), render_set("seconds_total_min"), render_set("seconds_total_max")], [0.05] * 3),
    (r"is \*\*([\d.]+) % on average\*\* \(median [\d.]+ %, max ([\d.]+) %",
     [lambda: 100 * render_set("textureless_fraction_mean")(), lambda: 100 * render_set("textureless_fraction_max")()], [0.05] * 2),
    # The shipped FCN models on the 300-scene set's held-out scenes (reports/fcn/shipped-on-300; issue 15).
    (r"`learned60-ft-180` continuous MAD \*\*([\d.]+) \[([\d.]+), ([\d.]+)\]\*\* Ψ \(0.939 on its own\s+45 held-out scenes\), top-1 ([\d.]+) %, ±1 ([\d.]+) %, MAPE ([\d.]+) %; `learned60-cls-180` ([\d.]+), top-1 ([\d.]+) %, ±1 ([\d.]+) %",
     [sh300("learned60-ft-180", "mad_psi_continuous"), sh300("learned60-ft-180", "mad_psi_ci95", 0),
      sh300("learned60-ft-180", "mad_psi_ci95", 1), percent(sh300("learned60-ft-180", "top1")),
      percent(sh300("learned60-ft-180", "within1")), sh300("learned60-ft-180", "mape_percent_continuous"),
      sh300("learned60-cls-180", "mad_psi_continuous"), percent(sh300("learned60-cls-180", "top1")),
      percent(sh300("learned60-cls-180", "within1"))],
     [0.005] * 3 + [0.05] * 3 + [0.005] + [0.05] * 2),
    # The FCN retrained on the 300-scene set against the shipped one (reports/fcn/compare-300; issue 15).
    (r"continuous MAD\s+\*\*([\d.]+) \[([\d.]+), ([\d.]+)\]\*\* Ψ against ([\d.]+), \*\*−([\d.]+) % \[−([\d.]+), −([\d.]+)\]\*\*, top-1 ([\d.]+) % / ±1 ([\d.]+) % against ([\d.]+) / ([\d.]+) %,\s+MAPE ([\d.]+) % against ([\d.]+) %",
     [c300("learned60-300", "mad_psi_continuous"), c300("learned60-300", "mad_psi_ci95", 0), c300("learned60-300", "mad_psi_ci95", 1),
      c300("learned60-180", "mad_psi_continuous")]
     + [(lambda g: lambda: -g())(c300("learned60-300", "change_vs_learned60-180_percent", *k)) for k in (("mean",), ("ci95", 0), ("ci95", 1))]
     + [percent(c300(m, k)) for m in ("learned60-300", "learned60-180") for k in ("top1", "within1")]
     + [c300(m, "mape_percent_continuous") for m in ("learned60-300", "learned60-180")],
     [0.005] * 4 + [0.05] * 3 + [0.05] * 6),
    # The 300-scene set (reports/render/tauagent300): times of the scenes rendered on an idle machine, texture, exposure, Psi.
    (r"in\s+\*\*([\d.]+) s a frame\*\* on average \(median ([\d.]+) s, ([\d.]+)–([\d.]+) s; (\d+) of (\d+) within 40 s\): colour render ([\d.]+) s,\s+scene build ([\d.]+) s",
     [r300_stat("seconds.total_with_io", k, 171) for k in ("mean", "median", "min", "max", "le40", "n")]
     + [r300_stat("seconds.render_rgb", "mean", 171), r300_stat("seconds.build", "mean", 171)], [0.05] * 4 + [0.5] * 2 + [0.05] * 2),
    (r"0000–0153 at one thread beside other work\s+\(([\d.]+) s on average\), 0154–0170 at two threads beside a CI run \(([\d.]+) s\)",
     [r300_stat("seconds.total_with_io", "mean", 0, 153), r300_stat("seconds.total_with_io", "mean", 154, 170)], [0.05] * 2),
    (r"textureless share\s+is ([\d.]+) % on average\*\*\s+\(median ([\d.]+) %; (\d+) of 300 scenes above 10 %, the most ([\d.]+) %",
     [r300_stat("post.textureless_fraction", k, scale=100) for k in ("mean", "median", "gt10", "max")], [0.05, 0.05, 0.5, 0.05]),
    (r"Exposure: clipped ([\d.]+) % on\s+average \(max ([\d.]+) %\), black ([\d.]+) % \(max ([\d.]+) %",
     [r300_stat("post.clipped_fraction", k, scale=100) for k in ("mean", "max")]
     + [r300_stat("post.black_fraction", k, scale=100) for k in ("mean", "max")], [0.005] * 3 + [0.05]),
    (r"Ψ for thesis-kowa: (\d+)–(\d+) occupied 0.1-bins \(mean (\d+)\), (\d+) of 300 reach both ends to the bin,\s+([\d.]+) % of the pixels clamped on average \(median ([\d.]+) %; ([\d.]+) % on one street",
     [r300_stat("occupied_psi_bins", k) for k in ("min", "max", "mean")]
     + [lambda: load("reports/render/tauagent300/notes.json")["summary"]["reach_both_ends"]]
     + [r300_stat("clamped_fraction", k, scale=100) for k in ("mean", "median", "max")], [0.5] * 4 + [0.05] * 3),
    (r"tauagent frames against a second seed \*\*([\d.]+) DN\*\* over all\npixels \(([\d.]+) on textured areas, ([\d.]+) on flat ones, ([\d.]+) on object edges",
     [render_noise("tauagent_vs_second_seed_mean", r) for r in ("all", "textured", "flat", "edges")], [0.005] * 4),
    (r"quick scenes ([\d.]+) DN per render \(edges ([\d.]+)\), systematic error ([\d.]+) DN, total error ([\d.]+) DN against\nthe reference, bias (-?[\d.]+) DN, texture power kept ([\d.]+) / ([\d.]+) / ([\d.]+)",
     [render_noise("quick_vs_second_seed_and_1024_sample_reference_mean", "all"),
      render_noise("quick_vs_second_seed_and_1024_sample_reference_mean", "edges"), render_noise("systematic_rms_dn_mean", "all"),
      render_noise("error_rms_dn_mean", "all"), render_noise("bias_dn_mean")] +
     [(lambda b: lambda: load("reports/render/noise/noise.json")["texture_power_ratio_mean"][b])(b) for b in range(3)], [0.005] * 8),
    # The denoiser sweep (scripts/render-denoise-sweep.py -> reports/render/denoise/results.json).
    (r"\| \*\*shipped: 11 px, σ 3 px, guide 0.12, depth weight 20\*\* \| ([\d.]+) \| ([\d.]+) \| \*\*([\d.]+)\*\* \|",
     [denoise_sweep(0, "noise_dn"), denoise_sweep(0, "systematic_rms_dn"), denoise_sweep(0, "error_rms_dn")], [0.005] * 3),
    (r"\| until 2026-12-18: 19 px, σ 6 px, guide 0.12, depth weight 5 \| ([\d.]+) \| ([\d.]+) \| ([\d.]+) \|",
     [denoise_sweep(1, "noise_dn"), denoise_sweep(1, "systematic_rms_dn"), denoise_sweep(1, "error_rms_dn")], [0.005] * 3),
    (r"it keeps ([\d.]+) of the raw ([\d.]+) DN on the\n  quick scenes", [denoise_sweep(12, "noise_dn"), denoise_sweep(2, "noise_dn")], [0.005] * 2),
    (r"\| 7 px, σ 2 px, guide 0.12, depth weight 20 \| ([\d.]+) \| ([\d.]+) \| ([\d.]+) \|",
     [denoise_sweep(9, "noise_dn"), denoise_sweep(9, "systematic_rms_dn"), denoise_sweep(9, "error_rms_dn")], [0.005] * 3),
    (r"\| shipped, on 1.5 px-filtered frames \(as until 2026-12-18\) \| ([\d.]+) \| ([\d.]+) \| ([\d.]+) \|",
     [denoise_sweep(0, f, "reports/render/denoise-filter1.5/results.json") for f in ("noise_dn", "systematic_rms_dn", "error_rms_dn")],
     [0.005] * 3),
    (r"`reports/render/noise-filter1.5/`: ([\d.]+), edges ([\d.]+)\)",
     [(lambda r: lambda: load("reports/render/noise-filter1.5/noise.json")["tauagent_vs_second_seed_mean"][r])(r) for r in ("all", "edges")],
     [0.005] * 2),
    (r"point-sampled frames against the point-sampled reference ([\d.]+) / ([\d.]+) / ([\d.]+), ([\d.]+);\n"
     r"1.5 px frames against the 1.5 px reference ([\d.]+) / ([\d.]+) / ([\d.]+), ([\d.]+); crossed, the 1.5 px frames score\n"
     r"([\d.]+) DN and keep ([\d.]+) of the finest band of the point-sampled truth, the point-sampled ones ([\d.]+) DN",
     [cross_truth("point", "point", f) for f in ("noise_dn", "systematic_rms_dn", "error_rms_dn", "texture0")] +
     [cross_truth("filter1.5", "filter1.5", f) for f in ("noise_dn", "systematic_rms_dn", "error_rms_dn", "texture0")] +
     [cross_truth("filter1.5", "point", "error_rms_dn"), cross_truth("filter1.5", "point", "texture0"),
      cross_truth("point", "filter1.5", "error_rms_dn")], [0.005] * 11),
    (r"\| none \(the raw frame\) \| ([\d.]+) \| ([\d.]+) \| ([\d.]+) \|",
     [denoise_sweep(2, "noise_dn"), denoise_sweep(2, "systematic_rms_dn"), denoise_sweep(2, "error_rms_dn")], [0.005] * 3),
    # Start-up and end-to-end times (scripts/measure-startup.sh -> reports/startup/times.json).
    (r"`phasebench --version` 0\.54–0\.75 s\n→ ([\d.]+) s \(`simulate --help` ([\d.]+) s\)",
     [startup("version"), startup("simulate_help")], [0.015, 0.015]),
    (r"`simulate` \(kodim05, Ψ = 8\)\n1\.11 s → ([\d.]+) s end to end \(EXRs are compressed on OpenEXR's thread pool\); `restore --method omp` on a 768×512 raw 3\.0–4\.1 s → ([\d.]+) s",
     [startup("simulate_kodim05_psi8"), startup("restore_omp_768x512")], [0.1, 0.1]),
    (r"`restore --method lista-t4` 1\.4–1\.6 s → ([\d.]+) s", [startup("restore_lista_t4_768x512")], [0.06]),
    (r"`depth --method\nfcn-discrete` ([\d.]+) s", [startup("depth_fcn_768x512")], [0.1]),
    (r"`depth --method fcn` on a full-HD raw ([\d.]+) s", [startup("depth_fcn_continuous_1920x1080")], [0.1]),
    # FCN inference speed (build/release/benchmark/bench_fcn --benchmark_out=reports/fcn/bench_fcn.json).
    (r"full-HD raw \(1920×1080\) →\ncontinuous Ψ in ([\d.]+) ms on two LibTorch threads \(([\d.]+) ms on one\), the discrete class map in ([\d.]+) ms",
     [gbench("fcn", "BM_FcnDepth/w:1920/h:1080/continuous:1/threads:2"), gbench("fcn", "BM_FcnDepth/w:1920/h:1080/continuous:1/threads:1"),
      gbench("fcn", "BM_FcnDepth/w:1920/h:1080/continuous:0/threads:2")], [1, 1, 1]),
    # FCN validation (models/fcn/*/validation/evaluation.json).
    (r"\| MAD in Ψ: discrete / continuous \| ([\d.]+) / ([\d.]+) \| ([\d.]+) / ([\d.]+) \|",
     [fcn("default", "mad_psi_discrete"), fcn("default", "mad_psi_continuous"), fcn("fixed-mask", "mad_psi_discrete"),
      fcn("fixed-mask", "mad_psi_continuous")], [0.005] * 4),
    (r"\| MAD in Ψ, continuous, 95 % interval over scenes \| \[([\d.]+), ([\d.]+)\] \| \[([\d.]+), ([\d.]+)\] \| ([\d.]+) \[([\d.]+), ([\d.]+)\] \|",
     [masks("learned", "mad_psi_ci95", 0), masks("learned", "mad_psi_ci95", 1), masks("fixed", "mad_psi_ci95", 0), masks("fixed", "mad_psi_ci95", 1),
      masks("clear", "mad_psi_continuous"), masks("clear", "mad_psi_ci95", 0), masks("clear", "mad_psi_ci95", 1)], [0.005] * 7),
    (r"top-1 ([\d.]+) / ([\d.]+) / ([\d.]+) / ([\d.]+) % and ±1 ([\d.]+) / ([\d.]+) / ([\d.]+) / ([\d.]+) % at 306 /\n612 / 1224 / 2448 training contexts",
     [curve(n, k) for k in ("top1", "within1") for n in (306, 612, 1224, 2448)], [0.05] * 8),
    (r"flattens: top-1 ([\d.]+) / ([\d.]+) / ([\d.]+) / ([\d.]+) % and ±1\n([\d.]+) / ([\d.]+) / ([\d.]+) / ([\d.]+) % at 846 / 1692 / 3384 / 6768 training contexts",
     [curve(n, k, "reports/fcn/learning-curve-180/learning_curve.json") for k in ("top1", "within1") for n in (846, 1692, 3384, 6768)],
     [0.05] * 8),
    # The 180-scene retrain, all four models on the same 45 held-out scenes (reports/fcn/compare-180/).
    (r"\| FCN top-1 / ±1 \(discrete\) \| " + r" \| ".join([r"([\d.]+) % / ([\d.]+) %"] * len(C180)) + r" \|",
     [(lambda g: (lambda: 100 * g()))(cmp180(m, k)) for m in C180 for k in ("top1", "within1")], [0.05] * 2 * len(C180)),
    (r"\| MAD in Ψ, continuous \[95 % over the 45 scenes\] \| " + r" \| ".join([r"([\d.]+) \[([\d.]+), ([\d.]+)\]"] * len(C180)) + r" \|",
     [g for m in C180 for g in (cmp180(m, "mad_psi_continuous"), cmp180(m, "mad_psi_ci95", 0), cmp180(m, "mad_psi_ci95", 1))],
     [0.0005, 0.005, 0.005] * len(C180)),
    (r"\| against the fixed mask at 180 scenes \| — \| " + r" \| ".join([r"([+−-][\d.]+) % \[([+−-][\d.]+), ([+−-][\d.]+)\]"] * (len(C180) - 1)) + r" \|",
     [g for m in C180[1:] for g in (cmp180(m, CH180, "mean"), cmp180(m, CH180, "ci95", 0), cmp180(m, CH180, "ci95", 1))], [0.05] * 3 * (len(C180) - 1)),
    (r"\| top-1 / ±1, textured pixels away from depth edges \(([\d.]+) % of the pixels\) \| " + r" \| ".join([r"([\d.]+) % / ([\d.]+) %"] * len(C180)) + r" \|",
     [(lambda: 100 * cmp180("fixed-180", "interior_textured_fraction")())]
     + [(lambda g: (lambda: 100 * g()))(cmp180(m, k)) for m in C180 for k in ("top1_interior_textured", "within1_interior_textured")],
     [0.5] + [0.05] * 2 * len(C180)),
    (r"the FCN\nreaches ([\d.]+) % top-1 and ([\d.]+) % ±1 \(`learned60-mask-180`; `fixed-mask-180` ([\d.]+) % / ([\d.]+) %\)",
     [(lambda g: (lambda: 100 * g()))(cmp180(m, k)) for m in ("learned60-180", "fixed-180") for k in ("top1_interior_textured", "within1_interior_textured")],
     [0.05] * 4),
    (r"\| MAPE \(continuous, focus 1.1 m\) \| " + r" \| ".join([r"([\d.]+) %"] * len(C180)) + r" \|",
     [cmp180(m, "mape_percent_continuous") for m in C180], [0.05] * len(C180)),
    # The jointly learned mask on 180 scenes (models/fcn/learned-mask-180).
    (r"converges to almost the mask `default` learned on 60 scenes: ring radii\n([\d.]+) / ([\d.]+) against ([\d.]+) / ([\d.]+), phases ([\d.]+) / ([\d.]+) rad against ([\d.]+) / ([\d.]+) \(the thesis's mask:\n([\d.]+) / ([\d.]+), ([\d.]+) / ([\d.]+)\)",
     [fcn_mask(m, "radii", i) for m in ("learned-mask-180", "learned60-mask-180") for i in (0, 1)]
     + [fcn_mask(m, "phases_rad", i) for m in ("learned-mask-180", "learned60-mask-180") for i in (0, 1)]
     + [fcn_mask("fixed-mask-180", k, i) for k in ("radii", "phases_rad") for i in (0, 1)],
     [0.0005] * 4 + [0.005] * 4 + [0.005] * 4),
    (r"Its classifier reaches ([\d.]+) % / ([\d.]+) % top-1 / ±1 \(`fixed-mask-180`: ([\d.]+) % /\n([\d.]+) %\), its FCN MAD ([\d.]+) \[([\d.]+), ([\d.]+)\], ([+−-][\d.]+) % \[([+−-][\d.]+), ([+−-][\d.]+)\]",
     [(lambda m, k: (lambda: 100 * load(f"models/fcn/{m}/model.json")["provenance"]["classifier"]["test_in_graph"][k]))(m, k)
      for m in ("learned-mask-180", "fixed-mask-180") for k in ("top1", "within1")]
     + [cmp180("joint-180", "mad_psi_continuous"), cmp180("joint-180", "mad_psi_ci95", 0), cmp180("joint-180", "mad_psi_ci95", 1),
        cmp180("joint-180", CH180, "mean"), cmp180("joint-180", CH180, "ci95", 0), cmp180("joint-180", CH180, "ci95", 1)],
     [0.05] * 4 + [0.0005, 0.005, 0.005, 0.05, 0.05, 0.05]),
    (r"reads Ψ to MAD\n([\d.]+) \[([\d.]+), ([\d.]+)\] against sparse depth's ([\d.]+) \[([\d.]+), ([\d.]+)\] \(a constant guess ([\d.]+)\), at ([\d.]+) against\n([\d.]+) s/MP; the 60-scene `fixed-mask` scored ([\d.]+) \[([\d.]+), ([\d.]+)\]",
     [sweep_fcn("fcn-fixed-mask-180", "metrics", "mad_psi", "mean"), sweep_fcn("fcn-fixed-mask-180", "metrics", "mad_psi", "ci95", 0),
      sweep_fcn("fcn-fixed-mask-180", "metrics", "mad_psi", "ci95", 1), sweep_fcn("sparse-depth", "metrics", "mad_psi", "mean"),
      sweep_fcn("sparse-depth", "metrics", "mad_psi", "ci95", 0), sweep_fcn("sparse-depth", "metrics", "mad_psi", "ci95", 1),
      sweep_fcn("constant-psi", "metrics", "mad_psi", "mean"), sweep_fcn("fcn-fixed-mask-180", "seconds_per_megapixel", "mean"),
      sweep_fcn("sparse-depth", "seconds_per_megapixel", "mean"), sweep_fcn("fcn-fixed-mask", "metrics", "mad_psi", "mean"),
      sweep_fcn("fcn-fixed-mask", "metrics", "mad_psi", "ci95", 0), sweep_fcn("fcn-fixed-mask", "metrics", "mad_psi", "ci95", 1)],
     [0.005] * 7 + [0.0005, 0.05] + [0.005] * 3),
    (r"\(([\d.]+)–([\d.]+) at Ψ −4 … −1, where sparse depth's dictionaries fail:\n([\d.]+) at Ψ = −4\) and its error grows steadily with Ψ \(([\d.]+) at Ψ = 8, ([\d.]+) at 10\), while sparse depth is best\nat Ψ 3–5 \(([\d.]+)–([\d.]+)\)",
     [lambda: min(sweep_fcn_psi("fcn-fixed-mask-180", p)() for p in (-4, -3, -2, -1)),
      lambda: max(sweep_fcn_psi("fcn-fixed-mask-180", p)() for p in (-4, -3, -2, -1)),
      sweep_fcn_psi("sparse-depth", -4), sweep_fcn_psi("fcn-fixed-mask-180", 8), sweep_fcn_psi("fcn-fixed-mask-180", 10),
      sweep_fcn_psi("sparse-depth", 4), sweep_fcn_psi("sparse-depth", 3)], [0.005] * 7),
    (r"\| the same, true Ψ within 0\.1 of a class centre \(([\d.]+) % of the pixels\) \| " + r" \| ".join([r"([\d.]+) % / ([\d.]+) %"] * len(C180)) + r" \|",
     [lambda: 100 * cmp180("learned60-180", "class_centre_interior_textured_fraction")()]
     + [(lambda g: (lambda: 100 * g()))(cmp180(m, k)) for m in C180 for k in ("top1_class_centre_interior_textured", "within1_class_centre_interior_textured")],
     [0.5] + [0.05] * 2 * len(C180)),
    (r"the edges\nand textureless pixels cost (\d+) points \(([\d.]+) % on the textured interior\), the continuous truth (\d+) \(([\d.]+) % on\nthe textured interior at class centres, (\d+) % of the pixels; ([\d.]+) % on all class-centre pixels\), and (\d+) are\nleft against the uniform frames \(([\d.]+) %\)",
     [lambda: 100 * (cmp180("learned60-180", "top1_interior_textured")() - cmp180("learned60-180", "top1")()),
      lambda: 100 * cmp180("learned60-180", "top1_interior_textured")(),
      lambda: 100 * (cmp180("learned60-180", "top1_class_centre_interior_textured")() - cmp180("learned60-180", "top1_interior_textured")()),
      lambda: 100 * cmp180("learned60-180", "top1_class_centre_interior_textured")(),
      lambda: 100 * cmp180("learned60-180", "class_centre_interior_textured_fraction")(),
      lambda: 100 * cmp180("learned60-180", "top1_class_centre")(),
      lambda: render_sweep_pct(RSL, "fcn-learned60-180-discrete", "top1")() - 100 * cmp180("learned60-180", "top1_class_centre_interior_textured")(),
      render_sweep_pct(RSL, "fcn-learned60-180-discrete", "top1")],
     [0.6, 0.05, 0.6, 0.05, 0.5, 0.05, 0.6, 0.05]),
    (r"MAD 1\.028 \[([\d.]+), ([\d.]+)\] against\none-hot's ([\d.]+), ([+−-][\d.]+) % \[([+−-][\d.]+), ([+−-][\d.]+)\] against the fixed mask \(one-hot ([+−-][\d.]+) %\), top-1 ([\d.]+) %, ±1 ([\d.]+) %,\nMAPE ([\d.]+) %",
     [cmp180("twohot-180", "mad_psi_ci95", 0), cmp180("twohot-180", "mad_psi_ci95", 1), cmp180("learned60-180", "mad_psi_continuous"),
      cmp180("twohot-180", CH180, "mean"), cmp180("twohot-180", CH180, "ci95", 0), cmp180("twohot-180", CH180, "ci95", 1),
      cmp180("learned60-180", CH180, "mean"), lambda: 100 * cmp180("twohot-180", "top1")(), lambda: 100 * cmp180("twohot-180", "within1")(),
      cmp180("twohot-180", "mape_percent_continuous")],
     [0.005, 0.005, 0.0005, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05]),
    (r"then the FCN stage took ([\d.]+) min and the continuous one ([\d.]+) min on one thread",
     [lambda: load("models/fcn/learned60-twohot-180/training.json")["fcn"]["seconds"] / 60,
      lambda: load("models/fcn/learned60-twohot-180/training.json")["continuous"]["seconds"] / 60], [0.05, 0.05]),
    (r"the learned-mask model's MAD goes ([\d.]+) → ([\d.]+), ([+−-][\d.]+) %\n\[([+−-][\d.]+), ([+−-][\d.]+)\] \(paired over scenes\), top-1 ([\d.]+) → ([\d.]+) %, ±1 ([\d.]+) → ([\d.]+) %, and the fixed-mask model's\n([\d.]+) → ([\d.]+); but the discrete map then costs ([\d.]+) s/MP against ([\d.]+)",
     [shs("learned60-180", "mad_psi_continuous"), shs("learned60-180-shift2", "mad_psi_continuous"),
      shs("learned60-180-shift2", "change_vs_learned60-180_percent", "mean"), shs("learned60-180-shift2", "change_vs_learned60-180_percent", "ci95", 0),
      shs("learned60-180-shift2", "change_vs_learned60-180_percent", "ci95", 1),
      lambda: 100 * shs("learned60-180", "top1")(), lambda: 100 * shs("learned60-180-shift2", "top1")(),
      lambda: 100 * shs("learned60-180", "within1")(), lambda: 100 * shs("learned60-180-shift2", "within1")(),
      shs("fixed-180", "mad_psi_continuous"), shs("fixed-180-shift2", "mad_psi_continuous"),
      lambda: load("reports/fcn/shift-and-stitch/learned60-180-shift2/evaluation.json")["seconds_per_mpixel"],
      lambda: load("reports/fcn/shift-and-stitch/learned60-180/evaluation.json")["seconds_per_mpixel"]],
     [0.0005, 0.0005, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.0005, 0.0005, 0.0005, 0.0005]),
    (r"512×256 renders to MAD ([\d.]+) \(top-1 ([\d.]+) %, ±1 ([\d.]+) %; on the same scenes at exact class Ψ, the\nclassifier's condition, top-1 ([\d.]+) %, ±1 ([\d.]+) %",
     [cmp180("learned60-180", "mad_psi_continuous"), lambda: 100 * cmp180("learned60-180", "top1")(), lambda: 100 * cmp180("learned60-180", "within1")(),
      render_sweep_pct(RSL, "fcn-learned60-180-discrete", "top1"), render_sweep_pct(RSL, "fcn-learned60-180-discrete", "within1")],
     [0.005, 0.05, 0.05, 0.05, 0.05]),
    # The continuous stage fine-tuned longer (reports/fcn/continuous-finetune).
    (r"it barely moves: MAD ([\d.]+) \[([\d.]+), ([\d.]+)\] against ([\d.]+), and ([\d.]+) with the flat prior\nagainst `learned60-mask-180`'s ([\d.]+):",
     [psi_sweep("render-sweep", RSL, "fcn-learned60-ft-180", "metrics", "mad_psi", "mean"),
      psi_sweep("render-sweep", RSL, "fcn-learned60-ft-180", "metrics", "mad_psi", "ci95", 0),
      psi_sweep("render-sweep", RSL, "fcn-learned60-ft-180", "metrics", "mad_psi", "ci95", 1),
      psi_sweep("render-sweep", RSL, "fcn-learned60-180", "metrics", "mad_psi", "mean"),
      psi_sweep("render-sweep", RSL, "fcn-learned60-ft-180-flat", "metrics", "mad_psi", "mean"),
      psi_sweep("render-sweep", RSL, "fcn-learned60-180-flat", "metrics", "mad_psi", "mean")], [0.005] * 6),
    (r"\(`learned60-ft-180`, the suites' and the CLI's model since 2026-12-18\) reads the same scenes to MAD ([\d.]+)\.",
     [cft("learned60-ft-180", "mad_psi_continuous")], [0.005]),
    (r"lowers the held-out\n  MAD by ([\d.]+) % \[−([\d.]+), −([\d.]+)\] to ([\d.]+) \(MAPE ([\d.]+) %\)",
     [lambda: -cft("learned60-ft-180", "change_vs_learned60-180_percent", "mean")(), lambda: -cft("learned60-ft-180", "change_vs_learned60-180_percent", "ci95", 0)(),
      lambda: -cft("learned60-ft-180", "change_vs_learned60-180_percent", "ci95", 1)(), cft("learned60-ft-180", "mad_psi_continuous"),
      cft("learned60-ft-180", "mape_percent_continuous")], [0.05, 0.05, 0.05, 0.005, 0.05]),
    *[held_out_row(cft, row, label, "learned60-180")
      for row, label in (("10 epochs, classifier layers × 0.01 (`learned60-mask-180`)", "learned60-180"), ("30 epochs, × 0.1", "ft01-30"),
                         ("30 epochs, × 0.3", "ft03-30"), ("30 epochs, × 1", "ft1-30"), ("60 epochs, × 0.1 (`learned60-ft-180`)", "learned60-ft-180"),
                         ("120 epochs, × 0.1 (2026-12-18)", "ft01-120"), ("60 epochs, × 0.1, class loss 0.5", "ft01-60-cls05"))],
    # Both masks with the longer continuous stage (reports/fcn/compare-ft), the sweeps with fixed-ft-180.
    *[held_out_row(cftx, f"`{model}`", label, "fixed-ft-180")
      for model, label in (("fixed-ft-180", "fixed-ft-180"), ("learned60-ft-180", "learned60-ft-180"), ("fixed-mask-180", "fixed-180"),
                           ("learned60-mask-180", "learned60-180"))],
    (r"learned mask still reads Ψ only ([\d.]+) % better",
     [lambda: -cftx("learned60-ft-180", "change_vs_fixed-ft-180_percent", "mean")()], [0.05]),
    (r"discrete top-1 / ±1\n([\d.]+) % / ([\d.]+) % \(`learned60-ft-180`\) and ([\d.]+) % / ([\d.]+) % \(`fixed-ft-180`\) against ([\d.]+) % / ([\d.]+) % and\n([\d.]+) % / ([\d.]+) % before; continuous MAD ([\d.]+) and ([\d.]+), as before",
     [render_sweep_pct(RSL, "fcn-learned60-ft-180-discrete", "top1"), render_sweep_pct(RSL, "fcn-learned60-ft-180-discrete", "within1"),
      render_sweep_pct(RS, "fcn-fixed-ft-180-discrete", "top1"), render_sweep_pct(RS, "fcn-fixed-ft-180-discrete", "within1"),
      render_sweep_pct(RSL, "fcn-learned60-180-discrete", "top1"), render_sweep_pct(RSL, "fcn-learned60-180-discrete", "within1"),
      render_sweep_pct(RS, "fcn-fixed-mask-180-discrete", "top1"), render_sweep_pct(RS, "fcn-fixed-mask-180-discrete", "within1"),
      psi_sweep("render-sweep", RSL, "fcn-learned60-ft-180", "metrics", "mad_psi", "mean"), psi_sweep("render-sweep", RS, "fcn-fixed-ft-180", "metrics", "mad_psi", "mean")],
     [0.05] * 8 + [0.005] * 2),
    (r"On the Kodak sweep `fixed-ft-180`\nreads ([\d.]+) \[([\d.]+), ([\d.]+)\] \(([\d.]+) \[([\d.]+), ([\d.]+)\] flat\) against `fixed-mask-180`'s ([\d.]+) and sparse depth's\n([\d.]+) \[([\d.]+), ([\d.]+)\]: level again, not better; it gains at large Ψ \(Ψ = 8: ([\d.]+) against ([\d.]+); Ψ = 10: ([\d.]+)\nagainst ([\d.]+)\)",
     [sweep_fcn("fcn-fixed-ft-180", "metrics", "mad_psi", "mean"), sweep_fcn("fcn-fixed-ft-180", "metrics", "mad_psi", "ci95", 0), sweep_fcn("fcn-fixed-ft-180", "metrics", "mad_psi", "ci95", 1),
      sweep_fcn("fcn-fixed-ft-180-flat", "metrics", "mad_psi", "mean"), sweep_fcn("fcn-fixed-ft-180-flat", "metrics", "mad_psi", "ci95", 0), sweep_fcn("fcn-fixed-ft-180-flat", "metrics", "mad_psi", "ci95", 1),
      sweep_fcn("fcn-fixed-mask-180", "metrics", "mad_psi", "mean"),
      sweep_fcn("sparse-depth", "metrics", "mad_psi", "mean"), sweep_fcn("sparse-depth", "metrics", "mad_psi", "ci95", 0), sweep_fcn("sparse-depth", "metrics", "mad_psi", "ci95", 1),
      sweep_fcn_psi("fcn-fixed-ft-180", 8), sweep_fcn_psi("fcn-fixed-mask-180", 8), sweep_fcn_psi("fcn-fixed-ft-180", 10), sweep_fcn_psi("fcn-fixed-mask-180", 10)],
     [0.005] * 14),
    # The class loss in the continuous stage (experiment; its table row is checked with the variants above).
    (r"its discrete map has top-1 ([\d.]+) % and ±1\n([\d.]+) % \(MAD ([\d.]+)\), the closest to the thesis's 68 % / 93 % of any of our models, and its continuous\noutput ([\d.]+)",
     [lambda: 100 * psi_sweep("continuous-finetune/cls05-render-sweep", RSL, "fcn-cls05-discrete", "metrics", "top1", "mean")(),
      lambda: 100 * psi_sweep("continuous-finetune/cls05-render-sweep", RSL, "fcn-cls05-discrete", "metrics", "within1", "mean")(),
      psi_sweep("continuous-finetune/cls05-render-sweep", RSL, "fcn-cls05-discrete", "metrics", "mad_psi", "mean"),
      psi_sweep("continuous-finetune/cls05-render-sweep", RSL, "fcn-cls05", "metrics", "mad_psi", "mean")], [0.05, 0.05, 0.005, 0.005]),
    (r"\(([+−-][\d.]+) % \[([+−-][\d.]+), ([+−-][\d.]+)\] MAD against `learned60-ft-180`: `scripts/fcn-compare-masks.py --out reports/fcn/class-loss",
     [ccl("ft01-60-cls05", "change_vs_learned60-ft-180_percent", "mean"), ccl("ft01-60-cls05", "change_vs_learned60-ft-180_percent", "ci95", 0),
      ccl("ft01-60-cls05", "change_vs_learned60-ft-180_percent", "ci95", 1)], [0.05] * 3),
    # The FCN section's goals table (issue 15), each figure from the report it summarises.
    (r"\| continuous MAD Ψ, held-out frames \| ≤ 0\.6 \| ([\d.]+) \[([\d.]+), ([\d.]+)\] \| `learned60-ft-180`",
     [cftx("learned60-ft-180", "mad_psi_continuous"), cftx("learned60-ft-180", "mad_psi_ci95", 0), cftx("learned60-ft-180", "mad_psi_ci95", 1)],
     [0.0005, 0.005, 0.005]),
    (r"\| MAPE in metres, held-out frames \| < 10 % \| ([\d.]+) % \| `learned60-ft-180`", [cftx("learned60-ft-180", "mape_percent_continuous")], [0.05]),
    (r"\| discrete top-1 / ±1 at class Ψ \(render sweep\) \| 68 % / 93 % \| ([\d.]+) % / ([\d.]+) % \| `learned60-cls-180`",
     [render_sweep_pct(RSL, "fcn-learned60-cls-180-discrete", "top1"), render_sweep_pct(RSL, "fcn-learned60-cls-180-discrete", "within1")], [0.05] * 2),
    (r"\| discrete top-1 / ±1, held-out frames \(continuous truth\) \| — \| ([\d.]+) % / ([\d.]+) % \| `learned60-cls-180`",
     [lambda: 100 * ccm("learned60-cls-180", "top1")(), lambda: 100 * ccm("learned60-cls-180", "within1")()], [0.05] * 2),
    (r"\| 5–10 % lower \| ([+−-][\d.]+) % \[([+−-][\d.]+), ([+−-][\d.]+)\]; with the class loss ([+−-][\d.]+) % \[([+−-][\d.]+), ([+−-][\d.]+)\] \|",
     [cftx("learned60-ft-180", "change_vs_fixed-ft-180_percent", "mean"), cftx("learned60-ft-180", "change_vs_fixed-ft-180_percent", "ci95", 0),
      cftx("learned60-ft-180", "change_vs_fixed-ft-180_percent", "ci95", 1), ccm_pair("fixed-cls-180", "learned60-cls-180", "mean"),
      ccm_pair("fixed-cls-180", "learned60-cls-180", "ci95", 0), ccm_pair("fixed-cls-180", "learned60-cls-180", "ci95", 1)], [0.05] * 6),
    (r"\| Kodak planes: better than sparse depth \| better \| ([\d.]+) against ([\d.]+) \| `fixed-ft-180`",
     [lbm("kodak-planes", "fcn-fixed-mask", "mad_psi"), lbm("kodak-planes", "sparse-depth", "mad_psi")], [0.005] * 2),
    (r"\| Kodak uniform sweep Ψ −4…10: better than sparse depth \| better \| ([\d.]+) \[([\d.]+), ([\d.]+)\] against ([\d.]+) \[([\d.]+), ([\d.]+)\] \| `fixed-ft-180`",
     [sweep_fcn("fcn-fixed-ft-180", "metrics", "mad_psi", "mean"), sweep_fcn("fcn-fixed-ft-180", "metrics", "mad_psi", "ci95", 0),
      sweep_fcn("fcn-fixed-ft-180", "metrics", "mad_psi", "ci95", 1), sweep_fcn("sparse-depth", "metrics", "mad_psi", "mean"),
      sweep_fcn("sparse-depth", "metrics", "mad_psi", "ci95", 0), sweep_fcn("sparse-depth", "metrics", "mad_psi", "ci95", 1)], [0.005] * 6),
    (r"\| full-HD continuous depth, 2 cores \| ≤ 0\.22 s \| ([\d.]+) ms \|", [gbench("fcn", "BM_FcnDepth/w:1920/h:1080/continuous:1/threads:2")], [1]),
    # The class-map models (reports/fcn/class-loss-masks, the render sweep): one table row per model.
    *[(r"\| `" + model + r"` \| ([\d.]+) \[([\d.]+), ([\d.]+)\] \| " + (r"([+−-][\d.]+) % \[([+−-][\d.]+), ([+−-][\d.]+)\]" if ref else "—")
       + r" \| ([\d.]+) % / ([\d.]+) % \| ([\d.]+) % / ([\d.]+) % \| ([\d.]+) \|",
       [ccm(model, "mad_psi_continuous"), ccm(model, "mad_psi_ci95", 0), ccm(model, "mad_psi_ci95", 1)]
       + ([ccm_pair(ref, model, "mean"), ccm_pair(ref, model, "ci95", 0), ccm_pair(ref, model, "ci95", 1)] if ref else [])
       + [lambda model=model: 100 * ccm(model, "top1")(), lambda model=model: 100 * ccm(model, "within1")(),
          render_sweep_pct(d, "fcn-" + model + "-discrete", "top1"), render_sweep_pct(d, "fcn-" + model + "-discrete", "within1"),
          psi_sweep("render-sweep", d, "fcn-" + model, "metrics", "mad_psi", "mean")],
       [0.0005, 0.005, 0.005] + ([0.05] * 3 if ref else []) + [0.05] * 4 + [0.005])
      for model, ref, d in (("fixed-ft-180", None, RS), ("fixed-cls-180", "fixed-ft-180", RS),
                            ("learned60-ft-180", None, RSL), ("learned60-cls-180", "learned60-ft-180", RSL))],
    (r"`learned60-cls-180` against `fixed-cls-180` ([+−-][\d.]+) % \[([+−-][\d.]+), ([+−-][\d.]+)\] \(at weight 0\.5 the same\n([+−-][\d.]+) %\)",
     [ccm_pair("fixed-cls-180", "learned60-cls-180", "mean"), ccm_pair("fixed-cls-180", "learned60-cls-180", "ci95", 0),
      ccm_pair("fixed-cls-180", "learned60-cls-180", "ci95", 1), ccm_pair("fixed-cls05", "learned60-cls05", "mean")], [0.05] * 4),
    # The flat Psi prior: held-out frames (reports/fcn/flat-prior), the render and Kodak sweeps.
    *[(r"\| `" + model + r"`, " + prior + r" \| ([\d.]+) \[([\d.]+), ([\d.]+)\]" + (r", ([+−-][\d.]+) % \[([+−-][\d.]+), ([+−-][\d.]+)\]" if change else "")
       + r" \| ([\d.]+) \[([\d.]+), ([\d.]+)\]; ([\d.]+) % / ([\d.]+) % \| " + (r"([\d.]+) \[([\d.]+), ([\d.]+)\] \|" if kodak else r"\|"),
       [fp(label, "mad_psi_continuous"), fp(label, "mad_psi_ci95", 0), fp(label, "mad_psi_ci95", 1)]
       + ([fp(label, "change_vs_learned60-180_percent", "mean"), fp(label, "change_vs_learned60-180_percent", "ci95", 0),
           fp(label, "change_vs_learned60-180_percent", "ci95", 1)] if change else [])
       + [psi_sweep("render-sweep", d, m, "metrics", "mad_psi", "mean"), psi_sweep("render-sweep", d, m, "metrics", "mad_psi", "ci95", 0),
          psi_sweep("render-sweep", d, m, "metrics", "mad_psi", "ci95", 1),
          render_sweep_pct(d, m + "-discrete", "top1"), render_sweep_pct(d, m + "-discrete", "within1")]
       + ([sweep_fcn(kodak, "metrics", "mad_psi", "mean"), sweep_fcn(kodak, "metrics", "mad_psi", "ci95", 0),
           sweep_fcn(kodak, "metrics", "mad_psi", "ci95", 1)] if kodak else []),
       [0.0005, 0.005, 0.005] + ([0.05] * 3 if change else []) + [0.005] * 3 + [0.05] * 2
       + ([0.005] * 3 if kodak else []))
      for model, prior, label, change, d, m, kodak in (
          ("learned60-mask-180", "training prior", "learned60-180", False, RSL, "fcn-learned60-180", None),
          ("learned60-mask-180", "flat", "learned60-180-flat", True, RSL, "fcn-learned60-180-flat", None),
          ("fixed-mask-180", "training prior", "fixed-180", False, RS, "fcn-fixed-mask-180", "fcn-fixed-mask-180"),
          ("fixed-mask-180", "flat", "fixed-180-flat", False, RS, "fcn-fixed-mask-180-flat", "fcn-fixed-mask-180-flat"))],
    (r"\| sparse depth \| \| \| ([\d.]+) \[([\d.]+), ([\d.]+)\] \|",
     [sweep_fcn("sparse-depth", "metrics", "mad_psi", "mean"), sweep_fcn("sparse-depth", "metrics", "mad_psi", "ci95", 0),
      sweep_fcn("sparse-depth", "metrics", "mad_psi", "ci95", 1)], [0.005] * 3),
    # The held-out render sweep at exact class Psi (reports/fcn/render-sweep), learned60 then fixed.
    (r"\| discrete top-1 / ±1 \| ([\d.]+) % / ([\d.]+) % \| ([\d.]+) % / ([\d.]+) % \| 68 % / 93 % \|",
     [render_sweep_pct(d, m + "-discrete", k) for d, m in ((RSL, "fcn-learned60-180"), (RS, "fcn-fixed-mask-180")) for k in ("top1", "within1")],
     [0.05] * 4),
    (r"\| continuous head: top-1 / ±1; MAD Ψ \[95 %\] \| ([\d.]+) % / ([\d.]+) %; ([\d.]+) \[([\d.]+), ([\d.]+)\] \| ([\d.]+) % / ([\d.]+) %; ([\d.]+) \[([\d.]+), ([\d.]+)\] \|",
     [g for d, m in ((RSL, "fcn-learned60-180"), (RS, "fcn-fixed-mask-180"))
      for g in (render_sweep_pct(d, m, "top1"), render_sweep_pct(d, m, "within1"), psi_sweep("render-sweep", d, m, "metrics", "mad_psi", "mean"),
                psi_sweep("render-sweep", d, m, "metrics", "mad_psi", "ci95", 0), psi_sweep("render-sweep", d, m, "metrics", "mad_psi", "ci95", 1))],
     [0.05, 0.05, 0.005, 0.005, 0.005] * 2),
    (r"\| discrete top-1 at Ψ −4 / −3 / −2 … 7 \(range\) / 9 / 10 \| (\d+) / (\d+) / (\d+)–(\d+) / (\d+) / (\d+) % \| (\d+) / (\d+) / (\d+)–(\d+) / (\d+) / (\d+) % \|",
     [g for d, m in ((RSL, "fcn-learned60-180-discrete"), (RS, "fcn-fixed-mask-180-discrete"))
      for g in (render_sweep_class_top1(d, m, -4), render_sweep_class_top1(d, m, -3),
                (lambda d, m: lambda: min(render_sweep_class_top1(d, m, p)() for p in range(-2, 8)))(d, m),
                (lambda d, m: lambda: max(render_sweep_class_top1(d, m, p)() for p in range(-2, 8)))(d, m),
                render_sweep_class_top1(d, m, 9), render_sweep_class_top1(d, m, 10))],
     [0.5] * 12),
    (r"\| MAD Ψ \(continuous\) at Ψ −3 / 0 / 4 / 8 / 10 \| " + r" \| ".join([r" / ".join([r"([\d.]+)"] * 5)] * 2) + r" \|",
     [(lambda d, m, p: lambda: next(b["mad_psi"] for b in psi_sweep("render-sweep", d, m, "by_psi")() if b["psi"] == p))(d, m, p)
      for d, m in ((RSL, "fcn-learned60-180"), (RS, "fcn-fixed-mask-180")) for p in (-3, 0, 4, 8, 10)],
     [0.005] * 10),
    (r"\| learned / clear against the fixed mask \| ([+−-][\d.]+) % \[([+−-][\d.]+), ([+−-][\d.]+)\] \| — \| ([+−-][\d.]+) % \[([+−-][\d.]+), ([+−-][\d.]+)\] \|",
     [masks("learned", "change_vs_fixed_percent", "mean"), masks("learned", "change_vs_fixed_percent", "ci95", 0),
      masks("learned", "change_vs_fixed_percent", "ci95", 1), masks("clear", "change_vs_fixed_percent", "mean"),
      masks("clear", "change_vs_fixed_percent", "ci95", 0), masks("clear", "change_vs_fixed_percent", "ci95", 1)], [0.05] * 6),
    (r"\| thesis-kowa, 1.25 µm, Ψ at 450 nm, 3 DN \| ([\d.]+) \[([\d.]+), ([\d.]+)\] \| ([\d.]+) / ([\d.]+) \|",
     [sweep(1.25, 450, 3, "psnr_db"), sweep(1.25, 450, 3, "psnr_db", "ci95", 0), sweep(1.25, 450, 3, "psnr_db", "ci95", 1),
      sweep(1.25, 450, 3, "ssim"), sweep(1.25, 450, 3, "ssim_luma")], [0.005, 0.005, 0.005, 0.0005, 0.0005]),
    (r"1.67 µm \(the Ch. 4 sensor\), Ψ at 450 nm, 3 DN \| ([\d.]+) \[([\d.]+), ([\d.]+)\] \| ([\d.]+) / ([\d.]+) \|",
     [sweep(1.67, 450, 3, "psnr_db"), sweep(1.67, 450, 3, "psnr_db", "ci95", 0), sweep(1.67, 450, 3, "psnr_db", "ci95", 1),
      sweep(1.67, 450, 3, "ssim"), sweep(1.67, 450, 3, "ssim_luma")], [0.005, 0.005, 0.005, 0.0005, 0.0005]),
    (r"\| 1.25 µm, 450 nm, no noise \| ([\d.]+) \[([\d.]+), ([\d.]+)\] \| ([\d.]+) / ([\d.]+) \|",
     [sweep(1.25, 450, 0, "psnr_db"), sweep(1.25, 450, 0, "psnr_db", "ci95", 0), sweep(1.25, 450, 0, "psnr_db", "ci95", 1),
      sweep(1.25, 450, 0, "ssim"), sweep(1.25, 450, 0, "ssim_luma")], [0.005, 0.005, 0.005, 0.0005, 0.0005]),
    (r"4.65 µm \(the other Ch. 4 sensor\), 450 nm, 3 DN \| ([\d.]+) \| ([\d.]+) \|",
     [sweep(4.65, 450, 3, "psnr_db"), sweep(4.65, 450, 3, "ssim")], [0.005, 0.0005]),
    (r"\| values, 1.1 µm \| ([\d.]+) \[([\d.]+), ([\d.]+)\] \| ([\d.]+) / ([\d.]+) / ([\d.]+) \|", values_sweep_row(1.1), VTOL),
    (r"\| \*\*values, thesis-kowa \(1.25 µm\)\*\* \| \*\*([\d.]+) \[([\d.]+), ([\d.]+)\]\*\* \| \*\*([\d.]+) / ([\d.]+) / ([\d.]+)\*\* \|",
     values_sweep_row(1.25), VTOL),
    (r"\| values, 1.67 µm \| ([\d.]+) \[([\d.]+), ([\d.]+)\] \| ([\d.]+) / ([\d.]+) / ([\d.]+) \|", values_sweep_row(1.67), VTOL),
    (r"\| thesis-table2 \(1.67 µm\), linear light \(the condition above\) \| ([\d.]+) \[([\d.]+), ([\d.]+)\] \| ([\d.]+) / ([\d.]+) / ([\d.]+) \|",
     t2_psnr_ci("lista", "raw-demosaiced") + [t2("lista", "raw-demosaiced", m) for m in ("ssim", "ssim_luma", "ssim_volume")], VTOL),
    (r"\| raw input, demosaiced \| ([\d.]+) \[([\d.]+), ([\d.]+)\] \| \| ([\d.]+) / ([\d.]+) / ([\d.]+) \| 22.63 / 0.59 \|",
     t2_psnr_ci("lista", "raw-demosaiced", VALUES) + [t2("lista", "raw-demosaiced", m, dataset=VALUES) for m in ("ssim", "ssim_luma", "ssim_volume")], VTOL),
    (r"\| OMP blind, the values dictionary \| ([\d.]+) \[([\d.]+), ([\d.]+)\] \| \+([\d.]+) \| ([\d.]+) / ([\d.]+) / ([\d.]+) \|",
     values_table_row("omp-blind-values"), GTOL),
    (r"\| LISTA T = 4, trained on values \| ([\d.]+) \[([\d.]+), ([\d.]+)\] \| \+([\d.]+) \| ([\d.]+) / ([\d.]+) / ([\d.]+) \|",
     values_table_row("lista-t4-psi8-values"), GTOL),
    (r"\| LISTA T = 8, trained on values \| ([\d.]+) \[([\d.]+), ([\d.]+)\] \| \+([\d.]+) \| ([\d.]+) / ([\d.]+) / ([\d.]+) \|",
     values_table_row("lista-t8-psi8-values"), GTOL),
    (r"\| diffraction ceiling \(clear aperture, in focus, no noise\) \| ([\d.]+) \[([\d.]+), ([\d.]+)\] \| \+([\d.]+) \| ([\d.]+) / ([\d.]+) / ([\d.]+) \|",
     values_board_row("diffraction-ceiling"), GTOL),
    (r"blind OMP\s+([\d.]+) \[([\d.]+), ([\d.]+)\] dB / ([\d.]+), a gain of\s+\+([\d.]+) dB",
     [t2c("kodak-uniform-psi8-table2", "omp-blind", "psnr_db"),
      t2c("kodak-uniform-psi8-table2", "omp-blind", "psnr_db", ci=0),
      t2c("kodak-uniform-psi8-table2", "omp-blind", "psnr_db", ci=1),
      t2c("kodak-uniform-psi8-table2", "omp-blind", "ssim"),
      lambda: t2c("kodak-uniform-psi8-table2", "omp-blind", "psnr_db")() - t2c("kodak-uniform-psi8-table2", "raw-demosaiced", "psnr_db")()],
     [0.005, 0.005, 0.005, 0.0005, 0.005]),
    (r"T = 4 ([\d.]+) \[([\d.]+), ([\d.]+)\] dB / ([\d.]+) and\s+T = 8 ([\d.]+) \[([\d.]+), ([\d.]+)\] dB / ([\d.]+) \(thesis",
     [t2c("kodak-uniform-psi8-table2", "lista-t4-table2", "psnr_db"),
      t2c("kodak-uniform-psi8-table2", "lista-t4-table2", "psnr_db", ci=0),
      t2c("kodak-uniform-psi8-table2", "lista-t4-table2", "psnr_db", ci=1),
      t2c("kodak-uniform-psi8-table2", "lista-t4-table2", "ssim"),
      t2c("kodak-uniform-psi8-table2", "lista-t8-table2", "psnr_db"),
      t2c("kodak-uniform-psi8-table2", "lista-t8-table2", "psnr_db", ci=0),
      t2c("kodak-uniform-psi8-table2", "lista-t8-table2", "psnr_db", ci=1),
      t2c("kodak-uniform-psi8-table2", "lista-t8-table2", "ssim")],
     [0.005, 0.005, 0.005, 0.0005, 0.005, 0.005, 0.005, 0.0005]),
    (r"noise-free, full RGB\) is ([\d.]+) dB / ([\d.]+) on thesis-table2 and ([\d.]+) dB / ([\d.]+) on thesis-kowa",
     [t2c("kodak-uniform-psi8-table2", "diffraction-ceiling", "psnr_db"), t2c("kodak-uniform-psi8-table2", "diffraction-ceiling", "ssim"),
      t2c("kodak-uniform-psi8", "diffraction-ceiling", "psnr_db"), t2c("kodak-uniform-psi8", "diffraction-ceiling", "ssim")],
     [0.005, 0.0005, 0.005, 0.0005]),
    (r"thesis-kowa LISTA T = 4 scores ([\d.]+) dB on\s+thesis-table2 images",
     [t2c("kodak-uniform-psi8-table2", "lista-t4-kowa", "psnr_db")], [0.005]),
    (r"OMP told Ψ ([\d.]+); the hyper-Laplacian told Ψ \(below\) ([\d.]+) \[([\d.]+), ([\d.]+)\] dB / ([\d.]+)\n\(thesis-kowa ([\d.]+) / ([\d.]+):",
     [t2c("kodak-uniform-psi8-table2", "omp-told-psi", "psnr_db"), t2c("kodak-uniform-psi8-table2", "hyper-laplacian-told-psi", "psnr_db"),
      t2c("kodak-uniform-psi8-table2", "hyper-laplacian-told-psi", "psnr_db", 0), t2c("kodak-uniform-psi8-table2", "hyper-laplacian-told-psi", "psnr_db", 1),
      t2c("kodak-uniform-psi8-table2", "hyper-laplacian-told-psi", "ssim"), t2c("kodak-uniform-psi8", "hyper-laplacian-told-psi", "psnr_db"),
      t2c("kodak-uniform-psi8", "hyper-laplacian-told-psi", "ssim")], [0.005] * 4 + [0.0005, 0.005, 0.0005]),
    (r"on thesis-kowa; its λ was chosen on thesis-kowa\); Wiener told Ψ ([\d.]+) \(\+([\d.]+) dB over the raw; thesis-kowa ([\d.]+), \+([\d.]+)\s",
     [t2c("kodak-uniform-psi8-table2", "wiener-told-psi", "psnr_db"),
      lambda: t2c("kodak-uniform-psi8-table2", "wiener-told-psi", "psnr_db")() - t2c("kodak-uniform-psi8-table2", "raw-demosaiced", "psnr_db")(),
      t2c("kodak-uniform-psi8", "wiener-told-psi", "psnr_db"),
      lambda: t2c("kodak-uniform-psi8", "wiener-told-psi", "psnr_db")() - t2c("kodak-uniform-psi8", "raw-demosaiced", "psnr_db")()],
     [0.005, 0.05, 0.005, 0.05]),
    (r"scenes × 4 turns \*as point-sampled frames\* [\s\S]*?\): retrained ([\d.]+) \[([\d.]+), ([\d.]+)\], the filtered-frame model ([\d.]+) \[([\d.]+), ([\d.]+)\] Ψ, a change of\n−([\d.]+) % \[−([\d.]+), \+([\d.]+)\]",
     [pt60("fixed-60-pt", "mad"), pt60("fixed-60-pt", "lo"), pt60("fixed-60-pt", "hi"),
      pt60("fixed-60-filter1.5", "mad"), pt60("fixed-60-filter1.5", "lo"), pt60("fixed-60-filter1.5", "hi"),
      pt60("fixed-60-filter1.5", "neg_change"), pt60("fixed-60-filter1.5", "neg_change_lo"), pt60("fixed-60-filter1.5", "change_hi")],
     [0.005] * 6 + [0.05] * 3),
    (r"Under the Table-2 condition \(thesis-kowa in value space, `kodak-uniform-psi8-values`: raw ([\d.]+) against\nthe thesis's 22\.63 dB\) the LISTA models made for it lead: T = 4 ([\d.]+) dB / ([\d.]+) \(the thesis 25\.86 / 0\.81\),\nT = 8 ([\d.]+) \(26\.16; since 2026-12-24 started from the trained T = 4, both on transposed pairs too\), blind OMP with the values dictionary ([\d.]+) \(25\.80; ([\d.]+) as `omp-blind-values-dcbp`, ([\d.]+) with 12-px patches as `omp-blind-values-p12`\), the hyper-Laplacian told Ψ ([\d.]+),\nWiener told Ψ ([\d.]+); the diffraction ceiling there is ([\d.]+) dB",
     [lbm(VALUES, "demosaic", "psnr_db"), lbm(VALUES, "lista-t4-values", "psnr_db"), lbm(VALUES, "lista-t4-values", "ssim"),
      lbm(VALUES, "lista-t8-values", "psnr_db"), lbm(VALUES, "omp-blind-values", "psnr_db"), lbm(VALUES, "omp-blind-values-dcbp", "psnr_db"),
      lbm(VALUES, "omp-blind-values-p12", "psnr_db"), lbm(VALUES, "hyper-laplacian-psi-map", "psnr_db"),
      lbm(VALUES, "wiener-psi", "psnr_db"), lbm(VALUES, "diffraction-ceiling", "psnr_db")], [0.005, 0.005, 0.0005] + [0.005] * 7),
    (r"Mean over the 60 items \[95 % interval\]: raw ([\d.]+) \[([\d.]+), ([\d.]+)\], Wiener\ntold Ψ ([\d.]+), OMP blind ([\d.]+), OMP told Ψ ([\d.]+), LISTA blind T = 4 / T = 8 ([\d.]+) / ([\d.]+) \[([\d.]+), ([\d.]+)\],\nhyper-Laplacian told Ψ ([\d.]+), the ceiling ([\d.]+)\. The Ψ = 8 model is good at Ψ = 8 \(([\d.]+) dB pooled,\nabove the blind T = 8's ([\d.]+)\) and bad near focus: ([\d.]+) at Ψ = 0, below the raw \(([\d.]+)\)",
     [rep("dof/values", "kodak-dof-values", "demosaic"),
      lambda: lb_entry(load("reports/dof/values/leaderboard.json"), "kodak-dof-values", "demosaic")["metrics"]["psnr_db"]["ci95"][0],
      lambda: lb_entry(load("reports/dof/values/leaderboard.json"), "kodak-dof-values", "demosaic")["metrics"]["psnr_db"]["ci95"][1]] +
     [rep("dof/values", "kodak-dof-values", m) for m in ("wiener-psi", "omp-blind-values", "omp-told-psi-values", "lista-t4-blind-values", "lista-t8-blind-values")] +
     [lambda: lb_entry(load("reports/dof/values/leaderboard.json"), "kodak-dof-values", "lista-t8-blind-values")["metrics"]["psnr_db"]["ci95"][0],
      lambda: lb_entry(load("reports/dof/values/leaderboard.json"), "kodak-dof-values", "lista-t8-blind-values")["metrics"]["psnr_db"]["ci95"][1],
      rep("dof/values", "kodak-dof-values", "hyper-laplacian-psi-map"), rep("dof/values", "kodak-dof-values", "diffraction-ceiling"),
      by_psi("dof/values", "kodak-dof-values", "lista-t8-values", 8), by_psi("dof/values", "kodak-dof-values", "lista-t8-blind-values", 8),
      by_psi("dof/values", "kodak-dof-values", "lista-t8-values", 0), by_psi("dof/values", "kodak-dof-values", "demosaic", 0)],
     [0.005] * 16),
    # OMP's patch DC (2026-12-24): predicted DC, DC back-projection, the oracles.
    (r"\| … with the predicted DC \(`\"dc\": \"predicted\"`\) \| ([\d.]+) \[([\d.]+), ([\d.]+)\] \| ([\d.]+) / ([\d.]+) / ([\d.]+) \| ([\d.]+) \|",
     sparse_row("omp-blind-values-dc"), VTOL + [0.005]),
    (r"\| … and two DC back-projection steps \(`\"dc_iterations\": 2`\) \| ([\d.]+) \[([\d.]+), ([\d.]+)\] \| ([\d.]+) / ([\d.]+) / ([\d.]+) \| ([\d.]+) \|",
     sparse_row("omp-blind-values-dcbp"), VTOL + [0.005]),
    # 12-px patches (2026-12-24, fifth session): the -p12 rows of reproduce sparse.
    (r"\| … and 12-px patches, ≤ 16 atoms, error gain 1\.0 \(row `omp-blind-values-p12`, since 2026-12-24\) \| \*\*([\d.]+) \[([\d.]+), ([\d.]+)\]\*\* \| ([\d.]+) / ([\d.]+) / ([\d.]+) \| ([\d.]+) \|",
     sparse_row("omp-blind-values-p12"), VTOL + [0.005]),
    (r"\| … and 12-px patches, ≤ 16 atoms, error gain 1\.0 \(`omp-told-psi-values-p12`\) \| ([\d.]+) \[([\d.]+), ([\d.]+)\] \| ([\d.]+) / ([\d.]+) / ([\d.]+) \| ([\d.]+) \|",
     sparse_row("omp-told-psi-values-p12"), VTOL + [0.005]),
    (r"\| … and 12-px patches, ≤ 16 atoms a patch, error gain 1\.0 \(ours; row `omp-blind-values-p12`\) \| ([\d.]+) \[([\d.]+), ([\d.]+)\] \| \+([\d.]+) \| ([\d.]+) / ([\d.]+) / ([\d.]+) \| ([\d.]+) \|",
     sparse_row("omp-blind-values-p12")[:3] + [lambda: t2("sparse", "omp-blind-values-p12", "psnr_db", dataset=VALUES)() - t2("sparse", "raw-demosaiced", "psnr_db", dataset=VALUES)()]
     + sparse_row("omp-blind-values-p12")[3:], GTOL + [0.005]),
    (r"\| … with the predicted DC and two back-projection steps \| ([\d.]+) \[([\d.]+), ([\d.]+)\] \| ([\d.]+) / ([\d.]+) / ([\d.]+) \| ([\d.]+) \|",
     sparse_row("omp-told-psi-values-dcbp"), VTOL + [0.005]),
    (r"\| … with the predicted DC and two DC back-projection steps \(ours; `reproduce sparse`, row `omp-blind-values-dcbp`\) \| ([\d.]+) \[([\d.]+), ([\d.]+)\] \| \+([\d.]+) \| ([\d.]+) / ([\d.]+) / ([\d.]+) \| ([\d.]+) \|",
     sparse_row("omp-blind-values-dcbp")[:3] + [lambda: t2("sparse", "omp-blind-values-dcbp", "psnr_db", dataset=VALUES)() - t2("sparse", "raw-demosaiced", "psnr_db", dataset=VALUES)()]
     + sparse_row("omp-blind-values-dcbp")[3:], GTOL + [0.005]),
    # Larger patches and the multi-focus sweep (2026-12-24, fifth session).
    (r"\| ≤ 8 atoms a patch, error gain 1\.15 \(the defaults\) \| ([\d.]+) \| ([\d.]+) \| ([\d.]+) \| ([\d.]+) \| ([\d.]+) \|",
     [rep("sparse-patch-size", "heldout2-set", m) for m in ("p8-256-192", "p10-256-192", "p12-384-288", "p12-512-384", "p14-512-384")], [0.005] * 5),
    (r"\| ≤ 16 atoms, error gain 1\.0 \| ([\d.]+) \| ([\d.]+) \| \| \*\*([\d.]+)\*\* \| \|",
     [rep("sparse-patch-size", "heldout2-set", m) for m in ("p8-256-192-atoms16-gain1.0", "p10-256-192-atoms16-gain1.0", "p12-512-384-atoms16-gain1.0")], [0.005] * 3),
    (r"an aggregation window of σ 2 / 3 / 4 / 6 px ([\d.]+) / ([\d.]+) /\n([\d.]+) / ([\d.]+), a third DC step ([\d.]+), a 48-px Ψ vote ([\d.]+)\.",
     [rep("sparse-patch-size", "heldout2-set", f"p12-512-384-atoms16-gain1.0-{k}") for k in ("window2", "window3", "window4", "window6", "steps3", "vote48")], [0.005] * 6),
    (r"\(4 items; raw ([\d.]+) dB\)", [rep("sparse-patch-size", "heldout2-set", "raw")], [0.005]),
    # The pursuit's speed-up (2026-12-25): medians of 5 before and after.
    (r"on 2 threads: the 12-px blind restore of kodim05 (\d+) → (\d+) ms \(1 thread (\d+) → (\d+) ms\), the\n8-px rows with both DC options (\d+) → (\d+) ms, plain 8-px blind (\d+) → (\d+) ms, Batch-OMP alone over 576 atoms\n(\d+) → (\d+) ms\.",
     [gbench_file(f"reports/sparse/bench_sparse_pursuit_{w}.json", f"{n}/real_time_median") for n, w in
      [(n, w) for n in ("BM_RestoreKodakPatch12/threads:2", "BM_RestoreKodakPatch12/threads:1", "BM_RestoreKodakDc/dc_iterations:2/threads:2",
                        "BM_RestoreKodak/stride:2/threads:2", "BM_BatchOmp/atoms:576/threads:2") for w in ("before", "after")]],
     [0.5] * 10),
    # One pass per block (2026-12-25, later): medians of 3, the second interleaved round.
    (r"the 12-px blind restore (\d+) → (\d+) ms on 1 thread and (\d+) → (\d+) ms on 2 \(the first round 1035 → 977\),\nthe 8-px rows with both DC options (\d+) → (\d+) ms on 1 thread, (\d+) → (\d+) on 2, plain 8-px blind (\d+) → (\d+) on 1:",
     [gbench_file(f"reports/sparse/bench_sparse_fused_{w}.json", f"{n}/real_time_median") for n, w in
      [(n, w) for n in ("BM_RestoreKodakPatch12/threads:1", "BM_RestoreKodakPatch12/threads:2", "BM_RestoreKodakDc/dc_iterations:2/threads:1",
                        "BM_RestoreKodakDc/dc_iterations:2/threads:2", "BM_RestoreKodak/stride:2/threads:1") for w in ("before", "after")]],
     [0.5] * 10),
    # LISTA's value-space T = 8 recipe under thesis-table2 (2026-12-25, later).
    # (That report's lista-t4-table2 / lista-t8-table2 are the models shipped until the third session of 2026-12-25.)
    (r"the T = 8 of this recipe is \+([\d.]+) \[\+([\d.]+), \+([\d.]+)\] over the previous\nshipped T = 8 \(trained from ISTA, ([\d.]+) dB, which sat −([\d.]+) \[−([\d.]+), −([\d.]+)\] below its T = 4\)\. Its T = 4 scores\n([\d.]+) dB, −([\d.]+) \[−([\d.]+), \+([\d.]+)\] against the previous T = 4 \(([\d.]+)\)",
     paired3(PT_WT, "lista-t8-table2-warm-transposed:lista-t8-table2")
     + [rep("lista/table2-warm-transposed", "kodak-uniform-psi8-table2", "lista-t8-table2")]
     + [lambda i=i: -paired(PT_WT, "lista-t8-table2:lista-t4-table2", i)() for i in (None, 0, 1)]
     + [rep("lista/table2-warm-transposed", "kodak-uniform-psi8-table2", "lista-t4-table2-transposed")]
     + [lambda: -paired(PT_WT, "lista-t4-table2-transposed:lista-t4-table2")(), lambda: -paired(PT_WT, "lista-t4-table2-transposed:lista-t4-table2", 0)(),
        paired(PT_WT, "lista-t4-table2-transposed:lista-t4-table2", 1)]
     + [rep("lista/table2-warm-transposed", "kodak-uniform-psi8-table2", "lista-t4-table2")],
     [0.0005] * 3 + [0.005] + [0.0005] * 3 + [0.005] + [0.0005] * 3 + [0.005]),
    (r"loses −([\d.]+)\s\[−([\d.]+), −([\d.]+)\] \((\d+) of 16\), the transposes then give back \+([\d.]+) \[−([\d.]+), \+([\d.]+)\]",
     [lambda i=i: -paired(PT_WT, "lista-t4-table2-retrain:lista-t4-table2", i)() for i in (None, 0, 1)]
     + [lambda: load(PT_WT)["pairs"]["lista-t4-table2-retrain:lista-t4-table2"]["better"]]
     + [paired(PT_WT, "lista-t4-table2-transposed:lista-t4-table2-retrain"), lambda: -paired(PT_WT, "lista-t4-table2-transposed:lista-t4-table2-retrain", 0)(),
        paired(PT_WT, "lista-t4-table2-transposed:lista-t4-table2-retrain", 1)],
     [0.0005] * 3 + [0] + [0.0005] * 3),
    # The 12-px dictionary's K-SVD training (2026-12-25).
    (r"grace_hopper; downloaded with\n`apt-get download`, nothing installed, package, version and licence in its `provenance.json`\) \+([\d.]+) \[\+([\d.]+), \+([\d.]+)\] dB",
     paired3(PT_DT, "p12-plus3:p12-base"), [0.0005] * 3),
    (r"`reproduce sparse` rows `-p12-n11`\) scores blind ([\d.]+) dB, −([\d.]+) \[−([\d.]+), −([\d.]+)\] against\nthe eight-image dictionary \((\d+) of 16 images better\), told −([\d.]+) \[−([\d.]+), −([\d.]+)\]",
     [t2_psnr_ci("sparse", "omp-blind-values-p12-n11", VALUES)[0]]
     + [lambda i=i: -paired("reports/sparse/paired-p12-n11.json", "omp-blind-values-p12-n11:omp-blind-values-p12", i)() for i in (None, 0, 1)]
     + [lambda: load("reports/sparse/paired-p12-n11.json")["pairs"]["omp-blind-values-p12-n11:omp-blind-values-p12"]["better"]]
     + [lambda i=i: -paired("reports/sparse/paired-p12-n11.json", "omp-told-psi-values-p12-n11:omp-told-psi-values-p12", i)() for i in (None, 0, 1)],
     [0.005] + [0.0005] * 3 + [0] + [0.0005] * 3),
    (r"against the\nrecipe's ([\d.]+) dB \(100 000 patches", [rep("sparse-dictionary-training", "heldout2-set", "p12-base")], [0.005]),
    (r"40 iterations \+([\d.]+) \[−([\d.]+), \+([\d.]+)\] dB, training sparsity 10 \+([\d.]+) \[−([\d.]+), \+([\d.]+)\], sparsity 4\n−([\d.]+) \[−([\d.]+), \+([\d.]+)\], the exact SVD atom update −([\d.]+) \[−([\d.]+), \+([\d.]+)\] \(9 min of training against 1\), 200 000\npatches −([\d.]+) \[−([\d.]+), −([\d.]+)\]",
     [paired(PT_DT, "p12-iterations40:p12-base"), lambda: -paired(PT_DT, "p12-iterations40:p12-base", 0)(), paired(PT_DT, "p12-iterations40:p12-base", 1),
      paired(PT_DT, "p12-sparsity10:p12-base"), lambda: -paired(PT_DT, "p12-sparsity10:p12-base", 0)(), paired(PT_DT, "p12-sparsity10:p12-base", 1),
      lambda: -paired(PT_DT, "p12-sparsity4:p12-base")(), lambda: -paired(PT_DT, "p12-sparsity4:p12-base", 0)(), paired(PT_DT, "p12-sparsity4:p12-base", 1),
      lambda: -paired(PT_DT, "p12-exact:p12-base")(), lambda: -paired(PT_DT, "p12-exact:p12-base", 0)(), paired(PT_DT, "p12-exact:p12-base", 1),
      lambda: -paired(PT_DT, "p12-samples200k:p12-base")(), lambda: -paired(PT_DT, "p12-samples200k:p12-base", 0)(), lambda: -paired(PT_DT, "p12-samples200k:p12-base", 1)()],
     [0.0005] * 15),
    (r"the atom limit 8 / 16 / 24 scores ([\d.]+) / ([\d.]+) / ([\d.]+) dB at the error gain 0\.8,\n([\d.]+) / ([\d.]+) / ([\d.]+) at 1\.0 and ([\d.]+) / ([\d.]+) / ([\d.]+) at 1\.15",
     [rep("sparse-patch-size", "heldout2-set", f"p12-512-384-atoms{a}-gain{g}" if (a, g) != (8, "1.15") else "p12-512-384") for g in ("0.8", "1.0", "1.15") for a in (8, 16, 24)], [0.005] * 9),
    (r"a gain over the raw of \*\*\+([\d.]+) \[\+([\d.]+), \+([\d.]+)\]\*\*",
     paired3("reports/sparse/paired-p12.json", "omp-blind-values-p12:raw-demosaiced"), [0.005] * 3),
    (r"\+([\d.]+) \[\+([\d.]+), \+([\d.]+)\] dB over the 8-px rows with the same DC options and \+([\d.]+) \[\+([\d.]+), \+([\d.]+)\] over plain OMP",
     paired3("reports/sparse/paired-p12.json", "omp-blind-values-p12:omp-blind-values-dcbp") +
     paired3("reports/sparse/paired-p12.json", "omp-blind-values-p12:omp-blind-values"), [0.005] * 6),
    (r"told Ψ ([\d.]+) dB, \+([\d.]+) \[\+([\d.]+), \+([\d.]+)\] over 8 px",
     [t2("sparse", "omp-told-psi-values-p12", "psnr_db", dataset=VALUES)] +
     paired3("reports/sparse/paired-p12.json", "omp-told-psi-values-p12:omp-told-psi-values-dcbp"), [0.005] * 4),
    (r"the 12-px rows score ([\d.]+) dB against ([\d.]+) for the 8-px rows",
     [rep("sparse-multifocus/dof", "kodak-dof-values", "p12-dcbp"), rep("sparse-multifocus/dof", "kodak-dof-values", "psis-048-dcbp")], [0.005] * 2),
    (r"\(the default\) score ([\d.]+) / ([\d.]+) dB; denser sets lose: \{0, 2, 4, 6, 8\} ([\d.]+) / ([\d.]+),",
     [rep("sparse-multifocus", VALUES, m) for m in ("psis-048", "psis-048-dcbp", "psis-02468", "psis-02468-dcbp")], [0.005] * 4),
    (r"\{0, 1, …, 8\} ([\d.]+) / ([\d.]+), \{0, 3, 6, 9\} ([\d.]+) / ([\d.]+), and a set reaching past the scored Ψ loses more:\n\{0, 4, 8, 10\} ([\d.]+) / ([\d.]+)\.",
     [rep("sparse-multifocus", VALUES, m) for m in ("psis-0to8", "psis-0to8-dcbp", "psis-0369", "psis-0369-dcbp", "psis-04810", "psis-04810-dcbp")], [0.005] * 6),
    (r"\{0, 8\} scores higher at Ψ = 8 \(([\d.]+) / ([\d.]+)\)", [rep("sparse-multifocus", VALUES, "psis-08"), rep("sparse-multifocus", VALUES, "psis-08-dcbp")], [0.005] * 2),
    (r"falls to ([\d.]+) dB at Ψ = 4 against ([\d.]+) for \{0, 4, 8\} \(pooled; ([\d.]+) against\n([\d.]+) over the 60 items\)",
     [by_psi("sparse-multifocus/dof", "kodak-dof-values", "psis-08-dcbp", 4), by_psi("sparse-multifocus/dof", "kodak-dof-values", "psis-048-dcbp", 4),
      rep("sparse-multifocus/dof", "kodak-dof-values", "psis-08-dcbp"), rep("sparse-multifocus/dof", "kodak-dof-values", "psis-048-dcbp")], [0.005] * 4),
    (r"0\.05 / 0\.08 / 0\.12 / 0\.16 / 0\.22 score ([\d.]+) / ([\d.]+) / ([\d.]+) / ([\d.]+) / ([\d.]+) dB",
     [rep("sparse-multifocus", VALUES, f"min-norm-{v}-dcbp") for v in ("0.05", "0.08", "0.12", "0.16", "0.22")], [0.005] * 5),
    (r"\*\*26\.10, \+([\d.]+) \[\+([\d.]+), \+([\d.]+)\], with 12-px patches",
     paired3("reports/sparse/paired-p12.json", "omp-blind-values-p12:raw-demosaiced"), [0.005] * 3),
    (r"blind\n\+([\d.]+) \[−([\d.]+), \+([\d.]+)\] dB under thesis-table2 and \+([\d.]+) \[\+([\d.]+), \+([\d.]+)\] on thesis-kowa, told −([\d.]+) and −([\d.]+)\.",
     [paired("reports/sparse-patch-size/linear/paired-kodak-uniform-psi8-table2.json", "omp-blind-p12:omp-blind-dcbp"), lambda: -paired("reports/sparse-patch-size/linear/paired-kodak-uniform-psi8-table2.json", "omp-blind-p12:omp-blind-dcbp", 0)(),
      paired("reports/sparse-patch-size/linear/paired-kodak-uniform-psi8-table2.json", "omp-blind-p12:omp-blind-dcbp", 1)] + paired3("reports/sparse-patch-size/linear/paired-kodak-uniform-psi8.json", "omp-blind-p12:omp-blind-dcbp") +
     [lambda: -paired("reports/sparse-patch-size/linear/paired-kodak-uniform-psi8-table2.json", "omp-told-psi-p12:omp-told-psi-dcbp")(), lambda: -paired("reports/sparse-patch-size/linear/paired-kodak-uniform-psi8.json", "omp-told-psi-p12:omp-told-psi-dcbp")()],
     [0.005] * 8),
    (r"8 px ([\d.]+) dB, 12 px with ≤ 16 atoms at the gain\n1\.0 / 1\.15 / 1\.4 ([\d.]+) / ([\d.]+) / ([\d.]+)\)",
     [rep("sparse-patch-size/light", "heldout2-light-set", m) for m in ("p8-256-192", "p12-512-384-atoms16-gain1.0", "p12-512-384-atoms16-gain1.15", "p12-512-384-atoms16-gain1.4")],
     [0.005] * 4),
    (r"blind \+([\d.]+) \[\+([\d.]+), \+([\d.]+)\] dB under thesis-table2 \(([\d.]+) against ([\d.]+)\) and \+([\d.]+) \[\+([\d.]+), \+([\d.]+)\] on thesis-kowa\n\(([\d.]+) against ([\d.]+); 16 of 16\), told \+([\d.]+) \[\+([\d.]+), \+([\d.]+)\] and \+([\d.]+) \[\+([\d.]+), \+([\d.]+)\]\.",
     paired3("reports/sparse-patch-size/linear/paired-kodak-uniform-psi8-table2.json", "omp-blind-p12-gain1.15:omp-blind-dcbp") +
     [rep("sparse-patch-size/linear", "kodak-uniform-psi8-table2", "omp-blind-p12-gain1.15"), rep("sparse-patch-size/linear", "kodak-uniform-psi8-table2", "omp-blind-dcbp")] +
     paired3("reports/sparse-patch-size/linear/paired-kodak-uniform-psi8.json", "omp-blind-p12-gain1.15:omp-blind-dcbp") +
     [rep("sparse-patch-size/linear", "kodak-uniform-psi8", "omp-blind-p12-gain1.15"), rep("sparse-patch-size/linear", "kodak-uniform-psi8", "omp-blind-dcbp")] +
     paired3("reports/sparse-patch-size/linear/paired-kodak-uniform-psi8-table2.json", "omp-told-psi-p12-gain1.15:omp-told-psi-dcbp") + paired3("reports/sparse-patch-size/linear/paired-kodak-uniform-psi8.json", "omp-told-psi-p12-gain1.15:omp-told-psi-dcbp"),
     [0.005] * 16),
    (r"\| … the DC from the truth \(oracle\) \| ([\d.]+) \[([\d.]+), ([\d.]+)\] \| ([\d.]+) \| \+([\d.]+) \[\+([\d.]+), \+([\d.]+)\], 16 of 16 \|",
     board_ci("sparse-oracles", VALUES, "omp-oracle-dc") + [rep("sparse-oracles", VALUES, "omp-oracle-dc", "ssim")] +
     paired3("reports/sparse-oracles/paired.json", "omp-oracle-dc:omp-blind-values"), [0.005, 0.005, 0.005, 0.0005, 0.005, 0.005, 0.005]),
    (r"\| … the codes from the truth \(oracle\) \| ([\d.]+) \[([\d.]+), ([\d.]+)\] \| ([\d.]+) \|",
     board_ci("sparse-oracles", VALUES, "omp-oracle-codes") + [rep("sparse-oracles", VALUES, "omp-oracle-codes", "ssim")], [0.005, 0.005, 0.005, 0.0005]),
    (r"\| … both \(the dictionary's own representation of the truth\) \| ([\d.]+) \[([\d.]+), ([\d.]+)\] \| ([\d.]+) \|",
     board_ci("sparse-oracles", VALUES, "omp-oracle-dc-codes") + [rep("sparse-oracles", VALUES, "omp-oracle-dc-codes", "ssim")], [0.005, 0.005, 0.005, 0.0005]),
    (r"\| … the predicted DC \| ([\d.]+) \[([\d.]+), ([\d.]+)\] \| ([\d.]+) \| \+([\d.]+) \[\+([\d.]+), \+([\d.]+)\], 16 of 16 \|",
     board_ci("sparse-oracles", VALUES, "omp-blind-values-dc") + [rep("sparse-oracles", VALUES, "omp-blind-values-dc", "ssim")] +
     paired3("reports/sparse-oracles/paired.json", "omp-blind-values-dc:omp-blind-values"), [0.005, 0.005, 0.005, 0.0005, 0.005, 0.005, 0.005]),
    (r"\| … the predicted DC and two back-projection steps \| ([\d.]+) \[([\d.]+), ([\d.]+)\] \| ([\d.]+) \| \+([\d.]+) \[\+([\d.]+), \+([\d.]+)\], 16 of 16 \|",
     board_ci("sparse-oracles", VALUES, "omp-blind-values-dcbp") + [rep("sparse-oracles", VALUES, "omp-blind-values-dcbp", "ssim")] +
     paired3("reports/sparse-oracles/paired.json", "omp-blind-values-dcbp:omp-blind-values"), [0.005, 0.005, 0.005, 0.0005, 0.005, 0.005, 0.005]),
    (r"blind, 32-px vote, 1 / 2 / 3 / 6 steps ([\d.]+) / ([\d.]+) / ([\d.]+) / ([\d.]+) dB, told ([\d.]+) / ([\d.]+) / ([\d.]+) / ([\d.]+);",
     [rep("sparse-dc-backprojection", VALUES, f"dcbp-n{n}-step1.0-vote32") for n in (1, 2, 3, 6)] +
     [rep("sparse-dc-backprojection", VALUES, f"told-dcbp-n{n}") for n in (1, 2, 3, 6)], [0.005] * 8),
    (r"with three steps a vote over 16 / 32 / 64 px ([\d.]+) / ([\d.]+) / ([\d.]+), each patch's own\ncode alone ([\d.]+); the back-projection on the raw's DC instead of the predicted one ([\d.]+); with two steps",
     [rep("sparse-dc-backprojection", VALUES, f"dcbp-n3-step1.0-vote{v}") for v in (16, 32, 64, 0)] +
     [rep("sparse-dc-backprojection", VALUES, "rawdc-bp-n2-step1.0-vote32")], [0.005] * 5),
    (r"error target's gain 0\.8 / 1\.0 / 1\.4 / 1\.8 scores ([\d.]+) / ([\d.]+) / ([\d.]+) / ([\d.]+) against ([\d.]+) at the default 1\.15,\nand 12 atoms a patch ([\d.]+)\)",
     [rep("sparse-dc-backprojection", VALUES, f"dcbp-n2-gain{g}") for g in (0.8, 1.0, 1.4, 1.8)] +
     [rep("sparse-dc-backprojection", VALUES, "dcbp-n2-step1.0-vote32"), rep("sparse-dc-backprojection", VALUES, "dcbp-n2-atoms12")],
     [0.005] * 6),
    (r"add \+([\d.]+) \[\+([\d.]+), \+([\d.]+)\] dB \(thesis-table2, blind OMP ([\d.]+) → ([\d.]+)\)\nand \+([\d.]+) \[\+([\d.]+), \+([\d.]+)\] \(thesis-kowa, ([\d.]+) → ([\d.]+)\)",
     paired3("reports/sparse/paired-dc-linear.json", "omp-blind-dcbp:omp-blind") + [t2("sparse", "omp-blind", "psnr_db"), t2("sparse", "omp-blind-dcbp", "psnr_db")] +
     paired3("reports/sparse/paired-dc-kowa.json", "omp-blind-dcbp:omp-blind") + [t2("sparse", "omp-blind", "psnr_db", dataset=KOWA), t2("sparse", "omp-blind-dcbp", "psnr_db", dataset=KOWA)],
     [0.005] * 10),
    (r"where depth varies [\s\S]*?\+([\d.]+) \[\+([\d.]+), \+([\d.]+)\] dB \(([\d.]+) → ([\d.]+); with the planes' own Ψ set \+([\d.]+) \[\+([\d.]+), \+([\d.]+)\], ([\d.]+)\n→ ([\d.]+)\)",
     paired3("reports/sparse-predicted-dc/paired.json", "omp-blind-dcbp:omp-blind") +
     [rep("sparse-predicted-dc", "kodak-planes", "omp-blind"), rep("sparse-predicted-dc", "kodak-planes", "omp-blind-dcbp")] +
     paired3("reports/sparse-predicted-dc/paired.json", "omp-blind-planes-psis-dcbp:omp-blind-planes-psis") +
     [rep("sparse-predicted-dc", "kodak-planes", "omp-blind-planes-psis"), rep("sparse-predicted-dc", "kodak-planes", "omp-blind-planes-psis-dcbp")],
     [0.005] * 10),
    (r"(\d+) ms with the predicted DC alone and (\d+) ms with the two steps at 1 thread\n\(2 threads: (\d+) / (\d+) ms;",
     [gbench("sparse", f"BM_RestoreKodakDc/dc_iterations:{n}/threads:{t}/real_time_median") for t in (1, 2) for n in (0, 2)],
     [0.5] * 4),
    (r"\(`BM_RestoreKodak`, kodim05, median of 3,\n`reports/sparse/bench_sparse.json`, 2026-12-24\): (\d+) ms at stride 2 on 2 threads \((\d+) ms on one\), (\d+) ms at\nstride 1 \((\d+) ms on one\)",
     [gbench("sparse", f"BM_RestoreKodak/stride:{s}/threads:{t}/real_time_median") for s, t in ((2, 2), (2, 1), (1, 2), (1, 1))],
     [0.5] * 4),
    # The Table-2 condition (thesis-kowa in value space, since 2026-12-24): sparse and LISTA tables.
    (r"\| OMP blind, Ψ ∈ \{0, 4, 8\}, the values dictionary \| ([\d.]+) \[([\d.]+), ([\d.]+)\] \| ([\d.]+) / ([\d.]+) / ([\d.]+) \| ([\d.]+) \|",
     t2_psnr_ci("sparse", "omp-blind-values", VALUES) + [t2("sparse", "omp-blind-values", m, dataset=VALUES) for m in ("ssim", "ssim_luma", "ssim_volume", "seconds_per_image")],
     VTOL + [0.005]),
    (r"\| OMP blind, the linear-light dictionary \| ([\d.]+) \[([\d.]+), ([\d.]+)\] \| ([\d.]+) / ([\d.]+) / ([\d.]+) \| ([\d.]+) \|",
     t2_psnr_ci("sparse", "omp-blind", VALUES) + [t2("sparse", "omp-blind", m, dataset=VALUES) for m in ("ssim", "ssim_luma", "ssim_volume", "seconds_per_image")],
     VTOL + [0.005]),
    (r"\| OMP told Ψ = 8, the values dictionary \| ([\d.]+) \[([\d.]+), ([\d.]+)\] \| ([\d.]+) / ([\d.]+) / ([\d.]+) \| ([\d.]+) \|",
     t2_psnr_ci("sparse", "omp-told-psi-values", VALUES) + [t2("sparse", "omp-told-psi-values", m, dataset=VALUES) for m in ("ssim", "ssim_luma", "ssim_volume", "seconds_per_image")],
     VTOL + [0.005]),
    (r"\| raw input, demosaiced \| ([\d.]+) \[([\d.]+), ([\d.]+)\] \| ([\d.]+) / ([\d.]+) / ([\d.]+) \| \|\n\| OMP blind, Ψ",
     t2_psnr_ci("sparse", "raw-demosaiced", VALUES) + [t2("sparse", "raw-demosaiced", m, dataset=VALUES) for m in ("ssim", "ssim_luma", "ssim_volume")], VTOL),
    (r"OMP gains \+([\d.]+) dB over the raw where the thesis gains \+3\.17 \(\*\*not met\*\*; LISTA under the same\ncondition gains \+([\d.]+):",
     [lambda: t2("sparse", "omp-blind-values", "psnr_db", dataset=VALUES)() - t2("sparse", "raw-demosaiced", "psnr_db", dataset=VALUES)(),
      lambda: t2("lista", "lista-t4-psi8-values-renders", "psnr_db", dataset=VALUES)() - t2("lista", "raw-demosaiced", "psnr_db", dataset=VALUES)()],
     [0.005, 0.005]),
    (r"\| clear aperture \+ blind deblurring \(\[151\]; our Krishnan–Tay–Fergus 2011\), first 8 images \| ([\d.]+) \[([\d.]+), ([\d.]+)\] \| \+([\d.]+) over the clear raw \| ([\d.]+) / – / – \| ([\d.]+) \|",
     [rep("blind-baseline/values", "kodak-uniform-psi8-clear-values", "blind-deconvolution"),
      lambda: lb_entry(load("reports/blind-baseline/values/leaderboard.json"), "kodak-uniform-psi8-clear-values", "blind-deconvolution")["metrics"]["psnr_db"]["ci95"][0],
      lambda: lb_entry(load("reports/blind-baseline/values/leaderboard.json"), "kodak-uniform-psi8-clear-values", "blind-deconvolution")["metrics"]["psnr_db"]["ci95"][1],
      lambda: rep("blind-baseline/values", "kodak-uniform-psi8-clear-values", "blind-deconvolution")() - rep("blind-baseline/values", "kodak-uniform-psi8-clear-values", "demosaic")(),
      rep("blind-baseline/values", "kodak-uniform-psi8-clear-values", "blind-deconvolution", "ssim"),
      lambda: lb_entry(load("reports/blind-baseline/values/leaderboard.json"), "kodak-uniform-psi8-clear-values", "blind-deconvolution")["seconds_per_megapixel"]["mean"] * 768 * 512 / 1e6],
     [0.005, 0.005, 0.005, 0.005, 0.0005, 0.05]),
    (r"\| OMP blind, Ψ ∈ \{0, 4, 8\}, the values dictionary \| ([\d.]+) \[([\d.]+), ([\d.]+)\] \| \+([\d.]+) \| ([\d.]+) / ([\d.]+) / ([\d.]+) \| ([\d.]+) \|",
     values_table_row("omp-blind-values") + [t2("lista", "omp-blind-values", "seconds_per_image", dataset=VALUES)], GTOL + [0.005]),
    (r"\| LISTA T = 4 \(values and renders\) \| ([\d.]+) \[([\d.]+), ([\d.]+)\] \| \+([\d.]+) \| ([\d.]+) / ([\d.]+) / ([\d.]+) \| ([\d.]+) \|",
     values_table_row("lista-t4-psi8-values-renders") + [t2("lista", "lista-t4-psi8-values-renders", "seconds_per_image", dataset=VALUES)], GTOL + [0.0005]),
    (r"\| \*\*LISTA T = 8\*\* \(values and renders\), started from the trained T = 4 \| \*\*([\d.]+) \[([\d.]+), ([\d.]+)\]\*\* \| \*\*\+([\d.]+)\*\* \| ([\d.]+) / ([\d.]+) / ([\d.]+) \| ([\d.]+) \|",
     values_table_row("lista-t8-psi8-values-renders") + [t2("lista", "lista-t8-psi8-values-renders", "seconds_per_image", dataset=VALUES)], GTOL + [0.0005]),
    (r"\| LISTA T = 4 / T = 8, natural images' values only \| ([\d.]+) / ([\d.]+) \| \+([\d.]+) / \+([\d.]+) \| ([\d.]+) / ([\d.]+) / ([\d.]+) \| ([\d.]+) / ([\d.]+) \|",
     [t2("lista", "lista-t4-psi8-values", "psnr_db", dataset=VALUES), t2("lista", "lista-t8-psi8-values", "psnr_db", dataset=VALUES),
      values_table_row("lista-t4-psi8-values")[3], values_table_row("lista-t8-psi8-values")[3]] +
     [t2("lista", "lista-t4-psi8-values", m, dataset=VALUES) for m in ("ssim", "ssim_luma", "ssim_volume", "seconds_per_image")] +
     [t2("lista", "lista-t8-psi8-values", "seconds_per_image", dataset=VALUES)], [0.005] * 4 + [0.0005] * 4 + [0.0005]),
    (r"\| 16-bit fixed point, each of the four models \| within ([\d.]+) dB of float \|", [lambda: max_fixed_gap(VALUES)], [0.0001]),
    (r"paired over the 16 images \+([\d.]+) \[\+([\d.]+), \+([\d.]+)\] dB\nabove T = 4, on (\d+) of 16 images[\s\S]{0,400}?transposed pairs together add \+([\d.]+) \[\+([\d.]+), \+([\d.]+)\] dB to T = 4 and \+([\d.]+) \[\+([\d.]+), \+([\d.]+)\] to T = 8 over the\nnatural images alone \((\d+) and (\d+) of 16 images\)",
     [paired_value("lista-t8-kowa-values-renders:lista-t4-kowa-values-renders", i) for i in (None, 0, 1)] +
     [lambda: load("reports/table2-conditions/values/paired.json")["pairs"]["lista-t8-kowa-values-renders:lista-t4-kowa-values-renders"]["better"]] +
     [paired_value(k, i) for k in ("lista-t4-kowa-values-renders:lista-t4-kowa-values", "lista-t8-kowa-values-renders:lista-t8-kowa-values") for i in (None, 0, 1)] +
     [(lambda k: (lambda: load("reports/table2-conditions/values/paired.json")["pairs"][k]["better"]))(k)
      for k in ("lista-t4-kowa-values-renders:lista-t4-kowa-values", "lista-t8-kowa-values-renders:lista-t8-kowa-values")],
     [0.0005, 0.0005, 0.0005, 0] + [0.005] * 6 + [0, 0]),
    (r"\| error of G = 10: max / peak, missed \| ([\d.]+), ([\d.]+) \| ([\d.]+), ([\d.]+) \| ([\d.]+), ([\d.]+) \| ([\d.]+), ([\d.]+) \| ([\d.]+), ([\d.]+) \|",
     [grouped(10, s, k) for s in range(5) for k in ("max_err", "missed")], [0.00005, 0.0005] * 5),
    (r"\| G = 10 \(Ψ 1.0\) \| (\d+) \(([\d.]+)×\) \| (\d+) \(([\d.]+)×\) \| (\d+) \(([\d.]+)×\) \| (\d+) \(([\d.]+)×\) \| (\d+) \(([\d.]+)×\) \|",
     [f for s in range(5) for f in (grouped(10, s, "real_time"), grouped(10, s, "ratio"))], [0.5, 0.05] * 5),
]


def main():
    text = open(os.path.join(ROOT, "README.md")).read()
    problems, checked = [], 0
    for pattern, funcs, tols in CHECKS:
        m = re.search(pattern, text)
        if not m:
            problems.append(f"README no longer says: /{pattern[:90]}/")
            continue
        for i, (f, tol) in enumerate(zip(funcs, tols)):
            if f is None:
                continue
            printed = float(m.group(i + 1).replace("−", "-"))
            try:
                v = f()
            except (KeyError, FileNotFoundError, StopIteration) as e:
                problems.append(f"{m.group(0)[:60]!r}: its report lacks {e}")
                continue
            checked += 1
            if abs(printed - v) > tol:
                problems.append(f"README prints {printed} in {m.group(0)[:70]!r}, the report says {v:.6g} (tolerance {tol})")
    print(f"check-readme-numbers: {checked} figures checked against their reports, {len(problems)} problem(s)")
    for p in problems:
        print("  " + p)
    sys.exit(1 if problems else 0)


if __name__ == "__main__":
    main()
