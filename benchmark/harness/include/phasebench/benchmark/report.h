#pragma once
// Reporters: each reads the leaderboard JSON (and, for pictures, the run's sample outputs) and
// writes one format. Markdown (leaderboard.md: the tables), plots (error against time with the
// Pareto front, error against the true Psi; gnuplot SVG), pictures (confusion matrices, sample
// montages; PNG) and HTML (report.html: per dataset the error-against-time plot and the leading
// methods with their intervals first, then the full tables, plots and pictures).
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "phasebench/benchmark/runner.h"

namespace phasebench::bench {

std::string leaderboard_markdown(const nlohmann::json& lb);

// File names (relative to `out`) per "DATASET_restore" / "DATASET_depth".
struct Figures {
  std::map<std::string, std::string> error_vs_time, error_vs_psi;
};
Figures write_plots(const nlohmann::json& lb, const std::filesystem::path& out);  // none without gnuplot
std::vector<std::string> write_confusion_pictures(const nlohmann::json& lb, const std::filesystem::path& out);
std::vector<std::string> write_sample_pictures(const RunResult& run, const std::filesystem::path& out);

void write_html(const nlohmann::json& lb, const Figures& figures, const std::vector<std::string>& confusion,
                const std::vector<std::string>& samples, const std::filesystem::path& out);

}  // namespace phasebench::bench
