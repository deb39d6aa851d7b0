#pragma once
/// \file The two least-squares problems of the `orb` and `gf` designs (our own
/// implementation after the published ORB-SLAM2 stereo design), solved with Ceres:
/// - pose-only optimization: one camera pose from fixed map points and their image
///   observations, robust (Huber) loss, rounds of outlier classification;
/// - local bundle adjustment: keyframe poses and map points together over a window of
///   covisible keyframes, the others that see its points held fixed (sparse Schur).
///
/// Poses are T_c_w (world to the left camera's optical frame: z forward, x right, y down).
/// A stereo observation has a third residual (rectified rig, right camera `baseline` m along
/// +x): its disparity u - u_right against bf / z, whitened by `disparity_info`; or, with
/// disparity_info 0, the right-image x as a pixel like u and v. A monocular one has none.
/// Residuals are in pixels, u and v whitened by `info` = 1 / sigma^2 (sigma: the keypoint's
/// pyramid scale, px).
#include <vector>

#include "clbench/core/geometry.hpp"
#include "clbench/sensors/camera.hpp"

namespace clb::estimation::orb {

/// chi-square thresholds at 95 % (2 and 3 degrees of freedom) of a whitened residual.
inline constexpr double kChi2Mono = 5.991;
inline constexpr double kChi2Stereo = 7.815;

/// An image observation: left pixel (u, v), right x (< 0: monocular), information.
/// The right x is found by matching the left keypoint's patch along the row, so it shares
/// the keypoint's position error; their difference, the disparity, is far more exact and
/// has its own information.
struct ImageObservation {
  Vec2 uv = Vec2::Zero();  ///< px
  double u_right = -1.0;   ///< px; < 0: no stereo match
  double info = 1.0;       ///< 1/px^2, of u and v
  double disparity_info =
      0.0;  ///< 1/px^2, of the disparity u - u_right; 0: u_right is a pixel with `info`
  bool stereo() const { return u_right >= 0.0; }
};

/// The whitened squared reprojection error (chi-square) of `p_w` seen at `obs` from T_c_w;
/// +infinity behind the camera.
double reprojectionChi2(const sensors::CameraParams& camera, const SE3& T_c_w, const Vec3& p_w,
                        const ImageObservation& obs);

/// A prior on a camera's tilt (roll and pitch; yaw is free): the world's up axis as seen in
/// the camera frame, from the IMU-propagated attitude. Its residual is
/// (R_c_w e_z - up_c) / sigma, whose component along up_c vanishes to first order, so it
/// weighs two degrees of freedom. Gravity makes the tilt observable to the IMU, while the
/// camera alone lets it drift, and a drifting tilt turns level driving into a climb.
///
/// Optionally also a heading prior: the world's x axis as seen in the camera frame,
/// residual (R_c_w e_x - x_c) / heading_sigma, which weighs the heading (and one tilt
/// axis): the IMU-propagated heading, whose gyro integrates a turn far more exactly than a
/// thin view of points measures it.
struct TiltPrior {
  Vec3 up_c = Vec3::Zero();        ///< unit; zero: no prior
  double sigma_rad = 0.0;          ///< rad; <= 0: no prior
  Vec3 x_c = Vec3::Zero();         ///< unit, the world's x axis in the camera frame
  double heading_sigma_rad = 0.0;  ///< rad; <= 0: no heading prior
  /// x_c is of a world-fixed reference (the gyro alone, HeadingReference): a loop's or
  /// merge's correction of the map leaves it, as it corrects the map, not the reference
  bool heading_fixed = false;
  bool active() const { return sigma_rad > 0.0 && up_c.squaredNorm() > 0.0; }
  bool headingActive() const { return heading_sigma_rad > 0.0 && x_c.squaredNorm() > 0.0; }
  /// The prior after the world frame moved by new = R_new_old * old (a loop's correction):
  /// the camera's predicted R_c_w becomes R_c_w R_new_old^T. Both axes are needed for a
  /// turn about any axis; with x_c unset, up_c is kept. A fixed heading keeps its x_c.
  TiltPrior inMovedWorld(const Mat3& R_new_old) const;
};

/// The tilt prior of a camera whose predicted pose is T_c_w: up_c = R_c_w e_z, and with
/// heading_sigma_rad > 0 the heading prior x_c = R_c_w e_x.
TiltPrior tiltPrior(const SE3& T_c_w, double sigma_rad, double heading_sigma_rad = 0.0);

struct PoseOnlyOptions {
  int rounds = 4;       ///< optimize, classify outliers, repeat
  int iterations = 10;  ///< Levenberg-Marquardt iterations per round
  TiltPrior tilt;       ///< inactive by default
};

struct PoseOnlyResult {
  SE3 T_c_w = SE3::Identity();
  std::vector<bool> inlier;  ///< per observation, after the last round
  int inliers = 0;
};

/// Optimizes T_c_w from `T_c_w0` against fixed world points `p_w[i]` seen at `obs[i]`.
/// Observations whose chi-square exceeds kChi2Mono / kChi2Stereo after a round are left out
/// of the next (and may come back); the robust loss is dropped in the last rounds as in the
/// published design. An active `options.tilt` adds its residuals to every round.
/// Precondition: p_w.size() == obs.size().
PoseOnlyResult optimizePose(const sensors::CameraParams& camera, const SE3& T_c_w0,
                            const std::vector<Vec3>& p_w, const std::vector<ImageObservation>& obs,
                            const PoseOnlyOptions& options = {});

/// A bundle adjustment problem: poses (some fixed), points, observations between them.
struct BundleProblem {
  struct Edge {
    int pose = 0;   ///< index into T_c_w
    int point = 0;  ///< index into p_w
    ImageObservation obs;
  };
  std::vector<SE3> T_c_w;
  std::vector<bool> fixed;  ///< per pose
  std::vector<Vec3> p_w;
  std::vector<Edge> edges;
  std::vector<TiltPrior> tilt;  ///< per pose (used on free poses), or empty: none
};

struct BundleOptions {
  int iterations = 10;  ///< Levenberg-Marquardt iterations
};

/// Optimizes the free poses and all points in place (Huber loss on the reprojections; the
/// tilt priors of the free poses, if any, without one; sparse Schur with
/// SuiteSparse). Returns per edge whether it is an outlier afterwards (chi-square above
/// the threshold, or the point behind the camera). Precondition: at least one fixed pose.
std::vector<bool> bundleAdjust(const sensors::CameraParams& camera, BundleProblem& problem,
                               const BundleOptions& options = {});

}  // namespace clb::estimation::orb
