#include "clbench/estimation/orb/orb_slam.hpp"

#include <utility>

#include "stage_timer.hpp"

namespace clb::estimation::orb {

OrbSlam::OrbSlam(const OrbParams& params, const sensors::CameraParams& camera, Rng rng, int budget,
                 CandidateSelector selector, bool lazy_stereo)
    : params_(params),
      camera_(camera),
      map_(params_, camera_),
      aligner_(map_, params_, camera_, rng),
      tracking_(map_, aligner_, times_, params_, camera_, budget, std::move(selector), lazy_stereo),
      local_mapping_(map_, times_, params_, camera_, budget),
      loop_closing_(map_, local_mapping_, aligner_, times_, params_) {}

TrackOutcome OrbSlam::process(const sensors::StereoCapture& images, std::int64_t index,
                              const SE3& T_w_c_predicted,
                              const std::optional<HeadingReference>& heading,
                              const std::function<void()>& ready) {
  ++times_.frames;
  Frame frame = tracking_.newFrame(images, T_w_c_predicted, heading);
  TrackOutcome out;
  if (map_.keyframes.empty()) {
    const bool started = tracking_.initialize(frame, index, T_w_c_predicted, out);
    ready();
    if (started) {
      StageTimer timer(times_.mapping_ms);
      local_mapping_.insertKeyframe(frame, index);
      tracking_.rememberLastFrame(frame, true);
      out.keyframe = true;
    }
  } else if (tracking_.track(frame, images, index, T_w_c_predicted, out)) {
    ready();
    upkeep(frame, images, index, out);
  } else {
    ready();
    if (tracking_.newStartDue(frame, images, T_w_c_predicted)) {
      StageTimer timer(times_.mapping_ms);
      ++map_.current;  // the old map and the new start disagree by the drift: never mix them
      local_mapping_.insertKeyframe(frame, index, /*adjust=*/false);
      tracking_.rememberLastFrame(frame, true);
      out.keyframe = true;
      tracking_.newStartMade(index);
      ++times_.restarts;
    }
  }
  tracking_.finish(frame, out);
  return out;
}

void OrbSlam::upkeep(Frame& frame, const sensors::StereoCapture& images, std::int64_t index,
                     TrackOutcome& out) {
  local_mapping_.frameTracked(frame);
  tracking_.keepFrame(frame, images);
  if (local_mapping_.needKeyframe(frame)) {
    StageTimer timer(times_.mapping_ms);
    local_mapping_.insertKeyframe(frame, index);
    out.keyframe = true;
    if (const std::optional<SE3> correction =
            loop_closing_.closeLoop(static_cast<int>(map_.keyframes.size()) - 1)) {
      out.world_correction = correction;
      frame.T_c_w = map_.keyframes.back().T_c_w;  // the last-frame points follow the corrected map
    }
  }
  StageTimer timer(times_.mapping_ms);
  tracking_.rememberLastFrame(frame, out.keyframe);
}

}  // namespace clb::estimation::orb
