// The registry entry = a factory plus the estimator's own parameter struct, and the part
// `estimator` that holds the chosen estimator's parameters only.
#include "clbench/estimation/estimator_registry.hpp"

#include <gtest/gtest.h>

#include "clbench/config/config.hpp"
#include "clbench/estimation/baselines.hpp"
#include "clbench/estimation/estimator_params.hpp"
#include "clbench/estimation/msckf/msckf_params.hpp"
#include "clbench/estimation/orb/orb_params.hpp"
#include "clbench/estimation/truth.hpp"

namespace clb::estimation {
namespace {

struct OwnParams {
  double gain = 1.0;
  std::string mode = "a";
  void visit(config::Visitor& v) {
    v.field("gain", gain, {.doc = "a gain", .rule = config::positive()});
    v.field("mode", mode, {.doc = "a mode", .rule = config::oneOf({"a", "b"})});
  }
};

/// Remembers the parameters its factory was given.
class Probe final : public Estimator {
 public:
  explicit Probe(const OwnParams& p) : params(p) {}
  bool usesImages() const override { return false; }
  void initialize(const InitialState&) override {}
  void addImu(const sensors::ImuSample&) override {}
  VisualResult processFrame(const StereoFrame& f, ReadyMark&) override {
    return {.frame = f.index, .capture_ns = f.t_ns};
  }
  void deliver(const VisualResult&) override {}
  std::optional<Estimate> estimate(TimeNs) const override { return std::nullopt; }
  EstimatorStatus status() const override { return EstimatorStatus::kInitializing; }
  OwnParams params;
};

void registerProbe() {
  auto& registry = EstimatorRegistry::instance();
  if (registry.contains("test_probe")) return;
  registry.add<OwnParams>(
      "test_probe", "a probe (test)",
      [](const EstimatorContext&, const OwnParams& p) { return std::make_unique<Probe>(p); });
}

EstimatorParams load(const std::string& yaml) {
  EstimatorParams p;
  config::loadText(yaml, "estimator.yaml", p);
  return p;
}

TEST(EstimatorRegistry, EveryBuiltInEstimatorRegistersItselfFromItsFolder) {
  const auto& registry = EstimatorRegistry::instance();
  for (const char* id :
       {"truth", "delayed_truth", "synthetic", "msckf", "sliding_window", "direct", "orb", "gf"}) {
    ASSERT_TRUE(registry.contains(id)) << id;
    EXPECT_FALSE(registry.doc(id).empty()) << id;
  }
  EXPECT_THROW(registry.defaultParams("nope"), InvalidArgument);
}

TEST(EstimatorRegistry, AUsersEstimatorDeclaresItsOwnParameters) {
  registerProbe();
  const EstimatorParams p = load("id: test_probe\ngain: 2.5\nmode: b\n");
  EXPECT_DOUBLE_EQ(p.as<OwnParams>().gain, 2.5);
  const std::unique_ptr<Estimator> e = p.create(EstimatorContext{});
  const auto* probe = dynamic_cast<const Probe*>(e.get());
  ASSERT_NE(probe, nullptr);
  EXPECT_DOUBLE_EQ(probe->params.gain, 2.5);
  EXPECT_EQ(probe->params.mode, "b");
  // its rules apply as every field's do
  EXPECT_THROW(load("id: test_probe\ngain: -1\n"), ConfigError);
  EXPECT_THROW(load("id: test_probe\nmode: c\n"), ConfigError);
  // and the id is taken once
  EXPECT_THROW(
      EstimatorRegistry::instance().add<OwnParams>(
          "test_probe", "again",
          [](const EstimatorContext&, const OwnParams& q) { return std::make_unique<Probe>(q); }),
      InvalidArgument);
  // another estimator's parameters are refused
  const std::unique_ptr<EstimatorOwnParams> msckf =
      EstimatorRegistry::instance().defaultParams("msckf");
  EXPECT_THROW(EstimatorRegistry::instance().create("test_probe", *msckf, EstimatorContext{}),
               InvalidArgument);
  EXPECT_THROW(p.as<msckf::MsckfParams>(), InvalidArgument);
}

TEST(EstimatorParams, LoadsAndSavesTheChosenEstimatorsFieldsOnly) {
  const EstimatorParams p = load("id: msckf\nmax_clones: 7\nklt: {max_features: 90}\n");
  EXPECT_EQ(p.as<msckf::MsckfParams>().max_clones, 7);
  EXPECT_EQ(p.as<msckf::MsckfParams>().klt.max_features, 90);
  const std::string saved = config::toYaml(p);
  EXPECT_NE(saved.find("max_clones: 7"), std::string::npos) << saved;
  EXPECT_EQ(saved.find("fusion"), std::string::npos) << saved;         // msckf has no filter
  EXPECT_EQ(saved.find("good_features"), std::string::npos) << saved;  // gf's
  // another estimator's field is an unknown key, named with its line
  try {
    load("id: msckf\nmin_inliers: 20\n");
    FAIL() << "an orb field loaded into msckf";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "min_inliers");
    EXPECT_EQ(e.line(), 2);
  }
  // the saved text loads back to the same text
  EXPECT_EQ(config::toYaml(load(saved)), saved);
}

TEST(EstimatorParams, GfHoldsOrbsParametersAsAMember) {
  const EstimatorParams p =
      load("id: gf\norb: {min_inliers: 12, fusion: {pose_sigma_p: 0.01}}\nlazy_stereo: false\n");
  const auto& gf = p.as<orb::GfParams>();
  EXPECT_EQ(gf.orb.slam.min_inliers, 12);
  EXPECT_DOUBLE_EQ(gf.orb.fusion.pose_sigma_p, 0.01);
  EXPECT_FALSE(gf.lazy_stereo);
  EXPECT_EQ(gf.good_features.budget, orb::GfParams{}.good_features.budget);
  EXPECT_THROW(load("id: gf\nmin_inliers: 12\n"), ConfigError);  // orb's field, not gf's own
  EXPECT_EQ(load("id: orb\nmin_inliers: 30\n").as<orb::OrbEstimatorParams>().slam.min_inliers, 30);
}

TEST(EstimatorParams, ACopyOwnsItsParametersAndANewIdStartsFromItsDefaults) {
  EstimatorParams a = load("id: synthetic\ndrift_percent: 3\n");
  EstimatorParams b = a;
  b.as<SyntheticParams>().drift_percent = 5.0;
  EXPECT_DOUBLE_EQ(a.as<SyntheticParams>().drift_percent, 3.0);
  a = b;
  EXPECT_DOUBLE_EQ(a.as<SyntheticParams>().drift_percent, 5.0);
  b.id = "delayed_truth";
  EXPECT_NO_THROW(b.as<DelayedTruthParams>());
  EXPECT_THROW(b.as<SyntheticParams>(), InvalidArgument);
  // an override of the id on load: the new estimator's defaults, not the old fields
  EstimatorParams c;
  config::loadText("id: synthetic\n", "e.yaml", c, {.overrides = {"id=msckf"}});
  EXPECT_EQ(c.as<msckf::MsckfParams>().max_clones, msckf::MsckfParams{}.max_clones);
}

TEST(EstimatorParams, TheSchemaListsEachEstimatorsFieldsUnderItsId) {
  EstimatorParams p;
  const std::string md = config::describeMarkdown(config::rootOf(p));
  EXPECT_NE(md.find("| when `id: gf` |"), std::string::npos);
  EXPECT_NE(md.find("| `orb.min_inliers` (gf) |"), std::string::npos);
  EXPECT_NE(md.find("| `min_inliers` (orb) |"), std::string::npos);
  EXPECT_NE(md.find("| `max_clones` (msckf) |"), std::string::npos);
  EXPECT_EQ(md.find("| `min_inliers` (msckf) |"), std::string::npos);
}

TEST(EstimatorParams, OnlyTheBaselinesReadTheTruth) {
  for (const std::string& id : EstimatorRegistry::instance().ids()) {
    if (id.starts_with("test_")) continue;
    EstimatorParams p;
    p.id = id;
    sensors::CameraParams camera;
    sensors::ImuParams imu;
    const std::unique_ptr<Estimator> e = p.create({.imu = &imu, .camera = &camera});
    const bool baseline = id == "truth" || id == "delayed_truth" || id == "synthetic";
    EXPECT_EQ(readsTruth(*e), baseline) << id;
  }
}

}  // namespace
}  // namespace clb::estimation
