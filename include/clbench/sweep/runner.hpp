#pragma once
/// \file Running a sweep's tasks on a local pool of child processes.
///
/// Each task is one child process, `PROGRAM run EXPERIMENT --set ... --out
/// DIR/tasks/ID`, its output in `DIR/logs/ID.log`. A child that crashes, aborts, exits
/// non-zero or outlives the time limit (then killed) is a task with status "error" and
/// its reason; the sweep goes on. A task whose run directory is complete (every file of
/// a run directory, and a summary.json that parses: `runDirectoryProblem`) is skipped
/// (run directories are written atomically, so killing the sweep loses nothing
/// finished); with `keep_recorded`, so is one the database records as finished by this
/// build. The parent is the only writer of its results database: it holds the
/// database's lock (`lockDatabase`) for the whole run, so a second `sweep run` on the
/// same database fails at once. Before the first task, a run measures the machine's render
/// bench (`PROGRAM bench render`, see `renderBench`) and records it, the host, its cores and
/// the build in the database's table `runs`.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "clbench/sweep/sweep.hpp"

namespace clb::sweep {

struct RunOptions {
  std::filesystem::path out_dir;  ///< the sweep directory
  std::filesystem::path db;       ///< results database; empty: out_dir/results.sqlite
  std::filesystem::path program;  ///< the clbench executable the children run
  int jobs = 1;                   ///< children at once, >= 1
  std::vector<int> selection;     ///< task indices to run; empty: every task
  double timeout_s = 0.0;         ///< s, wall-time limit per task; 0: none
  bool progress = true;           ///< progress line (drawn on a terminal only)
  bool render_bench = true;       ///< measure the render bench before the first task
  /// A task whose run directory is missing or incomplete but whose row in the database is
  /// ok or failed and was written by this build (`version.git` equal to gitRevision())
  /// counts as done: a database carried from another machine or an earlier session
  /// resumes there without its run directories. A row of another build runs again.
  bool keep_recorded = false;
};

struct RunStats {
  int selected = 0;  ///< tasks in the selection
  int skipped = 0;   ///< already complete (or recorded, with keep_recorded)
  int ok = 0;        ///< ran, episode ok
  int failed = 0;    ///< ran, episode failed (track loss, divergence, ...: summary status "failed")
  int errors = 0;    ///< crashed, aborted, timed out or exited non-zero
  double wall_s = 0.0;
};

/// The run directory of `task` in the sweep directory `out_dir`: out_dir/tasks/ID.
std::filesystem::path taskDirectory(const std::filesystem::path& out_dir, const Task& task);

/// Empty when `run_dir` is a complete run directory: it holds every file of
/// sim::runDirectoryFiles() and its summary.json reads back (sim::readSummary). Otherwise
/// what is wrong, e.g. "no run directory", "missing latency.csv, trajectory.png in DIR",
/// "PATH/summary.json is not valid JSON (...)", "PATH/summary.json is not a clbench
/// summary (status: missing)".
std::string runDirectoryProblem(const std::filesystem::path& run_dir);

/// What `program bench render --experiment EXPERIMENT_FILE --repeats 1` printed (its JSON
/// line: `ms_per_stereo_pair`, the thread CPU time per stereo pair, and the rest), its
/// output in `log_dir/render_bench.log`; null, with a warning, when it failed.
nlohmann::json renderBench(const std::filesystem::path& program,
                           const std::filesystem::path& experiment_file,
                           const std::filesystem::path& log_dir);

/// The executable of the running process (/proc/self/exe).
std::filesystem::path selfExecutable();

/// Cores not busy: hardware threads minus the 1-minute load average (may be < 0).
double freeCores();

/// The progress line: "sweep NAME  3/8 done  1 failed  2 running  ETA 40 s" (no ETA when
/// `eta_s` < 0). "failed" counts episode failures and errors.
std::string progressLine(const std::string& sweep_name, int done, int total, int failed,
                         int running, double eta_s);

/// The fixed and axis columns of a task's database row (see results_db.hpp).
nlohmann::json taskRow(const Sweep& sweep, const Task& task, const std::filesystem::path& out_dir);

/// Runs the selected tasks of `sweep`. Throws InvalidArgument for a bad selection or
/// options, FileError when the sweep directory or database cannot be written or another
/// process holds the database's lock (before any task runs).
RunStats runSweep(const Sweep& sweep, const RunOptions& options);

}  // namespace clb::sweep
