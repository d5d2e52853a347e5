// The leaderboard harness and CI regression checks (benchmark/harness): `bench`, `regress`,
// `instructions`.
#include <spdlog/spdlog.h>

#include <filesystem>
#include <fstream>
#include <iostream>

#include "cli_common.h"
#include "phasebench/benchmark/harness.h"
#include "phasebench/benchmark/regress.h"
#include "phasebench/core/atomic_file.h"
#include "phasebench/core/error.h"
#include "phasebench/core/json_fields.h"

namespace phasebench::cli {
namespace fs = std::filesystem;

namespace {
nlohmann::json read_json(const std::string& f, const std::string& opt) {
  if (!fs::exists(f)) throw UsageError(opt + " " + f + ": no such file");
  return load_json_file(f);
}
}  // namespace

void register_bench(CLI::App& app) {
  {
    struct A {
      std::string suite = "configs/suites/default.json", out = "out/leaderboard";
    };
    auto a = std::make_shared<A>();
    auto* b = app.add_subcommand("bench", "Score every method of a suite on its datasets: leaderboard.json/.md, report.html");
    b->add_option("--suite", a->suite, "Suite (JSON; see configs/suites/)")->capture_default_str();
    b->add_option("--out", a->out, "Output folder")->capture_default_str();
    b->callback([a] {
      set_action([a] {
        const auto suite = bench::load_suite(a->suite);
        check_output_folder("bench", "--out", a->out, {"leaderboard.json", "leaderboard.md", "report.html"}, {a->suite});
        const auto s = bench::run_suite(suite, a->out);
        spdlog::info("{} items scored, {} failed, {} non-finite outputs in {:.1f} s; report: {}", s.items_scored, s.items_failed,
                     s.non_finite_outputs, s.seconds, s.report.string());
        print_json({{"report", s.report.string()}, {"leaderboard", (fs::path(a->out) / "leaderboard.md").string()},
                    {"items_scored", s.items_scored}, {"items_failed", s.items_failed},
                    {"non_finite_outputs", s.non_finite_outputs}, {"seconds", s.seconds}});
        if (s.non_finite_outputs > 0) throw Error(std::to_string(s.non_finite_outputs) + " outputs contain NaN or inf");
      });
    });
  }
  {
    struct A {
      std::string baseline, current, summary, history, trend;
      bench::RegressOptions opt;
    };
    auto a = std::make_shared<A>();
    auto* r = app.add_subcommand("regress", "Compare baseline and current timings (Mann-Whitney U), instruction counts or leaderboards; exit 1 on a regression");
    r->add_option("--baseline", a->baseline, "Baseline JSON (Google Benchmark, instruction counts or leaderboard)")->required();
    r->add_option("--current", a->current, "Current JSON of the same kind")->required();
    r->add_option("--alpha", a->opt.alpha, "Significance level of the U test")->capture_default_str();
    r->add_option("--time-threshold", a->opt.time_threshold, "Relative slow-down that counts")->capture_default_str();
    r->add_option("--instruction-threshold", a->opt.instruction_threshold, "Relative instruction increase that counts")
        ->capture_default_str();
    r->add_option("--psnr-tolerance-db", a->opt.psnr_tolerance_db)->capture_default_str();
    r->add_option("--ssim-tolerance", a->opt.ssim_tolerance)->capture_default_str();
    r->add_option("--mad-tolerance", a->opt.mad_tolerance_psi)->capture_default_str();
    r->add_option("--summary", a->summary, "Write the Markdown summary here (also printed)");
    r->add_option("--history", a->history, "Append the comparison to this JSON-lines history");
    r->add_option("--trend", a->trend, "Plot the history to this SVG (with --history)");
    r->callback([a] {
      set_action([a] {
        const auto rep = bench::regress(read_json(a->baseline, "--baseline"), read_json(a->current, "--current"), a->opt);
        const std::string md = rep.markdown();
        std::cout << md;
        if (!a->summary.empty()) write_text_atomic(a->summary, md);
        if (!a->history.empty()) {
          bench::append_history(a->history, rep, bench::provenance());
          if (!a->trend.empty()) bench::plot_history(a->history, a->trend);
        }
        if (rep.regressed()) throw Error("regression found (see the summary above)");
      });
    });
  }
  {
    struct A {
      std::string name, out;
      std::vector<std::string> command;
    };
    auto a = std::make_shared<A>();
    auto* i = app.add_subcommand("instructions", "Count a command's instructions with valgrind's callgrind into a counts JSON (deterministic CI timing)");
    i->add_option("--name", a->name, "Name of this measurement")->required();
    i->add_option("--out", a->out, "Counts file to create or extend")->required();
    i->add_option("command", a->command, "The command, after --")->required();
    i->callback([a] {
      set_action([a] {
        const double ir = bench::callgrind_instructions(a->command, fs::path(a->out).parent_path() / (".callgrind-" + a->name));
        nlohmann::json j = fs::exists(a->out) ? read_json(a->out, "--out")
                                              : nlohmann::json{{"schema", "phasebench.instructions/1"}, {"counts", nlohmann::json::object()}};
        j["counts"][a->name] = ir;
        write_text_atomic(a->out, j.dump(1) + "\n");
        fs::remove_all(fs::path(a->out).parent_path() / (".callgrind-" + a->name));
        print_json({{"name", a->name}, {"instructions", ir}, {"out", a->out}});
      });
    });
  }
}

}  // namespace phasebench::cli
