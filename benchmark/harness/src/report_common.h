#pragma once
// What the reporters share: the (dataset, task) groups of a leaderboard in order, number formats.
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace phasebench::bench {

struct Group {
  std::string dataset, task;
  std::vector<const nlohmann::json*> entries;  // ranked by error
  std::string key() const { return dataset + "_" + task; }
};

// Groups in the order of the leaderboard's datasets, restoration before depth; entries by rank.
inline std::vector<Group> groups(const nlohmann::json& lb) {
  std::vector<Group> out;
  for (const auto& d : lb["datasets"])
    for (const char* task : {"restore", "depth"}) {
      Group g{d["name"].get<std::string>(), task, {}};
      for (const auto& e : lb["entries"])
        if (e["dataset"] == g.dataset && e["task"] == task && e.contains("rank_error")) g.entries.push_back(&e);
      std::sort(g.entries.begin(), g.entries.end(), [](auto* a, auto* b) { return (*a)["rank_error"] < (*b)["rank_error"]; });
      if (!g.entries.empty()) out.push_back(g);
    }
  return out;
}

inline std::vector<const nlohmann::json*> references(const nlohmann::json& lb, const Group& g) {
  std::vector<const nlohmann::json*> out;
  const nlohmann::json& suite = lb["suite"];
  if (!suite.contains("references")) return out;
  for (const auto& r : suite["references"])  // pointers into lb itself, not into a copy
    if (r["dataset"] == g.dataset && r["task"] == g.task) out.push_back(&r);
  return out;
}

inline std::string fmt(double v, int prec = 3) {
  if (!std::isfinite(v)) return "–";
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(prec);
  o << v;
  return o.str();
}
inline std::string mean_of(const nlohmann::json& e, const std::string& k, int prec) {
  const auto& v = e["metrics"].value(k, nlohmann::json::object());
  return v.contains("mean") ? fmt(v["mean"].get<double>(), prec) : std::string("–");
}
inline std::string with_ci(const nlohmann::json& e, const std::string& k, int prec) {
  const auto& v = e["metrics"].value(k, nlohmann::json::object());
  if (!v.contains("mean")) return "–";
  return fmt(v["mean"].get<double>(), prec) + " [" + fmt(v["ci95"][0].get<double>(), prec) + ", " + fmt(v["ci95"][1].get<double>(), prec) + "]";
}

}  // namespace phasebench::bench
