#pragma once
/// \file What a sweep will cost before it runs: each task's planned simulated time (its
/// episode's start phase and desired trajectory, sim::plannedEndNs) times the wall time
/// per simulated second that its estimator took in a results database of earlier runs
/// (`sweep run` on the machine the estimate is for: its task_wall_s over timing.sim_s).
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "clbench/sweep/sweep.hpp"

namespace clb::sweep {

/// One estimator's share of a sweep.
struct EstimatorCost {
  std::string estimator;
  int tasks = 0;       ///< of the sweep
  double sim_s = 0.0;  ///< s, their planned simulated time
  int measured = 0;    ///< finished tasks (ok or failed) of the database with this estimator
  double wall_per_sim_s = 0.0;  ///< their summed task_wall_s over their summed timing.sim_s
  double load1 = 0.0;           ///< median load average of the machine as they started
  double wall_s = 0.0;          ///< s, estimated: sim_s x wall_per_sim_s (0 without `measured`)
};

struct SweepEstimate {
  std::string sweep;
  int sweep_tasks = 0;                    ///< all of the sweep's tasks
  bool unfinished_only = false;           ///< of the tasks the database has not finished
  std::vector<EstimatorCost> estimators;  ///< in the order the sweep's tasks first use them
  double sim_s = 0.0;                     ///< s, all tasks
  double wall_s = 0.0;                    ///< s, one task after another (measured estimators)
  bool complete = true;                   ///< every estimator has a measurement

  /// The tasks the estimate covers: its estimators' tasks.
  int tasks() const {
    int n = 0;
    for (const EstimatorCost& c : estimators) n += c.tasks;
    return n;
  }
};

/// Which of a sweep's tasks an estimate covers.
enum class EstimateTasks {
  kAll,
  kUnfinished,  ///< those the database does not record as ok or failed (by task id): what
                ///< `sweep run --keep-recorded` on it has left to run
};

/// The estimate of `sweep` from the rows of a results database (ResultsDb::rows()).
SweepEstimate estimateSweep(const Sweep& sweep, const std::vector<nlohmann::json>& rows,
                            EstimateTasks which = EstimateTasks::kAll);

/// A Markdown table, one row per estimator, and the totals: one task after another and on
/// `jobs` tasks at once (the serial time over `jobs`: a bound that packing and shared
/// cores only raise). Throws InvalidArgument when jobs < 1.
std::string formatEstimate(const SweepEstimate& estimate, int jobs);

}  // namespace clb::sweep
