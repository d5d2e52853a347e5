#include "phasebench/benchmark/runner.h"

#include <spdlog/spdlog.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <thread>

#include "phasebench/benchmark/scoring.h"
#include "phasebench/benchmark/stats.h"
#include "phasebench/core/atomic_file.h"
#include "phasebench/core/error.h"
#include "phasebench/core/image_io.h"
#include "phasebench/core/json_fields.h"
#include "phasebench/core/parallel.h"
#include "phasebench/core/paths.h"
#include "phasebench/core/progress.h"
#include "phasebench/core/shell.h"
#include "phasebench/methods/registry.h"

namespace phasebench::bench {
namespace fs = std::filesystem;
using nlohmann::json;
using methods::Task;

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

struct Item {
  std::string id;
  fs::path dir;
};

// Items of a built dataset, sorted, filtered by split and limited.
std::vector<Item> dataset_items(const SuiteDataset& d, const json& manifest) {
  std::vector<std::string> ids;
  const json splits = manifest.value("splits", json::object());
  for (const char* s : {"train", "test"})
    if ((d.split == "all" || d.split == s) && splits.contains(s))
      for (const auto& i : splits[s]) ids.push_back(i.get<std::string>());
  std::sort(ids.begin(), ids.end());
  std::vector<Item> items;
  for (const auto& id : ids)
    if (fs::exists(d.ref.dir / "items" / id / "raw.png")) items.push_back({id, d.ref.dir / "items" / id});
  if (d.limit > 0 && int(items.size()) > d.limit) items.resize(std::size_t(d.limit));
  if (items.empty()) throw UsageError("dataset " + d.ref.dir.string() + ": no items with raw.png in split " + d.split);
  return items;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// One timed, scored call of a method on an item; throws on any failure (the caller records it).
void run_item(methods::Method& method, const methods::MethodInput& in, const Truth& t, const simulate::Optics& optics,
              const Suite& suite, bool first, Entry& e, json& row, Image& output) {
  method.prepare_item(in);  // untimed per-image set-up
  methods::MethodOutput o;
  for (int w = 0; w < (first ? suite.warmup : 0); ++w) o = method.run(in);  // warm caches and lazy set-up once
  std::vector<double> times;
  for (int r = 0; r < suite.repetitions; ++r) {
    const auto a = std::chrono::steady_clock::now();
    o = method.run(in);
    times.push_back(seconds_since(a));
  }
  const bool restore = e.task == Task::Restore;
  Image& result = restore ? o.rgb : o.psi;
  if (result.width != in.raw.width || result.height != in.raw.height || result.channels != (restore ? 3 : 1))
    throw Error("output has the wrong size or channel count");
  // A NaN or inf output is not scored (it would poison the means): the item fails, naming the pixel.
  if (const PixelScan bad = scan_non_finite(result); bad.count) {
    ++e.non_finite;
    row["non_finite_values"] = bad.count;
    throw Error("output holds " + std::to_string(bad.count) + " non-finite value(s), the first at " + bad.first(result));
  }
  const ItemScore s = restore ? score_restore(t, result) : score_depth(t, result, optics);
  const double sec = median(times);
  e.seconds_per_mpix.push_back(sec / (double(in.raw.width) * in.raw.height / 1e6));
  row["seconds"] = sec;
  row["seconds_repetitions"] = times;
  for (const auto& [k, v] : s.metrics) {
    e.metric[k].push_back(v);
    if (k == "psnr_db" || k == "ssim" || k == "ssim_volume" || k == "mad_psi" || k == "mape_percent") row[k] = v;
  }
  for (const auto& [b, sv] : s.by_psi) {
    e.by_psi[b].first += sv.first;
    e.by_psi[b].second += sv.second;
  }
  for (const auto& [b, sv] : s.by_psi_interior) {
    e.by_psi_interior[b].first += sv.first;
    e.by_psi_interior[b].second += sv.second;
  }
  if (s.confusion) {
    if (!e.confusion) e.confusion = metrics::ConfusionMatrix(s.confusion->classes());
    for (int a = 0; a < s.confusion->classes(); ++a)
      for (int b = 0; b < s.confusion->classes(); ++b)
        if (const auto n = s.confusion->at(a, b)) e.confusion->add(a, b, n);
  }
  output = std::move(result);
}
}  // namespace

json provenance() {
  const std::string src = source_dir().string();
  const std::string commit = run_capture("git -C " + shell_quote(src) + " rev-parse HEAD 2>/dev/null");
  const std::string dirty = run_capture("git -C " + shell_quote(src) + " status --porcelain --untracked-files=no 2>/dev/null");
  std::time_t t = std::time(nullptr);
  char date[32];
  std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return {{"commit", commit.empty() ? "unknown" : commit},
          {"dirty", !dirty.empty()},
          {"machine", {{"cpu", cpu_model()}, {"cores", std::thread::hardware_concurrency()}}},
          {"threads", thread_count()},
          {"date_utc", date}};
}

RunResult run_methods(const Suite& suite, const fs::path& out) {
  fs::create_directories(out / "scratch");
  RunResult res;
  std::ofstream rows(out / "results.jsonl.tmp");
  for (const SuiteDataset& sd : suite.datasets) {
    const json manifest = simulate::ensure_dataset(sd.ref);
    const auto items = dataset_items(sd, manifest);
    const json first_meta = load_json_file((items.front().dir / "meta.json").string());
    DatasetInfo info{sd.name(), sd.ref.dir, simulate::CameraConfig::from_json(first_meta.at("camera")), items.size(), sd.split,
                     manifest.value("spec", json())};
    const simulate::Optics optics(info.camera);
    const std::string& ds = info.name;
    std::vector<Truth> truths;
    std::vector<Image> raws;
    for (const auto& it : items) {
      truths.push_back(load_truth(it.dir));
      raws.push_back(read_image(it.dir / "raw.png"));
    }
    const std::size_t shown = std::min<std::size_t>(std::size_t(std::max(0, suite.samples)), items.size());
    std::vector<Sample> samples(shown);
    for (std::size_t s = 0; s < shown; ++s) samples[s] = {ds, items[s].id, truths[s].aif, truths[s].psi, {}};
    for (std::size_t mi = 0; mi < suite.methods.size(); ++mi) {
      if (!suite.runs_on(mi, ds)) continue;  // the suite gave this method other datasets
      std::unique_ptr<methods::Method> method = methods::make_method(suite.methods[mi], "suite.methods[" + std::to_string(mi) + "]");
      if (const std::string why = method->unsuitable(info.camera); !why.empty()) {
        res.skipped.push_back({{"dataset", ds}, {"method", method->id()}, {"reason", why}});
        spdlog::info("{} on {}: skipped, {}", method->id(), ds, why);
        continue;
      }
      Entry e;
      e.dataset = ds;
      e.method = method->id();
      e.task = method->task();
      e.description = method->describe();
      if (e.task == Task::Depth) e.psi_first_class = int(psi_classes(info.camera).first);
      const auto t0 = std::chrono::steady_clock::now();
      try {
        method->prepare(info.camera, optics);
      } catch (const std::exception& ex) {
        throw UsageError("method " + e.method + " on " + ds + ": prepare failed: " + ex.what());
      }
      e.setup_seconds = seconds_since(t0);
      Progress progress(e.method + " on " + ds, items.size());
      for (std::size_t i = 0; i < items.size(); ++i) {
        methods::MethodInput in{raws[i], method->told_psi() ? &truths[i].psi : nullptr, out / "scratch" / ds / e.method / items[i].id};
        if (method->oracle()) in.aif_truth = &truths[i].aif;
        json row = {{"dataset", ds}, {"item", items[i].id}, {"method", e.method}, {"task", to_string(e.task)}};
        try {
          Image output;
          run_item(*method, in, truths[i], optics, suite, i == 0, e, row, output);
          if (std::find(suite.save_outputs.begin(), suite.save_outputs.end(), items[i].id) != suite.save_outputs.end()) {
            const fs::path f = out / "outputs" / ds / items[i].id / (e.method + (e.task == Task::Restore ? ".png" : ".exr"));
            fs::create_directories(f.parent_path());
            write_image(f, e.task == Task::Restore ? display_rgb(output, truths[i].score_on_values) : output);
          }
          if (i < shown) samples[i].outputs.push_back({e.method, std::move(output)});
          ++res.items_scored;
        } catch (const std::exception& ex) {
          ++e.failed;
          ++res.items_failed;
          e.errors.push_back(items[i].id + ": " + ex.what());
          row["error"] = ex.what();
          spdlog::warn("{} on {}/{}: {}", e.method, ds, items[i].id, ex.what());
        }
        rows << row.dump() << "\n";
        progress.tick();
      }
      progress.finish();
      e.peak_rss_mb = peak_rss_mb();
      res.non_finite_outputs += e.non_finite;
      res.entries.push_back(std::move(e));
    }
    res.datasets.push_back(std::move(info));
    for (auto& s : samples) res.samples.push_back(std::move(s));
  }
  rows.close();
  fs::rename(out / "results.jsonl.tmp", out / "results.jsonl");
  fs::remove_all(out / "scratch");
  return res;
}

}  // namespace phasebench::bench
