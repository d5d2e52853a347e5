#include "phasebench/benchmark/harness.h"

#include <spdlog/spdlog.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "phasebench/benchmark/stats.h"
#include "phasebench/core/atomic_file.h"
#include "phasebench/core/error.h"
#include "phasebench/core/image_io.h"
#include "phasebench/core/json_fields.h"
#include "phasebench/core/parallel.h"
#include "phasebench/core/progress.h"
#include "phasebench/metrics/depth_metrics.h"
#include "phasebench/metrics/image_metrics.h"
#include "phasebench/methods/registry.h"
#include "phasebench/reports/panels.h"
#include "phasebench/reports/plot.h"
#include "phasebench/simulate/dataset.h"
#include "phasebench/simulate/sensor.h"

namespace phasebench::bench {
namespace fs = std::filesystem;
using nlohmann::json;
using methods::Method;
using methods::MethodInput;
using methods::MethodOutput;
using methods::Task;

Suite parse_suite(const json& j) {
  if (!j.is_object()) throw UsageError("suite: expected a JSON object");
  for (auto it = j.begin(); it != j.end(); ++it)
    if (it.key() != "name" && it.key() != "datasets" && it.key() != "methods" && it.key() != "timing" &&
        it.key() != "seed" && it.key() != "samples" && it.key() != "description" && it.key() != "references")
      throw UsageError("suite." + it.key() + ": unknown field");
  Suite s;
  s.source = j;
  s.name = j.value("name", std::string("suite"));
  if (!j.contains("datasets") || !j["datasets"].is_array() || j["datasets"].empty())
    throw UsageError("suite.datasets: a non-empty array is required");
  for (std::size_t i = 0; i < j["datasets"].size(); ++i) {
    const json& d = j["datasets"][i];
    const std::string at = "suite.datasets[" + std::to_string(i) + "]";
    for (auto it = d.begin(); it != d.end(); ++it)
      if (it.key() != "dir" && it.key() != "spec" && it.key() != "limit" && it.key() != "split")
        throw UsageError(at + "." + it.key() + ": unknown field");
    if (!d.contains("dir")) throw UsageError(at + ".dir: required (the built dataset folder)");
    SuiteDataset sd;
    sd.dir = d["dir"].get<std::string>();
    if (d.contains("spec")) sd.spec = d["spec"].get<std::string>();
    sd.limit = d.value("limit", 0);
    sd.split = d.value("split", std::string("all"));
    if (sd.split != "all" && sd.split != "train" && sd.split != "test") throw UsageError(at + ".split: all, train or test");
    if (sd.limit < 0) throw UsageError(at + ".limit: must be >= 0");
    s.datasets.push_back(sd);
  }
  if (!j.contains("methods") || !j["methods"].is_array() || j["methods"].empty())
    throw UsageError("suite.methods: a non-empty array is required");
  for (const auto& m : j["methods"]) s.methods.push_back(m);
  if (j.contains("timing")) {
    s.warmup = j["timing"].value("warmup", 1);
    s.repetitions = j["timing"].value("repetitions", 3);
    if (s.repetitions < 1) throw UsageError("suite.timing.repetitions: must be >= 1");
    if (s.warmup < 0) throw UsageError("suite.timing.warmup: must be >= 0");
  }
  s.seed = j.value("seed", std::uint64_t(1));
  s.samples = j.value("samples", 1);
  if (j.contains("references")) {
    if (!j["references"].is_array()) throw UsageError("suite.references: expected an array");
    for (std::size_t i = 0; i < j["references"].size(); ++i) {
      const json& r = j["references"][i];
      for (const char* k : {"dataset", "task", "method", "source"})
        if (!r.contains(k) || !r[k].is_string())
          throw UsageError("suite.references[" + std::to_string(i) + "]." + k + ": a string is required");
    }
    s.references = j["references"];
  }
  return s;
}

Suite load_suite(const fs::path& f) {
  if (!fs::exists(f)) throw UsageError("suite " + f.string() + ": no such file");
  return parse_suite(load_json_file(f.string()));
}

namespace {
std::string run_capture(const std::string& cmd) {
  std::string out;
  if (FILE* p = popen(cmd.c_str(), "r")) {
    char buf[256];
    while (fgets(buf, sizeof buf, p)) out += buf;
    pclose(p);
  }
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  return out;
}

std::string cpu_model() {
  std::ifstream f("/proc/cpuinfo");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown";
}

double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) / 1024.0;
}
}  // namespace

json provenance() {
  const std::string src = PHASEBENCH_SOURCE_DIR;
  const std::string commit = run_capture("git -C '" + src + "' rev-parse HEAD 2>/dev/null");
  const std::string dirty = run_capture("git -C '" + src + "' status --porcelain --untracked-files=no 2>/dev/null");
  std::time_t t = std::time(nullptr);
  char date[32];
  std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return {{"commit", commit.empty() ? "unknown" : commit},
          {"dirty", !dirty.empty()},
          {"machine", {{"cpu", cpu_model()}, {"cores", std::thread::hardware_concurrency()}}},
          {"threads", thread_count()},
          {"date_utc", date}};
}

namespace {
struct Item {
  std::string id;
  fs::path dir;
};

struct Truth {
  Image aif, psi, depth, valid;
  bool has_valid = false;
};

// Items of a built dataset, sorted, filtered by split.
std::vector<Item> dataset_items(const SuiteDataset& d) {
  if (!fs::exists(d.dir / "manifest.json")) {
    if (d.spec.empty())
      throw UsageError("dataset " + d.dir.string() + ": not built (no manifest.json) and the suite gives no spec");
    spdlog::info("building dataset {} from {}", d.dir.string(), d.spec.string());
    simulate::build_dataset(simulate::load_dataset_spec(d.spec), d.dir);
  }
  const json m = json::parse(read_text_file(d.dir / "manifest.json"));
  std::vector<std::string> ids;
  if (d.split == "all") {
    for (const auto& s : {"train", "test"})
      if (m.contains("splits") && m["splits"].contains(s))
        for (const auto& i : m["splits"][s]) ids.push_back(i.get<std::string>());
  } else if (m.contains("splits") && m["splits"].contains(d.split)) {
    for (const auto& i : m["splits"][d.split]) ids.push_back(i.get<std::string>());
  }
  std::sort(ids.begin(), ids.end());
  std::vector<Item> items;
  for (const auto& id : ids)
    if (fs::exists(d.dir / "items" / id / "raw.png")) items.push_back({id, d.dir / "items" / id});
  if (d.limit > 0 && static_cast<int>(items.size()) > d.limit) items.resize(d.limit);
  if (items.empty()) throw UsageError("dataset " + d.dir.string() + ": no items with raw.png in split " + d.split);
  return items;
}

Truth load_truth(const fs::path& dir) {
  Truth t;
  t.aif = read_image(dir / "aif.exr", ReadOptions{{"R", "G", "B"}});
  t.psi = read_scalar_map(dir / "psi.exr", {"Psi"});
  t.depth = read_scalar_map(dir / "depth.exr", {"Z"});
  if (fs::exists(dir / "valid.png")) {
    t.valid = read_image(dir / "valid.png");
    t.has_valid = true;
  }
  return t;
}

// Textured pixels: local standard deviation of sRGB luma over 7x7 above 0.02 (textureless regions
// are where neither restoration nor depth from defocus has anything to work with).
Image texture_mask(const Image& aif_linear) {
  const Image l = luma(linear_to_srgb(aif_linear));
  Image m(l.width, l.height, 1);
  const int r = 3;
  for (int y = 0; y < l.height; ++y)
    for (int x = 0; x < l.width; ++x) {
      double s = 0, s2 = 0;
      int n = 0;
      for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx) {
          const int xx = std::clamp(x + dx, 0, l.width - 1), yy = std::clamp(y + dy, 0, l.height - 1);
          const double v = l.at(xx, yy);
          s += v;
          s2 += v * v;
          ++n;
        }
      const double var = std::max(0.0, s2 / n - (s / n) * (s / n));
      m.at(x, y) = std::sqrt(var) > 0.02 ? 1.0f : 0.0f;
    }
  return m;
}

Image invert(const Image& m) {
  Image o = m;
  for (float& v : o.data) v = v > 0.5f ? 0.0f : 1.0f;
  return o;
}
Image both(const Image& a, const Image& b) {
  Image o = a;
  for (std::size_t i = 0; i < o.data.size(); ++i) o.data[i] = (a.data[i] > 0.5f && b.data[i] > 0.5f) ? 1.0f : 0.0f;
  return o;
}
bool any(const Image& m) {
  return std::any_of(m.data.begin(), m.data.end(), [](float v) { return v > 0.5f; });
}
double nan_if_inf(double v) { return std::isfinite(v) ? v : NAN; }

// Per-Psi-bin (integer Psi of the truth) sums for error-against-Psi plots.
struct BinSums {
  std::map<int, double> sum, count;
};

struct Entry {
  std::string dataset, method;
  Task task = Task::Restore;
  json description;
  std::map<std::string, std::vector<double>> metric;  // per item
  std::vector<double> seconds_per_mpix;
  BinSums bins;  // restore: squared error (sRGB); depth: |dPsi|
  double setup_seconds = 0, peak_rss_mb = 0;
  std::size_t failed = 0, non_finite = 0;
  std::vector<std::string> errors;
  // Depth: pixel counts by (true, estimated) integer Psi class over the camera's range (Fig. 50).
  int class_lo = 0, classes = 0;
  std::vector<std::uint64_t> confusion;
};

json aggregate(const std::vector<double>& v, std::uint64_t seed) {
  std::vector<double> f;
  for (double x : v)
    if (std::isfinite(x)) f.push_back(x);
  if (f.empty()) return {{"n", 0}};
  const Interval ci = bootstrap_mean_ci(f, 0.95, 2000, seed);
  return {{"n", f.size()}, {"mean", mean(f)}, {"median", median(f)}, {"ci95", {ci.lo, ci.hi}}};
}

std::string fmt(double v, int prec = 3) {
  if (!std::isfinite(v)) return "–";
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(prec);
  o << v;
  return o.str();
}
}  // namespace

RunSummary run_suite(const Suite& suite, const fs::path& out) {
  const auto t_start = std::chrono::steady_clock::now();
  fs::create_directories(out / "samples");
  fs::create_directories(out / "scratch");
  fs::remove_all(out / "confusion");  // no stale pictures from an earlier run into this report
  const json prov = provenance();
  RunSummary summary;
  std::vector<Entry> entries;
  std::ofstream rows(out / "results.jsonl.tmp");
  json datasets_info = json::array(), skipped = json::array();
  for (const SuiteDataset& sd : suite.datasets) {
    const auto items = dataset_items(sd);
    const json first_meta = json::parse(read_text_file(items.front().dir / "meta.json"));
    const simulate::CameraConfig cam = simulate::CameraConfig::from_json(first_meta.at("camera"));
    const simulate::Optics optics(cam);
    const std::string ds = sd.dir.filename().string();
    json manifest = json::parse(read_text_file(sd.dir / "manifest.json"));
    datasets_info.push_back({{"name", ds}, {"dir", sd.dir.string()}, {"camera", cam.name}, {"items", items.size()},
                             {"split", sd.split}, {"spec", manifest.value("spec", json())}});
    std::vector<Truth> truths;
    std::vector<Image> raws, textured;
    for (const auto& it : items) {
      truths.push_back(load_truth(it.dir));
      raws.push_back(read_image(it.dir / "raw.png"));
      textured.push_back(texture_mask(truths.back().aif));
    }
    std::map<std::string, std::vector<Image>> samples;  // method -> first items' outputs
    for (std::size_t mi = 0; mi < suite.methods.size(); ++mi) {
      std::unique_ptr<Method> method = methods::make_method(suite.methods[mi], "suite.methods[" + std::to_string(mi) + "]");
      if (const std::string why = method->unsuitable(cam); !why.empty()) {
        skipped.push_back({{"dataset", ds}, {"method", method->id()}, {"reason", why}});
        spdlog::info("{} on {}: skipped, {}", method->id(), ds, why);
        continue;
      }
      Entry e;
      e.dataset = ds;
      e.method = method->id();
      e.task = method->task();
      if (e.task == Task::Depth) {
        e.class_lo = int(std::ceil(cam.psi_min));
        e.classes = std::max(1, int(std::floor(cam.psi_max)) - e.class_lo + 1);
        e.confusion.assign(std::size_t(e.classes) * std::size_t(e.classes), 0);
      }
      e.description = method->describe();
      const auto t0 = std::chrono::steady_clock::now();
      try {
        method->prepare(cam, optics);
      } catch (const std::exception& ex) {
        throw UsageError("method " + e.method + " on " + ds + ": prepare failed: " + ex.what());
      }
      e.setup_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      Progress progress(e.method + " on " + ds, items.size());
      for (std::size_t i = 0; i < items.size(); ++i) {
        const Truth& t = truths[i];
        const fs::path scratch = out / "scratch" / ds / e.method / items[i].id;
        const MethodInput in{raws[i], method->told_psi() ? &t.psi : nullptr, scratch};
        json row = {{"dataset", ds}, {"item", items[i].id}, {"method", e.method}, {"task", to_string(e.task)}};
        try {
          MethodOutput o;
          method->prepare_item(in);  // untimed per-image set-up
          const int warm = i == 0 ? suite.warmup : 0;  // warm caches and lazy set-up once per method
          for (int w = 0; w < warm; ++w) o = method->run(in);
          std::vector<double> times;
          for (int r = 0; r < suite.repetitions; ++r) {
            const auto a = std::chrono::steady_clock::now();
            o = method->run(in);
            times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count());
          }
          const double sec = median(times);
          const double mpix = double(raws[i].width) * raws[i].height / 1e6;
          e.seconds_per_mpix.push_back(sec / mpix);
          row["seconds"] = sec;
          row["seconds_repetitions"] = times;
          const Image& result = e.task == Task::Restore ? o.rgb : o.psi;
          if (result.width != raws[i].width || result.height != raws[i].height ||
              result.channels != (e.task == Task::Restore ? 3 : 1))
            throw Error("output has the wrong size or channel count");
          std::size_t bad = 0;
          for (float v : result.data) bad += !std::isfinite(v);
          if (bad) {
            ++e.non_finite;
            row["non_finite_values"] = bad;
          }
          const Image tex = textured[i], flat = invert(textured[i]);
          if (e.task == Task::Restore) {
            const Image ref = linear_to_srgb(t.aif), test = linear_to_srgb(o.rgb);
            const double p = metrics::psnr(ref, test, 1.0);
            const double s = raws[i].width >= 11 && raws[i].height >= 11 ? metrics::ssim(ref, test) : NAN;
            e.metric["psnr_db"].push_back(nan_if_inf(p));
            e.metric["ssim"].push_back(s);
            e.metric["psnr_textured_db"].push_back(any(tex) ? nan_if_inf(metrics::psnr(ref, test, 1.0, &tex)) : NAN);
            e.metric["psnr_textureless_db"].push_back(any(flat) ? nan_if_inf(metrics::psnr(ref, test, 1.0, &flat)) : NAN);
            row["psnr_db"] = nan_if_inf(p);
            row["ssim"] = s;
            for (int y = 0; y < ref.height; ++y)
              for (int x = 0; x < ref.width; ++x) {
                const float ps = t.psi.at(x, y);
                if (!std::isfinite(ps)) continue;
                const int b = int(std::lround(ps));
                double se = 0;
                for (int c = 0; c < 3; ++c) se += std::pow(ref.at(x, y, c) - test.at(x, y, c), 2);
                e.bins.sum[b] += se / 3;
                e.bins.count[b] += 1;
              }
            if (int(i) < suite.samples) samples[e.method].push_back(o.rgb);
          } else {
            const Image* mask = t.has_valid ? &t.valid : nullptr;
            const auto pe = metrics::psi_errors(o.psi, t.psi, mask);
            Image est_m(o.psi.width, o.psi.height, {"Z"});
            for (std::size_t k = 0; k < est_m.data.size(); ++k)
              est_m.data[k] = static_cast<float>(optics.depth_from_psi(o.psi.data[k]));
            const auto de = metrics::depth_errors(est_m, t.depth, mask);
            std::size_t n = 0, top1 = 0, pm1 = 0;
            for (std::size_t k = 0; k < o.psi.data.size(); ++k) {
              if (mask && mask->data[k] <= 0.5f) continue;
              if (!std::isfinite(t.psi.data[k]) || !std::isfinite(o.psi.data[k])) continue;
              const long a = std::lround(o.psi.data[k]), b = std::lround(t.psi.data[k]);
              ++n;
              top1 += a == b;
              pm1 += std::labs(a - b) <= 1;
              e.bins.sum[int(b)] += std::abs(o.psi.data[k] - t.psi.data[k]);
              e.bins.count[int(b)] += 1;
              if (e.classes > 0) {
                const long tc = std::clamp<long>(b - e.class_lo, 0, e.classes - 1), pc = std::clamp<long>(a - e.class_lo, 0, e.classes - 1);
                ++e.confusion[std::size_t(tc) * std::size_t(e.classes) + std::size_t(pc)];
              }
            }
            const Image tm = mask ? both(tex, *mask) : tex, fm = mask ? both(flat, *mask) : flat;
            e.metric["mad_psi"].push_back(pe.count ? pe.mad : NAN);
            e.metric["mape_percent"].push_back(de.count ? de.mape_percent : NAN);
            e.metric["abs_rel"].push_back(de.count ? de.abs_rel : NAN);
            e.metric["rmse_m"].push_back(de.count ? de.rmse_m : NAN);
            e.metric["delta1"].push_back(de.count ? de.delta[0] : NAN);
            e.metric["top1"].push_back(n ? double(top1) / double(n) : NAN);
            e.metric["within1"].push_back(n ? double(pm1) / double(n) : NAN);
            e.metric["mad_psi_textured"].push_back(any(tm) ? metrics::psi_errors(o.psi, t.psi, &tm).mad : NAN);
            e.metric["mad_psi_textureless"].push_back(any(fm) ? metrics::psi_errors(o.psi, t.psi, &fm).mad : NAN);
            row["mad_psi"] = pe.count ? pe.mad : NAN;
            row["mape_percent"] = de.count ? de.mape_percent : NAN;
            if (int(i) < suite.samples) samples[e.method].push_back(o.psi);
          }
          ++summary.items_scored;
        } catch (const std::exception& ex) {
          ++e.failed;
          ++summary.items_failed;
          e.errors.push_back(items[i].id + ": " + ex.what());
          row["error"] = ex.what();
          spdlog::warn("{} on {}/{}: {}", e.method, ds, items[i].id, ex.what());
        }
        rows << row.dump() << "\n";
        progress.tick();
      }
      progress.finish();
      e.peak_rss_mb = peak_rss_mb();
      summary.non_finite_outputs += e.non_finite;
      if (e.task == Task::Depth && e.classes > 1) {
        // Row-normalised confusion picture, 12 px per cell (rows: true Psi, columns: estimated).
        Image cm(e.classes * 12, e.classes * 12, {"v"});
        for (int t = 0; t < e.classes; ++t) {
          std::uint64_t row = 0;
          for (int q = 0; q < e.classes; ++q) row += e.confusion[std::size_t(t) * e.classes + q];
          for (int q = 0; q < e.classes; ++q) {
            const float v = row ? float(double(e.confusion[std::size_t(t) * e.classes + q]) / double(row)) : 0.f;
            for (int y = 0; y < 12; ++y)
              for (int x = 0; x < 12; ++x) cm.at(q * 12 + x, t * 12 + y) = v;
          }
        }
        fs::create_directories(out / "confusion");
        write_image(out / "confusion" / (ds + "_" + e.method + ".png"), reports::false_colour(cm, 0, 1, 10));
      }
      entries.push_back(std::move(e));
    }
    // Sample pictures: truth and each method's output for the first items.
    for (int s = 0; s < std::min<int>(suite.samples, int(items.size())); ++s) {
      std::vector<Image> rp{linear_to_srgb(truths[s].aif)}, dp{reports::false_colour(truths[s].psi, cam.psi_min, cam.psi_max, 10)};
      for (const auto& [m, imgs] : samples) {
        if (s >= int(imgs.size())) continue;
        if (imgs[s].channels == 3)
          rp.push_back(linear_to_srgb(imgs[s]));
        else
          dp.push_back(reports::false_colour(imgs[s], cam.psi_min, cam.psi_max, 10));
      }
      const std::string stem = ds + "_" + items[s].id;
      // Montages wider than 2000 px are halved so a committed report stays small.
      auto fit = [](const Image& m) { return m.width > 2000 ? reports::shrink(m, 2) : m; };
      if (rp.size() > 1) write_image(out / "samples" / (stem + "_restore.png"), fit(reports::side_by_side(rp)));
      if (dp.size() > 1) write_image(out / "samples" / (stem + "_depth.png"), fit(reports::side_by_side(dp)));
    }
  }
  rows.close();
  fs::rename(out / "results.jsonl.tmp", out / "results.jsonl");

  // --- leaderboard: ranks by error and by speed, Pareto front, per dataset and task ---
  json lb = {{"schema", kLeaderboardSchema}, {"suite", suite.source}, {"provenance", prov}, {"datasets", datasets_info},
             {"timing", {{"warmup", suite.warmup}, {"repetitions", suite.repetitions}, {"statistic", "median over repetitions"}}},
             {"entries", json::array()}, {"skipped", skipped}};
  auto primary = [](const Entry& e) { return e.task == Task::Restore ? std::string("psnr_db") : std::string("mad_psi"); };
  std::vector<double> error_of(entries.size(), NAN), time_of(entries.size(), NAN);  // lower is better for both
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const Entry& e = entries[i];
    time_of[i] = mean(e.seconds_per_mpix);
    if (!e.metric.count(primary(e))) continue;
    std::vector<double> f;
    for (double x : e.metric.at(primary(e)))
      if (std::isfinite(x)) f.push_back(x);
    error_of[i] = e.task == Task::Restore ? -mean(f) : mean(f);
  }
  std::map<std::pair<std::string, Task>, std::vector<std::size_t>> groups;
  for (std::size_t i = 0; i < entries.size(); ++i)
    if (entries[i].metric.count(primary(entries[i]))) groups[{entries[i].dataset, entries[i].task}].push_back(i);
  std::vector<json> ej(entries.size());
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const Entry& e = entries[i];
    json m;
    for (const auto& [k, v] : e.metric) m[k] = aggregate(v, suite.seed);
    json b = json::array();
    for (const auto& [bin, s] : e.bins.sum) {
      const double c = e.bins.count.at(bin);
      b.push_back({{"psi", bin}, {"pixels", c},
                   {e.task == Task::Restore ? "psnr_db" : "mad_psi",
                    e.task == Task::Restore ? nan_if_inf(-10 * std::log10(s / c)) : s / c}});
    }
    ej[i] = {{"dataset", e.dataset}, {"method", e.method}, {"task", to_string(e.task)}, {"description", e.description},
             {"metrics", m}, {"by_psi", b}, {"seconds_per_megapixel", aggregate(e.seconds_per_mpix, suite.seed)},
             {"setup_seconds", e.setup_seconds}, {"peak_rss_mb_process", e.peak_rss_mb}, {"failed_items", e.failed},
             {"non_finite_outputs", e.non_finite}, {"errors", e.errors}};
    if (e.classes > 0) {
      json cm_rows = json::array();
      for (int t = 0; t < e.classes; ++t)
        cm_rows.push_back(std::vector<std::uint64_t>(e.confusion.begin() + t * e.classes, e.confusion.begin() + (t + 1) * e.classes));
      ej[i]["confusion"] = {{"psi_first_class", e.class_lo}, {"rows_true_columns_estimated", cm_rows}};
    }
  }
  for (auto& [key, idx] : groups) {
    auto by_err = idx, by_time = idx;
    std::sort(by_err.begin(), by_err.end(), [&](auto a, auto b) { return error_of[a] < error_of[b]; });
    std::sort(by_time.begin(), by_time.end(), [&](auto a, auto b) { return time_of[a] < time_of[b]; });
    for (std::size_t r = 0; r < by_err.size(); ++r) ej[by_err[r]]["rank_error"] = r + 1;
    for (std::size_t r = 0; r < by_time.size(); ++r) ej[by_time[r]]["rank_speed"] = r + 1;
    for (auto a : idx) {  // Pareto: no other method both at least as accurate and as fast, one strictly
      bool dominated = false;
      for (auto b : idx)
        if (b != a && error_of[b] <= error_of[a] && time_of[b] <= time_of[a] &&
            (error_of[b] < error_of[a] || time_of[b] < time_of[a]))
          dominated = true;
      ej[a]["pareto"] = !dominated;
    }
  }
  for (auto& j : ej) lb["entries"].push_back(j);
  write_text_atomic(out / "leaderboard.json", lb.dump(1) + "\n");

  // --- leaderboard.md and plots ---
  std::ostringstream md;
  md << "# Leaderboard: " << suite.name << "\n\n";
  md << "Commit `" << prov["commit"].get<std::string>() << "`" << (prov["dirty"].get<bool>() ? " (dirty tree)" : "") << ", "
     << prov["machine"]["cpu"].get<std::string>() << ", " << prov["machine"]["cores"] << " cores, " << prov["threads"]
     << " threads, " << prov["date_utc"].get<std::string>() << ". Time: median of " << suite.repetitions
     << " repetitions after " << suite.warmup << " warm-up run(s), per megapixel. Errors: mean [95 % bootstrap CI].\n\n";
  std::vector<std::string> figures;
  for (auto& [key, idx] : groups) {
    const bool restore = key.second == Task::Restore;
    std::vector<std::size_t> order = idx;
    std::sort(order.begin(), order.end(), [&](auto a, auto b) { return ej[a]["rank_error"] < ej[b]["rank_error"]; });
    md << "## " << key.first << " — " << (restore ? "restoration" : "depth") << "\n\n";
    if (restore)
      md << "| rank | method | told Ψ | PSNR dB | SSIM | PSNR textured / textureless | s / MP | rank speed | Pareto | failed |\n|---|---|---|---|---|---|---|---|---|---|\n";
    else
      md << "| rank | method | told Ψ | MAD Ψ | MAPE % | AbsRel | δ1 | top-1 | ±1 | s / MP | rank speed | Pareto | failed |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    reports::LinePlot p{key.first + ": " + (restore ? "PSNR (dB)" : "MAD (Psi)") + " against time", "seconds per megapixel",
                        restore ? "PSNR dB (higher is better)" : "MAD Psi (lower is better)", {}, 0, 0};
    std::vector<std::pair<double, double>> front;
    for (auto a : order) {
      const json& j = ej[a];
      auto mci = [&](const std::string& k, int prec) {
        const json& v = j["metrics"][k];
        if (!v.contains("mean")) return std::string("–");
        return fmt(v["mean"], prec) + " [" + fmt(v["ci95"][0], prec) + ", " + fmt(v["ci95"][1], prec) + "]";
      };
      auto mm = [&](const std::string& k, int prec) {
        const json& v = j["metrics"][k];
        return v.contains("mean") ? fmt(v["mean"], prec) : std::string("–");
      };
      const double t = j["seconds_per_megapixel"].value("mean", NAN);
      md << "| " << j["rank_error"] << " | " << j["method"].get<std::string>() << " | "
         << (j["description"].value("told_psi", false) ? "yes" : "") << " | ";
      if (restore)
        md << mci("psnr_db", 2) << " | " << mm("ssim", 3) << " | " << mm("psnr_textured_db", 2) << " / " << mm("psnr_textureless_db", 2);
      else
        md << mci("mad_psi", 2) << " | " << mm("mape_percent", 1) << " | " << mm("abs_rel", 3) << " | " << mm("delta1", 3) << " | "
           << mm("top1", 3) << " | " << mm("within1", 3);
      md << " | " << fmt(t, 3) << " | " << j["rank_speed"] << " | " << (j["pareto"].get<bool>() ? "★" : "") << " | "
         << j["failed_items"] << " |\n";
      const double err = j["metrics"][restore ? "psnr_db" : "mad_psi"].value("mean", NAN);
      if (std::isfinite(err) && std::isfinite(t)) {
        p.series.push_back({j["method"].get<std::string>(), {t}, {err}, "points"});
        if (j["pareto"].get<bool>()) front.push_back({t, err});
      }
    }
    for (const auto& r : suite.references) {
      if (r["dataset"] != key.first || r["task"] != to_string(key.second)) continue;
      md << "| ref. | " << r["method"].get<std::string>() << " (" << r["source"].get<std::string>() << ") | | ";
      auto v = [&](const char* k, int prec) { return r.contains(k) ? fmt(r[k].get<double>(), prec) : std::string("–"); };
      if (restore)
        md << v("psnr_db", 2) << " | " << v("ssim", 3) << " | | "
           << (r.contains("seconds_per_image") ? v("seconds_per_image", 2) + " s/image" : std::string()) << " | | | |\n";
      else
        md << v("mad_psi", 2) << " | | | | | | | | | |\n";
    }
    md << "\n";
    std::sort(front.begin(), front.end());
    if (front.size() > 1) {
      reports::Series s{"Pareto front", {}, {}, "lines"};
      for (auto& [x, y] : front) s.x.push_back(x), s.y.push_back(y);
      p.series.push_back(s);
    }
    const std::string stem = key.first + (restore ? "_restore" : "_depth");
    if (!p.series.empty() && reports::gnuplot_available()) {
      reports::write_plot(p, out / (stem + "_error_vs_time.svg"), false);
      figures.push_back(stem + "_error_vs_time.svg");
      reports::LinePlot q{key.first + ": " + (restore ? "PSNR" : "MAD") + " against true Psi (cf. Fig. 52)", "Psi",
                          restore ? "PSNR dB" : "MAD Psi", {}, 0, 0};
      for (auto a : order) {
        reports::Series s{ej[a]["method"].get<std::string>(), {}, {}, "linespoints"};
        for (const auto& b : ej[a]["by_psi"]) {
          const double v = b[restore ? "psnr_db" : "mad_psi"].is_number() ? b[restore ? "psnr_db" : "mad_psi"].get<double>() : NAN;
          if (std::isfinite(v)) s.x.push_back(b["psi"].get<double>()), s.y.push_back(v);
        }
        if (s.x.size() > 1) q.series.push_back(s);
      }
      if (!q.series.empty()) {
        reports::write_plot(q, out / (stem + "_error_vs_psi.svg"), false);
        figures.push_back(stem + "_error_vs_psi.svg");
      }
    }
  }
  if (!skipped.empty()) {
    md << "Not scored (the method cannot read that camera's images):\n\n";
    for (const auto& k : skipped)
      md << "- " << k["method"].get<std::string>() << " on " << k["dataset"].get<std::string>() << ": " << k["reason"].get<std::string>() << "\n";
    md << "\n";
  }
  write_text_atomic(out / "leaderboard.md", md.str());

  // --- report.html: the tables, the plots and the sample pictures ---
  std::ostringstream html;
  html << "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>phasebench: " << suite.name
       << "</title>\n<style>body{font-family:sans-serif;max-width:1200px;margin:2em auto;color:#222}"
          "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:3px 8px;font-size:14px}"
          "img{max-width:100%;margin:0.5em 0;border:1px solid #eee}</style></head><body>\n";
  html << "<h1>phasebench leaderboard: " << suite.name << "</h1>\n";
  // Markdown tables -> HTML (the Markdown above is simple: headings, paragraphs, pipe tables).
  std::istringstream in(md.str());
  std::string line;
  bool in_table = false;
  int table_row = 0;
  while (std::getline(in, line)) {
    if (line.rfind("|", 0) == 0) {
      if (!in_table) html << "<table>\n", in_table = true, table_row = 0;
      if (line.find("|---") == 0) continue;
      std::vector<std::string> cells;
      std::stringstream ss(line.substr(1));
      std::string c;
      while (std::getline(ss, c, '|')) cells.push_back(c);
      html << "<tr>";
      for (auto& cell : cells) html << (table_row == 0 ? "<th>" : "<td>") << cell << (table_row == 0 ? "</th>" : "</td>");
      html << "</tr>\n";
      ++table_row;
      continue;
    }
    if (in_table) html << "</table>\n", in_table = false;
    if (line.rfind("## ", 0) == 0)
      html << "<h2>" << line.substr(3) << "</h2>\n";
    else if (line.rfind("# ", 0) == 0)
      continue;
    else if (!line.empty())
      html << "<p>" << line << "</p>\n";
  }
  if (in_table) html << "</table>\n";
  html << "<h2>Plots</h2>\n";
  for (const auto& f : figures) html << "<div><img class=\"plot\" src=\"" << f << "\" alt=\"" << f << "\"></div>\n";
  if (fs::exists(out / "confusion")) {
    html << "<h2>Confusion matrices (rows: true Ψ class, columns: estimated; each row sums to 1; cf. Fig. 50)</h2>\n";
    std::vector<fs::path> cms;
    for (const auto& f : fs::directory_iterator(out / "confusion")) cms.push_back(f.path().filename());
    std::sort(cms.begin(), cms.end());
    for (const auto& f : cms)
      html << "<div style=\"display:inline-block;margin:6px\"><p>" << f.stem().string() << "</p><img src=\"confusion/" << f.string() << "\"></div>\n";
  }
  html << "<h2>Samples (truth first, then each method)</h2>\n";
  for (const auto& f : fs::directory_iterator(out / "samples"))
    html << "<div><p>" << f.path().filename().string() << "</p><img src=\"samples/" << f.path().filename().string() << "\"></div>\n";
  // A self-check a headless browser (tests) or a reader's console can see: every picture decoded.
  html << "<script>window.addEventListener('load', function () {\n"
          "  var imgs = document.images, bad = [];\n"
          "  for (var i = 0; i < imgs.length; ++i) if (!imgs[i].complete || imgs[i].naturalWidth === 0) bad.push(imgs[i].src);\n"
          "  bad.forEach(function (s) { console.error('report: picture did not load: ' + s); });\n"
          "  document.body.setAttribute('data-pictures', imgs.length + ' total, ' + bad.length + ' broken');\n"
          "});</script>\n";
  html << "</body></html>\n";
  write_text_atomic(out / "report.html", html.str());
  fs::remove_all(out / "scratch");
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  summary.report = out / "report.html";
  return summary;
}

}  // namespace phasebench::bench
