#pragma once
// The leaderboard: per (dataset, method) the aggregated metrics (n, mean, median, 95 % bootstrap
// interval of the per-item values, seeded), errors by true Psi, the confusion matrix, time per
// megapixel, and per (dataset, task) the rank by error, the rank by speed and the Pareto front
// (no other method both at least as accurate and as fast, one of them strictly).
#include <nlohmann/json.hpp>

#include "phasebench/benchmark/runner.h"
#include "phasebench/benchmark/suite.h"

namespace phasebench::bench {

constexpr const char* kLeaderboardSchema = "phasebench.leaderboard/1";

// The primary metric of a task and whether larger is better: restore psnr_db (higher), depth mad_psi (lower).
const char* primary_metric(methods::Task task);

nlohmann::json make_leaderboard(const Suite& suite, const RunResult& run, const nlohmann::json& provenance);

}  // namespace phasebench::bench
