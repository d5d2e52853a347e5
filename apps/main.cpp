// phasebench: synthetic data and benchmarks for phase-coded-aperture cameras.
// This file parses arguments and maps errors to exit codes; every command lives in cmd_*.cpp and
// calls the libraries. Exit codes: 0 success, 2 bad usage or bad input, 1 failure.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <iostream>
#include <thread>

#include "cli_common.h"
#include "phasebench/core/error.h"
#include "phasebench/core/memory.h"
#include "phasebench/core/parallel.h"
#include "phasebench/core/progress.h"

int main(int argc, char** argv) {
  using namespace phasebench;
  keep_freed_memory_for_reuse();  // large blocks reused, not page-faulted in afresh (core/memory.h)
  CLI::App app{"phasebench: synthetic RGBD data, coded-aperture simulation and benchmarks for phase-coded cameras",
               "phasebench"};
  app.set_version_flag("--version", std::string("phasebench ") + PHASEBENCH_VERSION);
  app.require_subcommand(1);
  app.fallthrough();
  // Unknown keys in a --config file are errors, as on the command line (subcommands inherit this).
  app.allow_config_extras(CLI::config_extras_mode::error);
  auto& g = cli::globals();
  std::string seed_text = std::to_string(g.seed);
  auto* seed_opt = app.add_option("--seed", seed_text, "Seed of every random draw, 0 ... 18446744073709551615 (same seed, same bytes)")
                       ->capture_default_str();
  const int max_threads = 4 * int(std::max(1u, std::thread::hardware_concurrency()));
  app.add_option("--threads", g.threads, "Worker threads, 0 (all cores) ... " + std::to_string(max_threads))
      ->capture_default_str()
      ->check(CLI::Range(0, max_threads));
  app.add_option("--log-level", g.log_level, "trace, debug, info, warn, error or off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}))
      ->capture_default_str();
  app.config_formatter(std::make_shared<cli::JsonConfig>());
  app.set_config("--config", "", "JSON file of option values, nested by subcommand");

  cli::register_metrics(app);
  cli::register_optics(app);
  cli::register_reproduce(app);
  cli::register_simulate(app);
  cli::register_dataset(app);
  cli::register_sparse(app);
  cli::register_methods(app);
  cli::register_bench(app);
  cli::register_render(app);
  cli::register_train(app);
  cli::register_applications(app);

  try {
    app.parse(argc, argv);
    g.seed = cli::parse_seed(seed_text, "--seed");
    g.seed_given = seed_opt->count() > 0;
  } catch (const UsageError& e) {  // a --config file that is not JSON, a bad seed
    std::string msg = e.what();
    if (msg.rfind("--config:", 0) == 0) {  // the parser sees only the stream: name the file
      const auto* c = app.get_config_ptr();
      if (c && c->count()) msg = "--config " + c->as<std::string>() + msg.substr(8);
    }
    std::cerr << "phasebench: error: " << msg << std::endl;
    return 2;
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "phasebench: " << e.what() << " (see phasebench --help)" << std::endl;
    return 2;
  }

  spdlog::set_default_logger(spdlog::stderr_color_mt("phasebench"));  // stdout is for results
  spdlog::set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");
  spdlog::set_level(spdlog::level::from_str(g.log_level));
  Progress::set_enabled(g.log_level != "off" && g.log_level != "error");
  set_thread_count(g.threads);

  try {
    if (cli::action()) cli::action()();
  } catch (const UsageError& e) {
    std::cerr << "phasebench: error: " << e.what() << std::endl;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "phasebench: failed: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}
