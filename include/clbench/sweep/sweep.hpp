#pragma once
/// \file A sweep: a base experiment expanded over axes of overrides into numbered tasks.
///
/// A sweep file (`configs/sweeps/NAME.yaml`) names a base experiment, overrides applied
/// to every task after its axis values (`set`, so it can adjust a part an axis chose), the axes
/// (each an override key with a list of values), the repeat count (seeds base, base+1, ...) and
/// optional exclusions. Expansion is deterministic: the first axis varies slowest, the repeat
/// fastest; a task's index is its position after exclusions, its id the stableHash of its resolved
/// experiment
/// (`config::toYaml`), so an edited sweep keeps the ids (and results) of unchanged tasks.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "clbench/config/visitor.hpp"
#include "clbench/sim/experiment.hpp"

namespace clb::sweep {

/// One axis: an override key ("trajectory", "speed", "estimator", "imu", "latency",
/// "estimator.drift_percent", ...) and the values it takes, as YAML text.
struct Axis {
  std::string key;
  std::vector<std::string> values;
  void visit(config::Visitor& v);
};

/// Leaves out every task whose axis values match all of `match` ("key=value" each).
struct Exclusion {
  std::vector<std::string> match;
  void visit(config::Visitor& v);
};

/// The sweep file.
struct SweepSpec {
  std::string name = "sweep";
  std::string experiment = "default";  ///< base experiment: a name in experiments/ or a path
                                       ///< (relative to the sweep file)
  std::vector<std::string>
      set;  ///< "a.b=value" overrides applied to every task, after the axis values
  std::vector<Axis> axes;
  int repeats = 1;  ///< seeds seed, seed+1, ... of the base experiment
  std::vector<Exclusion> exclude;
  void visit(config::Visitor& v);
};

/// One episode of the sweep.
struct Task {
  int index = 0;   ///< position in the expansion, 0-based
  std::string id;  ///< 16 hex digits: stableHash of the resolved experiment's YAML
  std::vector<std::pair<std::string, std::string>>
      axis_values;                     ///< (key, value) per axis, plus ("repeat", r)
  std::vector<std::string> overrides;  ///< everything given to `clbench run --set`, in order
  sim::Experiment experiment;          ///< the resolved experiment
  std::string label() const;           ///< "trajectory=s1 estimator=truth repeat=0"
};

/// A loaded and expanded sweep.
struct Sweep {
  SweepSpec spec;
  std::filesystem::path file;             ///< the sweep file, absolute
  std::filesystem::path experiment_file;  ///< the base experiment file, absolute
  std::vector<Task> tasks;
};

/// Loads and expands a sweep file: `source` is a name in `<config root>/sweeps/` or a
/// path. Every task's experiment is loaded, so a bad axis value fails here: the error
/// names the sweep file, the value's line, the axis, the value and the task (a base
/// experiment that does not load with the `set` overrides is blamed on `set`).
/// Throws ConfigError (also when two tasks resolve to the same experiment, or a task's
/// experiment has a latency study, which a sweep cannot run as one episode).
Sweep loadSweep(const std::string& source, const std::filesystem::path& config_root = {});

/// The tasks selected by a shard "I/N" (indices i with i % N == I). Throws InvalidArgument.
std::vector<int> shardIndices(const std::string& shard, int task_count);

}  // namespace clb::sweep
