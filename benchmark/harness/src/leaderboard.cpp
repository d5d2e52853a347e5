#include "phasebench/benchmark/leaderboard.h"

#include <algorithm>
#include <cmath>

#include "phasebench/benchmark/stats.h"
#include "phasebench/core/paths.h"

namespace phasebench::bench {
using nlohmann::json;
using methods::Task;

const char* primary_metric(Task task) { return task == Task::Restore ? "psnr_db" : "mad_psi"; }

namespace {
json aggregate(const std::vector<double>& v, std::uint64_t seed) {
  std::vector<double> f;
  for (double x : v)
    if (std::isfinite(x)) f.push_back(x);
  if (f.empty()) return {{"n", 0}};
  const Interval ci = bootstrap_mean_ci(f, 0.95, 2000, seed);
  return {{"n", f.size()}, {"mean", mean(f)}, {"median", median(f)}, {"ci95", {ci.lo, ci.hi}}};
}
double nan_if_inf(double v) { return std::isfinite(v) ? v : NAN; }
}  // namespace

json make_leaderboard(const Suite& suite, const RunResult& run, const json& prov) {
  json datasets = json::array();
  for (const auto& d : run.datasets)
    datasets.push_back({{"name", d.name}, {"dir", repo_relative(d.dir)}, {"camera", d.camera.name}, {"items", d.items},
                        {"split", d.split}, {"spec", d.spec}});
  json lb = {{"schema", kLeaderboardSchema}, {"suite", suite.source}, {"provenance", prov}, {"datasets", datasets},
             {"timing", {{"warmup", suite.warmup}, {"repetitions", suite.repetitions}, {"statistic", "median over repetitions"}}},
             {"entries", json::array()}, {"skipped", run.skipped}};
  const auto& entries = run.entries;
  // Lower is better for both: error (-PSNR for restoration) and time.
  std::vector<double> error_of(entries.size(), NAN), time_of(entries.size(), NAN);
  std::map<std::pair<std::string, Task>, std::vector<std::size_t>> groups;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const Entry& e = entries[i];
    time_of[i] = mean(e.seconds_per_mpix);
    const auto it = e.metric.find(primary_metric(e.task));
    if (it == e.metric.end()) continue;
    std::vector<double> f;
    for (double x : it->second)
      if (std::isfinite(x)) f.push_back(x);
    error_of[i] = e.task == Task::Restore ? -mean(f) : mean(f);
    groups[{e.dataset, e.task}].push_back(i);
  }
  std::vector<json> ej(entries.size());
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const Entry& e = entries[i];
    json m = json::object();
    for (const auto& [k, v] : e.metric) m[k] = aggregate(v, suite.seed);
    auto bins = [&](const std::map<int, std::pair<double, double>>& by) {
      json b = json::array();
      for (const auto& [bin, s] : by)
        b.push_back({{"psi", bin}, {"pixels", s.second},
                     {primary_metric(e.task), e.task == Task::Restore ? nan_if_inf(-10 * std::log10(s.first / s.second)) : s.first / s.second}});
      return b;
    };
    const json b = bins(e.by_psi);
    ej[i] = {{"dataset", e.dataset}, {"method", e.method}, {"task", to_string(e.task)}, {"description", e.description},
             {"metrics", m}, {"by_psi", b}, {"by_psi_interior", bins(e.by_psi_interior)}, {"seconds_per_megapixel", aggregate(e.seconds_per_mpix, suite.seed)},
             {"setup_seconds", e.setup_seconds}, {"peak_rss_mb_process", e.peak_rss_mb}, {"failed_items", e.failed},
             {"non_finite_outputs", e.non_finite}, {"errors", e.errors}};
    if (e.confusion) {
      json rows = json::array();
      for (int t = 0; t < e.confusion->classes(); ++t) {
        std::vector<std::uint64_t> r;
        for (int p = 0; p < e.confusion->classes(); ++p) r.push_back(e.confusion->at(t, p));
        rows.push_back(r);
      }
      ej[i]["confusion"] = {{"psi_first_class", e.psi_first_class}, {"rows_true_columns_estimated", rows}};
    }
  }
  for (auto& [key, idx] : groups) {
    auto by_err = idx, by_time = idx;
    std::stable_sort(by_err.begin(), by_err.end(), [&](auto a, auto b) { return error_of[a] < error_of[b]; });
    std::stable_sort(by_time.begin(), by_time.end(), [&](auto a, auto b) { return time_of[a] < time_of[b]; });
    for (std::size_t r = 0; r < by_err.size(); ++r) ej[by_err[r]]["rank_error"] = r + 1;
    for (std::size_t r = 0; r < by_time.size(); ++r) ej[by_time[r]]["rank_speed"] = r + 1;
    for (auto a : idx) {
      bool dominated = false;
      for (auto b : idx)
        if (b != a && error_of[b] <= error_of[a] && time_of[b] <= time_of[a] && (error_of[b] < error_of[a] || time_of[b] < time_of[a]))
          dominated = true;
      ej[a]["pareto"] = !dominated;
    }
  }
  for (auto& j : ej) lb["entries"].push_back(j);
  return lb;
}

}  // namespace phasebench::bench
