#pragma once
/// \file An sbatch script running a sweep as a Slurm job array.
///
/// Array element i runs `clbench sweep run SWEEP --out DIR --task-index i` with its own
/// results database `DIR/shards/task_i.sqlite` (one writer per file, safe on a shared
/// network file system); `clbench sweep merge` combines them afterwards.
#include <filesystem>
#include <string>
#include <vector>

namespace clb::sweep {

struct SlurmOptions {
  std::filesystem::path program;     ///< clbench executable (absolute) the elements run
  std::filesystem::path sweep_file;  ///< absolute
  std::filesystem::path out_dir;     ///< absolute, on a file system every node sees
  std::string job_name;
  int task_count = 0;               ///< array 0..task_count-1
  int array_limit = 0;              ///< at most this many elements at once (%N); 0: no limit
  double timeout_s = 0.0;           ///< per-task limit passed to `sweep run --timeout`; 0: none
  std::vector<std::string> sbatch;  ///< extra "#SBATCH" options, e.g. "--time=01:00:00"
};

/// The script text. Throws InvalidArgument when task_count < 1 or a path is relative.
std::string slurmScript(const SlurmOptions& options);

/// The shell commands that merge the shards and print the report, run after the array.
std::string slurmMergeCommand(const SlurmOptions& options);

}  // namespace clb::sweep
