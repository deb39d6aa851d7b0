// An experiment of one's own: registers an estimator under a new id and runs a closed-loop
// episode with it through the library API.
//
// The estimator, "jittery_truth", is the true pose at each camera frame with white noise,
// fused with the IMU by clbench's fusion filter; the experiment's latency model decides
// when each pose arrives. It declares its own parameters (the noise and the filter's), set
// in the experiment like any built-in estimator's (`estimator.noise_sigma_m=...`), and it
// reads the truth only through the truth channel it declares (TruthFeed).
#include <cstdio>
#include <memory>

#include <clbench/config/config.hpp>
#include <clbench/core/random.hpp>
#include <clbench/estimation/estimator_registry.hpp>
#include <clbench/estimation/fused_pose_estimator.hpp>
#include <clbench/estimation/truth.hpp>
#include <clbench/sim/episode.hpp>
#include <clbench/sim/run_directory.hpp>

namespace {

/// jittery_truth's parameters, visited like every part's: `visit` names each field once.
struct JitteryTruthParams {
  double noise_sigma_m = 0.02;
  clb::estimation::FusionParams fusion;
  void visit(clb::config::Visitor& v) {
    v.field("noise_sigma_m", noise_sigma_m,
            {.unit = "m", .doc = "white noise on x and y", .rule = clb::config::atLeast(0)});
    v.field("fusion", fusion, {.doc = clb::estimation::kFusionFieldDoc});
  }
};

/// TruthFeed: it reads the true pose at each capture, so it says so by type; a recording
/// without ground truth refuses it, as it refuses the truth baselines.
class JitteryTruth final : public clb::estimation::FusedPoseEstimator,
                           public clb::estimation::TruthFeed {
 public:
  JitteryTruth(const clb::estimation::EstimatorContext& context, const JitteryTruthParams& params)
      : FusedPoseEstimator(context, params.fusion),
        sigma_m_(params.noise_sigma_m),
        rng_(context.streams.stream("estimator.jittery_truth")) {}
  bool usesImages() const override { return false; }

 protected:
  std::optional<clb::SE3> measure(const clb::estimation::StereoFrame& frame,
                                  clb::estimation::ReadyMark&) override {
    clb::SE3 T = takeCaptureTruth(frame.index);
    T.translation() += sigma_m_ * clb::Vec3(rng_.gaussian(), rng_.gaussian(), 0.0);
    return T;
  }

 private:
  double sigma_m_;
  clb::Rng rng_;
};

}  // namespace

int main() {
  clb::estimation::EstimatorRegistry::instance().add<JitteryTruthParams>(
      "jittery_truth", "the true pose with white noise (docs/examples/custom_estimator)",
      [](const clb::estimation::EstimatorContext& c, const JitteryTruthParams& p) {
        return std::make_unique<JitteryTruth>(c, p);
      });
  std::printf("config root: %s\n", clb::config::defaultConfigRoot().c_str());

  // the installed default experiment, with our estimator and a shorter start phase
  const clb::sim::Experiment e = clb::sim::loadExperiment(
      "default", {"estimator.id=jittery_truth", "estimator.noise_sigma_m=0.03",
                  "estimator.start_duration_s=2", "latency=constant_60ms"});
  const clb::sim::EpisodeRecord record = clb::sim::runEpisode(e, {.progress = false});
  const clb::sim::Summary summary = clb::sim::summarize(e, record);  // what summary.json holds
  std::printf(
      "estimator %s on %s: status %s, tracking RMSE %.4f m, estimation RMSE %.4f m, mean latency "
      "%.1f ms\n",
      summary.estimator.c_str(), summary.trajectory.c_str(), summary.status.c_str(),
      summary.tracking.rmse_m.value_or(-1.0), summary.estimation.rmse_m.value_or(-1.0),
      summary.latency_ms.mean_ms.value_or(-1.0));
  const bool ok =
      summary.ok() && summary.estimator == "jittery_truth" && summary.tracking.rmse_m.has_value();
  std::printf("%s\n", ok ? "example ok" : "example failed");
  return ok ? 0 : 1;
}
