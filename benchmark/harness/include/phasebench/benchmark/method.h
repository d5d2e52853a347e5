#pragma once
// The one small interface every scored method implements: restoration (raw mosaic -> linear RGB)
// or depth (raw mosaic -> Psi). Built-ins are made by name; anything else enters through the
// external command-line protocol (docs: benchmark/README.md).
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "phasebench/core/image.h"
#include "phasebench/simulate/camera.h"
#include "phasebench/simulate/optics.h"

namespace phasebench::bench {

enum class Task { Restore, Depth };
std::string to_string(Task t);
Task parse_task(const std::string& s);

struct MethodInput {
  const Image& raw;              // one channel, linear, the camera's CFA from (0, 0)
  const Image* psi_truth;        // for methods told the true Psi (reference bounds); else nullptr
  std::filesystem::path scratch; // a private folder for this call (external methods write here)
};

struct MethodOutput {
  Image rgb;  // Restore: linear RGB, raw's size
  Image psi;  // Depth: one channel Psi
};

class Method {
 public:
  virtual ~Method() = default;
  virtual std::string id() const = 0;  // unique in a suite, e.g. "omp-blind"
  virtual Task task() const = 0;
  virtual bool told_psi() const { return false; }
  virtual nlohmann::json describe() const { return {{"id", id()}, {"task", to_string(task())}, {"told_psi", told_psi()}}; }
  // Non-empty: why this method cannot score sets from this camera (e.g. a model trained for
  // another mask); the harness then skips the pair and lists it in the leaderboard's "skipped".
  virtual std::string unsuitable(const simulate::CameraConfig&) const { return {}; }
  // Once per camera, untimed (dictionaries, models, PSFs).
  virtual void prepare(const simulate::CameraConfig& camera, const simulate::Optics& optics) = 0;
  // Once per image before it is timed, untimed (e.g. a Psi-told method builds that Psi's dictionary).
  virtual void prepare_item(const MethodInput&) {}
  virtual MethodOutput run(const MethodInput& in) = 0;
};

// {"method": "omp", "id": "...", options...}. Known: demosaic, omp, omp-psi, lista, fcn, wiener-psi,
// sparse-depth, constant-psi, external. Unknown names and options are errors naming the field.
std::unique_ptr<Method> make_method(const nlohmann::json& spec);
std::vector<std::string> builtin_method_names();

// The median of a Psi map's finite values (what Psi-told patch methods use for an image).
double median_psi(const Image& psi);

}  // namespace phasebench::bench
