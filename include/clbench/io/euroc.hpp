#pragma once
/// \file EuRoC MAV sequences in the ASL layout: reading, writing, and stereo rectification.
///
/// Layout under the sequence folder (or its `mav0` subfolder):
/// `cam0/`, `cam1/` each with `sensor.yaml` and `data.csv` (`#timestamp [ns],filename`)
/// and the PNG images in `data/`; `imu0/` with `sensor.yaml` and `data.csv`
/// (`#timestamp [ns]`, gyro xyz rad/s, accel xyz m/s^2); optional
/// `state_groundtruth_estimate0/data.csv` (see trajectory_file.hpp) and its
/// `sensor.yaml`; `body.yaml`. The sensor files start with the OpenCV directive
/// `%YAML:1.0`, which yaml-cpp does not accept: it is dropped before parsing.
///
/// Frames: the body frame B (EuRoC's; clbench's base_link when a sequence is run) and
/// each sensor frame S, `T_BS` maps sensor to body (T_b_s). Camera frames are optical
/// (z forward, x right, y down). Ground-truth poses in the file are of the ground-truth
/// sensor in the world, T_w_s; the reader returns body poses T_w_b = T_w_s T_BS^-1.
#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "clbench/core/trajectory.hpp"
#include "clbench/sensors/camera.hpp"
#include "clbench/sensors/image.hpp"
#include "clbench/sensors/imu_sample.hpp"
#include "clbench/sensors/imu_params.hpp"

namespace clb::io {

/// One camera's `sensor.yaml`.
struct EurocCamera {
  SE3 T_b_c = SE3::Identity();                                     ///< camera (optical) to body
  double rate_hz = 20.0;                                           ///< Hz
  int width = 752;                                                 ///< px
  int height = 480;                                                ///< px
  Eigen::Vector4d intrinsics{458.654, 457.296, 367.215, 248.375};  ///< px: fu, fv, cu, cv
  Eigen::Vector4d distortion{0, 0, 0, 0};  ///< radial-tangential k1, k2, p1, p2
  std::string comment;
};

/// The IMU's `sensor.yaml` (noise densities with Kalibr's names, rate as update_rate).
struct EurocImu {
  SE3 T_b_imu = SE3::Identity();  ///< IMU to body
  sensors::ImuParams params;      ///< update_rate and the four noise terms are read
  std::string comment;
};

/// One image row of a camera's data.csv.
struct EurocImage {
  TimeNs t_ns = 0;
  std::string filename;  ///< relative to the camera's `data/` folder
};

/// A whole sequence. Image pixels are not loaded until readEurocImage is called.
struct EurocSequence {
  std::filesystem::path mav0;  ///< the folder holding cam0, cam1, imu0
  EurocCamera cam0, cam1;
  std::vector<EurocImage> cam0_images, cam1_images;
  EurocImu imu;
  std::vector<sensors::ImuSample> imu_samples;
  std::optional<Trajectory> ground_truth;  ///< body poses T_w_b, when the folder exists
};

/// The largest gap readEuroc accepts between IMU samples, and between the camera span's
/// ends and the first / last IMU sample, in nominal periods of imu0's `rate_hz`
/// (50 ms at EuRoC's 200 Hz: one 20 Hz frame interval).
inline constexpr double kEurocImuMaxGapPeriods = 10.0;
/// kEurocImuMaxGapPeriods periods of `imu`'s update_rate, in ns.
TimeNs eurocImuMaxGapNs(const EurocImu& imu);

/// Reads a sequence from `dir` (the sequence folder or its `mav0`). Throws FileError
/// naming the file (and line) for a missing or malformed part, a directory or other
/// non-file in place of a file; stamps must strictly increase. cam0 must list at least one
/// image, every listed image must exist, and every cam0 stamp must have the same stamp in
/// cam1 (stereo pairs); both cameras must have one resolution. imu0 must have samples
/// covering the camera span (first to last cam0 frame) with no gap above
/// eurocImuMaxGapNs: the first sample at most that after the first frame, the last at most
/// that before the last frame, and no two consecutive samples further apart where the gap
/// overlaps the span.
EurocSequence readEuroc(const std::filesystem::path& dir);

/// Parses a camera or IMU `sensor.yaml` text (`%YAML:1.0` allowed); `origin` names it in
/// errors. Cameras must be `pinhole` with `radial-tangential` distortion.
EurocCamera parseEurocCameraYaml(const std::string& text, const std::string& origin);
EurocImu parseEurocImuYaml(const std::string& text, const std::string& origin);
/// The sensor.yaml text of a camera / an IMU, as the EuRoC files have it.
std::string eurocCameraYaml(const EurocCamera& camera);
std::string eurocImuYaml(const EurocImu& imu);

/// The 8-bit grayscale image `index` of camera 0 or 1. Throws FileError naming the image
/// file when it is unreadable or its size is not the camera's sensor.yaml `resolution`.
sensors::Image8 readEurocImage(const EurocSequence& sequence, int camera, std::size_t index);

/// Writes a sequence as `dir/mav0/...` while its data arrive, so that long sequences
/// need not be held in memory: PNG images (`<stamp>.png`), the data.csv files, the
/// sensor.yaml files, body.yaml and, when given, the ground truth (body poses, with an
/// identity T_BS). Every file is written atomically; the sequence is complete after
/// finish(). Throws FileError.
class EurocWriter {
 public:
  EurocWriter(const std::filesystem::path& dir, const EurocCamera& cam0, const EurocCamera& cam1,
              const EurocImu& imu);
  /// One stereo pair; stamps must strictly increase.
  void addFrame(TimeNs t_ns, const sensors::StereoCapture& images);
  /// One IMU sample; stamps must strictly increase.
  void addImu(const sensors::ImuSample& sample);
  /// Writes the lists, the IMU data and the ground truth (none when empty).
  void finish(const Trajectory& ground_truth);

 private:
  std::filesystem::path mav0_;
  std::string image_list_;
  std::string imu_csv_;
  TimeNs last_frame_ns_ = 0;
  TimeNs last_imu_ns_ = 0;
  bool any_frame_ = false;
  bool any_imu_ = false;
};

/// Stereo rectification of a calibrated pair (OpenCV stereoRectify with zero alpha, then
/// undistort-rectify maps): both rectified cameras share intrinsics and rotation; the
/// right camera sits `baseline_m` along the rectified left camera's +x; no distortion.
class StereoRectifier {
 public:
  StereoRectifier(const EurocCamera& left, const EurocCamera& right);
  ~StereoRectifier();
  StereoRectifier(StereoRectifier&&) noexcept;
  StereoRectifier& operator=(StereoRectifier&&) noexcept;

  /// Remaps a raw image of camera 0 (left) or 1 (right), bilinear. Precondition: the image
  /// has the calibrated size.
  sensors::Image8 rectify(const sensors::Image8& raw, int camera) const;
  /// The rectified stereo camera, as the renderer's camera model describes one.
  const sensors::CameraParams& rectifiedCamera() const { return camera_; }
  /// The rectified left camera in the body frame (the raw left camera rotated).
  const SE3& T_b_rectified_left() const { return T_b_rl_; }

 private:
  struct Maps;
  std::unique_ptr<Maps> maps_;
  sensors::CameraParams camera_;
  SE3 T_b_rl_ = SE3::Identity();
};

}  // namespace clb::io
