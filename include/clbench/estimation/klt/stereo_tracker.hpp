#pragma once
/// \file The stereo KLT front end shared by the `msckf` and `sliding_window` designs (our
/// own implementation after the front ends of the stereo MSCKF of Sun et al. 2018 and of
/// VINS-Fusion, not those programs): Shi-Tomasi corners spread over a grid, pyramidal
/// Lucas-Kanade tracking from frame to frame with the initial positions predicted by the
/// camera rotation (infinite homography K R K^-1), left-to-right Lucas-Kanade for the
/// stereo match checked against the rectified geometry, and outlier removal by two-point
/// RANSAC with the known rotation (or fundamental-matrix RANSAC without one).
///
/// Frames: `cl` is the left camera's optical frame (z forward, x right, y down); the right
/// camera is `baseline` along +x with the same rotation. Pixels (u, v): u right, v down,
/// centre of the top-left pixel at (0, 0). Images must be rectified and undistorted (the
/// simulated rig is) and of the camera's size.
#include <cstdint>
#include <memory>
#include <vector>

#include "clbench/config/visitor.hpp"
#include "clbench/core/geometry.hpp"
#include "clbench/core/random.hpp"
#include "clbench/sensors/camera.hpp"
#include "clbench/sensors/image.hpp"

namespace clb::estimation::klt {

/// Parameters of the tracker. Defaults suit the 752 x 480 simulated rig at 30 Hz; each
/// field's unit, rule and meaning are in visit() (the schema, docs/configuration.md).
struct KltParams {
  int max_features = 200;
  int grid_cols = 8;
  int grid_rows = 6;
  double quality_level = 0.01;
  double min_eigenvalue = 1e-3;
  double min_distance_px = 15.0;
  int pyramid_levels = 3;
  int window_px = 21;
  int max_iterations = 30;
  double epsilon_px = 0.01;
  double max_track_error = 30.0;
  double forward_backward_px = 1.0;
  double stereo_max_row_error_px = 1.5;
  double min_disparity_px = 0.3;
  double max_disparity_px = 120.0;
  double ransac_threshold_px = 1.0;
  int ransac_iterations = 200;
  double min_parallax_px = 1.0;
  double min_corner_ratio = 0.3;

  void visit(config::Visitor& v);
};

/// One feature in one frame.
struct FeatureObservation {
  std::uint64_t id = 0;    ///< unique, increasing in order of creation; stable along a track
  Vec2 left_px;            ///< px, position in the left image
  Vec2 right_px;           ///< px, position in the right image; valid only if has_right
  bool has_right = false;  ///< a stereo match passed the checks
  int track_length = 1;    ///< frames this feature has been seen in, this one included
};

/// Counters of one call of track().
struct TrackStats {
  int tracked = 0;             ///< features carried over from the previous frame
  int lost = 0;                ///< Lucas-Kanade failed, failed forward-backward or its window
                               ///< left the image
  int rejected_ransac = 0;     ///< tracked but outliers of the frame-to-frame RANSAC
  int merged = 0;              ///< tracked but closer than min_distance_px to a longer track
  int rejected_edge = 0;       ///< tracked onto an edge: the window's corner ratio fell
                               ///< below min_corner_ratio
  int added = 0;               ///< new features detected in this frame
  int stereo_matched = 0;      ///< features of this frame with a stereo match
  bool rotation_only = false;  ///< the frame pair had too little parallax for the epipolar test
};

/// The features of one stereo frame, in increasing id order (longest tracks first).
struct TrackedFrame {
  std::vector<FeatureObservation> features;
  TrackStats stats;
};

/// Tracks features through a sequence of stereo frames. Deterministic: the same images,
/// rotations, parameters and generator seed give the same output.
class StereoKltTracker {
 public:
  /// `rng` drives the RANSAC hypotheses (pass a named stream of the episode's seed).
  /// Throws InvalidArgument if the window is not odd and at least 5.
  StereoKltTracker(const KltParams& params, const sensors::CameraParams& camera,
                   Rng rng = Rng(0x6b6c74));
  ~StereoKltTracker();
  StereoKltTracker(StereoKltTracker&&) noexcept;
  StereoKltTracker& operator=(StereoKltTracker&&) noexcept;

  /// Tracks the previous frame's features into this one, matches them into the right
  /// image and replenishes empty grid cells with new corners.
  /// `R_cprev_ccur`: rotation of this frame's left camera in the previous frame's
  /// (maps vectors from the current optical frame to the previous one), e.g. from the
  /// integrated gyro; it predicts where each feature moves and fixes the rotation of the
  /// RANSAC. nullptr: no prediction (features start where they were) and
  /// fundamental-matrix RANSAC instead. Precondition: both images of the camera's size.
  TrackedFrame track(const sensors::Image8& left, const sensors::Image8& right,
                     const Mat3* R_cprev_ccur);

  /// Forgets all features (the next frame starts new tracks; ids keep increasing).
  void reset();

  /// Normalised image coordinates (x/z, y/z) of a pixel of either (rectified) camera.
  Vec2 normalized(const Vec2& px) const;

  const KltParams& params() const { return params_; }
  const sensors::CameraParams& camera() const { return camera_; }

 private:
  struct Track {
    std::uint64_t id;
    Vec2 left;   // px
    Vec2 right;  // px; the initial guess of the next stereo match while !has_right
    bool has_right;
    int length;
  };
  struct Frame;  // the images' pyramids and buffers (OpenCV types stay out of this header)

  void trackFromPrevious(const Frame& frame, const Mat3* R_cprev_ccur, TrackStats& stats);
  std::vector<char> ransacInliers(const std::vector<Vec2>& prev, const std::vector<Vec2>& cur,
                                  const Mat3* R_cprev_ccur, bool& rotation_only);
  void mergeClose(TrackStats& stats);
  void detect(Frame& frame, TrackStats& stats);
  void matchStereo(const Frame& frame);
  /// The Lucas-Kanade window about px lies inside the image (else border pixels, which
  /// differ between images, bias the result).
  bool windowInside(const Vec2& px) const;

  KltParams params_;
  sensors::CameraParams camera_;
  Rng rng_;
  std::vector<Track> tracks_;      // the current frame's features, increasing id
  std::unique_ptr<Frame> frames_;  // this and the previous frame; null before the first
  std::uint64_t next_id_ = 0;
};

}  // namespace clb::estimation::klt
