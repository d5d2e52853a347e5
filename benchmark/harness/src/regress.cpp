#include "phasebench/benchmark/regress.h"

#include <sys/wait.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "phasebench/benchmark/stats.h"
#include "phasebench/core/atomic_file.h"
#include "phasebench/core/error.h"
#include "phasebench/core/json_fields.h"
#include "phasebench/core/shell.h"
#include "phasebench/reports/plot.h"

namespace phasebench::bench {
namespace fs = std::filesystem;
using nlohmann::json;

bool RegressReport::regressed() const {
  for (const auto& r : rows)
    if (r.regression) return true;
  return false;
}

namespace {
std::string kind_of(const json& j) {
  if (j.contains("benchmarks")) return "google-benchmark";
  const std::string s = j.value("schema", std::string());
  if (s == "phasebench.instructions/1") return "instructions";
  if (s.rfind("phasebench.leaderboard/", 0) == 0) return "leaderboard";
  throw UsageError("regress: unrecognised input (expected Google Benchmark JSON, instruction counts or a leaderboard)");
}

double to_ns(double v, const std::string& unit) {
  if (unit == "ns") return v;
  if (unit == "us") return v * 1e3;
  if (unit == "ms") return v * 1e6;
  if (unit == "s") return v * 1e9;
  return v;
}

std::map<std::string, std::vector<double>> benchmark_times(const json& j) {
  std::map<std::string, std::vector<double>> t;
  for (const auto& b : j["benchmarks"]) {
    if (b.value("run_type", std::string("iteration")) != "iteration") continue;  // skip mean/median/stddev rows
    const std::string name = b.value("run_name", b.value("name", std::string()));
    t[name].push_back(to_ns(b.at("real_time").get<double>(), b.value("time_unit", std::string("ns"))));
  }
  return t;
}

std::string pct(double x) {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(1);
  o << (x >= 0 ? "+" : "") << 100 * x << " %";
  return o.str();
}
std::string num(double x, int p = 4) {
  std::ostringstream o;
  o.precision(p);
  o << x;
  return o.str();
}
}  // namespace

RegressReport regress(const json& base, const json& cur, const RegressOptions& opt) {
  const std::string kb = kind_of(base), kc = kind_of(cur);
  if (kb != kc) throw UsageError("regress: baseline is " + kb + " but current is " + kc);
  RegressReport rep;
  if (kb == "google-benchmark") {
    const auto tb = benchmark_times(base), tc = benchmark_times(cur);
    for (const auto& [name, a] : tb) {
      Comparison c{"time", name, "real_time_ns"};
      auto it = tc.find(name);
      if (it == tc.end()) {
        c.note = "missing in current";
        rep.rows.push_back(c);
        continue;
      }
      const auto& b = it->second;
      c.baseline = median(a);
      c.current = median(b);
      c.change = c.current / c.baseline - 1;
      const UTest u = mann_whitney_u(a, b);
      c.p_value = u.valid ? u.p_value : -1;
      if (!u.valid) c.note = "fewer than 2 repetitions: U test not possible, threshold only";
      const bool significant = u.valid ? u.p_value < opt.alpha : true;
      c.regression = significant && c.change > opt.time_threshold;
      c.improvement = significant && c.change < -opt.time_threshold;
      rep.rows.push_back(c);
    }
  } else if (kb == "instructions") {
    for (const auto& [name, v] : base["counts"].items()) {
      Comparison c{"instructions", name, "Ir"};
      c.baseline = v.get<double>();
      if (!cur["counts"].contains(name)) {
        c.note = "missing in current";
        rep.rows.push_back(c);
        continue;
      }
      c.current = cur["counts"][name].get<double>();
      c.change = c.current / c.baseline - 1;
      c.regression = c.change > opt.instruction_threshold;
      c.improvement = c.change < -opt.instruction_threshold;
      rep.rows.push_back(c);
    }
  } else {  // leaderboards: accuracy with tolerances
    std::map<std::string, const json*> cm;
    for (const auto& e : cur["entries"]) cm[e["dataset"].get<std::string>() + "/" + e["method"].get<std::string>()] = &e;
    for (const auto& e : base["entries"]) {
      const std::string key = e["dataset"].get<std::string>() + "/" + e["method"].get<std::string>();
      auto it = cm.find(key);
      for (const auto& [metric, tol, higher_better] :
           std::vector<std::tuple<std::string, double, bool>>{{"psnr_db", opt.psnr_tolerance_db, true},
                                                              {"ssim", opt.ssim_tolerance, true},
                                                              {"mad_psi", opt.mad_tolerance_psi, false}}) {
        if (!e["metrics"].contains(metric) || !e["metrics"][metric].contains("mean")) continue;
        Comparison c{"accuracy", key, metric};
        c.baseline = e["metrics"][metric]["mean"].get<double>();
        if (it == cm.end() || !(*it->second)["metrics"].contains(metric) ||
            !(*it->second)["metrics"][metric].contains("mean")) {
          c.note = "missing in current";
          c.regression = true;  // a method that stopped producing a number is a regression
          rep.rows.push_back(c);
          continue;
        }
        c.current = (*it->second)["metrics"][metric]["mean"].get<double>();
        c.change = c.current - c.baseline;
        const double worse = higher_better ? -c.change : c.change;
        c.regression = worse > tol;
        c.improvement = -worse > tol;
        rep.rows.push_back(c);
      }
      const std::size_t fb = e.value("failed_items", 0), fc = it == cm.end() ? 0 : it->second->value("failed_items", 0);
      if (it != cm.end() && fc > fb) {
        Comparison c{"accuracy", key, "failed_items"};
        c.baseline = double(fb);
        c.current = double(fc);
        c.change = c.current - c.baseline;
        c.regression = true;
        rep.rows.push_back(c);
      }
    }
  }
  return rep;
}

std::string RegressReport::markdown() const {
  std::ostringstream md;
  std::size_t reg = 0, imp = 0;
  for (const auto& r : rows) reg += r.regression, imp += r.improvement;
  md << "## phasebench regress: " << (reg ? "REGRESSION" : "no regression") << " (" << rows.size() << " compared, " << reg
     << " worse, " << imp << " better)\n\n";
  md << "| | kind | name | metric | baseline | current | change | p |\n|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : rows) {
    md << "| " << (r.regression ? "❌" : r.improvement ? "✅" : "") << " | " << r.kind << " | " << r.name << " | " << r.metric
       << " | " << num(r.baseline) << " | " << num(r.current) << " | "
       << (r.kind == "accuracy" ? num(r.change, 3) : pct(r.change)) << " | " << (r.p_value >= 0 ? num(r.p_value, 3) : "")
       << (r.note.empty() ? "" : " " + r.note) << " |\n";
  }
  return md.str();
}

json RegressReport::to_json() const {
  json a = json::array();
  for (const auto& r : rows)
    a.push_back({{"kind", r.kind}, {"name", r.name}, {"metric", r.metric}, {"baseline", r.baseline}, {"current", r.current},
                 {"change", r.change}, {"p_value", r.p_value}, {"regression", r.regression}, {"improvement", r.improvement},
                 {"note", r.note}});
  return {{"regressed", regressed()}, {"rows", a}};
}

void append_history(const fs::path& history, const RegressReport& r, const json& prov) {
  if (!history.parent_path().empty()) fs::create_directories(history.parent_path());
  std::ofstream f(history, std::ios::app);
  if (!f) throw Error("regress: cannot append to " + history.string());
  json line = {{"date_utc", prov.value("date_utc", "")}, {"commit", prov.value("commit", "")}, {"report", r.to_json()}};
  f << line.dump() << "\n";
}

void plot_history(const fs::path& history, const fs::path& svg) {
  std::ifstream f(history);
  std::string line;
  std::map<std::string, reports::Series> series;
  int k = 0, line_no = 0;
  while (std::getline(f, line)) {
    ++line_no;
    if (line.empty()) continue;
    const std::string where = history.string() + " line " + std::to_string(line_no);
    const json j = parse_json(line, where);  // a damaged history is named, not a raw parser message
    try {
      for (const auto& r : j.at("report").at("rows")) {
        if (!r.at("baseline").is_number() || !r.at("current").is_number()) continue;  // NaN is written as null
        const std::string key = r.at("name").get<std::string>() + " " + r.at("metric").get<std::string>();
        auto& s = series[key];
        s.title = key;
        s.style = "linespoints";
        s.x.push_back(k);
        // Relative to the baseline of that run, so different metrics share one axis.
        const double b = r.at("baseline").get<double>(), c = r.at("current").get<double>();
        s.y.push_back(b != 0 ? c / b : 1.0);
      }
    } catch (const json::exception& e) {
      throw UsageError(where + ": not a regress history record (" + std::string(e.what()) + ")");
    }
    ++k;
  }
  reports::LinePlot p{"phasebench regress history (current / baseline)", "run", "ratio", {}, 0, 0};
  for (auto& [key, s] : series) p.series.push_back(s);
  if (!p.series.empty()) reports::write_plot(p, svg, false);
}

double callgrind_instructions(const std::vector<std::string>& command, const fs::path& scratch) {
  fs::create_directories(scratch);
  const fs::path out = scratch / "callgrind.out", log = scratch / "callgrind.log";
  std::string cmd = "valgrind --tool=callgrind --callgrind-out-file=" + shell_quote(out.string());
  for (const auto& a : command) cmd += " " + shell_quote(a);
  cmd += " > " + shell_quote(log.string()) + " 2>&1";
  const int rc = std::system(cmd.c_str());
  if (rc != 0) throw Error("callgrind run failed (exit " + std::to_string(WEXITSTATUS(rc)) + "), see " + log.string());
  std::ifstream f(out);
  std::string line;
  while (std::getline(f, line)) {
    for (const char* key : {"summary:", "totals:"})
      if (line.rfind(key, 0) == 0) return std::stod(line.substr(std::string(key).size()));
  }
  throw Error("callgrind output " + out.string() + " has no totals line");
}

}  // namespace phasebench::bench
