#pragma once
/// \file The results database of a sweep: SQLite, one row per task.
///
/// Table `tasks`: fixed columns `task_id` (primary key), `task_index`, `sweep`,
/// `task_label`, `task_status` ("running", "ok", "failed" or "error"), `task_failure`,
/// `task_host`, `task_load1`, `task_jobs`, `task_started_utc`, `task_finished_utc`,
/// `task_wall_s`, `task_run_dir`, `task_overrides`, `task_config`; one column
/// `axis.KEY` per axis; the identifying fields `trajectory`, `speed_mps`, `estimator`,
/// `imu`, `mode`, `seed` (known before the run, also for crashed tasks); and every field of the task's summary.json flattened with dots
/// (`tracking.rmse_m`, `estimation.relative.0.trans_rmse_m`, ...), added as they appear.
/// Writers use WAL and a busy timeout, each write in one immediate transaction, so
/// several processes on one host may write the same file. Shards on other hosts write
/// their own files, combined with `mergeDatabases`.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

struct sqlite3;

namespace clb::sweep {

/// `summary` flattened to one level: nested keys joined with '.', list items by index.
/// Leaves are numbers, strings, booleans or null.
nlohmann::json flattenSummary(const nlohmann::json& summary);

class ResultsDb {
 public:
  /// Opens (creating when missing) the database at `path`. Throws FileError.
  explicit ResultsDb(const std::filesystem::path& path);
  ~ResultsDb();
  ResultsDb(const ResultsDb&) = delete;
  ResultsDb& operator=(const ResultsDb&) = delete;

  /// Inserts or replaces the row of `row["task_id"]` (a flat JSON object: column ->
  /// scalar or null), adding missing columns. Throws FileError.
  void put(const nlohmann::json& row);
  /// Like `put`, unless the stored row of that task finished later (`task_finished_utc`)
  /// or is finished while `row` is still running. True when the row was written.
  bool merge(const nlohmann::json& row);
  /// Every row, ordered by task_index then task_id.
  std::vector<nlohmann::json> rows() const;

 private:
  void exec(const std::string& sql) const;
  std::vector<std::string> columns() const;
  void write(const nlohmann::json& row, bool only_if_newer, bool* written);
  sqlite3* db_ = nullptr;
  std::filesystem::path path_;
};

/// Merges the rows of every database in `inputs` into `output` (created when missing),
/// keeping for each task the row that finished last. Returns the number of rows written.
int mergeDatabases(const std::filesystem::path& output, const std::vector<std::filesystem::path>& inputs);

struct Sweep;

/// Where one task of a sweep stands according to a results database.
struct TaskState {
  int index = 0;
  std::string id;
  std::string label;
  std::string status;   ///< "ok", "failed", "error", "running" or "missing" (no row)
  std::string failure;  ///< the failure reason, when failed or error
  std::string host;
  double wall_s = 0.0;
};

/// One state per task of `sweep`, in task order, from the database rows `rows` (rows of
/// tasks that are not in the sweep are ignored).
std::vector<TaskState> taskStates(const Sweep& sweep, const std::vector<nlohmann::json>& rows);

}  // namespace clb::sweep
