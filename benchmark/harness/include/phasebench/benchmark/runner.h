#pragma once
// The runner: every method of a suite on every item of every dataset whose camera it can read,
// timed (warm-up, repetitions, median) and scored (scoring.h). It knows nothing of ranking or of
// formats: it returns per (dataset, method) entries with per-item values, and streams one JSON
// row per (dataset, item, method) to results.jsonl.
#include <cstdint>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "phasebench/benchmark/suite.h"
#include "phasebench/core/image.h"
#include "phasebench/methods/method.h"
#include "phasebench/metrics/classification.h"
#include "phasebench/simulate/camera.h"

namespace phasebench::bench {

struct Entry {
  std::string dataset, method;
  methods::Task task = methods::Task::Restore;
  nlohmann::json description;                          // the method's resolved options
  std::map<std::string, std::vector<double>> metric;   // per scored item (NaN where undefined)
  std::vector<double> seconds_per_mpix;                // per scored item: median over repetitions
  std::map<int, std::pair<double, double>> by_psi;     // integer true Psi -> (sum, pixels), all items
  std::map<int, std::pair<double, double>> by_psi_interior;  // the same away from depth edges
  std::optional<metrics::ConfusionMatrix> confusion;   // depth: summed over items
  int psi_first_class = 0;
  double setup_seconds = 0, peak_rss_mb = 0;
  std::size_t failed = 0, non_finite = 0;
  std::vector<std::string> errors;
};

struct DatasetInfo {
  std::string name;
  std::filesystem::path dir;
  simulate::CameraConfig camera;
  std::size_t items = 0;
  std::string split;
  nlohmann::json spec;  // the resolved spec recorded in its manifest
};

// The first items' truth and outputs, for the report's pictures.
struct Sample {
  std::string dataset, item;
  Image truth_rgb, truth_psi;
  std::vector<std::pair<std::string, Image>> outputs;  // method -> linear RGB or Psi
};

struct RunResult {
  std::vector<DatasetInfo> datasets;
  std::vector<Entry> entries;
  nlohmann::json skipped = nlohmann::json::array();  // [{dataset, method, reason}]
  std::vector<Sample> samples;
  std::size_t items_scored = 0, items_failed = 0, non_finite_outputs = 0;
};

// Runs the suite; results.jsonl is written (atomically, when complete) into `out`, scratch files
// under out/scratch (removed at the end).
RunResult run_methods(const Suite& suite, const std::filesystem::path& out);

// Provenance every output carries: commit (and whether the tree was dirty), machine, threads, date.
nlohmann::json provenance();

}  // namespace phasebench::bench
