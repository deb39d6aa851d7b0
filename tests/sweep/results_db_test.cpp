#include "clbench/sweep/results_db.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>

#include "clbench/core/error.hpp"
#include "clbench/core/files.hpp"
#include "clbench/sweep/sweep.hpp"

namespace clb::sweep {
namespace {
namespace fs = std::filesystem;

fs::path freshDb(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("clbench_db_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path file = dir / (name + ".sqlite");
  for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(file.string() + suffix);
  return file;
}

nlohmann::json row(const std::string& id, int index, const std::string& status,
                   const std::string& finished) {
  return {{"task_id", id},
          {"task_index", index},
          {"task_status", status},
          {"task_finished_utc", finished}};
}

TEST(ResultsDb, FlattensNestedSummaries) {
  sim::Summary s;
  s.status = "ok";
  s.tracking = {.rmse_m = 0.25, .pairs = 10};
  s.estimation.alignment = "se3";
  s.estimation.relative = {{.segment_m = 1.0, .count = 3}, {.segment_m = 2.0, .count = 1}};
  const nlohmann::json f = flattenSummary(s);
  EXPECT_EQ(f["status"], "ok");
  EXPECT_TRUE(f["failure"].is_null());
  EXPECT_EQ(f["tracking.rmse_m"], 0.25);
  EXPECT_EQ(f["tracking.pairs"], 10);
  EXPECT_TRUE(f["tracking.max_m"].is_null());
  EXPECT_FALSE(f.contains("tracking.median_m"));  // absent, as in summary.json
  EXPECT_EQ(f["estimation.relative.1.count"], 1);
  EXPECT_EQ(f["estimation.relative.1.segment_m"], 2.0);
  EXPECT_FALSE(f.contains("timing.wall_s"));  // not set
  for (const auto& [key, value] : f.items())
    EXPECT_FALSE(value.is_object() || value.is_array()) << key;
}

TEST(ResultsDb, StoresRowsAddingColumnsAsTheyAppear) {
  const fs::path file = freshDb("columns");
  {
    ResultsDb db(file);
    db.put(row("b", 1, "running", ""));
    nlohmann::json a = row("a", 0, "ok", "2026-01-01T00:00:00.000Z");
    a["tracking.rmse_m"] = 0.5;
    a["axis.trajectory"] = "s1";
    a["track_loss_ratio"] = nullptr;
    db.put(a);
    nlohmann::json b = row("b", 1, "error", "2026-01-01T00:00:01.000Z");
    b["task_failure"] = "timed out";
    db.put(b);  // replaces the running row
  }
  const ResultsDb db(file);
  const auto rows = db.rows();
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0]["task_id"], "a");
  EXPECT_EQ(rows[0]["tracking.rmse_m"], 0.5);
  EXPECT_EQ(rows[0]["axis.trajectory"], "s1");
  EXPECT_EQ(rows[1]["task_status"], "error");
  EXPECT_EQ(rows[1]["task_failure"], "timed out");
  EXPECT_TRUE(rows[1]["tracking.rmse_m"].is_null());
}

TEST(ResultsDb, ConcurrentWritersLoseNoRow) {
  const fs::path file = freshDb("concurrent");
  { ResultsDb create(file); }
  constexpr int kWriters = 4, kRows = 20;
  std::vector<pid_t> children;
  for (int w = 0; w < kWriters; ++w) {
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      int code = 0;
      try {
        ResultsDb db(file);
        for (int i = 0; i < kRows; ++i) {
          nlohmann::json r =
              row("w" + std::to_string(w) + "_" + std::to_string(i), w * kRows + i, "ok", "t");
          r["metric_of_writer_" + std::to_string(w)] = i;  // each writer adds its own column
          db.put(r);
        }
      } catch (...) {
        code = 1;
      }
      ::_exit(code);
    }
    children.push_back(pid);
  }
  for (pid_t pid : children) {
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  }
  const auto rows = ResultsDb(file).rows();
  ASSERT_EQ(rows.size(), static_cast<std::size_t>(kWriters * kRows));
  EXPECT_EQ(rows.back()["metric_of_writer_3"], kRows - 1);
}

TEST(ResultsDb, MergeKeepsTheRowThatFinishedLast) {
  const fs::path a = freshDb("shard_a"), b = freshDb("shard_b"), out = freshDb("merged");
  {
    ResultsDb da(a);
    da.put(row("x", 0, "error", "2026-01-01T10:00:00.000Z"));
    da.put(row("y", 1, "ok", "2026-01-01T10:00:00.000Z"));
    ResultsDb db(b);
    db.put(row("x", 0, "ok", "2026-01-01T11:00:00.000Z"));  // the retry
    db.put(row("y", 1, "running", ""));                     // never replaces a finished row
    db.put(row("z", 2, "failed", "2026-01-01T09:00:00.000Z"));
  }
  EXPECT_EQ(mergeDatabases(out, {a, b}), 4);  // x, y from a; x, z from b
  EXPECT_EQ(mergeDatabases(out, {a, b}), 0);  // merging again changes nothing
  const auto rows = ResultsDb(out).rows();
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0]["task_status"], "ok");
  EXPECT_EQ(rows[1]["task_status"], "ok");
  EXPECT_EQ(rows[2]["task_status"], "failed");
  EXPECT_THROW(mergeDatabases(out, {fs::path("/nonexistent/x.sqlite")}), FileError);
}

/// The rows of `db`, or "absent" when there is no such file.
std::string contentOf(const fs::path& db) {
  if (!fs::exists(db)) return "absent";
  std::string out;
  for (const auto& r : ResultsDb(db, ResultsDb::Access::kRead).rows()) out += r.dump() + "\n";
  return out;
}

/// Files in the folder of `file` whose names start with its name (the database, its
/// -wal/-shm, a lock, a temporary merge file).
std::vector<std::string> filesBeside(const fs::path& file) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(file.parent_path())) {
    const std::string name = e.path().filename().string();
    if (name.rfind(file.filename().string(), 0) == 0) out.push_back(name);
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(ResultsDb, AFailedMergeLeavesTheTargetAsItWas) {
  const fs::path good = freshDb("good"), other = freshDb("other"), out = freshDb("target");
  const fs::path junk = freshDb("junk"), empty = freshDb("empty");
  {
    ResultsDb g(good);
    g.put(row("x", 0, "ok", "2026-01-01T10:00:00.000Z"));
    ResultsDb o(other);
    o.put(row("y", 1, "ok", "2026-01-01T10:00:00.000Z"));
  }
  writeFileAtomic(junk, "these are not the rows you are looking for\n");
  writeFileAtomic(empty, "");
  auto expectFailureNaming = [&](const std::vector<fs::path>& inputs, const fs::path& culprit) {
    try {
      mergeDatabases(out, inputs);
      ADD_FAILURE() << "merged " << culprit;
    } catch (const FileError& e) {
      EXPECT_NE(
          std::string(e.what()).find(culprit.string() + ": is not a clbench results database"),
          std::string::npos)
          << e.what();
    }
  };
  // a new target: a good input, then a junk one; an empty file alone
  expectFailureNaming({good, junk}, junk);
  EXPECT_EQ(contentOf(out), "absent");
  EXPECT_TRUE(filesBeside(out).empty())
      << filesBeside(out).front();  // no temporary, no lock, no -wal
  expectFailureNaming({empty}, empty);
  EXPECT_EQ(contentOf(out), "absent");
  EXPECT_EQ(fs::file_size(empty), 0u);  // the input is not written either
  EXPECT_EQ(readFile(junk), "these are not the rows you are looking for\n");

  // an existing target: unchanged by a merge that fails halfway through its inputs
  ASSERT_EQ(mergeDatabases(out, {good}), 1);
  const std::string before = contentOf(out);
  expectFailureNaming({other, junk}, junk);
  EXPECT_EQ(contentOf(out), before);
  EXPECT_EQ(mergeDatabases(out, {other}), 1);  // and it still merges
  EXPECT_EQ(ResultsDb(out).rows().size(), 2u);
  EXPECT_FALSE(fs::exists(databaseLockFile(out)));
}

TEST(ResultsDb, AMergeFailsAtOnceWhileAnotherWriterHoldsTheTarget) {
  const fs::path in = freshDb("in"), out = freshDb("held");
  ResultsDb(in).put(row("x", 0, "ok", "2026-01-01T10:00:00.000Z"));
  const FileLock held = lockDatabase(out);
  EXPECT_THROW(mergeDatabases(out, {in}), FileError);
  EXPECT_FALSE(fs::exists(out));
}

TEST(ResultsDb, ARunningRowIsInterruptedWhenNoWriterHoldsTheDatabase) {
  const fs::path db = freshDb("liveness");
  EXPECT_FALSE(databaseInUse(db));  // no lock file
  {
    const FileLock lock = lockDatabase(db);
    EXPECT_TRUE(databaseInUse(db));
  }
  EXPECT_FALSE(databaseInUse(db));
  writeFileAtomic(databaseLockFile(db), "999999\n");  // left by a writer that was killed
  EXPECT_FALSE(databaseInUse(db));
  fs::remove(databaseLockFile(db));

  Sweep sweep;
  Task t;
  t.id = "task0";
  t.axis_values = {{"trajectory", "s1"}};
  sweep.tasks.push_back(t);
  const std::vector<nlohmann::json> rows = {row("task0", 0, "running", "")};
  EXPECT_EQ(taskStates(sweep, rows, {}, /*writer_alive=*/true)[0].status, "running");
  const TaskState dead = taskStates(sweep, rows, {}, /*writer_alive=*/false)[0];
  EXPECT_EQ(dead.status, "interrupted");
  EXPECT_FALSE(dead.failure.empty());
}

TEST(ResultsDb, TaskStatesFollowTheSweepAndMarkMissingTasks) {
  Sweep sweep;
  for (int i = 0; i < 3; ++i) {
    Task t;
    t.index = i;
    t.id = "task" + std::to_string(i);
    t.axis_values = {{"trajectory", "s" + std::to_string(i + 1)}};
    sweep.tasks.push_back(t);
  }
  nlohmann::json failed = row("task2", 2, "failed", "2026-01-01T00:00:02Z");
  failed["task_failure"] = "timeout after 5 s";
  failed["task_host"] = "node7";
  const std::vector<nlohmann::json> rows = {row("task0", 0, "ok", "2026-01-01T00:00:00Z"), failed,
                                            row("other", 9, "ok", "2026-01-01T00:00:00Z")};
  const std::vector<TaskState> states = taskStates(sweep, rows);
  ASSERT_EQ(states.size(), 3u);
  EXPECT_EQ(states[0].status, "ok");
  EXPECT_EQ(states[1].status, "missing");
  EXPECT_EQ(states[1].label, sweep.tasks[1].label());
  EXPECT_EQ(states[2].status, "failed");
  EXPECT_EQ(states[2].failure, "timeout after 5 s");
  EXPECT_EQ(states[2].host, "node7");
}

}  // namespace
}  // namespace clb::sweep
