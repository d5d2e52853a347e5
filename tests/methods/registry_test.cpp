// The method registry: a family registered the way README "Adding a method" shows, made from JSON
// specs and from CLI-style options; defaults, wrong types, options that do not apply, presets and
// methods from a plugin that is not there.
#include <gtest/gtest.h>

#include "phasebench/core/error.h"
#include "phasebench/methods/registry.h"
#include "phasebench/simulate/camera.h"
#include "phasebench/simulate/optics.h"
#include "phasebench/simulate/sensor.h"

namespace phasebench::methods {
namespace {
using nlohmann::json;

// The README's worked example: a restore method with one option whose default lives in its struct.
struct GainOptions {
  double gain = 1.5;
};
class Gain : public MethodBase {
 public:
  Gain(std::string id, GainOptions o) : MethodBase(std::move(id), Task::Restore, false, {{"gain", o.gain}}), o_(o) {}
  void prepare(const simulate::CameraConfig& c, const simulate::Optics&) override { cfa_ = c.sensor.cfa; }
  MethodOutput run(const MethodInput& in) override {
    MethodOutput out;
    out.rgb = simulate::demosaic(in.raw, cfa_);
    for (float& v : out.rgb.data) v *= float(o_.gain);
    return out;
  }

 private:
  GainOptions o_;
  simulate::Cfa cfa_ = simulate::Cfa::RGGB;
};
void register_gain_methods(Registry& r) {
  r.add("gain", Task::Restore, "demosaic, then a gain", [](const std::string& id, JsonFields& o) {
    GainOptions g;
    g.gain = o.number("gain", 0, 100, g.gain);
    return std::make_unique<Gain>(id, g);
  });
  r.add_preset("gain-2", "gain", {{"gain", 2.0}}, "gain 2");
}

std::string error_of(const Registry& r, const json& spec, OptionStyle style = OptionStyle::Json) {
  try {
    r.make(spec, style == OptionStyle::Json ? "methods[0]" : "restore", style);
  } catch (const UsageError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Registry, MakesRegisteredMethodsWithDefaultsPresetsAndStrictOptions) {
  Registry r;
  register_gain_methods(r);
  auto m = r.make({{"method", "gain"}}, "methods[0]");
  EXPECT_EQ(m->id(), "gain");
  EXPECT_EQ(m->describe()["gain"], 1.5);  // the struct's default
  EXPECT_EQ(r.make({{"method", "gain"}, {"id", "g3"}, {"gain", 3}}, "m")->describe()["gain"], 3.0);
  EXPECT_EQ(r.make({{"method", "gain-2"}}, "m")->describe()["gain"], 2.0);
  EXPECT_NE(error_of(r, {{"method", "gain"}, {"gain", "2"}}).find("methods[0].gain: must be a number"), std::string::npos);
  EXPECT_NE(error_of(r, {{"method", "gain"}, {"gian", 2}}).find("methods[0].gian: not an option of method gain (its options: gain)"),
            std::string::npos);
  EXPECT_NE(error_of(r, {{"method", "gain-2"}, {"gain", 3}}).find("method gain-2 fixes it to 2.0"), std::string::npos);
  // The CLI names options as its flags.
  EXPECT_NE(error_of(r, {{"method", "gain"}, {"max_atoms", 3}}, OptionStyle::CliFlags)
                .find("restore --max-atoms: not an option of method gain (its options: --gain)"),
            std::string::npos);
  EXPECT_NE(error_of(r, {{"method", "nope"}}).find("unknown method \"nope\" (known: gain, gain-2)"), std::string::npos);
  EXPECT_NE(error_of(r, {{"id", "x"}}).find("methods[0].method: required"), std::string::npos);
  EXPECT_EQ(r.names(Task::Depth).size(), 0u);
  EXPECT_EQ(r.names(Task::Restore), (std::vector<std::string>{"gain", "gain-2"}));
}

TEST(Registry, PluginMethodsAreListedWithoutLoadingAndAMissingPluginIsNamed) {
  Registry r;
  r.add_plugin_method("far", Task::Depth, "from a plugin", "phasebench_no_such_plugin");
  EXPECT_EQ(r.names(Task::Depth), (std::vector<std::string>{"far"}));
  try {
    r.make({{"method", "far"}}, "m");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("libphasebench_no_such_plugin.so not found (looked in"), std::string::npos) << e.what();
  }
}

// Every built-in method is made with its defaults, and the families' tasks are as documented.
TEST(Registry, EveryBuiltInMethodIsMadeWithItsDefaults) {
  for (const auto* info : registry().list()) {
    if (info->name == "external") continue;  // needs a command or descriptor
    auto m = make_method({{"method", info->name}});
    ASSERT_TRUE(m) << info->name;
    if (info->task) EXPECT_EQ(m->task(), *info->task) << info->name;
    EXPECT_FALSE(info->summary.empty()) << info->name;
  }
  EXPECT_TRUE(make_method({{"method", "omp-psi"}})->told_psi());
  EXPECT_TRUE(make_method({{"method", "wiener-psi"}})->told_psi());
  EXPECT_FALSE(make_method({{"method", "omp"}})->told_psi());
  EXPECT_TRUE(make_method({{"method", "wiener-psi-map"}})->told_psi());
  EXPECT_TRUE(make_method({{"method", "hyper-laplacian-psi-map"}})->told_psi());
  EXPECT_FALSE(make_method({{"method", "blind-deconvolution"}})->told_psi());
  // Options are checked where the method is made, naming the field.
  auto refused = [](const nlohmann::json& spec, const std::string& word) {
    try {
      make_method(spec);
      ADD_FAILURE() << spec.dump() << " was accepted";
    } catch (const UsageError& e) {
      EXPECT_NE(std::string(e.what()).find(word), std::string::npos) << e.what();
    }
  };
  refused({{"method", "blind-deconvolution"}, {"kernel_px", 20}}, "kernel_px");
  refused({{"method", "hyper-laplacian-psi-map"}, {"alpha", 2}}, "alpha");
  refused({{"method", "wiener-psi-map"}, {"max_layers", -1}}, "max_layers");
  refused({{"method", "hyper-laplacian-psi-map"}, {"lambda", "big"}}, "lambda");
  refused({{"method", "demosaic"}, {"algorithm", "nearest"}}, "algorithm");
  // The patch DC: predicted or the raw's for omp / omp-psi, the truth's for the oracle only.
  refused({{"method", "omp"}, {"dc", "truth"}}, "dc");
  refused({{"method", "omp-oracle"}, {"dc", "raw"}}, "dc");
  refused({{"method", "omp"}, {"dc", "predicted"}, {"decoder", "learned"}}, "dc");
  EXPECT_THROW(make_method({{"method", "sparse-depth"}, {"dc", "predicted"}}), UsageError);
  EXPECT_TRUE(make_method({{"method", "omp-oracle"}})->oracle());
  EXPECT_FALSE(make_method({{"method", "omp"}, {"dc", "predicted"}})->oracle());
  EXPECT_EQ(make_method({{"method", "omp-psi"}, {"dc", "predicted"}})->describe().value("dc", ""), "predicted");
  EXPECT_FALSE(make_method({{"method", "omp"}})->describe().contains("dc"));  // the default's record as it was
}

// demosaic's "algorithm" picks the interpolation: the method's output is the sensor library's
// demosaic of that kind, the default stays edge-aware, and the choice shows in the description.
TEST(Registry, DemosaicAlgorithmOptionChoosesTheInterpolation) {
  const simulate::CameraConfig cfg = simulate::load_camera("thesis-kowa");
  const simulate::Optics optics(cfg);
  Image raw(20, 14, 1);
  for (int y = 0; y < raw.height; ++y)
    for (int x = 0; x < raw.width; ++x) raw.at(x, y) = float((x * 7 + y * 13) % 11) / 10.0f;
  auto m_default = make_method({{"method", "demosaic"}}), m_bilinear = make_method({{"method", "demosaic"}, {"algorithm", "bilinear"}});
  m_default->prepare(cfg, optics);
  m_bilinear->prepare(cfg, optics);
  const Image a = m_default->run({raw}).rgb, b = m_bilinear->run({raw}).rgb;
  EXPECT_EQ(a.data, simulate::demosaic(raw, cfg.sensor.cfa, simulate::DemosaicMethod::EdgeAware).data);
  EXPECT_EQ(b.data, simulate::demosaic(raw, cfg.sensor.cfa, simulate::DemosaicMethod::Bilinear).data);
  EXPECT_NE(a.data, b.data);
  EXPECT_EQ(m_bilinear->describe().value("algorithm", ""), "bilinear");
  EXPECT_FALSE(m_default->describe().contains("algorithm"));  // older leaderboards keep their identity
}

}  // namespace
}  // namespace phasebench::methods
