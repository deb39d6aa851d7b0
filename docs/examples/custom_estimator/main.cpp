// An experiment of one's own: registers an estimator under a new id and runs a closed-loop
// episode with it through the library API.
//
// The estimator, "jittery_truth", is the true pose at each camera frame with 2 cm of
// white noise, fused with the IMU by clbench's fusion filter; the experiment's latency
// model decides when each pose arrives.
#include <cstdio>
#include <memory>

#include <clbench/config/config.hpp>
#include <clbench/core/random.hpp>
#include <clbench/estimation/fused_pose_estimator.hpp>
#include <clbench/sim/episode.hpp>
#include <clbench/sim/run_directory.hpp>

namespace {

class JitteryTruth final : public clb::estimation::FusedPoseEstimator {
 public:
  explicit JitteryTruth(const clb::estimation::EstimatorContext& context)
      : FusedPoseEstimator(context), rng_(context.streams.stream("estimator.jittery_truth")) {}
  bool usesImages() const override { return false; }
  /// It reads the frame's true pose, so it says so: a recording without ground truth
  /// refuses it, as it refuses the truth baselines.
  bool usesTruth() const override { return true; }

 protected:
  std::optional<clb::SE3> measure(const clb::estimation::StereoFrame& frame,
                                  clb::estimation::ReadyMark&) override {
    clb::SE3 T = frame.truth_T_w_b;
    T.translation() += 0.02 * clb::Vec3(rng_.gaussian(), rng_.gaussian(), 0.0);
    return T;
  }

 private:
  clb::Rng rng_;
};

}  // namespace

int main() {
  clb::estimation::EstimatorRegistry::instance().add(
      "jittery_truth",
      [](const clb::estimation::EstimatorContext& c) { return std::make_unique<JitteryTruth>(c); });
  std::printf("config root: %s\n", clb::config::defaultConfigRoot().c_str());

  // the installed default experiment, with our estimator and a shorter start phase
  const clb::sim::Experiment e = clb::sim::loadExperiment(
      "default",
      {"estimator.id=jittery_truth", "estimator.start_duration_s=2", "latency=constant_60ms"});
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
