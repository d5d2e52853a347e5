#include "phasebench/methods/method.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "phasebench/core/error.h"

namespace phasebench::methods {

std::string to_string(Task t) { return t == Task::Restore ? "restore" : "depth"; }
Task parse_task(const std::string& s) {
  if (s == "restore") return Task::Restore;
  if (s == "depth") return Task::Depth;
  throw UsageError("task: expected restore or depth, got \"" + s + "\"");
}

nlohmann::json Method::describe() const { return {{"id", id()}, {"task", to_string(task())}, {"told_psi", told_psi()}}; }

nlohmann::json MethodBase::describe() const {
  nlohmann::json j = Method::describe();
  for (auto it = options_.begin(); it != options_.end(); ++it) j[it.key()] = it.value();
  return j;
}

double median_psi(const Image& psi) {
  std::vector<float> v;
  for (float x : psi.data)
    if (std::isfinite(x)) v.push_back(x);
  if (v.empty()) throw UsageError("Psi-told method: the ground-truth Psi map has no finite value");
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace phasebench::methods
