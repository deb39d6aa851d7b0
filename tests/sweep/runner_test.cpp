// The pool runs a fake `clbench` (a shell script) so that each outcome of a child
// process can be produced on demand: a result, a crash, an error exit, a hang.
#include "clbench/sweep/runner.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "clbench/core/files.hpp"
#include "clbench/sim/run_directory.hpp"
#include "clbench/sweep/results_db.hpp"

namespace clb::sweep {
namespace {
namespace fs = std::filesystem;

/// A complete summary.json (one line) with tracking RMSE `rmse_m`, as a fake child writes it.
std::string fakeSummary(double rmse_m) {
  sim::Summary s;
  s.status = "ok";
  s.tracking.rmse_m = rmse_m;
  s.estimation.alignment = "posyaw";
  return s.toJson().dump();
}

fs::path scratch() {
  const fs::path dir =
      fs::temp_directory_path() / ("clbench_runner_test_" + std::to_string(::getpid()));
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
  *speed=0.5*) mkdir -p "$out" && echo ')" +
                             fakeSummary(0.5) + R"(' > "$out/summary.json"
               for f in config.yaml desired.tum actual.tum estimate.tum latency.csv events.log trajectory.png; do
                 echo x > "$out/$f"; done ;;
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
  std::ofstream(sweep_file)
      << "name: outcomes\naxes:\n  - key: speed\n    values: [0.5, 1.0, 1.5, 2.0]\n";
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

/// A fake `clbench` that writes a whole run directory for every task and appends its
/// --out to runs.log beside itself.
fs::path completeProgram(const fs::path& dir) {
  const fs::path file = dir / "complete_clbench";
  std::ofstream(file) << R"(#!/bin/sh
out=""
while [ $# -gt 0 ]; do [ "$1" = --out ] && out="$2"; shift; done
mkdir -p "$out"
echo ')" + fakeSummary(0.25) +
                             R"(' > "$out/summary.json"
for f in config.yaml desired.tum actual.tum estimate.tum latency.csv events.log trajectory.png; do echo x > "$out/$f"; done
echo "$out" >> ")" + (dir / "runs.log").string() +
                             R"("
)";
  fs::permissions(file, fs::perms::owner_all);
  return file;
}

/// How often the fake ran `task` (lines of runs.log naming its run directory).
int runsOf(const fs::path& dir, const fs::path& run_dir) {
  std::ifstream in(dir / "runs.log");
  int n = 0;
  for (std::string line; std::getline(in, line);) n += line == run_dir.string() ? 1 : 0;
  return n;
}

struct TwoTasks {
  fs::path dir = scratch();
  Sweep sweep;
  RunOptions o;
  TwoTasks() {
    const fs::path file = dir / "two.yaml";
    std::ofstream(file) << "name: two\naxes:\n  - key: speed\n    values: [0.5, 0.7]\n";
    sweep = loadSweep(file.string());
    o.out_dir = dir / "out";
    o.program = completeProgram(dir);
    o.progress = false;
    o.render_bench = false;  // the fake knows only `run`
  }
  ~TwoTasks() { fs::remove_all(dir); }
  fs::path runDir(int i) const {
    return taskDirectory(o.out_dir, sweep.tasks[static_cast<std::size_t>(i)]);
  }
};

TEST(Runner, ATaskWithAMissingFileIsIncompleteForStatusAndResume) {
  TwoTasks t;
  ASSERT_EQ(runSweep(t.sweep, t.o).ok, 2);
  EXPECT_EQ(runDirectoryProblem(t.runDir(0)), "");
  fs::remove(t.runDir(0) / "latency.csv");  // e.g. a second writer's half-moved directory
  EXPECT_EQ(runDirectoryProblem(t.runDir(0)), "missing latency.csv in " + t.runDir(0).string());

  const auto states =
      taskStates(t.sweep, ResultsDb(t.o.out_dir / "results.sqlite").rows(), t.o.out_dir);
  EXPECT_EQ(states[0].status, "incomplete");
  EXPECT_NE(states[0].failure.find("latency.csv"), std::string::npos) << states[0].failure;
  EXPECT_EQ(states[1].status, "ok");

  const RunStats again = runSweep(t.sweep, t.o);
  EXPECT_EQ(again.skipped, 1);
  EXPECT_EQ(again.ok, 1);
  EXPECT_EQ(runsOf(t.dir, t.runDir(0)), 2);  // ran again
  EXPECT_EQ(runsOf(t.dir, t.runDir(1)), 1);
  EXPECT_TRUE(sim::missingRunFiles(t.runDir(0)).empty());
}

TEST(Runner, ACorruptOrEmptySummaryIsWarnedAboutByPathAndRunAgain) {
  TwoTasks t;
  ASSERT_EQ(runSweep(t.sweep, t.o).ok, 2);
  for (const fs::path& db : {t.o.out_dir / "results.sqlite", t.dir / "fresh.sqlite"}) {
    SCOPED_TRACE(
        db.string());  // with the rows of the first run, and with none (the row is then recovered)
    t.o.db = db;
    writeFileAtomic(t.runDir(0) / "summary.json", "");
    writeFileAtomic(t.runDir(1) / "summary.json", "{\"status\": \"ok\", \"tracking\": {");
    EXPECT_EQ(runDirectoryProblem(t.runDir(0)),
              (t.runDir(0) / "summary.json").string() + " is empty");
    ::testing::internal::CaptureStderr();
    const RunStats again = runSweep(t.sweep, t.o);
    const std::string err = ::testing::internal::GetCapturedStderr();
    EXPECT_EQ(again.skipped, 0);
    EXPECT_EQ(again.ok, 2);
    EXPECT_NE(err.find((t.runDir(0) / "summary.json").string() + " is empty"), std::string::npos)
        << err;
    EXPECT_NE(err.find((t.runDir(1) / "summary.json").string() + " is not valid JSON"),
              std::string::npos)
        << err;
    const auto rows = ResultsDb(db).rows();
    ASSERT_EQ(rows.size(), 2u);
    for (const auto& r : rows) EXPECT_EQ(r["tracking.rmse_m"], 0.25);
  }
}

TEST(Runner, ASummaryWithoutAStatusStringIsIncomplete) {
  TwoTasks t;
  ASSERT_EQ(runSweep(t.sweep, t.o).ok, 2);
  for (const char* text : {"[1, 2]", "{\"status\": 3}", "{\"tracking\": {}}"}) {
    writeFileAtomic(t.runDir(0) / "summary.json", text);
    EXPECT_NE(runDirectoryProblem(t.runDir(0)), "") << text;
  }
  // a complete summary but for one field: the problem names the file and the field
  nlohmann::json broken = nlohmann::json::parse(fakeSummary(0.25));
  broken["tracking"]["rmse_m"] = "small";
  writeFileAtomic(t.runDir(0) / "summary.json", broken.dump());
  EXPECT_EQ(
      runDirectoryProblem(t.runDir(0)),
      (t.runDir(0) / "summary.json").string() +
          " is not a clbench summary (tracking.rmse_m: expected a number or null, got string)");
  EXPECT_EQ(runSweep(t.sweep, t.o).ok, 1);  // run again instead of a raw JSON type error
}

TEST(Runner, ARecoveredRowKeepsItsLaunchColumns) {
  TwoTasks t;
  ASSERT_EQ(runSweep(t.sweep, t.o).ok, 2);
  // the parent died after launching task 0 on node-a: its row says running, its child
  // finished the run directory
  {
    ResultsDb db(t.o.out_dir / "results.sqlite");
    nlohmann::json row = taskRow(t.sweep, t.sweep.tasks[0], t.o.out_dir);
    row["task_status"] = "running";
    row["task_host"] = "node-a";
    row["task_load1"] = 1.25;
    row["task_jobs"] = 7;
    row["task_started_utc"] = "2026-01-01T00:00:00.000Z";
    db.put(row);
  }
  const RunStats again = runSweep(t.sweep, t.o);
  EXPECT_EQ(again.skipped, 2);
  EXPECT_EQ(runsOf(t.dir, t.runDir(0)), 1);  // not run again
  const auto rows = ResultsDb(t.o.out_dir / "results.sqlite").rows();
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0]["task_status"], "ok");
  EXPECT_EQ(rows[0]["tracking.rmse_m"], 0.25);
  EXPECT_EQ(rows[0]["task_host"], "node-a");
  EXPECT_EQ(rows[0]["task_load1"], 1.25);
  EXPECT_EQ(rows[0]["task_jobs"], 7);
  EXPECT_EQ(rows[0]["task_started_utc"], "2026-01-01T00:00:00.000Z");
  EXPECT_TRUE(rows[0]["task_finished_utc"].is_string());
}

TEST(Runner, ASecondRunOnALockedDatabaseFailsAtOnce) {
  TwoTasks t;
  const fs::path db = t.o.out_dir / "results.sqlite";
  fs::create_directories(t.o.out_dir);
  {
    const FileLock held = lockDatabase(db);  // as a sweep run that is alive
    EXPECT_TRUE(databaseInUse(db));
    try {
      runSweep(t.sweep, t.o);
      ADD_FAILURE() << "a second writer ran";
    } catch (const FileError& e) {
      EXPECT_NE(std::string(e.what()).find("is being written by another clbench process (pid " +
                                           std::to_string(::getpid()) + ")"),
                std::string::npos)
          << e.what();
    }
    EXPECT_FALSE(fs::exists(t.dir / "runs.log"));  // no task ran
    EXPECT_FALSE(fs::exists(db));
  }
  EXPECT_FALSE(databaseInUse(db));
  EXPECT_EQ(runSweep(t.sweep, t.o).ok, 2);         // free again
  EXPECT_FALSE(fs::exists(databaseLockFile(db)));  // released on return
}

TEST(Runner, ARunRecordsTheMachineAndItsRenderBenchOnce) {
  TwoTasks t;
  // the fake answers `bench render` with a JSON line, as the CLI does
  const fs::path complete = t.o.program, bench = t.dir / "bench_clbench";
  std::ofstream(bench) << "#!/bin/sh\nif [ \"$1\" = bench ]; then echo '{\"bench\": \"render\", "
                          "\"ms_per_stereo_pair\": 12.5}'; exit 0; fi\nexec "
                       << complete.string() << " \"$@\"\n";
  fs::permissions(bench, fs::perms::owner_all);
  t.o.program = bench;
  t.o.render_bench = true;
  ASSERT_EQ(runSweep(t.sweep, t.o).ok, 2);
  const ResultsDb db(t.o.out_dir / "results.sqlite", ResultsDb::Access::kRead);
  auto runs = db.runs();
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0]["run_sweep"], "two");
  EXPECT_EQ(runs[0]["run_render_ms_per_stereo_pair"], 12.5);
  EXPECT_EQ(runs[0]["run_tasks"], 2);
  EXPECT_EQ(runs[0]["run_jobs"], 1);
  EXPECT_GE(runs[0]["run_cores"].get<int>(), 1);
  EXPECT_TRUE(runs[0]["run_finished_utc"].is_string());
  EXPECT_TRUE(runs[0]["run_git"].is_string());
  // nothing left to run: no second run row
  EXPECT_EQ(runSweep(t.sweep, t.o).skipped, 2);
  EXPECT_EQ(ResultsDb(t.o.out_dir / "results.sqlite").runs().size(), 1u);
  // a bench that fails is a warning and a null, not a failed sweep
  std::ofstream(bench)
      << "#!/bin/sh\nif [ \"$1\" = bench ]; then echo broken >&2; exit 1; fi\nexec "
      << complete.string() << " \"$@\"\n";
  fs::remove_all(t.runDir(0));
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(runSweep(t.sweep, t.o).ok, 1);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("the render bench failed"), std::string::npos) << err;
  runs = ResultsDb(t.o.out_dir / "results.sqlite").runs();
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_TRUE(runs[1]["run_render_ms_per_stereo_pair"].is_null());
}

TEST(Runner, ProgressLineCountsTasks) {
  EXPECT_EQ(progressLine("smoke", 3, 8, 1, 2, 40.0),
            "sweep smoke  3/8 done  1 failed  2 running  ETA 40 s");
  EXPECT_EQ(progressLine("paper", 0, 540, 0, 2, -1.0),
            "sweep paper  0/540 done  0 failed  2 running");
  EXPECT_EQ(progressLine("paper", 10, 540, 0, 2, 7200.0),
            "sweep paper  10/540 done  0 failed  2 running  ETA 2.0 h");
}

}  // namespace
}  // namespace clb::sweep
