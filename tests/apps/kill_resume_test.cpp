// kill -9 at random moments (seeded) during `phasebench dataset build`, then resume: every resumed
// folder must verify clean, hold no temporaries, and carry a manifest byte-identical to a build that
// was never interrupted.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "phasebench/core/image_io.h"
#include "run_command.h"

namespace fs = std::filesystem;
extern char** environ;

namespace {
std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// Starts phasebench with these arguments (no shell, so the kill reaches the builder itself).
pid_t spawn_phasebench(const std::vector<std::string>& args) {
  std::vector<std::string> all = {PHASEBENCH_BINARY};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  return rc == 0 ? pid : -1;
}

int wait_exit(pid_t pid) {
  int st = 0;
  waitpid(pid, &st, 0);
  return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

bool has_temporaries(const fs::path& dir) {
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().filename().string().find(".tmp") != std::string::npos) return true;
  return false;
}
}  // namespace

TEST(KillResume, RandomKillsThenResumeGiveTheUninterruptedManifest) {
  const fs::path d = fs::temp_directory_path() / ("pb_kill_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d / "src");
  // Sources big enough that a build takes a few tenths of a second: kills land mid-item.
  for (int k = 0; k < 3; ++k) {
    phasebench::Image img(384, 256, std::vector<std::string>{"R", "G", "B"});
    std::mt19937 g(k);
    std::uniform_real_distribution<float> u(0.05f, 0.95f);
    for (auto& v : img.data) v = u(g);
    phasebench::write_image(d / "src" / ("s" + std::to_string(k) + ".png"), img);
  }
  {
    std::ofstream f(d / "spec.json");
    f << R"({"kind": "uniform", "sources": [")" << (d / "src").string() << R"("], "psi": [-2, 3, 8], "seed": 5})";
  }
  const std::vector<std::string> common = {"--log-level", "error", "--threads", "1", "dataset", "build", "--spec", (d / "spec.json").string(), "--out"};
  auto build_args = [&](const fs::path& out) {
    auto a = common;
    a.push_back(out.string());
    return a;
  };

  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(wait_exit(spawn_phasebench(build_args(d / "clean"))), 0);
  const double build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string want = slurp(d / "clean" / "manifest.json");
  ASSERT_FALSE(want.empty());

  std::mt19937_64 rng(20261216);  // the kill moments are reproducible
  std::uniform_real_distribution<double> moment(0.02, 1.0);
  const int runs = 8;
  int killed_mid_build = 0;
  for (int r = 0; r < runs; ++r) {
    SCOPED_TRACE("run " + std::to_string(r));
    const fs::path out = d / ("killed" + std::to_string(r));
    // One or two kills per run, each after a random share of a clean build's time.
    const int kills = 1 + int(rng() % 2);
    for (int k = 0; k < kills; ++k) {
      const pid_t pid = spawn_phasebench(build_args(out));
      ASSERT_GT(pid, 0);
      std::this_thread::sleep_for(std::chrono::duration<double>(moment(rng) * build_s));
      ::kill(pid, SIGKILL);
      killed_mid_build += wait_exit(pid) == 128 + SIGKILL;
    }
    ASSERT_EQ(wait_exit(spawn_phasebench(build_args(out))), 0);
    EXPECT_TRUE(slurp(out / "manifest.json") == want) << "the resumed manifest differs from the uninterrupted build's";
    EXPECT_FALSE(has_temporaries(out));
    const auto v = phasebench::testing::run_phasebench("dataset verify " + out.string());
    EXPECT_EQ(v.code, 0) << v.out;
  }
  std::printf("kill -9 resume: %d runs, %d kills landed mid-build, clean build %.2f s\n", runs, killed_mid_build, build_s);
  EXPECT_GT(killed_mid_build, runs / 2);  // the test exercises interrupted builds, not finished ones
  fs::remove_all(d);
}
