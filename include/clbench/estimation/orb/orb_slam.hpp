#pragma once
/// \file The visual SLAM core of `orb` and `gf` (our own implementation after the ORB-SLAM2
/// stereo design and Zhao & Vela's good-feature variant, not those programs): a map of
/// keyframes and map points built from stereo ORB features, tracking of each frame against
/// the local map from a motion prediction, keyframe insertion, point culling, covisibility,
/// local bundle adjustment, map reuse near the predicted pose and relocalization.
///
/// Frames: world z up; T_w_c maps the left camera's optical frame (z forward, x right,
/// y down) to the world. The caller supplies a predicted T_w_c for each frame (from the
/// fusion filter's IMU propagation) and gets the tracked T_w_c back.
#include <array>
#include <cstdint>
#include <deque>
#include <functional>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "clbench/core/geometry.hpp"
#include "clbench/core/random.hpp"
#include "clbench/estimation/orb/optimization.hpp"
#include "clbench/estimation/orb/orb_params.hpp"
#include "clbench/estimation/orb/stereo_features.hpp"
#include "clbench/sensors/image.hpp"

namespace clb::estimation::orb {

/// A 256-bit ORB descriptor.
using Descriptor = std::array<std::uint64_t, 4>;
int hamming(const Descriptor& a, const Descriptor& b);

/// How far the image moved between two frames: the median distance (px) from each
/// keypoint of `b` to the keypoint of `a` on the same pyramid level within `radius_px`
/// with the nearest descriptor (Hamming distance at most 50). Infinite when fewer than
/// half of b's keypoints (or fewer than 10) find one: too much changed to tell.
double medianKeypointMotion(const std::vector<cv::KeyPoint>& a, const std::vector<Descriptor>& da,
                            const std::vector<cv::KeyPoint>& b, const std::vector<Descriptor>& db,
                            double radius_px);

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
  bool at_rest = false;    ///< failed, but the image stood still over the last rest_window_frames
                           ///< frames (rest_max_motion_px)
  int keypoints = 0;       ///< left keypoints
  int stereo = 0;          ///< keypoints with a stereo match (0 while lazy stereo skipped it)
  int candidates = 0;      ///< local map points projected into the image (last search)
  int matched = 0;         ///< of them matched to a keypoint (last search)
  int temporary_matched = 0;  ///< of the matched, the last frame's temporary points (last search)
  /// a loop closure corrected the map after the pose was ready: the estimate's world
  /// frame moves, new T_w_c = world_correction * old (the outcome's T_w_c is in the old one)
  std::optional<SE3> world_correction;
};

/// Thread CPU time per stage, summed over the frames (for timing logs).
struct StageTimes {
  double detect_ms = 0.0;   ///< left ORB
  double stereo_ms = 0.0;   ///< right ORB and stereo matching
  double track_ms = 0.0;    ///< local map, selection, projection search, pose-only optimization
  double mapping_ms = 0.0;  ///< keyframe, culling, local bundle adjustment
  double reloc_ms = 0.0;    ///< relocalization
  std::int64_t frames = 0;
  std::int64_t keyframes = 0;
  std::int64_t restarts = 0;  ///< new starts after reinit_after_failures failed frames
  std::int64_t loops = 0;     ///< loop closures
  std::int64_t merges = 0;    ///< maps merged into an older one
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

class OrbSlam {
 public:
  /// `budget` > 0 with a `selector`: good-feature matching (gf); `lazy_stereo`: the right
  /// image is matched only when the pose is ready and mapping needs it.
  OrbSlam(const OrbParams& params, const sensors::CameraParams& camera, Rng rng, int budget = 0,
          CandidateSelector selector = {}, bool lazy_stereo = false);

  /// Tracks one frame from the predicted T_w_c; calls `ready()` exactly once, as soon as
  /// the outcome's pose is final (the map upkeep follows).
  /// With `heading` (the gyro's), the frame's heading prior is its camera orientation, with
  /// its std dev added to heading_prior_sigma_deg; without, the frame has no heading prior.
  TrackOutcome process(const sensors::StereoImages& images, std::int64_t frame,
                       const SE3& T_w_c_predicted, const std::optional<HeadingReference>& heading,
                       const std::function<void()>& ready);

  const std::vector<KeyFrame>& keyframes() const { return keyframes_; }
  const std::vector<MapPoint>& points() const { return points_; }
  const StageTimes& times() const { return times_; }

 private:
  struct Frame;
  Frame makeFrame(const StereoFeatures& f) const;
  void addStereo(Frame& frame, const sensors::StereoImages& images);
  void addTemporaryPoints();
  void dropTemporaryPoints(Frame& frame);
  void rememberLastFrame(const Frame& frame, bool keyframe);
  bool trackLocalMap(Frame& frame, const SE3& T_c_w_predicted, double radius_px,
                     std::int64_t stamp);
  int last_candidates_ = 0, last_matched_ = 0, last_temporary_matched_ = 0,
      last_inliers_ = 0;  ///< of the last trackLocalMap call (diagnostics)
  bool relocalize(Frame& frame, const SE3& T_c_w_predicted, std::int64_t stamp);
  /// m: how far from the prediction a relocalized pose may be at frame `stamp`
  double relocalizationBoundM(std::int64_t stamp) const;
  std::vector<int> localKeyframes(const SE3& T_w_c_predicted) const;
  std::vector<int> pointsOf(
      const std::vector<int>& keyframes) const;  ///< their map points, each once, in order
  std::vector<std::pair<int, int>> covisible(
      int keyframe) const;  ///< (keyframe, shared points), most first
  bool needKeyframe(const Frame& frame) const;
  void insertKeyframe(const Frame& frame, std::int64_t index, bool adjust = true);
  void updatePointDescriptor(MapPoint& p) const;
  void cullRecentPoints();
  void localBundleAdjustment(int keyframe);
  void markBad(int point);
  void fuseDuplicates(Frame& frame);
  void replacePoint(int drop, int keep);
  int createPoint(const KeyFrame& kf, int kf_id, int keypoint);
  /// The keypoint as an observation, whitened by its pyramid level (right_x < 0: monocular).
  ImageObservation observation(const cv::KeyPoint& kp, double right_x) const;
  /// Stereo keypoints matched by descriptor to map points `points` (radius_px > 0: only
  /// keypoints within radius_px of the point's projection from T_c_w0, with the projection
  /// search's distance and ratio; else all, with relocalization's), aligned by RANSAC over
  /// 3-point rigid alignments and refined by pose-only optimization (with `tilt`); nullopt
  /// with fewer than `min_inliers` at any step (the counts so far stay, for diagnostics).
  struct PointAlignment {
    bool ok = false;  ///< min_inliers met at every step
    SE3 T_c_w = SE3::Identity();
    std::vector<int> keypoint, point;  ///< the matches
    int ransac_inliers = 0;            ///< of the best 3-point alignment
    std::vector<bool> inlier;          ///< per match, after pose-only optimization
    int inliers = 0;
  };
  PointAlignment alignToPoints(const std::vector<cv::KeyPoint>& keypoints,
                               const std::vector<Descriptor>& descriptors,
                               const std::vector<float>& depth, const std::vector<float>& right_x,
                               const std::vector<int>& points, const TiltPrior& tilt,
                               const SE3& T_c_w0, int min_inliers, double radius_px);
  /// Loop closure after keyframe `keyframe` was inserted: the correction new = T * old of
  /// the world frame, or nullopt when no loop was closed.
  std::optional<SE3> closeLoop(int keyframe);
  /// Pose graph from `candidate` on, the loop edge from `matches`, then the matches merged.
  void correctLoop(int keyframe, int candidate, const PointAlignment& matches);
  /// The current map moved rigidly by `T_new_old` (world correction) onto the older map of
  /// `candidate` and relabelled as it, then the matches merged.
  void mergeMaps(int keyframe, int candidate, const SE3& T_new_old, const PointAlignment& matches);
  /// A loop's inlier matches become one landmark each (the new keyframe's point joins the
  /// old one), then local bundle adjustment around `keyframe`.
  void joinLoopMatches(int keyframe, const PointAlignment& matches);
  int last_loop_keyframe_ = -1000000;

  OrbParams params_;
  sensors::CameraParams camera_;
  OrbStereoExtractor extractor_;
  Rng rng_;
  int budget_;
  CandidateSelector selector_;
  bool lazy_stereo_;
  std::vector<KeyFrame> keyframes_;
  std::vector<MapPoint> points_;
  std::vector<int> recent_points_;
  std::vector<int> last_points_;  ///< map points tracked in the last tracked frame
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
  std::size_t temp_begin_ = 0;    ///< points_ from here on are temporary (this frame's tracking)
  std::int64_t local_calls_ = 0;  ///< local-map searches so far
  int frames_since_keyframe_ = 0;
  struct RecentFrame {
    std::vector<cv::KeyPoint> keypoints;
    std::vector<Descriptor> descriptors;
  };
  std::deque<RecentFrame>
      recent_;  ///< the last rest_window_frames frames' keypoints, oldest first (the rest test)
  int failures_ = 0;  ///< failed frames in a row
  std::int64_t last_tracked_frame_ =
      -1;        ///< index of the last tracked or relocalized frame (the relocalization bound)
  int map_ = 0;  ///< the current map (KeyFrame::map)
  StageTimes times_;
};

}  // namespace clb::estimation::orb
