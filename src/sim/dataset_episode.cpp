#include "clbench/sim/dataset_episode.hpp"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>

#include "clbench/core/error.hpp"
#include "clbench/core/files.hpp"
#include "clbench/core/log.hpp"
#include "clbench/estimation/estimator.hpp"
#include "clbench/sim/run_directory.hpp"
#include "sim/scheduler.hpp"

namespace clb::sim {
namespace fs = std::filesystem;
namespace {

/// The ground truth as a truth source: interpolated, held at its ends.
class GroundTruth final : public estimation::TruthSource {
 public:
  explicit GroundTruth(const Trajectory& poses) : poses_(poses) {}
  SE3 poseNow(TimeNs t_ns) const override {
    const TimeNs t = std::clamp(t_ns, poses_.front().t_ns, poses_.back().t_ns);
    return *interpolatePose(poses_, t);
  }
  Vec3 velocityNow(TimeNs t_ns) const override {
    // central difference over 10 ms, one-sided at the ends of the span
    constexpr TimeNs kHalf = 5 * kNsPerMs;
    const TimeNs a = std::max(t_ns - kHalf, poses_.front().t_ns);
    const TimeNs b = std::min(t_ns + kHalf, poses_.back().t_ns);
    if (b <= a) return Vec3::Zero();
    return (poseNow(b).translation() - poseNow(a).translation()) / toSeconds(b - a);
  }

 private:
  const Trajectory& poses_;
};

/// The rectified stereo camera and its mounts in the body frame.
struct CameraSetup {
  io::StereoRectifier rectifier;
  SE3 T_b_cl;
  SE3 T_b_cr;
  explicit CameraSetup(const io::EurocSequence& s)
      : rectifier(s.cam0, s.cam1),
        T_b_cl(rectifier.T_b_rectified_left()),
        T_b_cr(T_b_cl *
               makeSE3(Mat3::Identity(), Vec3(rectifier.rectifiedCamera().baseline, 0, 0))) {}
};

Experiment adapted(const io::EurocSequence& sequence, const Experiment& experiment,
                   const sensors::CameraParams& camera) {
  Experiment e = experiment;
  e.imu = sequence.imu.params;
  e.camera = camera;
  e.mode = LoopMode::kOpen;
  e.trajectory.name = "recorded";
  return e;
}

/// A recording as the Scheduler's source: the recorded IMU samples and frames at their
/// stamps (the stereo pair read and rectified when the estimator uses images), the ground
/// truth when the sequence has it, and an output tick at which nothing is controlled.
class Recording final : public internal::EventSource {
 public:
  Recording(const io::EurocSequence& sequence, const CameraSetup& cameras, const GroundTruth* truth,
            bool load_images, const RateSchedule& tick_clock)
      : sequence_(sequence),
        cameras_(cameras),
        truth_(truth),
        load_images_(load_images),
        tick_clock_(tick_clock) {}

  std::optional<TimeNs> imuTime(std::int64_t k) const override {
    if (static_cast<std::size_t>(k) >= sequence_.imu_samples.size()) return std::nullopt;
    return sequence_.imu_samples[static_cast<std::size_t>(k)].t_ns;
  }
  std::optional<TimeNs> frameTime(std::int64_t k) const override {
    if (static_cast<std::size_t>(k) >= sequence_.cam0_images.size()) return std::nullopt;
    return sequence_.cam0_images[static_cast<std::size_t>(k)].t_ns;
  }
  std::optional<TimeNs> tickTime(std::int64_t k) const override { return tick_clock_.at(k); }

  sensors::ImuSample imu(std::int64_t k, TimeNs) override {
    return sequence_.imu_samples[static_cast<std::size_t>(k)];
  }
  estimation::StereoFrame frame(std::int64_t k, TimeNs t) override {
    estimation::StereoFrame frame{.index = k, .t_ns = t, .images = nullptr};
    if (load_images_) {
      const auto i = static_cast<std::size_t>(k);
      // the right image is read when the estimator first asks for it
      frame.images = std::make_shared<sensors::StereoCapture>(
          cameras_.rectifier.rectify(io::readEurocImage(sequence_, 0, i), 0),
          [this, i] { return cameras_.rectifier.rectify(io::readEurocImage(sequence_, 1, i), 1); });
    }
    return frame;
  }
  const estimation::TruthSource* truth() const override { return truth_; }
  std::string tick(TimeNs, const estimation::Estimate*, const std::optional<SE3>&) override {
    return {};
  }

 private:
  const io::EurocSequence& sequence_;
  const CameraSetup& cameras_;
  const GroundTruth* truth_;
  bool load_images_;
  RateSchedule tick_clock_;
};

}  // namespace

std::optional<RestingStart> restingStart(const std::vector<sensors::ImuSample>& samples,
                                         const SE3& T_b_imu, TimeNs begin_ns, TimeNs window_ns,
                                         double gravity) {
  std::vector<const sensors::ImuSample*> window;
  for (const sensors::ImuSample& m : samples) {
    if (m.t_ns >= begin_ns && m.t_ns <= begin_ns + window_ns) window.push_back(&m);
  }
  if (window.size() < 10) return std::nullopt;
  Vec3 f = Vec3::Zero(), w = Vec3::Zero();
  for (const sensors::ImuSample* m : window) {
    f += m->accel;
    w += m->gyro;
  }
  f /= static_cast<double>(window.size());
  w /= static_cast<double>(window.size());
  // a MEMS gyro's bias can reach 0.1 rad/s, so the rate test is loose; vibration (a
  // MAV's rotors: 1.3 m/s^2 rms on the EuRoC head) averages out of the mean
  if (w.norm() > 0.2 || std::abs(f.norm() - gravity) > 0.5) return std::nullopt;
  const Vec3 f_b = T_b_imu.linear() * f;  // at rest the specific force points up
  // at rest the gyro reads its bias (the earth's rate, 7e-5 rad/s, is below a MEMS
  // gyro's bias stability); the EuRoC head's is 0.08 rad/s about z, which a filter
  // started at zero bias turns into centimetres of drift per second
  return RestingStart{.R_w_b = Quat::FromTwoVectors(f_b, Vec3::UnitZ()).toRotationMatrix(),
                      .gyro_bias = w};
}

Experiment datasetExperiment(const io::EurocSequence& sequence, const Experiment& experiment) {
  return adapted(sequence, experiment, CameraSetup(sequence).rectifier.rectifiedCamera());
}

EpisodeRecord runDatasetEpisode(const io::EurocSequence& sequence, const Experiment& experiment,
                                const EpisodeOptions& options) {
  const auto wall_start = std::chrono::steady_clock::now();
  if (sequence.cam0_images.empty())
    throw FileError(sequence.mav0.string(), "the sequence has no camera frames");
  const CameraSetup cameras(sequence);
  const Experiment e = adapted(sequence, experiment, cameras.rectifier.rectifiedCamera());
  const RandomStreams streams(e.seed);
  EpisodeRecord rec;
  rec.start_motion = "recorded";

  const estimation::EstimatorContext context{.imu = &e.imu,
                                             .camera = &e.camera,
                                             .T_b_imu = sequence.imu.T_b_imu,
                                             .T_b_cl = cameras.T_b_cl,
                                             .T_b_cr = cameras.T_b_cr,
                                             .gravity = e.robot.gravity,
                                             .streams = streams};
  std::unique_ptr<estimation::Estimator> estimator;
  try {
    estimator = e.estimator.create(context);
  } catch (const InvalidArgument& err) {
    throw ConfigError("experiment", 0, "estimator.id", err.what());
  }
  std::optional<GroundTruth> truth;
  if (sequence.ground_truth && !sequence.ground_truth->empty())
    truth.emplace(*sequence.ground_truth);
  if (estimation::readsTruth(*estimator) && !truth) {
    throw FileError(sequence.mav0.string(),
                    "no ground truth (state_groundtruth_estimate0), which the estimator '" +
                        e.estimator.id + "' needs");
  }
  const bool load_images = estimator->usesImages();
  rec.rendered = load_images;

  const TimeNs begin_ns = sequence.cam0_images.front().t_ns;
  const TimeNs end_ns = sequence.cam0_images.back().t_ns;
  rec.trajectory_start_ns = begin_ns;
  rec.planned_end_ns = end_ns;
  const RateSchedule tick_clock(e.controller.tracking.rate_hz, begin_ns);

  estimation::InitialState initial{.t_ns = begin_ns};
  if (truth) {
    initial.T_w_b = truth->poseNow(begin_ns);
    initial.v_w = truth->velocityNow(begin_ns);
  } else if (const std::optional<RestingStart> rest =
                 restingStart(sequence.imu_samples, sequence.imu.T_b_imu, begin_ns, 500'000'000,
                              e.robot.gravity)) {
    initial.T_w_b.linear() = rest->R_w_b;
    initial.gyro_bias = rest->gyro_bias;
  } else {
    log::warning("dataset ", sequence.mav0.string(),
                 ": the IMU is not at rest in the first 0.5 s, so the start attitude is not "
                 "levelled (identity) and the gyro bias starts at zero");
  }
  Recording recording(sequence, cameras, truth ? &*truth : nullptr, load_images, tick_clock);
  internal::Scheduler scheduler(
      e.latency, streams,
      {.start_ns = begin_ns,
       .end_ns = end_ns,
       .max_estimate_error_m = e.failure.max_estimate_error_m,
       .truth_name = "ground truth",
       .start_text = "estimator " + e.estimator.id + " on " + sequence.mav0.string() +
                     (truth ? " (with ground truth)" : " (no ground truth)"),
       .progress_label = "dataset " + sequence.mav0.parent_path().filename().string(),
       .progress = options.progress,
       .profile = options.profile,
       .on_imu = options.on_imu,
       .on_frame = options.on_frame});
  scheduler.run(*estimator, initial, recording, rec);
  rec.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return rec;
}

Summary summarizeDataset(const io::EurocSequence& sequence, const Experiment& experiment,
                         const EpisodeRecord& record) {
  const Experiment e = datasetExperiment(sequence, experiment);
  Summary s = summarize(e, record);
  const bool has_truth = !record.actual.empty();
  s.mode = "dataset";
  s.dataset = sequence.mav0.string();
  s.ground_truth = has_truth;
  s.speed_mps.reset();
  s.imu = sequence.imu.comment.empty() ? e.imu.name : sequence.imu.comment;
  s.tracking.rmse_m.reset();
  s.tracking.max_m.reset();
  s.tracking.orientation_rmse_deg.reset();
  s.tracking.pairs = 0;
  s.tracking.note = "nothing is controlled in a dataset run";
  if (!has_truth) {
    s.estimation = {};
    s.estimation.alignment = e.scoring.alignment;
    s.estimation.note = "no ground truth";
  }
  // the sim clock of a dataset run starts at the sequence's first stamp
  const double sim_s = toSeconds(record.end_ns - record.trajectory_start_ns);
  s.timing->sim_s = sim_s;
  s.timing->real_time_factor = record.wall_s > 0 ? sim_s / record.wall_s : 0.0;
  return s;
}

EurocCalibration eurocCalibration(const Experiment& e) {
  EurocCalibration c;
  auto camera = [&](const SE3& T_b_c, const char* comment) {
    io::EurocCamera cam;
    cam.T_b_c = T_b_c;
    cam.rate_hz = e.camera.rate_hz;
    cam.width = e.camera.width;
    cam.height = e.camera.height;
    cam.intrinsics = e.camera.intrinsics;
    cam.distortion = e.camera.distortion_coeffs;
    cam.comment = comment;
    return cam;
  };
  c.cam0 = camera(e.robot.left_camera_mount.T_b_s(), "clbench left camera");
  c.cam1 = camera(e.robot.T_b_right_camera(), "clbench right camera");
  c.imu.T_b_imu = e.robot.imu_mount.T_b_s();
  c.imu.params.update_rate = e.imu.update_rate;
  c.imu.params.gyroscope_noise_density = e.imu.gyroscope_noise_density;
  c.imu.params.gyroscope_random_walk = e.imu.gyroscope_random_walk;
  c.imu.params.accelerometer_noise_density = e.imu.accelerometer_noise_density;
  c.imu.params.accelerometer_random_walk = e.imu.accelerometer_random_walk;
  c.imu.comment = "clbench imu " + e.imu.name;
  return c;
}

EurocExport exportEpisodeAsEuroc(const Experiment& experiment, const fs::path& dir, TimeNs stop_ns,
                                 bool progress, bool force) {
  OutputDirectory output(dir, "sequence folder", nullptr, force);
  const EurocCalibration calibration = eurocCalibration(experiment);
  io::EurocWriter writer(output.staging(), calibration.cam0, calibration.cam1, calibration.imu);
  EurocExport out;
  std::map<TimeNs, SE3> truth;
  EpisodeOptions options{.progress = progress, .render_images = true, .stop_ns = stop_ns};
  options.on_imu = [&](const sensors::ImuSample& m) {
    writer.addImu(m);
    ++out.imu_samples;
  };
  options.on_frame = [&](const estimation::StereoFrame& f, const std::optional<SE3>& T_w_b) {
    writer.addFrame(f.t_ns, *f.images);
    if (T_w_b) truth[f.t_ns] = *T_w_b;
    ++out.frames;
  };
  out.record = runEpisode(experiment, options);
  for (const StampedPose& p : out.record.actual) truth[p.t_ns] = p.T_w_b;
  Trajectory ground_truth;
  for (const auto& [t, T] : truth) ground_truth.push_back({t, T});
  out.ground_truth_poses = ground_truth.size();
  writer.finish(ground_truth);
  output.commit();
  return out;
}

}  // namespace clb::sim
