// Runs sweeps through the CLI as a user would: the smoke sweep with two jobs, its resume,
// a sweep with a failing and a hanging task, the report, merge and the Slurm script.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "clbench/core/files.hpp"
#include "clbench/sim/run_directory.hpp"
#include "clbench/sweep/results_db.hpp"
#include "clbench/sweep/runner.hpp"
#include "clbench/sweep/sweep.hpp"
#include "common/cli_runner.hpp"

namespace clb::sweep {
namespace {
namespace fs = std::filesystem;
using clb::testing::runCli;

fs::path scratchRoot() {
  return fs::temp_directory_path() / ("clbench_sweep_it_" + std::to_string(::getpid()));
}

/// Removes the scratch folders when the test binary ends.
class ScratchCleanup : public ::testing::Environment {
 public:
  void TearDown() override { fs::remove_all(scratchRoot()); }
};
[[maybe_unused]] const auto* const kCleanup =
    ::testing::AddGlobalTestEnvironment(new ScratchCleanup);

fs::path scratch(const std::string& name) {
  const fs::path dir = scratchRoot() / name;
  fs::remove_all(dir);
  fs::create_directories(dir.parent_path());
  return dir;
}

bool has(const std::string& text, const std::string& needle) {
  return text.find(needle) != std::string::npos;
}

// every file in configs/sweeps and its folders is valid: it loads and expands (the paper's 900
// tasks take seconds)
TEST(SweepFiles, EveryShippedSweepFileExpands) {
  int files = 0;
  for (const auto& entry :
       fs::recursive_directory_iterator(fs::path(CLBENCH_SOURCE_DIR) / "configs" / "sweeps")) {
    if (entry.path().extension() != ".yaml") continue;
    ++files;
    SCOPED_TRACE(entry.path().string());
    const Sweep s = loadSweep(entry.path().string());
    EXPECT_FALSE(s.tasks.empty());
    if (entry.path().stem() == "paper_closed_loop") {
      EXPECT_EQ(s.tasks.size(), 2u * 6 * 3 * 5 * 5);  // the paper's 900 episodes
    }
    // the paper's behaviour on loss: steer on the dead-reckoned estimate; stop_on_loss's
    // alternative stops the robot
    if (entry.path().stem().string().starts_with("paper_")) {
      for (const Task& t : s.tasks) EXPECT_EQ(t.experiment.on_loss, sim::LossPolicy::kDeadReckon);
    }
    if (entry.path().stem() == "stop_on_loss") {
      for (const Task& t : s.tasks) EXPECT_EQ(t.experiment.on_loss, sim::LossPolicy::kStop);
    }
    if (entry.path().stem() == "paper_closed_loop_paper_latency") {
      EXPECT_EQ(s.tasks.size(), 2u * 6 * 3 * 5 * 3);  // the same matrix, 3 repeats
      for (const Task& t : s.tasks) {
        EXPECT_EQ(t.experiment.latency.model, sim::LatencyKind::kDistribution);
        EXPECT_TRUE(t.experiment.latency.designs.empty());  // resolved per design
      }
    }
    if (entry.path().stem() == "paper_open_loop") {
      EXPECT_EQ(s.tasks.size(), 6u * 5 * 5);
    }
    if (entry.path().stem() == "smoke") {
      EXPECT_EQ(s.tasks.size(), 4u);
    }
    // issue 32's drift x latency: 2 IMUs x 3 trajectories x 5 designs x 6 latencies, and the
    // synthetic grid (its header gives the count's reasons)
    if (entry.path().stem() == "drift_latency_designs") {
      EXPECT_EQ(s.tasks.size(), 2u * 3 * 5 * 6);
      for (const Task& t : s.tasks) {
        EXPECT_EQ(t.experiment.latency.model, sim::LatencyKind::kConstant);
        EXPECT_EQ(t.experiment.latency.frame_policy, sim::FramePolicy::kLatest);
        EXPECT_EQ(t.experiment.speed, 1.0);
      }
    }
    if (entry.path().stem() == "drift_latency_synthetic") {
      EXPECT_EQ(s.tasks.size(), 2u * 3 * 5 * 6 * 5);
      for (const Task& t : s.tasks) {
        EXPECT_EQ(t.experiment.estimator.id, "synthetic");
        EXPECT_EQ(t.experiment.trajectory.name, "s1");
        EXPECT_EQ(t.experiment.latency.model, sim::LatencyKind::kConstant);
      }
    }
  }
  EXPECT_GE(files, 3);
}

TEST(SweepCli, SmokeSweepRunsOnTwoJobsAndResumesWithoutRerunning) {
  const fs::path out = scratch("smoke");
  const auto list = runCli("sweep list smoke");
  ASSERT_EQ(list.code, 0) << list.out;
  EXPECT_TRUE(has(list.out, "4 tasks")) << list.out;
  EXPECT_TRUE(has(list.out, "    3  ")) << list.out;

  const auto first = runCli("sweep run smoke --jobs 2 --out " + out.string());
  ASSERT_EQ(first.code, 0) << first.out;
  EXPECT_TRUE(has(first.out, "4 tasks, 0 skipped (complete), 4 ok, 0 failed, 0 errors"))
      << first.out;
  const auto rows = ResultsDb(out / "results.sqlite").rows();
  ASSERT_EQ(rows.size(), 4u);
  for (const auto& r : rows) {
    EXPECT_EQ(r["task_status"], "ok");
    EXPECT_TRUE(r["tracking.rmse_m"].is_number());
    EXPECT_TRUE(r["task_load1"].is_number());
    EXPECT_FALSE(r["task_host"].get<std::string>().empty());
    EXPECT_EQ(r["task_jobs"], 2);
    EXPECT_TRUE(fs::is_regular_file(out / r["task_run_dir"].get<std::string>() / "summary.json"));
  }
  EXPECT_EQ(rows[0]["axis.trajectory"], "s1");
  EXPECT_EQ(rows[3]["estimator"], "synthetic");
  const std::string summary_before =
      readFile(out / rows[0]["task_run_dir"].get<std::string>() / "summary.json");

  const auto again = runCli("sweep run smoke --jobs 2 --out " + out.string());
  ASSERT_EQ(again.code, 0) << again.out;
  EXPECT_TRUE(has(again.out, "4 tasks, 4 skipped (complete), 0 ok, 0 failed, 0 errors"))
      << again.out;
  EXPECT_EQ(readFile(out / rows[0]["task_run_dir"].get<std::string>() / "summary.json"),
            summary_before);

  const auto report = runCli("sweep report " + out.string());
  ASSERT_EQ(report.code, 0) << report.out;
  EXPECT_TRUE(has(report.out, "| trajectory | speed (m/s) | delayed_truth | synthetic |"))
      << report.out;
  EXPECT_TRUE(has(report.out, "| s2 | 1.0 | ")) << report.out;
  EXPECT_FALSE(has(report.out, "| s1 | 1.0 | - |")) << report.out;
  // its database estimates the sweep itself: both estimators measured on their own tasks
  const auto estimate =
      runCli("sweep estimate smoke --jobs 2 --from " + (out / "results.sqlite").string());
  ASSERT_EQ(estimate.code, 0) << estimate.out;
  EXPECT_TRUE(has(estimate.out, "| delayed_truth | 2 | ")) << estimate.out;
  EXPECT_TRUE(has(estimate.out, "sweep 'smoke': 4 tasks, ")) << estimate.out;
  EXPECT_TRUE(has(estimate.out, "on 2 at once\n")) << estimate.out;
  // resumed from its database, nothing is left; the sweep directory names its database
  const auto remaining = runCli("sweep estimate smoke --remaining --from " + out.string());
  ASSERT_EQ(remaining.code, 0) << remaining.out;
  EXPECT_TRUE(has(remaining.out, "sweep 'smoke': 0 of its 4 tasks not finished in the database"))
      << remaining.out;
  const auto no_db = runCli("sweep estimate smoke --from " + (out / "none.sqlite").string());
  EXPECT_NE(no_db.code, 0);
  EXPECT_TRUE(has(no_db.out, "none.sqlite")) << no_db.out;
  const auto plots =
      runCli("sweep report " + out.string() + " --format csv --plots " + (out / "plots").string());
  ASSERT_EQ(plots.code, 0) << plots.out;
  for (const char* png : {"boxplot_closed_adis16448.png", "paths_closed_adis16448_s1_1.0.png",
                          "paths_closed_adis16448_s2_1.0.png"}) {
    EXPECT_GT(fs::file_size(out / "plots" / png), 1000u) << png;
  }
  // no drift axis: no drift-latency heat map
  for (const auto& entry : fs::directory_iterator(out / "plots"))
    EXPECT_FALSE(entry.path().filename().string().starts_with("heatmap_")) << entry.path();
}

TEST(SweepCli, FailingAndHangingTasksAreRecordedAndTheSweepCompletes) {
  const fs::path out = scratch("crash");
  const fs::path file = out.parent_path() / "crash.yaml";
  std::ofstream(file)
      << "name: crash\nexperiment: default\n"
         "set: [estimator.start_duration_s=2, latency.replay_file=/nonexistent/latency.csv]\n"
         "axes:\n  - key: latency.model\n    values: [constant, replay]\n";
  const auto run = runCli("sweep run " + file.string() + " --jobs 2 --out " + out.string());
  ASSERT_EQ(run.code, 0) << run.out;
  EXPECT_TRUE(has(run.out, "2 tasks, 0 skipped (complete), 1 ok, 0 failed, 1 errors")) << run.out;
  const auto rows = ResultsDb(out / "results.sqlite").rows();
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0]["task_status"], "ok");
  EXPECT_EQ(rows[1]["task_status"], "error");
  EXPECT_TRUE(has(rows[1]["task_failure"].get<std::string>(), "exit code 1: clbench: error: "))
      << rows[1];
  EXPECT_TRUE(has(rows[1]["task_failure"].get<std::string>(), "/nonexistent/latency.csv"))
      << rows[1];
  EXPECT_EQ(rows[1]["trajectory"], "s1");  // config fields are there without a summary

  // the failed task is retried on resume (it has no result), the finished one is not
  const auto again = runCli("sweep run " + file.string() + " --out " + out.string());
  EXPECT_TRUE(has(again.out, "2 tasks, 1 skipped (complete), 0 ok, 0 failed, 1 errors"))
      << again.out;

  // a task over its time limit is killed and recorded
  const fs::path slow_out = scratch("timeout");
  const fs::path slow = out.parent_path() / "slow.yaml";
  std::ofstream(slow) << "name: slow\nexperiment: default\nset: [speed=0.3]\n"
                         "axes:\n  - key: trajectory\n    values: [l2]\n";
  const auto timed =
      runCli("sweep run " + slow.string() + " --timeout 1 --out " + slow_out.string());
  ASSERT_EQ(timed.code, 0) << timed.out;
  EXPECT_TRUE(has(timed.out, "1 errors")) << timed.out;
  const auto slow_rows = ResultsDb(slow_out / "results.sqlite").rows();
  ASSERT_EQ(slow_rows.size(), 1u);
  EXPECT_TRUE(has(slow_rows[0]["task_failure"].get<std::string>(), "timed out after 1 s"))
      << slow_rows[0];
  EXPECT_GT(slow_rows[0]["task_wall_s"].get<double>(), 1.0);
  EXPECT_LT(slow_rows[0]["task_wall_s"].get<double>(), 5.0);
}

/// A sweep file of two quick tasks (truth at 1.0 and 1.5 m/s, a 1 s start) at `file`.
fs::path writeTinySweep(const fs::path& file) {
  std::ofstream(file)
      << "name: tiny\nexperiment: default\nset: [estimator.start_duration_s=1, estimator=truth]\n"
         "axes:\n  - key: speed\n    values: [1.0, 1.5]\n";
  return file;
}

TEST(SweepCli, ShardsMergeIntoOneDatabase) {
  const fs::path out = scratch("shards");
  const fs::path file = writeTinySweep(out.parent_path() / "tiny.yaml");
  for (const char* shard : {"0/2", "1/2"}) {
    const auto r =
        runCli("sweep run " + file.string() + " --shard " + shard + " --out " + out.string() +
               " --db " + (out / ("shard" + std::string(1, shard[0]) + ".sqlite")).string());
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_TRUE(has(r.out, "1 tasks, 0 skipped (complete), 1 ok")) << r.out;
  }
  const auto merged =
      runCli("sweep merge --out " + (out / "results.sqlite").string() + " " +
             (out / "shard0.sqlite").string() + " " + (out / "shard1.sqlite").string());
  ASSERT_EQ(merged.code, 0) << merged.out;
  EXPECT_TRUE(has(merged.out, "2 rows written")) << merged.out;
  const auto rows = ResultsDb(out / "results.sqlite").rows();
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0]["task_index"], 0);
  EXPECT_EQ(rows[1]["task_index"], 1);
  EXPECT_EQ(runCli("sweep run " + file.string() + " --task-index 2 --out " + out.string()).code, 1);
}

// a database carried without its run directories (committed, or from another machine)
// resumes with --keep-recorded: its finished rows of this build count as done, a row of
// another build runs again; without the flag every task without a run directory runs
TEST(SweepCli, KeepRecordedResumesFromADatabaseWithoutItsRunDirectories) {
  const fs::path out = scratch("recorded");
  const fs::path file = writeTinySweep(out.parent_path() / "tiny_recorded.yaml");
  const fs::path db = out.parent_path() / "carried.sqlite";
  ASSERT_EQ(
      runCli("sweep run " + file.string() + " --out " + out.string() + " --db " + db.string()).code,
      0);
  fs::remove_all(out);  // only the database is carried on
  {
    ResultsDb carried(db);
    std::vector<nlohmann::json> rows = carried.rows();
    ASSERT_EQ(rows.size(), 2u);
    rows[1]["version.git"] = "another-build";
    carried.put(rows[1]);
  }
  const fs::path again = scratch("recorded_again");
  const auto kept = runCli("sweep run " + file.string() + " --keep-recorded --out " +
                           again.string() + " --db " + db.string());
  ASSERT_EQ(kept.code, 0) << kept.out;
  EXPECT_TRUE(has(kept.out, "2 tasks, 1 skipped (complete), 1 ok")) << kept.out;
  EXPECT_FALSE(fs::exists(again / "tasks" / ResultsDb(db).rows()[0]["task_id"].get<std::string>()));
  const auto rows = ResultsDb(db).rows();
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_NE(rows[1]["version.git"], "another-build");  // ran again, by this build
  const auto rerun = runCli("sweep run " + file.string() + " --out " +
                            scratch("recorded_all").string() + " --db " + db.string());
  ASSERT_EQ(rerun.code, 0) << rerun.out;
  EXPECT_TRUE(has(rerun.out, "2 tasks, 0 skipped (complete), 2 ok")) << rerun.out;
}

TEST(SweepCli, WarnsWhenMeasuredLatenciesShareTheCores) {
  const fs::path out = scratch("measured");
  const fs::path file = out.parent_path() / "measured.yaml";
  std::ofstream(file) << "name: measured\nexperiment: default\n"
                         "set: [estimator.start_duration_s=1, latency=measured]\n"
                         "axes:\n  - key: estimator\n    values: [truth]\n";
  const auto r = runCli("sweep run " + file.string() + " --jobs 64 --out " + out.string(),
                        clb::testing::Stderr::kSeparate);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_TRUE(has(r.err, "warning: --jobs 64 exceeds the ")) << r.err;
  const auto resumed = runCli("sweep run " + file.string() + " --jobs 64 --out " + out.string(),
                              clb::testing::Stderr::kSeparate);
  EXPECT_FALSE(has(resumed.err, "exceeds")) << resumed.err;  // nothing left to run
}

/// Starts `clbench ARGS > LOG 2>&1` in the background; returns its pid.
pid_t startCli(const std::string& args, const fs::path& log) {
  const std::string command =
      std::string(CLBENCH_CLI) + " " + args + " > " + log.string() + " 2>&1";
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return pid;
}

// the second sweep run on one directory (one results database) fails at once and runs
// nothing; the first completes every task whole
TEST(SweepCli, ASecondSweepRunOnOneDirectoryFailsAtOnce) {
  const fs::path out = scratch("concurrent");
  const fs::path file = out.parent_path() / "concurrent.yaml";
  std::ofstream(file) << "name: concurrent\nexperiment: default\nset: [estimator=synthetic, "
                         "estimator.start_duration_s=1]\n"
                         "axes:\n  - key: speed\n    values: [0.6, 0.7, 0.8, 0.9]\n";
  const pid_t first =
      startCli("sweep run " + file.string() + " --no-progress --out " + out.string(),
               out.parent_path() / "first.log");
  ASSERT_GT(first, 0);
  // the database is opened once its lock is held
  for (int i = 0; i < 3000 && !fs::exists(out / "results.sqlite"); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_TRUE(fs::exists(out / "results.sqlite"));
  const auto t0 = std::chrono::steady_clock::now();
  const auto second = runCli("sweep run " + file.string() + " --no-progress --out " + out.string());
  const double second_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  int status = 0;
  const bool first_still_running = ::waitpid(first, &status, WNOHANG) == 0;
  EXPECT_EQ(second.code, 1) << second.out;
  EXPECT_TRUE(has(second.out, "clbench: error: " + (out / "results.sqlite").string() +
                                  ": is being written by another clbench process (pid "))
      << second.out;
  EXPECT_LT(second_s, 5.0);
  if (first_still_running) {
    ASSERT_EQ(::waitpid(first, &status, 0), first);
  }
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << readFile(out.parent_path() / "first.log");
  EXPECT_TRUE(has(readFile(out.parent_path() / "first.log"), "4 tasks, 0 skipped (complete), 4 ok"))
      << readFile(out.parent_path() / "first.log");
  EXPECT_TRUE(first_still_running);  // else the test proved nothing: make the tasks longer
  const Sweep s = loadSweep(file.string());
  for (const Task& t : s.tasks)
    EXPECT_TRUE(sim::missingRunFiles(taskDirectory(out, t)).empty()) << t.id;
  EXPECT_EQ(
      runCli("sweep status " + file.string() + " --require-complete --out " + out.string()).code,
      0);
  EXPECT_FALSE(fs::exists(out / "results.sqlite.lock"));
}

// sweep status reads the run directories and the lock, not only the rows: a row left
// running by a dead sweep run is interrupted, an ok row with a missing file incomplete
TEST(SweepCli, StatusShowsDeadTasksAsInterruptedAndIncompleteRunsAsIncomplete) {
  const fs::path out = scratch("status");
  const Sweep s = loadSweep("smoke");
  const fs::path db_file = out / "results.sqlite";
  {
    ResultsDb db(db_file);
    nlohmann::json running = taskRow(s, s.tasks[0], out);
    running["task_status"] = "running";
    db.put(running);
    nlohmann::json ok = taskRow(s, s.tasks[1], out);
    ok["task_status"] = "ok";
    db.put(ok);
    for (const std::string& f : sim::runDirectoryFiles()) {
      if (f != "actual.tum")
        writeFileAtomic(taskDirectory(out, s.tasks[1]) / f, f == "summary.json" ? "{}" : "x");
    }
  }
  const auto dead = runCli("sweep status smoke --out " + out.string());
  EXPECT_EQ(dead.code, 0) << dead.out;
  EXPECT_TRUE(has(dead.out, "    0  " + s.tasks[0].id + "  interrupted ")) << dead.out;
  EXPECT_TRUE(has(dead.out, "    1  " + s.tasks[1].id + "  incomplete ")) << dead.out;
  EXPECT_TRUE(has(dead.out, "missing actual.tum in ")) << dead.out;
  EXPECT_TRUE(
      has(dead.out,
          "4 tasks: 0 ok, 0 failed, 0 errors, 0 running, 1 interrupted, 1 incomplete, 2 missing"))
      << dead.out;
  EXPECT_EQ(runCli("sweep status smoke --require-complete --out " + out.string()).code, 1);
  {
    const FileLock alive = lockDatabase(db_file);  // as a sweep run that is alive
    const auto live = runCli("sweep status smoke --out " + out.string());
    EXPECT_TRUE(has(live.out, "    0  " + s.tasks[0].id + "  running ")) << live.out;
  }
}

TEST(SweepCli, AMergeOfAJunkFileFailsNamingItAndCreatesNothing) {
  const fs::path dir = scratch("junk_merge");
  fs::create_directories(dir);
  writeFileAtomic(dir / "junk.sqlite", "no database here\n");
  const auto r = runCli("sweep merge --out " + (dir / "merged.sqlite").string() + " " +
                        (dir / "junk.sqlite").string());
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_TRUE(has(r.out, (dir / "junk.sqlite").string() + ": is not a clbench results database"))
      << r.out;
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(dir)) left.push_back(e.path().filename().string());
  EXPECT_EQ(left, std::vector<std::string>{"junk.sqlite"});
}

// "a bad axis value fails at once": sweep list and sweep run refuse it before any task
TEST(SweepCli, ABadAxisValueFailsListAndRunBeforeAnyTask) {
  const fs::path out = scratch("bad_axis");
  const fs::path file = out.parent_path() / "bad_axis.yaml";
  std::ofstream(file)
      << "name: bad_axis\nexperiment: default\nset: [estimator.start_duration_s=1]\n"
         "axes:\n  - key: estimator.id\n    values: [synthetic, bogus]\n";
  for (const std::string& command :
       {"sweep list " + file.string(), "sweep run " + file.string() + " --out " + out.string()}) {
    const auto r = runCli(command);
    EXPECT_EQ(r.code, 1) << command << "\n" << r.out;
    EXPECT_TRUE(
        has(r.out,
            "clbench: error: " + file.string() +
                ":6: field 'axes[0].values[1]': axis 'estimator.id' value 'bogus' is bad (task 1 "))
        << r.out;
  }
  EXPECT_FALSE(fs::exists(out));  // nothing ran, nothing written
}

// report --compare paper on a small database made through the results_db API: the paper's
// table with clbench's value beside it, a user's estimator as one more column, the plot;
// an unknown --compare value is a usage error that writes nothing; a page with --compare
// and --study
TEST(SweepCli, ReportComparesWithThePaper) {
  const fs::path out = scratch("compare");
  fs::create_directories(out);
  {
    ResultsDb db(out / "results.sqlite");
    int i = 0;
    for (const auto& [estimator, rmse] :
         {std::pair<std::string, double>{"gf", 0.12}, {"gf", 0.14}, {"my_estimator", 0.5}}) {
      db.put({{"task_id", "t" + std::to_string(i++)},
              {"task_status", "ok"},
              {"mode", "closed"},
              {"imu", "mpu6000"},
              {"trajectory", "m2"},
              {"speed_mps", 1.5},
              {"estimator", estimator},
              {"tracking.rmse_m", rmse},
              {"latency_ms.mean", 30.0},
              {"version.git", "0123456789ab"},
              {"sweep", "mine"}});
    }
  }
  const auto md = runCli("sweep report " + out.string() + " --compare paper");
  ASSERT_EQ(md.code, 0) << md.out;
  EXPECT_TRUE(has(md.out, "### tab:Nav_RMSE_Low: ")) << md.out;
  EXPECT_TRUE(has(md.out, "| sliding_window (VINS) | my_estimator |\n")) << md.out;
  EXPECT_TRUE(has(md.out,
                  "| m2 | 1.5 | n/a vs 4.21 | n/a vs - | 0.130 (0.120-0.140) vs 0.39 | "
                  "n/a vs - | n/a vs - | 0.500 (0.500-0.500) vs n/a |\n"))
      << md.out;
  const auto csv = runCli("sweep report " + out.string() + " --compare paper --format csv --out " +
                          (out / "compare.csv").string() + " --plots " + out.string());
  ASSERT_EQ(csv.code, 0) << csv.out;
  EXPECT_TRUE(has(readFile(out / "compare.csv"), ",cell,m2,1.5,gf,GF,2,2,0.130000,")) << csv.out;
  EXPECT_GT(fs::file_size(out / "compare_closed_mpu6000.png"), 1000u);

  const auto unknown = runCli("sweep report " + out.string() + " --compare thesis --out " +
                              (out / "thesis.md").string());
  EXPECT_EQ(unknown.code, 2) << unknown.out;
  EXPECT_TRUE(has(unknown.out, "--compare: thesis not in {paper}")) << unknown.out;
  EXPECT_FALSE(fs::exists(out / "thesis.md"));
  // a page of the study: the comparison as its tables, and how far a sweep it is part of
  // has come (none of the smoke sweep's tasks is among these)
  const auto page =
      runCli("report " + out.string() + " --compare paper --format page --study smoke --out " +
             (out / "page.md").string());
  ASSERT_EQ(page.code, 0) << page.out;
  const std::string text = readFile(out / "page.md");
  EXPECT_TRUE(text.starts_with("# Results: smoke\n")) << text;
  EXPECT_TRUE(has(text, " --format page --compare paper --study smoke --out ")) << text;
  EXPECT_TRUE(has(text, "(Docs.GeneratedPagesMatchTheirCommands)")) << text;
  // the smoke sweep's designs have no finished task here: its rest is not estimated
  EXPECT_TRUE(
      has(text,
          "| progress | 0 of the 4 tasks of `smoke` (by task id); left to run, 4 tasks: not "
          "estimated, a design of theirs has no finished task (`clbench sweep estimate "
          "smoke --from " +
              out.string() + " --remaining --jobs "))
      << text;
  EXPECT_TRUE(has(text, "--keep-recorded")) << text;
  EXPECT_TRUE(has(text,
                  "| m2 | 1.5 | n/a vs 4.21 | n/a vs - | 0.130 (0.120-0.140) vs 0.39 | "
                  "n/a vs - | n/a vs - | 0.500 (0.500-0.500) vs n/a |\n"))
      << text;
  EXPECT_FALSE(has(text, "What the paper study costs")) << text;
  const auto study_tables = runCli("sweep report " + out.string() + " --study smoke");
  EXPECT_EQ(study_tables.code, 2) << study_tables.out;
  EXPECT_TRUE(has(study_tables.out, "--study needs --format page")) << study_tables.out;
}

// a 2-task drift-latency sweep of the synthetic estimator: the report draws its heat map
TEST(SweepCli, ReportDrawsTheDriftLatencyHeatMap) {
  const fs::path out = scratch("drift_latency");
  fs::create_directories(out);
  const fs::path sweep_file = out / "drift_latency.yaml";
  writeFileAtomic(sweep_file,
                  "name: drift_latency_it\n"
                  "experiment: default\n"
                  "set:\n"
                  "  - estimator=synthetic\n"
                  "  - estimator.start_duration_s=2\n"
                  "  - latency.model=constant\n"
                  "axes:\n"
                  "  - key: estimator.drift_percent\n"
                  "    values: [0.5, 4]\n"
                  "  - key: latency.constant_ms\n"
                  "    values: [50]\n");
  const auto run = runCli("sweep run " + sweep_file.string() + " --jobs 1 --no-progress --out " +
                          (out / "run").string());
  ASSERT_EQ(run.code, 0) << run.out;
  EXPECT_TRUE(has(run.out, "2 tasks, 0 skipped (complete), 2 ok")) << run.out;
  const auto report =
      runCli("sweep report " + (out / "run").string() + " --plots " + (out / "plots").string());
  ASSERT_EQ(report.code, 0) << report.out;
  EXPECT_TRUE(
      has(report.out, "wrote " + (out / "plots" / "heatmap_closed_adis16448_s1_1.0.png").string()))
      << report.out;
  const fs::path png = out / "plots" / "heatmap_closed_adis16448_s1_1.0.png";
  ASSERT_TRUE(fs::is_regular_file(png));
  EXPECT_GT(fs::file_size(png), 1000u);
  // a database kept without its run directories: the heat map, no path overlays
  fs::create_directories(out / "kept");
  fs::copy_file(out / "run" / "results.sqlite", out / "kept" / "drift_latency.db");
  const auto kept = runCli("sweep report " + (out / "kept" / "drift_latency.db").string() +
                           " --plots " + (out / "kept_plots").string());
  ASSERT_EQ(kept.code, 0) << kept.out;
  EXPECT_TRUE(fs::is_regular_file(out / "kept_plots" / "heatmap_closed_adis16448_s1_1.0.png"));
  EXPECT_FALSE(fs::exists(out / "kept_plots" / "paths_closed_adis16448_s1_1.0.png"));
  EXPECT_TRUE(has(kept.out, "no run directory for s1 at 1.0 m/s")) << kept.out;
}

TEST(SweepCli, SlurmWritesAJobArrayScript) {
  const fs::path out = scratch("slurm");
  const auto r = runCli("sweep slurm smoke --array-limit 2 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string script = readFile(out / "sweep.sbatch");
  EXPECT_TRUE(has(script, "#SBATCH --array=0-3%2\n")) << script;
  EXPECT_TRUE(has(script, "--task-index \"$SLURM_ARRAY_TASK_ID\"")) << script;
  EXPECT_TRUE(has(script, fs::path(CLBENCH_CLI).filename().string())) << script;
  EXPECT_TRUE(fs::is_directory(out / "slurm"));
  EXPECT_TRUE(has(r.out, "sweep merge --out")) << r.out;
}

}  // namespace
}  // namespace clb::sweep
