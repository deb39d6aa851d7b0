#pragma once
/// \file The results database of a sweep: SQLite, one row per task.
///
/// Table `tasks`: fixed columns `task_id` (primary key), `task_index`, `sweep`,
/// `task_label`, `task_status` ("running", "ok", "failed" or "error"), `task_failure`,
/// `task_host`, `task_load1`, `task_jobs`, `task_started_utc`, `task_finished_utc`,
/// `task_wall_s`, `task_run_dir`, `task_overrides`, `task_config`; one column
/// `axis.KEY` per axis; the identifying fields `trajectory`, `speed_mps`, `estimator`,
/// `imu`, `mode`, `seed` (known before the run, also for crashed tasks); and every field of the
/// task's summary.json flattened with dots
/// (`tracking.rmse_m`, `estimation.relative.0.trans_rmse_m`, ...), added as they appear.
/// Table `runs`: one row per `sweep run` that ran tasks, keyed by `run_id`: where and
/// with what it ran (`run_host`, `run_cores`, `run_load1`, `run_jobs`, `run_git`, ...) and
/// the render bench it measured first (`run_render_ms_per_stereo_pair`; see runner.hpp).
/// Writers use WAL and a busy timeout, each write in one immediate transaction, so
/// several processes on one host may write the same file. A `sweep run` or `sweep merge`
/// holds the database's lock (`DB.lock`, see `lockDatabase`) while it writes, so one
/// command writes a database at a time. Shards on other hosts write their own files,
/// combined with `mergeDatabases`.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "clbench/core/files.hpp"
#include "clbench/sim/summary.hpp"

struct sqlite3;

namespace clb::sweep {

/// `summary.toJson()` (summary.json) flattened to one level: nested keys joined with '.',
/// list items by index ("tracking.rmse_m", "estimation.relative.0.count"). Leaves are
/// numbers, strings, booleans or null. These are the database's summary columns.
nlohmann::json flattenSummary(const sim::Summary& summary);

class ResultsDb {
 public:
  enum class Access {
    kWrite,  ///< created when missing, table `tasks` created when missing
    kRead,   ///< must exist and hold table `tasks`; never changed
  };
  /// Opens the database at `path`. Throws FileError (for kRead also when `path` is not a
  /// results database, naming it).
  explicit ResultsDb(const std::filesystem::path& path, Access access = Access::kWrite);
  ~ResultsDb();
  ResultsDb(const ResultsDb&) = delete;
  ResultsDb& operator=(const ResultsDb&) = delete;

  /// Inserts or replaces the row of `row["task_id"]` (a flat JSON object: column ->
  /// scalar or null), adding missing columns. Throws FileError.
  void put(const nlohmann::json& row);
  /// Like `put`, unless the stored row of that task finished later (`task_finished_utc`)
  /// or is finished while `row` is still running. True when the row was written.
  bool merge(const nlohmann::json& row);
  /// `merge` of every row of `rows`, and `putRun` of every run of `runs`, all in one
  /// transaction: either everything is considered or (on an error) nothing changes.
  /// Returns the number of task rows written.
  int mergeAll(const std::vector<nlohmann::json>& rows,
               const std::vector<nlohmann::json>& runs = {});
  /// Every row, ordered by task_index then task_id.
  std::vector<nlohmann::json> rows() const;
  /// Inserts or replaces the run `run["run_id"]` of table `runs` (a flat JSON object),
  /// adding missing columns. Throws FileError.
  void putRun(const nlohmann::json& run);
  /// Every row of table `runs`, ordered by start; empty for a database without that table.
  std::vector<nlohmann::json> runs() const;

 private:
  void exec(const std::string& sql) const;
  std::vector<std::string> columns(const char* table) const;
  /// INSERT OR REPLACE of `row` into `table`, adding missing columns, inside the caller's
  /// transaction.
  void insertOrReplace(const char* table, const nlohmann::json& row);
  std::vector<nlohmann::json> select(const std::string& sql) const;
  /// Writes one row inside the caller's transaction; true when written.
  bool writeRow(const nlohmann::json& row, bool only_if_newer);
  template <class F>
  void inTransaction(F&& body);
  sqlite3* db_ = nullptr;
  std::filesystem::path path_;
};

/// The lock file of the database `db`: `DB.lock` beside it (of the normalized path).
std::filesystem::path databaseLockFile(const std::filesystem::path& db);

/// Takes the writer's lock of the database `db` (`databaseLockFile`). Throws FileError
/// naming `db` at once when another process holds it.
FileLock lockDatabase(const std::filesystem::path& db);

/// Whether a process holds the writer's lock of `db` now (a `sweep run` or `sweep merge`
/// that is alive). False when the lock file is missing or left by a process that died.
bool databaseInUse(const std::filesystem::path& db);

/// Merges the rows of every database in `inputs` into `output` (created when missing),
/// keeping for each task the row that finished last. All or nothing: every input is
/// read and checked first (a missing file or one that is not a results database throws
/// FileError naming it), then all rows are written in one transaction (an existing
/// `output`) or into a temporary file renamed into place (a new one); on any error
/// `output` is left as it was (or absent). Holds `output`'s lock. Returns the number of
/// rows written.
int mergeDatabases(const std::filesystem::path& output,
                   const std::vector<std::filesystem::path>& inputs);

struct Sweep;

/// Where one task of a sweep stands according to a results database.
struct TaskState {
  int index = 0;
  std::string id;
  std::string label;
  /// "ok", "failed", "error", "running", "missing" (no row), "incomplete" (a finished row
  /// whose run directory lacks files or has an unreadable summary.json) or "interrupted"
  /// (a "running" row while no process holds the database's lock: its sweep run died)
  std::string status;
  std::string failure;  ///< the failure reason, when failed, error, incomplete or interrupted
  std::string host;
  double wall_s = 0.0;
};

/// One state per task of `sweep`, in task order, from the database rows `rows` (rows of
/// tasks that are not in the sweep are ignored). With a sweep directory `out_dir`, an ok
/// or failed row counts only when the task's run directory is complete
/// (`runDirectoryProblem`), else it is "incomplete". Unless `writer_alive` (see
/// `databaseInUse`), a "running" row is "interrupted".
std::vector<TaskState> taskStates(const Sweep& sweep, const std::vector<nlohmann::json>& rows,
                                  const std::filesystem::path& out_dir = {},
                                  bool writer_alive = true);

}  // namespace clb::sweep
