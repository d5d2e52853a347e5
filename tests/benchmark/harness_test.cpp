// Statistics, regression checks and the harness end to end (hard suite, external method).
#include <gtest/gtest.h>
#include <sstream>
#include <map>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>

#include "phasebench/benchmark/harness.h"
#include "phasebench/methods/registry.h"
#include "phasebench/benchmark/regress.h"
#include "phasebench/benchmark/stats.h"
#include "phasebench/core/atomic_file.h"
#include "phasebench/core/folder_lock.h"
#include "phasebench/core/error.h"
#include "phasebench/core/image_io.h"

namespace phasebench::bench {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

TEST(Stats, MedianMeanAndBootstrapInterval) {
  EXPECT_DOUBLE_EQ(median({3, 1, 2}), 2);
  EXPECT_DOUBLE_EQ(median({4, 1, 2, 3}), 2.5);
  EXPECT_DOUBLE_EQ(mean({1, 2, 3, 6}), 3);
  std::vector<double> v;
  std::mt19937 g(1);
  std::normal_distribution<double> nd(10, 2);
  for (int i = 0; i < 200; ++i) v.push_back(nd(g));
  const Interval ci = bootstrap_mean_ci(v, 0.95, 2000, 3);
  EXPECT_LT(ci.lo, mean(v));
  EXPECT_GT(ci.hi, mean(v));
  // Width ~ 2 * 1.96 * sigma / sqrt(n) = 0.55
  EXPECT_NEAR(ci.hi - ci.lo, 2 * 1.96 * 2 / std::sqrt(200.0), 0.12);
  EXPECT_EQ(bootstrap_mean_ci(v, 0.95, 500, 3).lo, bootstrap_mean_ci(v, 0.95, 500, 3).lo);  // seeded
}

TEST(Stats, MannWhitneyUAgainstPairCountingAndTheNormalApproximation) {
  const std::vector<double> a{1.1, 2.5, 3.0, 4.2, 5.9, 7.7}, b{2.0, 6.1, 8.0, 9.5, 10.2, 11.0, 12.3};
  double u = 0;  // U = #pairs a > b + half the ties, counted directly
  for (double x : a)
    for (double y : b) u += x > y ? 1 : x == y ? 0.5 : 0;
  const UTest t = mann_whitney_u(a, b);
  ASSERT_TRUE(t.valid);
  EXPECT_DOUBLE_EQ(t.u, u);
  const double n1 = 6, n2 = 7, mu = n1 * n2 / 2, sd = std::sqrt(n1 * n2 * (n1 + n2 + 1) / 12);
  EXPECT_NEAR(t.p_value, std::erfc((std::abs(u - mu) - 0.5) / sd / std::sqrt(2.0)), 1e-12);
  EXPECT_FALSE(mann_whitney_u({1}, {2, 3}).valid);
  EXPECT_DOUBLE_EQ(mann_whitney_u({2, 2, 2}, {2, 2}).p_value, 1.0);  // all ties
}

json gbench(const std::string& name, const std::vector<double>& ms) {
  json j = {{"context", {}}, {"benchmarks", json::array()}};
  for (std::size_t i = 0; i < ms.size(); ++i)
    j["benchmarks"].push_back({{"name", name}, {"run_name", name}, {"run_type", "iteration"}, {"repetitions", ms.size()},
                               {"repetition_index", i}, {"real_time", ms[i]}, {"time_unit", "ms"}});
  j["benchmarks"].push_back({{"name", name + "_mean"}, {"run_name", name}, {"run_type", "aggregate"}, {"real_time", 0.0}});
  return j;
}

std::vector<double> noisy(double centre, int n, unsigned seed) {
  std::mt19937 g(seed);
  std::normal_distribution<double> nd(centre, 0.03 * centre);
  std::vector<double> v;
  for (int i = 0; i < n; ++i) v.push_back(nd(g));
  return v;
}

TEST(Regress, FlagsADeliberatelySlowedMethodAndNotAnUnchangedOneByTime) {
  const json base = gbench("BM_Restore", noisy(100, 10, 1));
  const RegressReport same = regress(base, gbench("BM_Restore", noisy(100, 10, 2)), {});
  ASSERT_EQ(same.rows.size(), 1u);
  EXPECT_FALSE(same.regressed()) << same.markdown();
  const RegressReport slow = regress(base, gbench("BM_Restore", noisy(130, 10, 3)), {});
  EXPECT_TRUE(slow.regressed()) << slow.markdown();
  EXPECT_LT(slow.rows[0].p_value, 0.01);
  EXPECT_NEAR(slow.rows[0].change, 0.3, 0.05);
  const RegressReport fast = regress(base, gbench("BM_Restore", noisy(70, 10, 4)), {});
  EXPECT_FALSE(fast.regressed());
  EXPECT_TRUE(fast.rows[0].improvement);
}

TEST(Regress, FlagsInstructionIncreasesDeterministically) {
  auto counts = [](double ir) { return json{{"schema", "phasebench.instructions/1"}, {"counts", {{"restore", ir}}}}; };
  EXPECT_FALSE(regress(counts(1e9), counts(1.001e9), {}).regressed());
  EXPECT_TRUE(regress(counts(1e9), counts(1.2e9), {}).regressed());
  EXPECT_THROW(regress(counts(1e9), gbench("x", {1, 2}), {}), UsageError);
}

// The deterministic mode for real: callgrind instruction counts of a kernel, unchanged and
// deliberately slowed (run twice), through `phasebench instructions` and `phasebench regress`.
TEST(Regress, CallgrindCountsFlagASlowedKernelAndNotAnUnchangedOne) {
  if (std::system("valgrind --version > /dev/null 2>&1") != 0) GTEST_SKIP() << "valgrind not installed";
  const fs::path dir = fs::temp_directory_path() / "phasebench_instr_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string pb = PHASEBENCH_BINARY, k = PHASEBENCH_INSTR_KERNELS;
  auto measure = [&](const std::string& file, const std::string& extra) {
    const std::string cmd = "OPENBLAS_CORETYPE=Prescott " + pb + " --log-level warn instructions --name omp --out " +
                            (dir / file).string() + " -- " + k + " omp " + extra + " > /dev/null";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  };
  measure("base.json", "");
  measure("same.json", "");
  measure("slow.json", "--slow");
  auto load = [&](const std::string& f) { return json::parse(read_text_file(dir / f)); };
  const RegressReport same = regress(load("base.json"), load("same.json"), {});
  EXPECT_FALSE(same.regressed()) << same.markdown();
  EXPECT_LT(std::abs(same.rows.at(0).change), 1e-3);  // callgrind counts repeat to ~1e-5
  const RegressReport slow = regress(load("base.json"), load("slow.json"), {});
  EXPECT_TRUE(slow.regressed()) << slow.markdown();
  EXPECT_GT(slow.rows.at(0).change, 0.5);
  // The CLI's exit code is what CI sees.
  const std::string cli = pb + " --log-level off regress --baseline " + (dir / "base.json").string() + " --current ";
  EXPECT_EQ(std::system((cli + (dir / "same.json").string() + " > /dev/null").c_str()), 0);
  EXPECT_NE(std::system((cli + (dir / "slow.json").string() + " > /dev/null").c_str()), 0);
  fs::remove_all(dir);
}

TEST(Regress, FlagsAccuracyLossBeyondTolerance) {
  auto lb = [](double psnr, double mad) {
    return json{{"schema", kLeaderboardSchema},
                {"entries",
                 {{{"dataset", "d"}, {"method", "omp"}, {"metrics", {{"psnr_db", {{"mean", psnr}}}}}, {"failed_items", 0}},
                  {{"dataset", "d"}, {"method", "sparse"}, {"metrics", {{"mad_psi", {{"mean", mad}}}}}, {"failed_items", 0}}}}};
  };
  EXPECT_FALSE(regress(lb(24.0, 1.0), lb(23.95, 1.01), {}).regressed());
  EXPECT_TRUE(regress(lb(24.0, 1.0), lb(23.5, 1.0), {}).regressed());
  EXPECT_TRUE(regress(lb(24.0, 1.0), lb(24.0, 1.2), {}).regressed());
}

TEST(Regress, HistoryAppendsOneLinePerRun) {
  const fs::path h = fs::temp_directory_path() / "phasebench_regress_history.jsonl";
  fs::remove(h);
  const auto r = regress(gbench("a", {1, 2, 3}), gbench("a", {1, 2, 3}), {});
  append_history(h, r, {{"commit", "abc"}, {"date_utc", "2026-12-14"}});
  append_history(h, r, {{"commit", "def"}, {"date_utc", "2026-12-15"}});
  std::ifstream f(h);
  std::string line;
  int n = 0;
  while (std::getline(f, line)) {
    EXPECT_EQ(json::parse(line)["report"]["rows"].size(), 1u);
    ++n;
  }
  EXPECT_EQ(n, 2);
  // A damaged history is refused with its file and line named, not a raw parser message.
  const fs::path svg = fs::temp_directory_path() / "phasebench_regress_history.svg";
  for (const char* bad : {"{\"report\": {\"rows\": [", "{\"report\": 3}"}) {
    std::ofstream(h, std::ios::app) << bad << "\n";
    try {
      plot_history(h, svg);
      ADD_FAILURE() << "plotted a history ending in " << bad;
    } catch (const UsageError& e) {
      EXPECT_NE(std::string(e.what()).find("line 3"), std::string::npos) << e.what();
    }
    fs::remove(h);
    append_history(h, r, {{"commit", "abc"}, {"date_utc", "2026-12-14"}});
    append_history(h, r, {{"commit", "def"}, {"date_utc", "2026-12-15"}});
  }
  fs::remove(h);
  fs::remove(svg);
}

TEST(Harness, SuiteValidationNamesTheField) {
  try {
    parse_suite(json{{"datasets", {{{"dir", "x"}, {"limt", 3}}}}, {"methods", {{{"method", "demosaic"}}}}});
    FAIL();
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("suite.datasets[0].limt"), std::string::npos) << e.what();
  }
  EXPECT_THROW(methods::make_method(json{{"method", "omp"}, {"strid", 2}}), UsageError);
  EXPECT_THROW(methods::make_method(json{{"method", "nope"}}), UsageError);
  // Wrong types, duplicate ids and unknown datasets are named before anything runs.
  auto message = [](const json& suite) {
    try {
      parse_suite(suite);
    } catch (const UsageError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const json ds = {{{"dir", "out/x"}}};
  EXPECT_NE(message({{"datasets", ds}, {"methods", {{{"method", "omp"}, {"stride", "2"}}}}}).find("suite.methods[0].stride: must be an integer"),
            std::string::npos);
  EXPECT_NE(message({{"datasets", {{{"dir", "out/x"}, {"limit", 1.5}}}}, {"methods", {{{"method", "demosaic"}}}}})
                .find("suite.datasets[0].limit: must be an integer"),
            std::string::npos);
  EXPECT_NE(message({{"datasets", ds}, {"methods", {{{"method", "demosaic"}}, {{"method", "demosaic"}}}}}).find("used twice"),
            std::string::npos);
  EXPECT_NE(message({{"datasets", ds}, {"methods", {{{"method", "demosaic"}}}}, {"timing", 3}}).find("suite.timing: must be a JSON object"),
            std::string::npos);
  EXPECT_NE(message({{"datasets", ds}, {"methods", {{{"method", "demosaic"}}}}, {"seed", 1.5}}).find("suite.seed: 1.5 is not a whole number"),
            std::string::npos);
  EXPECT_NE(message({{"datasets", ds},
                     {"methods", {{{"method", "demosaic"}}}},
                     {"references", {{{"dataset", "y"}, {"task", "restore"}, {"method", "m"}, {"source", "s"}}}}})
                .find("suite.references[0].dataset: \"y\" is not one of the suite's datasets"),
            std::string::npos);
  EXPECT_NE(message({{"datasets", ds},
                     {"methods", {{{"method", "demosaic"}}}},
                     {"references", {{{"dataset", "x"}, {"task", "restore"}, {"method", "m"}, {"source", "s"}, {"psnr_db", "25"}}}}})
                .find("suite.references[0].psnr_db: must be a number"),
            std::string::npos);
  // A method's datasets: names of the suite's datasets, checked before anything runs.
  EXPECT_NE(message({{"datasets", ds}, {"methods", {{{"method", "demosaic"}, {"datasets", json::array({"y"})}}}}})
                .find("suite.methods[0].datasets[0]: \"y\" is not one of the suite's datasets"),
            std::string::npos);
  EXPECT_NE(message({{"datasets", ds}, {"methods", {{{"method", "demosaic"}, {"datasets", json::array()}}}}})
                .find("suite.methods[0].datasets: must be a non-empty array"),
            std::string::npos);
  EXPECT_NE(message({{"datasets", ds}, {"methods", {{{"method", "demosaic"}, {"datasets", json::array({3})}}}}})
                .find("suite.methods[0].datasets[0]: must be a dataset name"),
            std::string::npos);
  const Suite ok = parse_suite({{"datasets", {{{"dir", "out/x"}}, {{"dir", "out/z"}}}},
                                {"methods", {{{"method", "demosaic"}, {"datasets", json::array({"z"})}}, {{"method", "omp"}}}}});
  EXPECT_FALSE(ok.methods[0].contains("datasets"));  // a harness field, not the method's option
  EXPECT_FALSE(ok.runs_on(0, "x"));
  EXPECT_TRUE(ok.runs_on(0, "z"));
  EXPECT_TRUE(ok.runs_on(1, "x"));
  EXPECT_TRUE(ok.runs_on(1, "z"));
}

// The hard-case suite through every built-in method, and the external example on three items: no
// NaN, no crash; only the inputs smaller than a patch (hard-tiny-*) may fail, each with a message.
TEST(Harness, HardSuiteAndExternalMethodAreScoredWithoutNan) {
  const fs::path out = fs::temp_directory_path() / "phasebench_harness_hard";
  fs::remove_all(out);
  setenv("PHASEBENCH_BIN", PHASEBENCH_BINARY, 1);
  const fs::path src = PHASEBENCH_SOURCE_DIR;
  json j = json::parse(read_text_file(src / "configs/suites/hard.json"));
  j["datasets"][0]["dir"] = (out / "data").string();
  j["datasets"][0]["spec"] = (src / "configs/datasets/hard.json").string();
  j["samples"] = 1;
  // The learned-mask FCN cannot read thesis-kowa raws: skipped and listed, not scored as garbage.
  j["methods"].push_back({{"method", "fcn"}, {"id", "fcn-learned-mask"}, {"model", "default"}});
  const RunSummary s = run_suite(parse_suite(j), out / "run");
  EXPECT_EQ(s.non_finite_outputs, 0u);
  EXPECT_GE(s.items_scored, 6u * 12u);
  const json lb = json::parse(read_text_file(out / "run" / "leaderboard.json"));
  EXPECT_EQ(lb["schema"], kLeaderboardSchema);
  EXPECT_TRUE(lb["provenance"].contains("commit"));
  EXPECT_TRUE(lb["provenance"]["machine"].contains("cpu"));
  ASSERT_EQ(lb["skipped"].size(), 1u);
  EXPECT_EQ(lb["skipped"][0]["method"], "fcn-learned-mask");
  bool fcn_scored = false;
  for (const auto& e : lb["entries"]) {
    EXPECT_NE(e["method"], "fcn-learned-mask");
    if (e["method"] == "fcn-fixed-mask") fcn_scored = e["failed_items"].get<int>() == 0;
    for (const auto& err : e["errors"]) EXPECT_EQ(err.get<std::string>().rfind("hard-tiny-", 0), 0u) << err;
    EXPECT_LE(e["failed_items"].get<int>(), 3) << e["method"];
    EXPECT_EQ(e["non_finite_outputs"].get<int>(), 0) << e["method"];
  }
  EXPECT_TRUE(fcn_scored);  // every hard case, tiny ones included
  // Depth entries carry a confusion matrix (15 x 15 for thesis-kowa) and its picture is in the report.
  int with_confusion = 0;
  for (const auto& e : lb["entries"]) {
    if (e["task"] != "depth") continue;
    ASSERT_TRUE(e.contains("confusion")) << e["method"];
    const auto& rows = e["confusion"]["rows_true_columns_estimated"];
    EXPECT_EQ(rows.size(), 15u);
    EXPECT_EQ(e["confusion"]["psi_first_class"], -4);
    std::uint64_t total = 0;
    for (const auto& r : rows)
      for (const auto& v : r) total += v.get<std::uint64_t>();
    EXPECT_GT(total, 0u);
    EXPECT_TRUE(fs::exists(out / "run" / "confusion" / (e["dataset"].get<std::string>() + "_" + e["method"].get<std::string>() + ".png")));
    ++with_confusion;
  }
  EXPECT_GE(with_confusion, 3);
  EXPECT_NE(read_text_file(out / "run" / "report.html").find("src=\"confusion/"), std::string::npos);
  for (const char* f : {"leaderboard.md", "report.html", "results.jsonl"}) EXPECT_TRUE(fs::exists(out / "run" / f)) << f;

  json ext = {{"name", "external"},
              {"datasets", {{{"dir", (out / "data").string()}, {"limit", 3}}}},
              {"methods", {{{"method", "external"}, {"descriptor", (src / "examples/external/omp-stride4.json").string()}},
                           {{"method", "demosaic"}}}},
              {"timing", {{"warmup", 0}, {"repetitions", 1}}}};
  const RunSummary se = run_suite(parse_suite(ext), out / "ext");
  EXPECT_EQ(se.items_failed, 0u);
  const json le = json::parse(read_text_file(out / "ext" / "leaderboard.json"));
  bool scored = false;
  for (const auto& e : le["entries"])
    if (e["method"] == "external-omp-stride4") scored = e["metrics"]["psnr_db"].value("n", 0) == 3;
  EXPECT_TRUE(scored) << le.dump(1);
  fs::remove_all(out);
}

// item -> method -> PSNR dB, from a run's results.jsonl.
std::map<std::string, std::map<std::string, double>> psnr_by_item(const fs::path& results) {
  std::map<std::string, std::map<std::string, double>> psnr;
  std::istringstream rows(read_text_file(results));
  for (std::string line; std::getline(rows, line);) {
    const json r = json::parse(line);
    if (r.contains("psnr_db") && r["psnr_db"].is_number()) psnr[r["item"]][r["method"]] = r["psnr_db"];
  }
  return psnr;
}

// A bench into a folder another bench is writing stops before it builds, scores or writes anything.
TEST(Harness, AFolderAnotherBenchIsWritingIsRefusedBeforeAnythingIsWritten) {
  const fs::path out = fs::temp_directory_path() / "phasebench_harness_locked";
  fs::remove_all(out);
  fs::create_directories(out / "run");
  write_text_atomic(out / "run" / "leaderboard.json", "{}\n");  // the other bench's results so far
  const json suite = {{"name", "locked"},
                      {"datasets", {{{"dir", (out / "data").string()}, {"spec", (fs::path(PHASEBENCH_SOURCE_DIR) / "configs/datasets/hard.json").string()}}}},
                      {"methods", {{{"method", "demosaic"}}}}};
  const FolderLock other(out / "run", "bench --out");
  EXPECT_THROW(run_suite(parse_suite(suite), out / "run"), UsageError);
  EXPECT_EQ(read_text_file(out / "run" / "leaderboard.json"), "{}\n");
  EXPECT_FALSE(fs::exists(out / "data")) << "the datasets were built before the folder was found busy";
  fs::remove_all(out);
}

// The diffraction ceiling is an oracle: the harness hands it the truth and it must score above
// every method of the camera's raw (here the raw input and Wiener told Psi) on every image.
TEST(Harness, DiffractionCeilingIsAboveTheMethodsOnEveryItem) {
  const fs::path out = fs::temp_directory_path() / "phasebench_harness_ceiling";
  fs::remove_all(out);
  fs::create_directories(out);
  const fs::path src = PHASEBENCH_SOURCE_DIR;
  write_text_atomic(out / "spec.json", json({{"kind", "uniform"}, {"sources", {"shared:natural"}}, {"psi", {0, 8}}, {"seed", 2}}).dump());
  json suite = {{"name", "ceiling"},
                {"datasets", {{{"dir", (out / "data").string()}, {"spec", (out / "spec.json").string()}, {"limit", 4}}}},
                {"methods", {{{"method", "demosaic"}}, {{"method", "wiener-psi"}}, {{"method", "diffraction-ceiling"}},
                             // runs on no dataset of this run: never scored, not listed as skipped
                             {{"method", "omp"}}}},
                {"timing", {{"warmup", 0}, {"repetitions", 1}}}};
  suite["datasets"].push_back({{"dir", (out / "elsewhere").string()}, {"spec", (out / "spec.json").string()}, {"limit", 1}});
  suite["methods"][3]["datasets"] = json::array({"elsewhere"});
  Suite parsed = parse_suite(suite);
  parsed.datasets.pop_back();  // the filter names a dataset the run no longer has: omp runs nowhere
  const RunSummary s = run_suite(parsed, out / "run");
  EXPECT_EQ(s.items_failed, 0u);
  const json lb = json::parse(read_text_file(out / "run" / "leaderboard.json"));
  for (const auto& e : lb["entries"]) EXPECT_NE(e["method"], "omp") << "a method ran on a dataset the suite did not give it";
  EXPECT_TRUE(lb["skipped"].empty());
  const auto psnr = psnr_by_item(out / "run" / "results.jsonl");
  ASSERT_EQ(psnr.size(), 4u);
  for (const auto& [item, m] : psnr) {
    ASSERT_EQ(m.size(), 3u) << item;
    EXPECT_GT(m.at("diffraction-ceiling"), m.at("demosaic") + 1.0) << item;
    EXPECT_GT(m.at("diffraction-ceiling"), m.at("wiener-psi")) << item;
  }
  fs::remove_all(out);
}

// Told the Psi map, a deconvolution must never lose to the raw input on a depth-varying scene (here
// natural-image planes at Psi -3 ... 9 over a background): a wrong Psi is the only way it could.
TEST(Harness, PsiMapDeconvolutionNeverLosesToTheRawOnPlanes) {
  const fs::path out = fs::temp_directory_path() / "phasebench_harness_psi_map";
  fs::remove_all(out);
  fs::create_directories(out);
  write_text_atomic(out / "spec.json", json({{"kind", "planes"}, {"sources", {"shared:natural"}}, {"scenes", 4}, {"width", 320},
                                             {"height", 224}, {"background_psi", -3}, {"object_psi", {0, 5, 9}}, {"seed", 4}})
                                           .dump());
  json suite = {{"name", "psi-map"},
                {"datasets", {{{"dir", (out / "data").string()}, {"spec", (out / "spec.json").string()}}}},
                {"methods", {{{"method", "demosaic"}}, {{"method", "wiener-psi-map"}}, {{"method", "hyper-laplacian-psi-map"}}}},
                {"timing", {{"warmup", 0}, {"repetitions", 1}}}};
  const RunSummary s = run_suite(parse_suite(suite), out / "run");
  EXPECT_EQ(s.items_failed, 0u);
  const auto psnr = psnr_by_item(out / "run" / "results.jsonl");
  ASSERT_EQ(psnr.size(), 4u);
  for (const auto& [item, m] : psnr) {
    ASSERT_EQ(m.size(), 3u) << item;
    EXPECT_GT(m.at("wiener-psi-map"), m.at("demosaic") + 0.2) << item;
    EXPECT_GT(m.at("hyper-laplacian-psi-map"), m.at("demosaic") + 0.2) << item;
  }
  fs::remove_all(out);
}

// report.html in headless Chromium: it loads, every picture decodes (the page's own check, read
// back from the DOM), nothing is logged as an error, and the screenshot shows drawn plots.
TEST(Report, RendersInHeadlessChromium) {
  const char* browser = nullptr;
  for (const char* b : {"chromium", "chromium-browser"})
    if (std::system((std::string("command -v ") + b + " > /dev/null 2>&1").c_str()) == 0) browser = b;
  if (!browser) GTEST_SKIP() << "chromium not installed (scripts/install-deps.sh installs it)";
  const fs::path out = fs::temp_directory_path() / "phasebench_report_test";
  fs::remove_all(out);
  const fs::path src = PHASEBENCH_SOURCE_DIR;
  json suite = {{"name", "report-test"},
                {"datasets", {{{"dir", (out / "data").string()}, {"spec", (src / "configs/datasets/hard.json").string()},
                               {"limit", 4}}}},
                {"methods", {{{"method", "demosaic"}}, {{"method", "wiener-psi"}}, {{"method", "constant-psi"}},
                             {{"method", "constant-psi"}, {"id", "constant-psi-8"}, {"psi", 8.0}}}},
                {"timing", {{"warmup", 0}, {"repetitions", 2}}}};
  run_suite(parse_suite(suite), out / "run");
  const fs::path html = out / "run" / "report.html", shot = out / "shot.png", dom = out / "dom.html", log = out / "log.txt";
  const std::string flags = std::string(browser) + " --headless --no-sandbox --disable-gpu --disable-dev-shm-usage --hide-scrollbars "
                            "--enable-logging=stderr --v=0 --virtual-time-budget=5000 ";
  ASSERT_EQ(std::system((flags + "--dump-dom 'file://" + html.string() + "' > " + dom.string() + " 2> " + log.string()).c_str()), 0);
  const std::string d = read_text_file(dom), l = read_text_file(log);
  EXPECT_NE(d.find("data-pictures=\""), std::string::npos) << "the page's load handler did not run";
  EXPECT_NE(d.find(" 0 broken\""), std::string::npos) << d.substr(d.find("data-pictures"), 60);
  EXPECT_EQ(l.find("CONSOLE"), std::string::npos) << l;  // console messages (errors included) are logged so
  ASSERT_EQ(std::system((flags + "--window-size=1200,2400 --screenshot=" + shot.string() + " 'file://" + html.string() +
                         "' > /dev/null 2>&1").c_str()), 0);
  const Image img = read_image(shot);
  // Plots are drawn: a good share of the page is neither white nor near-white (tables, axes, curves).
  std::size_t ink = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) ink += img.at(x, y, 0) < 0.8f || img.at(x, y, 1) < 0.8f || img.at(x, y, 2) < 0.8f;
  EXPECT_GT(double(ink) / double(img.width * img.height), 0.01);
  fs::remove_all(out);
}

}  // namespace
}  // namespace phasebench::bench
