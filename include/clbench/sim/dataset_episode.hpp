#pragma once
/// \file An estimator run open loop on a recorded EuRoC sequence.
///
/// The recorded IMU samples and stereo frames are replayed at their own stamps through
/// the same event order, visual pipeline and latency model as a simulated episode
/// (episode.hpp): IMU sample, camera capture, start of the visual path, deliveries, then
/// the output tick. The estimator's high-rate output is sampled at
/// `controller.tracking.rate_hz` from the first frame on; nothing is controlled.
///
/// Frames: the EuRoC body frame B is the estimator's base_link (T_b_imu = imu0's T_BS).
/// Estimators that use images get the stereo pair rectified (io::StereoRectifier) with
/// the rectified camera as their CameraParams, T_b_cl the rectified left camera and T_b_cr
/// that camera moved `baseline` along its +x.
///
/// The start state is the ground truth's at the first frame; without ground truth the
/// position is the origin, the velocity zero and the attitude levelled from the resting
/// IMU and the gyro bias its mean rate there (restingStart over the first 0.5 s; identity
/// and zero bias, with a warning, when the rig moves there).
///
/// Ground truth, when the sequence has it, is the truth source (interpolated at any time,
/// held at its first / last pose outside its span; velocity by central difference over
/// 10 ms, one-sided at the ends) and the reference of the estimation scores. Estimators
/// that need the truth (Estimator::usesTruth(), the baselines) cannot run on a sequence
/// without it.
#include <optional>
#include <vector>

#include <nlohmann/json.hpp>

#include "clbench/io/euroc.hpp"
#include "clbench/sim/episode.hpp"
#include "clbench/sim/summary.hpp"

namespace clb::sim {

/// The start of a sequence without ground truth, from the IMU at rest. The attitude is
/// levelled: the mean specific force of the samples in [begin_ns, begin_ns + window_ns],
/// turned into the body frame by T_b_imu, is taken as world +z, by the least rotation (no yaw
/// information: the body's heading is kept as far as levelling allows). Empty when the
/// window has fewer than 10 samples or the rig is visibly not at rest there: mean rate
/// above 0.2 rad/s (a MEMS gyro's bias alone can reach 0.1) or mean specific force off
/// `gravity` by more than 0.5 m/s^2. A steady horizontal acceleration is not detected
/// (it tilts the levelled attitude); vibration averages out. The gyro bias is the mean
/// rate (the fusion filter of orb, gf and direct starts from it, and msckf; sliding_window
/// estimates its own at its static start).
struct RestingStart {
  Mat3 R_w_b = Mat3::Identity();  ///< the levelled attitude of base_link
  Vec3 gyro_bias = Vec3::Zero();  ///< rad/s, IMU frame: the mean rate at rest
};
std::optional<RestingStart> restingStart(const std::vector<sensors::ImuSample>& samples,
                                         const SE3& T_b_imu, TimeNs begin_ns, TimeNs window_ns,
                                         double gravity);

/// Runs `experiment`'s estimator (estimator, latency, seed, controller.tracking.rate_hz,
/// robot.gravity, failure.max_estimate_error_m) on `sequence`. The record has no desired
/// trajectory; `actual` is the ground truth at each output tick (empty without ground
/// truth); `start_motion` is "recorded". Throws ConfigError for an unknown estimator and
/// FileError when the estimator needs ground truth the sequence lacks, or the sequence
/// has no frames.
EpisodeRecord runDatasetEpisode(const io::EurocSequence& sequence, const Experiment& experiment,
                                const EpisodeOptions& options = {});

/// The experiment as the dataset run used it: `experiment` with the IMU noise read from
/// the sequence, the camera it saw (rectified or raw cam0), mode open and trajectory
/// name "recorded" (so config.yaml records what the estimator was given).
Experiment datasetExperiment(const io::EurocSequence& sequence, const Experiment& experiment);

/// summarize() adapted to a dataset run: mode "dataset", the `dataset` folder, whether it
/// had ground truth; tracking fields null (nothing was controlled); without ground truth
/// the estimation fields are null and `estimation.note` is "no ground truth".
Summary summarizeDataset(const io::EurocSequence& sequence, const Experiment& experiment,
                         const EpisodeRecord& record);

/// The true calibration of an experiment's sensors in EuRoC terms (body = base_link):
/// cam0 / cam1 T_BS the left / right camera mounts, both with the camera's resolution,
/// intrinsics, radial-tangential distortion and rate; imu0 T_BS the IMU mount, its rate
/// and its four Kalibr noise terms (turn-on biases, Gauss-Markov times, saturation and
/// resolution have no EuRoC field and are not carried).
struct EurocCalibration {
  io::EurocCamera cam0, cam1;
  io::EurocImu imu;
};
EurocCalibration eurocCalibration(const Experiment& experiment);

/// What exportEpisodeAsEuroc wrote, and the episode it ran.
struct EurocExport {
  std::size_t frames = 0;
  std::size_t imu_samples = 0;
  std::size_t ground_truth_poses = 0;
  EpisodeRecord record;
};

/// Runs `experiment` as `clbench run` does (closed or open loop by its mode), rendering
/// every frame, until the reference ends or `stop_ns`, and writes the sensor data the
/// estimator was given to `dir` as a EuRoC sequence (io::EurocWriter): every stereo pair
/// (PNG), every IMU sample (with its noise), the calibration of eurocCalibration(), and as
/// ground truth the true base_link pose at every frame and controller tick. Stamps are the
/// simulated clock (ns from 0). `dir` is checked and locked before the episode and moved
/// into place whole when complete (clb::OutputDirectory): it must be new or empty, since a
/// sequence folder cannot be told from a user's own recording, unless `force` (then it is
/// replaced as a whole). Throws FileError, ConfigError.
EurocExport exportEpisodeAsEuroc(const Experiment& experiment, const std::filesystem::path& dir,
                                 TimeNs stop_ns = kTimeNever, bool progress = true,
                                 bool force = false);

}  // namespace clb::sim
