#pragma once
// Test fixture: the sliding-window navigation state of a known motion's frame.
#include "clbench/dynamics/robot_dynamics.hpp"
#include "clbench/estimation/sliding_window/preintegration.hpp"

namespace clb::testing {

/// Orientation, position and velocity of `f` as a NavState (biases zero).
inline estimation::sliding_window::NavState navStateOf(const dynamics::FrameState& f) {
  estimation::sliding_window::NavState s;
  s.t_ns = f.t_ns;
  s.q_w_i = Quat(f.R_w_f());
  s.p_w = f.T_w_f.translation();
  s.v_w = f.v_w;
  return s;
}

}  // namespace clb::testing
