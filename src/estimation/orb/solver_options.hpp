#pragma once
// Internal to the orb sources: the Ceres solver settings its problems share.
#include <ceres/ceres.h>

namespace clb::estimation::orb {

/// Silent, single-threaded (results must not depend on thread timing), tight tolerances.
inline void quietOptions(ceres::Solver::Options& s, int iterations) {
  s.max_num_iterations = iterations;
  s.num_threads = 1;
  s.logging_type = ceres::SILENT;
  s.minimizer_progress_to_stdout = false;
  s.function_tolerance = 1e-12;
  s.gradient_tolerance = 1e-14;
  s.parameter_tolerance = 1e-12;
}

}  // namespace clb::estimation::orb
