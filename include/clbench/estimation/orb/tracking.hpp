#pragma once
/// \file The tracking stage of the `orb` and `gf` SLAM core (orb_slam.hpp): each frame's
/// features (stereo lazily with `lazy_stereo`), its pose from the local map searched from
/// the motion prediction (the last frame's stereo points joining as temporary points, the
/// good-feature selection under a matching budget), the quality test, relocalization
/// against the current map's keyframes, the new start after failures, and the rest test.
///
/// Frames: world z up; T_w_c maps the left camera's optical frame (z forward, x right,
/// y down) to the world.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "clbench/core/geometry.hpp"
#include "clbench/estimation/orb/frame.hpp"
#include "clbench/estimation/orb/map.hpp"
#include "clbench/estimation/orb/orb_params.hpp"
#include "clbench/estimation/orb/point_alignment.hpp"
#include "clbench/estimation/orb/stage_times.hpp"
#include "clbench/estimation/orb/stereo_features.hpp"
#include "clbench/sensors/camera.hpp"
#include "clbench/sensors/image.hpp"

namespace clb::estimation::orb {

/// What became of one frame.
enum class TrackState {
  kInitializing,  ///< no map yet (too few stereo points)
  kTracked,       ///< the pose passed the quality test
  kRelocalized,   ///< tracked after relocalization against the keyframes
  kFailed,        ///< no pose this frame
};

struct TrackOutcome {
  TrackState state = TrackState::kInitializing;
  SE3 T_w_c = SE3::Identity();  ///< when tracked or relocalized
  int inliers =
      0;  ///< pose-only inliers (failed: of the last search's pose, which the quality test refused)
  double offset_m = -1.0;  ///< m, the last search's pose from the prediction; < 0: no pose (too few
                           ///< matches or inliers)
  bool keyframe = false;   ///< a keyframe was inserted
  int keypoints = 0;       ///< left keypoints
  int stereo = 0;          ///< keypoints with a stereo match (0 while lazy stereo skipped it)
  int candidates = 0;      ///< local map points projected into the image (last search)
  int matched = 0;         ///< of them matched to a keypoint (last search)
  int temporary_matched = 0;  ///< of the matched, the last frame's temporary points (last search)
  /// a loop closure corrected the map after the pose was ready: the estimate's world
  /// frame moves, new T_w_c = world_correction * old (the outcome's T_w_c is in the old one)
  std::optional<SE3> world_correction;
};

/// Selects the order in which projected map-point candidates are matched: indices into
/// `candidates`, most informative first, at most `budget`. The good-feature design passes
/// one; without it all candidates are matched.
struct Candidate {
  int point = 0;
  Vec3 p_c = Vec3::Zero();  ///< m, in the predicted camera frame
  Vec2 uv = Vec2::Zero();   ///< px, predicted
  int level = 0;            ///< predicted pyramid level
};
using CandidateSelector =
    std::function<std::vector<int>(const std::vector<Candidate>& candidates, int budget)>;

/// A heading that does not drift with the map: the camera's orientation from the gyro
/// alone (FusedPoseEstimator::gyroReference) and its std dev.
struct HeadingReference {
  Mat3 R_w_c = Mat3::Identity();
  double sigma_rad = 0.0;
};

/// Tracks each frame against the map; OrbSlam::process calls its steps in order.
class Tracking {
 public:
  /// Keeps references to all but `budget`, `selector` and `lazy_stereo` (see OrbSlam),
  /// which must outlive it.
  Tracking(Map& map, PointAligner& aligner, StageTimes& times, const OrbParams& params,
           const sensors::CameraParams& camera, int budget, CandidateSelector selector,
           bool lazy_stereo);
  Tracking(const Tracking&) = delete;
  Tracking& operator=(const Tracking&) = delete;

  /// The frame's left features and its tilt (and heading) prior from the prediction; its
  /// stereo matches too unless they are lazy and there is a map.
  Frame newFrame(const sensors::StereoCapture& images, const SE3& T_w_c_predicted,
                 const std::optional<HeadingReference>& heading);
  /// Without a map: whether the frame has the stereo points to start one at the predicted
  /// pose (then the frame and `out` have it; the caller inserts the keyframe).
  bool initialize(Frame& frame, std::int64_t index, const SE3& T_w_c_predicted, TrackOutcome& out);
  /// The frame's pose from the local map, or by relocalization; `out` has the pose (or,
  /// failed, the last search's counts); false when it failed.
  bool track(Frame& frame, const sensors::StereoCapture& images, std::int64_t index,
             const SE3& T_w_c_predicted, TrackOutcome& out);
  /// After a failed frame: whether a new start is due (`reinit_after_failures` failed frames
  /// in a row and the stereo points for a map), then the frame is at the predicted pose
  /// without matches; the caller starts the new map and calls newStartMade.
  bool newStartDue(Frame& frame, const sensors::StereoCapture& images, const SE3& T_w_c_predicted);
  void newStartMade(std::int64_t index);
  /// After a tracked frame: its map points seed the next frame's local map, its stereo
  /// matches (lazily, here) its temporary points.
  void keepFrame(Frame& frame, const sensors::StereoCapture& images);
  /// The frame's stereo keypoints that are not map points (after a keyframe: those it did
  /// not map) become the next frame's temporary points.
  void rememberLastFrame(const Frame& frame, bool keyframe);
  /// The map's world frame moved (a committed loop correction, new = T_new_old * old): the
  /// last frame's stereo points move with it.
  void moveWorld(const SE3& T_new_old);
  /// On every way out: the per-frame counts and the rest test; the frame's keypoints then
  /// join the recent frames of later rest tests (the frame is not used after this).
  void finish(Frame& frame, TrackOutcome& out);

 private:
  void addStereo(Frame& frame, const sensors::StereoCapture& images);
  /// The frame's stereo points within max_point_depth_m.
  int mappable(const Frame& frame) const;
  void addTemporaryPoints();
  void dropTemporaryPoints(Frame& frame);
  bool trackLocalMap(Frame& frame, const SE3& T_c_w_predicted, double radius_px,
                     std::int64_t stamp);
  bool relocalize(Frame& frame, const SE3& T_c_w_predicted, std::int64_t stamp);
  /// m: how far from the prediction a relocalized pose may be at frame `stamp`
  double relocalizationBoundM(std::int64_t stamp) const;
  std::vector<int> localKeyframes(const SE3& T_w_c_predicted) const;

  Map& map_;
  PointAligner& aligner_;
  StageTimes& times_;
  const OrbParams& params_;
  const sensors::CameraParams& camera_;
  OrbStereoExtractor extractor_;
  int budget_;
  CandidateSelector selector_;
  bool lazy_stereo_;
  int last_candidates_ = 0, last_matched_ = 0, last_temporary_matched_ = 0,
      last_inliers_ = 0;  ///< of the last trackLocalMap call (diagnostics)
  /// The last tracked frame's stereo keypoints that are not map points: world point and
  /// descriptor (the published stereo design's visual-odometry points).
  struct LastStereoPoint {
    Vec3 p_w;
    Descriptor descriptor;
    double distance;  ///< m, from that frame's camera
    int octave;
    Vec3 normal;
  };
  std::vector<LastStereoPoint> last_stereo_;
  std::size_t temp_begin_ = 0;    ///< map points from here on are temporary (this frame's tracking)
  std::int64_t local_calls_ = 0;  ///< local-map searches so far
  int failures_ = 0;              ///< failed frames in a row
  std::int64_t last_tracked_frame_ =
      -1;  ///< index of the last tracked or relocalized frame (the relocalization bound)
};

}  // namespace clb::estimation::orb
