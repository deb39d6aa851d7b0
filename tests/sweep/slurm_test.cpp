#include "clbench/sweep/slurm.hpp"

#include <gtest/gtest.h>

#include "clbench/core/error.hpp"

namespace clb::sweep {
namespace {

SlurmOptions options() {
  SlurmOptions o;
  o.program = "/opt/clbench/bin/clbench";
  o.sweep_file = "/home/u/configs/sweeps/smoke.yaml";
  o.out_dir = "/shared/smoke";
  o.job_name = "clbench-smoke";
  o.task_count = 4;
  return o;
}

bool has(const std::string& text, const std::string& needle) {
  return text.find(needle) != std::string::npos;
}

TEST(Slurm, ScriptIsAJobArrayRunningOneTaskPerElement) {
  const std::string s = slurmScript(options());
  EXPECT_TRUE(s.starts_with("#!/bin/bash\n"));
  EXPECT_TRUE(has(s, "#SBATCH --array=0-3\n"));
  EXPECT_TRUE(has(s, "#SBATCH --job-name=clbench-smoke\n"));
  EXPECT_TRUE(has(s, "#SBATCH --output=/shared/smoke/slurm/%A_%a.out\n"));
  EXPECT_TRUE(
      has(s,
          "exec '/opt/clbench/bin/clbench' sweep run '/home/u/configs/sweeps/smoke.yaml' --out "
          "'/shared/smoke' --task-index \"$SLURM_ARRAY_TASK_ID\" --db "
          "'/shared/smoke/shards'/task_\"$SLURM_ARRAY_TASK_ID\".sqlite --no-progress\n"));
  EXPECT_FALSE(has(s, "--timeout"));
}

TEST(Slurm, OptionsReachTheScript) {
  SlurmOptions o = options();
  o.array_limit = 2;
  o.timeout_s = 600;
  o.sbatch = {"--time=01:00:00", "--partition=cpu"};
  const std::string s = slurmScript(o);
  EXPECT_TRUE(has(s, "#SBATCH --array=0-3%2\n"));
  EXPECT_TRUE(has(s, "#SBATCH --time=01:00:00\n#SBATCH --partition=cpu\n"));
  EXPECT_TRUE(has(s, " --timeout 600 "));
  EXPECT_EQ(slurmMergeCommand(o),
            "'/opt/clbench/bin/clbench' sweep merge --out '/shared/smoke'/results.sqlite "
            "'/shared/smoke'/shards/task_*.sqlite && '/opt/clbench/bin/clbench' sweep report "
            "'/shared/smoke'");
}

TEST(Slurm, RejectsRelativePathsAndEmptyArrays) {
  SlurmOptions o = options();
  o.out_dir = "relative/dir";
  EXPECT_THROW(slurmScript(o), InvalidArgument);
  o = options();
  o.task_count = 0;
  EXPECT_THROW(slurmScript(o), InvalidArgument);
}

}  // namespace
}  // namespace clb::sweep
