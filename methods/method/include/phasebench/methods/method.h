#pragma once
// The one interface every restoration or depth method implements, whoever runs it (the CLI's
// `restore` / `depth`, the leaderboard harness, a user's program):
//   restore: raw Bayer mosaic -> linear RGB of the same size;
//   depth:   raw Bayer mosaic -> Psi per pixel (and, optionally, a confidence in [0, 1]).
// Methods are made by name from the registry (registry.h); each family (sparse, lista, fcn,
// baseline, external) has one adapter file that registers its methods.
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "phasebench/core/image.h"
#include "phasebench/simulate/camera.h"
#include "phasebench/simulate/optics.h"

namespace phasebench::methods {

enum class Task { Restore, Depth };
std::string to_string(Task t);
Task parse_task(const std::string& s);  // "restore" or "depth"; UsageError otherwise

struct MethodInput {
  const Image& raw;                   // one channel, linear [0, 1], the camera's CFA from (0, 0)
  const Image* psi_truth = nullptr;   // told-Psi methods (reference bounds): the true Psi map
  std::filesystem::path scratch = {};  // a private folder for this call (external methods write here)
  const Image* aif_truth = nullptr;   // oracles only (oracle() true): the all-in-focus truth, linear RGB
};

struct MethodOutput {
  Image rgb;         // restore: linear RGB, the raw's size
  Image psi;         // depth: one channel "Psi", the raw's size
  Image confidence;  // depth, optional: one channel in [0, 1]
  nlohmann::json stats = nlohmann::json::object();  // optional details (patches, atoms, ...) for the CLI
};

class Method {
 public:
  virtual ~Method() = default;
  virtual std::string id() const = 0;  // unique in a suite, e.g. "omp-blind"
  virtual Task task() const = 0;
  virtual bool told_psi() const { return false; }
  // An oracle reads the ground truth itself (e.g. the diffraction ceiling): a bound beside the
  // leaderboard, never a method; only the harness can run it.
  virtual bool oracle() const { return false; }
  // Options as resolved (defaults filled in), for the leaderboard's provenance.
  virtual nlohmann::json describe() const;
  // Non-empty: why this method cannot read this camera's raws (e.g. a model trained for another
  // mask); callers skip it and say so rather than score garbage.
  virtual std::string unsuitable(const simulate::CameraConfig&) const { return {}; }
  // The camera a trained model was made for, if it has one (the CLI images with it when no
  // --camera is given).
  virtual std::optional<simulate::CameraConfig> own_camera() const { return std::nullopt; }
  // Once per camera, untimed (dictionaries, models, PSFs).
  virtual void prepare(const simulate::CameraConfig& camera, const simulate::Optics& optics) = 0;
  // Once per image before it is timed, untimed (e.g. a Psi-told method builds that Psi's dictionary).
  virtual void prepare_item(const MethodInput&) {}
  virtual MethodOutput run(const MethodInput& in) = 0;
};

// The common part of most methods: id, task, told-Psi flag and the resolved options.
class MethodBase : public Method {
 public:
  MethodBase(std::string id, Task task, bool told, nlohmann::json options)
      : id_(std::move(id)), task_(task), told_(told), options_(std::move(options)) {}
  std::string id() const override { return id_; }
  Task task() const override { return task_; }
  bool told_psi() const override { return told_; }
  nlohmann::json describe() const override;

 protected:
  std::string id_;
  Task task_;
  bool told_;
  nlohmann::json options_;
};

// The median of a Psi map's finite values (what Psi-told patch methods use for an image); throws
// UsageError when there is none.
double median_psi(const Image& psi);

}  // namespace phasebench::methods
