#pragma once
/// \file The map of the `orb` and `gf` SLAM core (orb_slam.hpp), the state its stages share:
/// keyframes and map points, which map (of the atlas of new starts) each keyframe belongs
/// to, the points the last tracked frame saw, and the helpers that keep them consistent
/// (covisibility, point descriptors, point creation, merging and culling).
///
/// Frames: world z up; a keyframe's T_c_w maps the world to its left camera's optical
/// frame (z forward, x right, y down).
#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "clbench/core/geometry.hpp"
#include "clbench/estimation/orb/optimization.hpp"
#include "clbench/estimation/orb/orb_params.hpp"
#include "clbench/sensors/camera.hpp"

namespace clb::estimation::orb {

/// A 256-bit ORB descriptor.
using Descriptor = std::array<std::uint64_t, 4>;
int hamming(const Descriptor& a, const Descriptor& b);

struct MapPoint {
  Vec3 p_w = Vec3::Zero();      ///< m, world
  Descriptor descriptor{};      ///< the observation descriptor nearest all others
  Vec3 normal = Vec3::UnitZ();  ///< mean unit viewing direction (camera to point), world
  double max_distance = 0.0;    ///< m, scale-invariance range of the descriptor
  double min_distance = 0.0;    ///< m
  std::vector<std::pair<int, int>> observations;  ///< (keyframe, keypoint)
  int first_keyframe = 0;
  int visible = 1;  ///< frames whose view it fell in
  int found = 1;    ///< frames it was matched in
  bool bad = false;
  bool temporary = false;           ///< a last-frame stereo point, for one frame's tracking only
  std::int64_t local_stamp = -1;    ///< last local-map search it joined
  std::int64_t visible_stamp = -1;  ///< last frame it was counted visible
};

struct KeyFrame {
  std::int64_t frame = 0;
  int map = 0;  ///< the map it belongs to: a new start begins a new one (the old ones are not
                ///< tracked against until a loop candidate merges them)
  SE3 T_c_w = SE3::Identity();
  TiltPrior tilt;  ///< the IMU-propagated tilt at capture (local bundle adjustment keeps the map
                   ///< level with it)
  std::vector<cv::KeyPoint> keypoints;
  std::vector<Descriptor> descriptors;
  std::vector<float> right_x;  ///< px, < 0: no stereo match
  std::vector<float> depth;    ///< m, < 0: no stereo match
  std::vector<int> points;     ///< map point of each keypoint, -1: none
  Vec3 center() const { return T_c_w.inverse().translation(); }
  Vec3 axis() const { return T_c_w.linear().row(2).transpose(); }  ///< optical axis in the world
};

/// The keyframes and map points of all maps (the atlas): the stages (tracking, local
/// mapping, loop closing) read and change them directly; the methods are the operations
/// more than one stage needs. Indices into `keyframes` and `points` are stable (nothing is
/// erased: a culled point is marked bad), except that tracking appends its temporary points
/// for one frame and removes them again.
class Map {
 public:
  /// Keeps references to `params` and `camera`, which must outlive it.
  Map(const OrbParams& params, const sensors::CameraParams& camera);
  Map(const Map&) = delete;
  Map& operator=(const Map&) = delete;

  std::vector<KeyFrame> keyframes;
  std::vector<MapPoint> points;
  int current = 0;  ///< the current map (KeyFrame::map)
  /// map points tracked in the last tracked frame (after a keyframe or a loop: its points),
  /// the seed of the next frame's local map
  std::vector<int> last_points;

  /// The map points of `window` (keyframes), each once, in order.
  std::vector<int> pointsOf(const std::vector<int>& window) const;
  /// (keyframe, shared points), most first.
  std::vector<std::pair<int, int>> covisible(int keyframe) const;
  void updatePointDescriptor(MapPoint& p) const;
  /// The point is bad and leaves the keyframes that saw it.
  void markBad(int point);
  /// Point `drop` joins `keep` (its observations, counts) and is bad.
  void replacePoint(int drop, int keep);
  /// A new map point from the stereo depth of keypoint `keypoint` of keyframe `kf_id`.
  int createPoint(const KeyFrame& kf, int kf_id, int keypoint);
  /// The keypoint as an observation, whitened by its pyramid level (right_x < 0: monocular).
  ImageObservation observation(const cv::KeyPoint& kp, double right_x) const;

 private:
  const OrbParams& params_;
  const sensors::CameraParams& camera_;
};

}  // namespace clb::estimation::orb
