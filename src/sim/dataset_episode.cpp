#include "clbench/sim/dataset_episode.hpp"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>
#include <queue>

#include "clbench/core/error.hpp"
#include "clbench/core/files.hpp"
#include "clbench/core/log.hpp"
#include "clbench/estimation/estimator.hpp"
#include "clbench/sim/run_directory.hpp"
#include "sim/schedule.hpp"

namespace clb::sim {
namespace fs = std::filesystem;
namespace {

using internal::Event;
using internal::Kind;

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
                   const render::CameraParams& camera) {
  Experiment e = experiment;
  e.imu = sequence.imu.params;
  e.camera = camera;
  e.mode = LoopMode::kOpen;
  e.trajectory.name = "recorded";
  return e;
}

}  // namespace

std::optional<RestingStart> restingStart(const std::vector<sensors::ImuSample>& samples, const SE3& T_b_imu,
                                        TimeNs begin_ns, TimeNs window_ns, double gravity) {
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
  return RestingStart{.R_w_b = Quat::FromTwoVectors(f_b, Vec3::UnitZ()).toRotationMatrix(), .gyro_bias = w};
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
  auto log_event = [&](TimeNs t, const std::string& kind, const std::string& text) {
    rec.events.push_back(internal::eventStamp(t) + " " + kind + " " + text);
  };

  const estimation::EstimatorContext context{.params = &e.estimator,
                                             .imu = &e.imu,
                                             .camera = &e.camera,
                                             .T_b_imu = sequence.imu.T_b_imu,
                                             .T_b_cl = cameras.T_b_cl,
                                             .T_b_cr = cameras.T_b_cr,
                                             .gravity = e.robot.gravity,
                                             .streams = streams};
  std::unique_ptr<estimation::Estimator> estimator;
  try {
    estimator = estimation::EstimatorRegistry::instance().create(e.estimator.id, context);
  } catch (const InvalidArgument& err) {
    throw ConfigError("experiment", 0, "estimator.id", err.what());
  }
  std::optional<GroundTruth> truth;
  if (sequence.ground_truth && !sequence.ground_truth->empty())
    truth.emplace(*sequence.ground_truth);
  if (estimator->usesTruth() && !truth) {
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
    initial.truth = &*truth;
  } else if (const std::optional<RestingStart> rest =
                 restingStart(sequence.imu_samples, sequence.imu.T_b_imu, begin_ns, 500'000'000, e.robot.gravity)) {
    initial.T_w_b.linear() = rest->R_w_b;
    initial.gyro_bias = rest->gyro_bias;
  } else {
    log::warning("dataset ", sequence.mav0.string(),
                 ": the IMU is not at rest in the first 0.5 s, so the start attitude is not levelled (identity) and the gyro bias starts at zero");
  }
  estimator->initialize(initial);
  log_event(begin_ns, "start",
            "estimator " + e.estimator.id + " on " + sequence.mav0.string() +
                (truth ? " (with ground truth)" : " (no ground truth)"));

  std::priority_queue<Event, std::vector<Event>, std::greater<>> queue;
  std::int64_t seq = 0;
  auto push = [&](TimeNs t, Kind kind, std::int64_t index) {
    queue.push(Event{t, kind, seq++, index});
  };
  if (!sequence.imu_samples.empty()) push(sequence.imu_samples.front().t_ns, Kind::kImu, 0);
  push(begin_ns, Kind::kCamera, 0);
  push(tick_clock.at(0), Kind::kControl, 0);
  internal::VisualPath visual(e.latency, streams, push);

  log::Progress progress("dataset " + sequence.mav0.parent_path().filename().string(),
                         toSeconds(end_ns - begin_ns),
                         options.progress && log::interactiveTerminal());
  TimeNs last_valid_tick = -1;
  TimeNs now = begin_ns;
  while (!queue.empty() && queue.top().t_ns <= end_ns && rec.failure.empty()) {
    const Event ev = queue.top();
    queue.pop();
    now = ev.t_ns;
    const auto k = static_cast<std::size_t>(ev.index);
    switch (ev.kind) {
      case Kind::kImu: {
        const sensors::ImuSample& m = sequence.imu_samples[k];
        if (options.on_imu) options.on_imu(m);
        estimator->addImu(m);
        if (k + 1 < sequence.imu_samples.size())
          push(sequence.imu_samples[k + 1].t_ns, Kind::kImu, ev.index + 1);
        break;
      }
      case Kind::kCamera: {
        estimation::StereoFrame frame{.index = ev.index,
                                      .t_ns = now,
                                      .images = nullptr,
                                      .truth_T_w_b = truth ? truth->poseNow(now) : SE3::Identity()};
        if (load_images) {
          auto images = std::make_shared<render::StereoImages>();
          images->left = cameras.rectifier.rectify(io::readEurocImage(sequence, 0, k), 0);
          images->right = cameras.rectifier.rectify(io::readEurocImage(sequence, 1, k), 1);
          frame.images = std::move(images);
        }
        if (options.on_frame) options.on_frame(frame);
        visual.capture(std::move(frame), now);
        if (k + 1 < sequence.cam0_images.size())
          push(sequence.cam0_images[k + 1].t_ns, Kind::kCamera, ev.index + 1);
        break;
      }
      case Kind::kVisualStart:
        visual.start(*estimator, now);
        break;
      case Kind::kDelivery:
        estimator->deliver(visual.takeDelivery(ev.index));
        break;
      case Kind::kControl: {
        const std::optional<estimation::Estimate> est = estimator->estimate(now);
        const bool valid = est && estimator->status() == estimation::EstimatorStatus::kTracking &&
                           est->T_w_b.matrix().allFinite();
        if (truth) rec.actual.push_back({now, truth->poseNow(now)});
        if (valid) {
          rec.estimate.push_back({est->t_ns, est->T_w_b});
          if (last_valid_tick >= 0) rec.valid_estimate_ns += now - last_valid_tick;
          last_valid_tick = now;
          if (truth && (est->T_w_b.translation() - truth->poseNow(now).translation()).norm() >
                           e.failure.max_estimate_error_m) {
            rec.failure = "diverged: estimate more than " +
                          std::to_string(e.failure.max_estimate_error_m) +
                          " m from the ground truth";
          }
        } else {
          last_valid_tick = -1;
          if (est && !est->T_w_b.matrix().allFinite())
            rec.failure = "diverged: non-finite estimate";
        }
        progress.update(toSeconds(now - begin_ns));
        push(tick_clock.at(ev.index + 1), Kind::kControl, ev.index + 1);
        break;
      }
    }
  }
  progress.finish();
  rec.end_ns = now;
  if (!rec.failure.empty()) log_event(rec.end_ns, "failure", rec.failure);
  log_event(rec.end_ns, "end",
            "estimator status " + std::string(estimation::statusName(estimator->status())));
  rec.frames = visual.timings();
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
  options.on_frame = [&](const estimation::StereoFrame& f) {
    writer.addFrame(f.t_ns, *f.images);
    truth[f.t_ns] = f.truth_T_w_b;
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
