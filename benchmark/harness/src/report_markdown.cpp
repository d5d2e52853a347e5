// leaderboard.md: one table per (dataset, task), ranked by error, the suite's references below.
#include <cmath>
#include <sstream>

#include "phasebench/benchmark/report.h"
#include "report_common.h"

namespace phasebench::bench {
using nlohmann::json;

std::string leaderboard_markdown(const json& lb) {
  const json& prov = lb["provenance"];
  const json& suite = lb["suite"];
  std::ostringstream md;
  md << "# Leaderboard: " << suite.value("name", std::string("suite")) << "\n\n";
  md << "Commit `" << prov["commit"].get<std::string>() << "`" << (prov["dirty"].get<bool>() ? " (dirty tree)" : "") << ", "
     << prov["machine"]["cpu"].get<std::string>() << ", " << prov["machine"]["cores"] << " cores, " << prov["threads"] << " threads, "
     << prov["date_utc"].get<std::string>() << ". Time: median of " << lb["timing"]["repetitions"] << " repetitions after "
     << lb["timing"]["warmup"] << " warm-up run(s), per megapixel. Errors: mean [95 % bootstrap CI].\n\n";
  for (const Group& g : groups(lb)) {
    const bool restore = g.task == "restore";
    md << "## " << g.dataset << " — " << (restore ? "restoration" : "depth") << "\n\n";
    if (restore)
      md << "| rank | method | told Ψ | PSNR dB | SSIM | PSNR textured / textureless | s / MP | rank speed | Pareto | failed |\n"
            "|---|---|---|---|---|---|---|---|---|---|\n";
    else
      md << "| rank | method | told Ψ | MAD Ψ | MAPE % | AbsRel | δ1 | top-1 | ±1 | s / MP | rank speed | Pareto | failed |\n"
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const json* e : g.entries) {
      const json& j = *e;
      md << "| " << j["rank_error"] << " | " << j["method"].get<std::string>() << " | "
         << (j["description"].value("told_psi", false) ? "yes" : "") << " | ";
      if (restore)
        md << with_ci(j, "psnr_db", 2) << " | " << mean_of(j, "ssim", 3) << " | " << mean_of(j, "psnr_textured_db", 2) << " / "
           << mean_of(j, "psnr_textureless_db", 2);
      else
        md << with_ci(j, "mad_psi", 2) << " | " << mean_of(j, "mape_percent", 1) << " | " << mean_of(j, "abs_rel", 3) << " | "
           << mean_of(j, "delta1", 3) << " | " << mean_of(j, "top1", 3) << " | " << mean_of(j, "within1", 3);
      md << " | " << fmt(j["seconds_per_megapixel"].value("mean", NAN), 3) << " | " << j["rank_speed"] << " | "
         << (j["pareto"].get<bool>() ? "★" : "") << " | " << j["failed_items"] << " |\n";
    }
    for (const json* r : references(lb, g)) {
      md << "| ref. | " << (*r)["method"].get<std::string>() << " (" << (*r)["source"].get<std::string>() << ") | | ";
      auto v = [&](const char* k, int prec) { return r->contains(k) ? fmt((*r)[k].get<double>(), prec) : std::string("–"); };
      if (restore)
        md << v("psnr_db", 2) << " | " << v("ssim", 3) << " | | "
           << (r->contains("seconds_per_image") ? v("seconds_per_image", 2) + " s/image" : std::string()) << " | | | |\n";
      else
        md << v("mad_psi", 2) << " | | | | " << v("top1", 3) << " | " << v("within1", 3) << " | | | | |\n";
    }
    md << "\n";
  }
  if (!lb["skipped"].empty()) {
    md << "Not scored (the method cannot read that camera's images):\n\n";
    for (const auto& k : lb["skipped"])
      md << "- " << k["method"].get<std::string>() << " on " << k["dataset"].get<std::string>() << ": " << k["reason"].get<std::string>()
         << "\n";
    md << "\n";
  }
  return md.str();
}

}  // namespace phasebench::bench
