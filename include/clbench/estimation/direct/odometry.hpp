#pragma once
/// \file The semi-direct stereo visual odometry of the `direct` estimator (our own
/// implementation after the published SVO 2.0 design, not that program).
///
/// Per frame: sparse image alignment against the last frame (or, while lost, the last
/// keyframe), seeded with a motion prior; feature alignment of the map points that
/// project into the image against their reference keyframes; motion-only Gauss-Newton on
/// the aligned reprojections (Tukey weights); refinement of a few points; depth-filter
/// updates; keyframe selection, and new points from stereo at a keyframe.
///
/// Frames: T_w_c maps the left camera's optical frame (z forward, x right, y down) to the
/// world. Images must be rectified, the right camera `baseline` along the left's +x.
#include <cstdint>
#include <deque>
#include <map>
#include <vector>

#include "clbench/core/geometry.hpp"
#include "clbench/estimation/direct/depth_filter.hpp"
#include "clbench/estimation/direct/direct_params.hpp"
#include "clbench/estimation/direct/feature_alignment.hpp"
#include "clbench/estimation/direct/image_pyramid.hpp"
#include "clbench/estimation/direct/sparse_alignment.hpp"
#include "clbench/estimation/direct/stereo_points.hpp"
#include "clbench/sensors/camera.hpp"
#include "clbench/sensors/image.hpp"

namespace clb::estimation::direct {

/// The outcome of one frame.
struct TrackResult {
  bool tracking = false;  ///< false: lost (no pose), relocalizing or restarting
  SE3 T_w_c = SE3::Identity();
  int features = 0;  ///< aligned features after the pose refinement
};

/// Sizes of the map, for logs and tests.
struct MapStats {
  std::size_t keyframes = 0;
  std::size_t points = 0;
  std::size_t seeds = 0;
  std::int64_t restarts = 0;
};

class DirectOdometry {
 public:
  DirectOdometry(const DirectParams& params, const sensors::CameraParams& camera);

  /// The pose of one stereo frame; `T_w_c_prior` is the motion prior (the first frame's
  /// pose is taken as given and starts the map). Never throws for expected failures.
  /// When it returns tracking, `finishFrame` must follow before the next call.
  TrackResult track(const sensors::StereoCapture& images, const SE3& T_w_c_prior);

  /// The work after the pose (SVO's mapping side): point refinement, depth-filter updates,
  /// the keyframe decision and new stereo points. Returns true when the frame became a
  /// keyframe; does nothing after a lost frame.
  bool finishFrame(const sensors::StereoCapture& images);

  MapStats stats() const;

 private:
  struct Observation {
    std::int64_t keyframe;
    Vec2 px;
  };
  struct MapPoint {
    Vec3 p_w;
    std::vector<Observation> obs;
    int failures = 0;
    int successes = 0;
  };
  struct Feature {
    Vec2 px;  ///< level-0 pixel
    std::int64_t point;
  };
  struct Keyframe {
    std::int64_t id = 0;
    SE3 T_w_c = SE3::Identity();
    Pyramid pyramid;
    std::vector<Feature> features;
    double median_depth = 1.0;  ///< m
  };

  void startMap(const sensors::StereoCapture& images, const SE3& T_w_c);
  TrackResult
  lostFrame();  // books a lost frame; restarts the map when relocalization keeps failing
  void alignFeatures(const SE3& T_w_c);
  void refinePose(const SE3& T_w_c_prior, SE3& T_w_c);
  void refineStructure(const SE3& T_w_c);
  void updateSeeds(const SE3& T_w_c);
  bool needKeyframe(const SE3& T_w_c) const;
  void addKeyframe(const sensors::StereoCapture& images, const SE3& T_w_c);
  void dropOldestKeyframe();
  const Keyframe* findKeyframe(std::int64_t id) const;
  Vec2 project(const Vec3& p_c) const;
  int cellOf(const Vec2& px) const;

  DirectParams params_;
  sensors::CameraParams camera_;
  SparseAligner aligner_;
  StereoDetector detector_;

  std::map<std::int64_t, MapPoint> points_;
  std::deque<Keyframe> keyframes_;  // by increasing id
  std::vector<Seed> seeds_;
  std::int64_t next_point_ = 0, next_keyframe_ = 0, frame_ = 0, restarts_ = 0;
  std::size_t next_seed_ = 0;

  Pyramid cur_, last_;
  Pyramid right_;  // levels 0 and 1 of the right image at a keyframe
  std::vector<Feature> cur_features_, last_features_;
  SE3 last_T_w_c_ = SE3::Identity();
  bool initialized_ = false, have_last_ = false;
  bool pending_ = false;  // a tracked frame waits for finishFrame
  SE3 pending_T_w_c_ = SE3::Identity();
  int lost_frames_ = 0;

  // per-frame buffers
  std::vector<std::vector<std::int64_t>> cells_;
  std::vector<int> cell_order_;
  std::vector<AlignmentPoint> align_points_;
  std::vector<double> errors_;
  std::vector<std::int64_t> doomed_;
};

}  // namespace clb::estimation::direct
