#pragma once
// The dataset builder: training and evaluation sets every method and the leaderboard use.
//
// A spec (JSON, every field validated) names a kind, a camera, sources and a seed. The output:
//   DIR/manifest.json   schema, resolved spec and camera, splits, every file with its SHA-256;
//   DIR/items/<id>/     one capture per item (images, uniform, planes, hard): see capture.h;
//   DIR/patches/        the patches kind: .npy arrays per split (see README, "Datasets").
// Deterministic: the same spec gives the same bytes whatever the thread count (items run one after
// another, each internally parallel and deterministic; seeds derive from the spec seed and the
// item). Resumable: every file is written atomically and an item's meta.json last, so an item with
// a meta.json is complete and is skipped after a kill; the manifest is written at the very end.
//
// Kinds (thesis Sec. 4.4, 5.4):
//   patches  32x32 texture patches, each imaged at every integer Psi in [-4, 10] (15 classes), AWGN,
//            four rotations, split by source image (Sec. 5.4.1);
//   images   RGB-D scenes (render/ output folders, or an MPI-Sintel tree) imaged with the
//            quasi-continuous model, rotation augmentation, split by scene (Sec. 5.4.2-5.4.3);
//   uniform  every image blurred with one Psi and mosaiced: the Table 2 set (Kodak, Psi = 8);
//   planes   2.5D scenes of fronto-parallel textured objects at chosen Psi (random rectangles), or
//            Fig. 36's strips (one strip per Psi, each from its own source image);
//   hard     numerical-stability cases: range ends and beyond, sky, flat, saturated, zero and high
//            noise, tiny and odd-sized images, thin structures at depth edges, missing depth.
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "phasebench/core/image.h"
#include "phasebench/core/json_fields.h"
#include "phasebench/simulate/camera.h"
#include "phasebench/simulate/imaging.h"

namespace phasebench::simulate {

struct DatasetSpec {
  std::string kind, name;
  CameraConfig camera;
  std::uint64_t seed = 1;
  BlurModel model = BlurModel::Occlusion;
  double psf_basis_tolerance = 0;  // > 0: the linear model through the low-rank PSF basis (psf_basis.h)
  bool continuous_psi = false;     // with the basis: unquantised Psi
  int occlusion_group_bins = 1;    // occlusion model: > 1 groups adjacent bins (imaging.h, approximate)
  bool noise = true;
  // How a photograph's 8-bit values become light: "srgb" (default) decodes them to linear light, so
  // blur and sensor noise act on intensities and scores are taken in sRGB; "values" takes the values
  // themselves as intensities (MATLAB's im2double, as most restoration papers simulate), so blur and
  // noise act on the encoded values and scores are taken on them (no transfer curve). Items record
  // it in meta.json ("photo_encoding"), which the harness reads to score in the same space.
  std::string photo_encoding = "srgb";
  double train_fraction = 0.8;  // per source folder, in sorted file order
  std::vector<std::filesystem::path> sources;  // resolved folders or files
  // patches
  int patch_px = 32, patches_per_image = 24, rotations = 4;
  double min_patch_std = 0.01;  // linear-luma standard deviation below which a patch is too flat
  // > 0: also store each position's clean crop with this margin, unrotated (context.npy, row j for
  // clean rows j*rotations ...), so a learned optics layer can image the patch itself (methods/fcn).
  int context_px = 0;
  std::vector<double> psis;     // patches: class Psi values; uniform: the Psi values
  // images
  std::vector<int> quarter_turns{0};
  // planes: "random" rectangles over a background, or "strips": one scene of vertical strips, strip
  // k at object_psi[k] textured by source file k at the same pixel positions (Fig. 36's layout)
  std::string layout = "random";
  int scenes = 8, width = 768, height = 512;
  double background_psi = -3;
  std::vector<double> object_psis;
  nlohmann::json resolved;  // the spec with every default filled in
};

// Parses and validates a spec; relative source paths resolve against the working directory, and a
// "shared:" prefix against the shared data folder ($PHASEBENCH_SHARED_DATA or ../shared/data).
DatasetSpec parse_dataset_spec(const nlohmann::json& j);
// A source image as the spec's photo_encoding reads it: "srgb" decodes a photograph to linear
// light (read_linear_rgb); "values" takes a photograph's stored values (read_rgb_values) and an EXR's
// light as the values of its 8-bit sRGB export (clipped to [0, 1], encoded, rounded to 1/255).
bool source_is_linear(const std::filesystem::path& file);  // an EXR (by its bytes), which holds light
Image read_source_image(const DatasetSpec& s, const std::filesystem::path& file);
DatasetSpec load_dataset_spec(const std::filesystem::path& file);
std::filesystem::path shared_data_dir();
// "shared:NAME" -> shared_data_dir() / NAME; any other string is a path as given.
std::filesystem::path resolve_source(const std::string& s);

struct BuildReport {
  int items = 0, built = 0, skipped = 0;
  double seconds = 0;
  std::size_t files = 0, bytes = 0;
};
// One build per folder at a time (FolderLock): a folder another process is building is refused, or
// with wait_if_busy waited for (then found complete, or resumed).
BuildReport build_dataset(const DatasetSpec& spec, const std::filesystem::path& out, bool wait_if_busy = false);

// A dataset named by a suite or a training spec: its folder, and the spec it is built from when the
// folder holds no manifest yet. JSON: {"dir": "...", "spec": "..."} (spec optional).
struct DatasetRef {
  std::filesystem::path dir, spec;
  static DatasetRef read(JsonFields& f);  // reads "dir" and "spec" (finish() is the caller's)
};
// The dataset's manifest, building the set from its spec first when it is missing. A built set whose
// manifest records another resolved spec than `ref.spec` is refused: the numbers would not be the
// spec's.
nlohmann::json ensure_dataset(const DatasetRef& ref);

struct VerifyReport {
  std::size_t files_checked = 0;
  std::vector<std::string> problems;  // empty: the set is intact
};
VerifyReport verify_dataset(const std::filesystem::path& dir);

// Kodak (shared_data_dir()/kodak) is the evaluation set: true for it and anything inside it.
bool is_evaluation_only(const std::filesystem::path& p);
// For every training loader: a UsageError naming `what` when a built set's manifest lists a source
// that is evaluation-only. No model may be trained on the images it is scored on.
void refuse_evaluation_only_sources(const nlohmann::json& manifest, const std::string& what);

// Image files under a folder (PNG, JPEG, EXR), sorted; a file path is returned as itself. A folder
// of rendered scenes (the render/ layout: sub-folders holding rgb.exr, no image at the top) gives each
// scene's rgb.exr in scene order, the order the images kind splits by, so a patches or uniform set
// drawn from renders puts the same scenes in train as an images set of the same train_fraction.
std::vector<std::filesystem::path> list_images(const std::filesystem::path& folder_or_file);

// The split a spec assigns to each source image or scene, as its manifest will name them ("sources"
// entry + "/" + the file's or scene's path inside it), without building anything.
struct SourceSplit {
  std::string source, split;
  std::filesystem::path path;  // the file or scene folder, resolved (what overlap is decided on)
};
std::vector<SourceSplit> planned_source_splits(const DatasetSpec& spec);
// A UsageError naming `what` when a source that `train` trains on is, or lies inside, a source that
// `held_out` keeps for testing (e.g. classifier patches from a scene the FCN is validated on).
void refuse_train_test_overlap(const DatasetSpec& train, const DatasetSpec& held_out, const std::string& what);

// MPI-Sintel depth (.dpt): float tag 202021.25, int32 width, int32 height, float32 rows.
Image read_sintel_depth(const std::filesystem::path& path);
void write_sintel_depth(const std::filesystem::path& path, const Image& depth);  // for tests and tools

// An RGB-D scene found in a source folder.
struct RgbdPair {
  std::string id;
  std::filesystem::path rgb, depth;
};
// Finds pairs: sub-folders holding rgb.exr + depth.exr (the render/ layout), or an MPI-Sintel tree
// (final/ or clean/ PNG frames beside depth/ .dpt files of the same sequence and frame).
std::vector<RgbdPair> find_rgbd_pairs(const std::filesystem::path& folder);

}  // namespace phasebench::simulate
