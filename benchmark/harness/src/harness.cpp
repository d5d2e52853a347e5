#include "phasebench/benchmark/harness.h"

#include <chrono>

#include "phasebench/benchmark/report.h"
#include "phasebench/core/atomic_file.h"
#include "phasebench/core/folder_lock.h"
#include "phasebench/core/error.h"

namespace phasebench::bench {
namespace fs = std::filesystem;

RunSummary run_suite(const Suite& suite, const fs::path& out) {
  const auto t0 = std::chrono::steady_clock::now();
  // An output folder that cannot be written fails now, not after the scoring.
  fs::create_directories(out);
  // Two benches writing one folder would overwrite each other's results and report.
  const FolderLock lock(out, "bench --out");
  write_text_atomic(out / ".writable", "");
  fs::remove(out / ".writable");
  const nlohmann::json prov = provenance();
  const RunResult run = run_methods(suite, out);
  const nlohmann::json lb = make_leaderboard(suite, run, prov);
  write_text_atomic(out / "leaderboard.json", lb.dump(1) + "\n");
  write_text_atomic(out / "leaderboard.md", leaderboard_markdown(lb));
  fs::remove_all(out / "samples");
  write_html(lb, write_plots(lb, out), write_confusion_pictures(lb, out), write_sample_pictures(run, out), out);
  RunSummary s;
  s.items_scored = run.items_scored;
  s.items_failed = run.items_failed;
  s.non_finite_outputs = run.non_finite_outputs;
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  s.report = out / "report.html";
  return s;
}

}  // namespace phasebench::bench
