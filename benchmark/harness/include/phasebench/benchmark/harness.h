#pragma once
// The leaderboard harness, end to end: the runner (runner.h: timing and scoring of every method on
// every dataset of a suite), the leaderboard (leaderboard.h: aggregates, ranks, Pareto front) and
// the reporters (report.h). Writes into `out`: results.jsonl (per item), leaderboard.json
// (versioned), leaderboard.md, report.html, plots, confusion/ and samples/ pictures.
#include <filesystem>

#include "phasebench/benchmark/leaderboard.h"
#include "phasebench/benchmark/runner.h"
#include "phasebench/benchmark/suite.h"

namespace phasebench::bench {

struct RunSummary {
  std::size_t items_scored = 0, items_failed = 0, non_finite_outputs = 0;
  double seconds = 0;
  std::filesystem::path report;
};

RunSummary run_suite(const Suite& suite, const std::filesystem::path& out);

}  // namespace phasebench::bench
