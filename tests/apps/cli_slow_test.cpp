// Slow end-to-end runs of the command line (label "slow": `make test-slow`, a bounded CI step):
// LISTA trained from a dataset-builder set through `train lista`, then used by `restore`.
#include <gtest/gtest.h>

#include "run_command.h"

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "phasebench/core/image_io.h"
#include "phasebench/metrics/image_metrics.h"

namespace fs = std::filesystem;

namespace {
const auto& run = phasebench::testing::run_phasebench;
}  // namespace

TEST(CliSlow, TrainListaFromADatasetThenRestoreBeatsTheRaw) {
  const fs::path d = fs::temp_directory_path() / ("pb_cli_slow_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  const std::string src = PHASEBENCH_SOURCE_DIR;
  {  // two natural images for training, one Kodak image for the test split
    std::ofstream f(d / "set.json");
    f << R"({"kind": "uniform", "name": "tiny", "camera": "thesis-kowa", "psi": [8], "train_fraction": 0.5, "seed": 3,
             "sources": [")" << PHASEBENCH_SHARED_DATA << R"(/natural/astronaut.png", ")" << PHASEBENCH_SHARED_DATA
      << R"(/natural/coffee.png"]})";
  }
  {
    std::ofstream f(d / "spec.json");
    f << R"({"name": "tiny", "psis": [8], "atoms_per_psi": 64, "layers": 3,
             "datasets": [{"dir": ")" << (d / "set").string() << R"(", "spec": ")" << (d / "set.json").string() << R"("}],
             "pairs": {"stride": 4, "max_per_item": 8000}, "train": {"epochs": 2, "learning_rate": 1e-3}})";
  }
  auto r = run("--log-level warn train lista --spec " + (d / "spec.json").string() + " --out " + (d / "model").string() +
               " --work " + (d / "work").string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  EXPECT_LT(j["final_validation_loss"].get<double>(), j["initial_validation_loss"].get<double>());
  for (auto f : {"network.json", "w.npy", "s.npy", "theta.npy", "decoder.npy", "loss.json"}) EXPECT_TRUE(fs::exists(d / "model" / f)) << f;
  EXPECT_TRUE(fs::exists(d / "work" / "tiny.checkpoint.pt"));
  // A second run with the same spec resumes after the last epoch and trains no further.
  r = run("--log-level info train lista --spec " + (d / "spec.json").string() + " --out " + (d / "model2").string() + " --work " +
          (d / "work").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("resuming after epoch 2"), std::string::npos) << r.out;
  // Restore a held-out Kodak capture with it.
  r = run("--log-level warn simulate --camera thesis-kowa --rgb " + std::string(PHASEBENCH_SHARED_DATA) +
          "/kodak/kodim13.png --psi 8 --out " + (d / "cap").string());
  ASSERT_EQ(r.code, 0) << r.out;
  r = run("--log-level warn restore --method lista --model " + (d / "model").string() + " --raw " + (d / "cap/raw.png").string() +
          " --out " + (d / "out.exr").string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto aif = phasebench::read_image(d / "cap/aif.exr"), out = phasebench::read_image(d / "out.exr"),
             pre = phasebench::read_image(d / "cap/preview.png");
  const double p_lista = phasebench::metrics::psnr(phasebench::linear_to_srgb(aif), phasebench::linear_to_srgb(out), 1);
  const double p_raw = phasebench::metrics::psnr(phasebench::linear_to_srgb(aif), pre, 1);
  EXPECT_GT(p_lista, p_raw + 0.5) << p_lista << " vs raw " << p_raw;
  // Bad input: a missing model and a stride LISTA cannot use.
  r = run("restore --method lista --model " + (d / "nope").string() + " --raw " + (d / "cap/raw.png").string() + " --out " +
          (d / "x.png").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("network.json"), std::string::npos) << r.out;
  r = run("restore --method lista --model " + (d / "model").string() + " --stride 3 --raw " + (d / "cap/raw.png").string() +
          " --out " + (d / "x.png").string());
  EXPECT_EQ(r.code, 2);
  fs::remove_all(d);
}
