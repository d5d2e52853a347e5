#pragma once
// A suite: the datasets (built by the dataset builder, or built from their spec on first use), the
// methods (registry specs), timing, seeds and the published numbers to show beside ours. Read with
// the strict JSON reader: unknown fields, wrong types, duplicate method ids and references to
// datasets the suite does not have are errors naming the field, before anything runs.
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "phasebench/simulate/dataset.h"

namespace phasebench::bench {

struct SuiteDataset {
  simulate::DatasetRef ref;    // built dataset folder, and the spec it is built from when missing
  int limit = 0;               // first N items in sorted order (0: all)
  std::string split = "all";   // "all", "train" or "test"
  std::string name() const { return ref.dir.filename().string(); }
};

struct Suite {
  std::string name, description;
  std::vector<SuiteDataset> datasets;
  std::vector<nlohmann::json> methods;  // registry specs: {"method", "id", options...}
  // Per method (parallel to `methods`): the suite datasets it runs on, from the method entry's
  // optional "datasets" (a harness field, removed from the registry spec); empty: all of them.
  // For a model made for one camera in a suite that holds several.
  std::vector<std::vector<std::string>> method_datasets;
  bool runs_on(std::size_t method, const std::string& dataset) const;
  int warmup = 1, repetitions = 3;
  std::uint64_t seed = 1;
  int samples = 1;  // items per dataset shown as pictures in the report
  // Items (by id) whose outputs are written to out/outputs/<dataset>/<item>/<method>.{png,exr}
  // (restorations as sRGB PNG, Psi maps as EXR), e.g. for a figure of the thesis.
  std::vector<std::string> save_outputs;
  // Published numbers shown beside ours: [{"dataset", "task", "method", "source", "psnr_db"|"ssim"|"mad_psi"|...}].
  nlohmann::json references = nlohmann::json::array();
  nlohmann::json source;  // the suite file as given
};

Suite parse_suite(const nlohmann::json& j);
Suite load_suite(const std::filesystem::path& file);

}  // namespace phasebench::bench
