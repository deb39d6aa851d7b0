// The pool runs a fake `clbench` (a shell script) so that each outcome of a child
// process can be produced on demand: a result, a crash, an error exit, a hang.
#include "clbench/sweep/runner.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "clbench/sweep/results_db.hpp"

namespace clb::sweep {
namespace {
namespace fs = std::filesystem;

fs::path scratch() {
  const fs::path dir = fs::temp_directory_path() / ("clbench_runner_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

/// speed=0.5: writes a summary; 1.0: crashes (SIGSEGV); 1.5: exits 3; 2.0: hangs.
fs::path fakeProgram(const fs::path& dir) {
  const fs::path file = dir / "fake_clbench";
  std::ofstream(file) << R"(#!/bin/sh
args="$*"
out=""
while [ $# -gt 0 ]; do [ "$1" = --out ] && out="$2"; shift; done
case "$args" in
  *speed=0.5*) mkdir -p "$out" && echo '{"status":"ok","failure":null,"tracking":{"rmse_m":0.5}}' > "$out/summary.json" ;;
  *speed=1.0*) kill -SEGV $$ ;;
  *speed=1.5*) echo "something went wrong" >&2; exit 3 ;;
  *speed=2.0*) exec sleep 30 ;;
esac
)";
  fs::permissions(file, fs::perms::owner_all);
  return file;
}

TEST(Runner, EveryOutcomeOfAChildIsRecordedAndTheSweepCompletes) {
  const fs::path dir = scratch();
  const fs::path sweep_file = dir / "outcomes.yaml";
  std::ofstream(sweep_file) << "name: outcomes\naxes:\n  - key: speed\n    values: [0.5, 1.0, 1.5, 2.0]\n";
  const Sweep sweep = loadSweep(sweep_file.string());
  RunOptions o;
  o.out_dir = dir / "out";
  o.program = fakeProgram(dir);
  o.jobs = 4;
  o.timeout_s = 1.5;  // well above the fake's start-up on a loaded machine
  o.progress = false;
  const RunStats st = runSweep(sweep, o);
  EXPECT_EQ(st.selected, 4);
  EXPECT_EQ(st.ok, 1);
  EXPECT_EQ(st.errors, 3);
  EXPECT_LT(st.wall_s, 10.0);  // the hang (sleep 30) was killed at its limit
  const auto rows = ResultsDb(o.out_dir / "results.sqlite").rows();
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0]["task_status"], "ok");
  EXPECT_EQ(rows[0]["tracking.rmse_m"], 0.5);
  EXPECT_EQ(rows[1]["task_failure"], "killed by signal 11 (Segmentation fault)");
  EXPECT_EQ(rows[2]["task_failure"], "exit code 3: something went wrong");
  EXPECT_EQ(rows[3]["task_failure"], "timed out after 1.5 s (killed)");
  for (const auto& r : rows) EXPECT_EQ(r["task_jobs"], 4);

  // resume: the complete task is skipped, the others run again; a selection runs only its tasks
  o.selection = {0, 1, 2};
  const RunStats again = runSweep(sweep, o);
  EXPECT_EQ(again.selected, 3);
  EXPECT_EQ(again.skipped, 1);
  EXPECT_EQ(again.errors, 2);
  o.selection = {4};
  EXPECT_THROW(runSweep(sweep, o), InvalidArgument);
  o.selection.clear();
  o.jobs = 0;
  EXPECT_THROW(runSweep(sweep, o), InvalidArgument);
  fs::remove_all(dir);
}

TEST(Runner, ProgressLineCountsTasks) {
  EXPECT_EQ(progressLine("smoke", 3, 8, 1, 2, 40.0), "sweep smoke  3/8 done  1 failed  2 running  ETA 40 s");
  EXPECT_EQ(progressLine("paper", 0, 540, 0, 2, -1.0), "sweep paper  0/540 done  0 failed  2 running");
  EXPECT_EQ(progressLine("paper", 10, 540, 0, 2, 7200.0), "sweep paper  10/540 done  0 failed  2 running  ETA 2.0 h");
}

}  // namespace
}  // namespace clb::sweep
