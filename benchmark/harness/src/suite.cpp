#include "phasebench/benchmark/suite.h"

#include <algorithm>
#include <set>

#include "phasebench/core/error.h"
#include "phasebench/core/json_fields.h"
#include "phasebench/methods/registry.h"

namespace phasebench::bench {
namespace fs = std::filesystem;
using nlohmann::json;

Suite parse_suite(const json& j) {
  if (!j.is_object()) throw ConfigError("suite: expected a JSON object");
  JsonFields f(j, "suite");
  Suite s;
  s.source = j;
  s.name = f.string("name", {}, "suite");
  s.description = f.string("description", {}, "");
  const json* ds = f.raw("datasets");
  if (!ds || !ds->is_array() || ds->empty()) config_fail("suite.datasets", "a non-empty array is required");
  std::set<std::string> names;
  for (std::size_t i = 0; i < ds->size(); ++i) {
    JsonFields d((*ds)[i], "suite.datasets[" + std::to_string(i) + "]");
    SuiteDataset sd;
    sd.ref = simulate::DatasetRef::read(d);
    sd.limit = d.integer("limit", 0, 1000000, 0);
    sd.split = d.string("split", {"all", "train", "test"}, "all");
    d.finish();
    if (!names.insert(sd.name()).second)
      config_fail("suite.datasets[" + std::to_string(i) + "].dir", "another dataset is also named " + sd.name());
    s.datasets.push_back(sd);
  }
  const json* ms = f.raw("methods");
  if (!ms || !ms->is_array() || ms->empty()) config_fail("suite.methods", "a non-empty array is required");
  std::set<std::string> ids;
  for (std::size_t i = 0; i < ms->size(); ++i) {
    const std::string where = "suite.methods[" + std::to_string(i) + "]";
    json spec = (*ms)[i];
    std::vector<std::string> only;
    if (spec.is_object() && spec.contains("datasets")) {
      const json& d = spec["datasets"];
      if (!d.is_array() || d.empty()) config_fail(where + ".datasets", "must be a non-empty array of the suite's dataset names");
      for (std::size_t k = 0; k < d.size(); ++k) {
        const std::string at = where + ".datasets[" + std::to_string(k) + "]";
        if (!d[k].is_string()) config_fail(at, "must be a dataset name (a string)");
        const std::string n = d[k].get<std::string>();
        if (!names.count(n)) config_fail(at, "\"" + n + "\" is not one of the suite's datasets");
        only.push_back(n);
      }
      spec.erase("datasets");
    }
    const auto m = methods::make_method(spec, where);  // every option checked now, not after hours of scoring
    if (!ids.insert(m->id()).second) config_fail(where + ".id", "\"" + m->id() + "\" is used twice (give each an id)");
    s.methods.push_back(spec);
    s.method_datasets.push_back(std::move(only));
  }
  if (auto t = f.object("timing")) {
    s.warmup = t->integer("warmup", 0, 100, 1);
    s.repetitions = t->integer("repetitions", 1, 1000, 3);
    t->finish();
  }
  s.seed = f.unsigned_integer("seed", 1);
  s.samples = f.integer("samples", 0, 1000, 1);
  if (const json* so = f.raw("save_outputs")) {
    if (!so->is_array()) config_fail("suite.save_outputs", "expected an array of item ids");
    for (std::size_t i = 0; i < so->size(); ++i) {
      if (!(*so)[i].is_string()) config_fail("suite.save_outputs[" + std::to_string(i) + "]", "must be an item id string");
      s.save_outputs.push_back((*so)[i].get<std::string>());
    }
  }
  if (const json* r = f.raw("references")) {
    if (!r->is_array()) config_fail("suite.references", "expected an array");
    for (std::size_t i = 0; i < r->size(); ++i) {
      JsonFields rf((*r)[i], "suite.references[" + std::to_string(i) + "]");
      const std::string d = rf.string("dataset");
      if (!names.count(d)) config_fail(rf.field_path("dataset"), "\"" + d + "\" is not one of the suite's datasets");
      rf.string("task", {"restore", "depth"});
      rf.string("method");
      rf.string("source");
      for (const char* k : {"psnr_db", "ssim", "mad_psi", "mape_percent", "top1", "within1", "seconds_per_image"})
        if (rf.has(k)) rf.number(k, -1e9, 1e9);
      rf.finish();
    }
    s.references = *r;
  }
  f.finish();
  return s;
}

Suite load_suite(const fs::path& file) {
  if (!fs::exists(file)) throw UsageError("suite " + file.string() + ": no such file");
  return parse_suite(load_json_file(file.string()));
}

bool Suite::runs_on(std::size_t method, const std::string& dataset) const {
  if (method >= method_datasets.size() || method_datasets[method].empty()) return true;
  const auto& d = method_datasets[method];
  return std::find(d.begin(), d.end(), dataset) != d.end();
}

}  // namespace phasebench::bench
