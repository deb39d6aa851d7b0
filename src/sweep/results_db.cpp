#include "clbench/sweep/results_db.hpp"

#include <sqlite3.h>
#include <unistd.h>

#include <algorithm>
#include <map>
#include <set>

#include "clbench/core/error.hpp"
#include "clbench/sweep/runner.hpp"
#include "clbench/sweep/sweep.hpp"

namespace clb::sweep {
namespace fs = std::filesystem;
namespace {

constexpr int kBusyTimeoutMs = 120000;

std::string quoted(const std::string& identifier) {
  std::string out = "\"";
  for (char c : identifier) out += (c == '"') ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

void flattenInto(const nlohmann::json& j, const std::string& prefix, nlohmann::json& out) {
  if (j.is_object()) {
    for (const auto& [k, v] : j.items()) flattenInto(v, prefix.empty() ? k : prefix + "." + k, out);
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i)
      flattenInto(j[i], prefix + "." + std::to_string(i), out);
  } else {
    out[prefix] = j;
  }
}

/// A prepared statement, finalized on scope exit.
class Statement {
 public:
  Statement(sqlite3* db, const std::string& sql, const fs::path& path) : path_(path) {
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt_, nullptr) != SQLITE_OK) {
      throw FileError(path.string(), std::string("sqlite: ") + sqlite3_errmsg(db) + " in: " + sql);
    }
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  sqlite3_stmt* get() const { return stmt_; }
  /// Steps once; true when a row is available.
  bool step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw FileError(path_.string(),
                    std::string("sqlite: ") + sqlite3_errmsg(sqlite3_db_handle(stmt_)));
  }
  void bind(int i, const nlohmann::json& v) {
    if (v.is_null()) {
      sqlite3_bind_null(stmt_, i);
    } else if (v.is_boolean()) {
      sqlite3_bind_int64(stmt_, i, v.get<bool>() ? 1 : 0);
    } else if (v.is_number_integer()) {
      sqlite3_bind_int64(stmt_, i, v.get<std::int64_t>());
    } else if (v.is_number()) {
      sqlite3_bind_double(stmt_, i, v.get<double>());
    } else {
      const std::string s = v.is_string() ? v.get<std::string>() : v.dump();
      sqlite3_bind_text(stmt_, i, s.c_str(), static_cast<int>(s.size()), SQLITE_TRANSIENT);
    }
  }
  nlohmann::json column(int i) const {
    switch (sqlite3_column_type(stmt_, i)) {
      case SQLITE_INTEGER:
        return sqlite3_column_int64(stmt_, i);
      case SQLITE_FLOAT:
        return sqlite3_column_double(stmt_, i);
      case SQLITE_TEXT:
        return std::string(reinterpret_cast<const char*>(sqlite3_column_text(stmt_, i)));
      default:
        return nullptr;
    }
  }

 private:
  sqlite3_stmt* stmt_ = nullptr;
  fs::path path_;
};

}  // namespace

nlohmann::json flattenSummary(const sim::Summary& summary) {
  nlohmann::json out = nlohmann::json::object();
  flattenInto(summary.toJson(), "", out);
  return out;
}

ResultsDb::ResultsDb(const fs::path& path, Access access) : path_(path) {
  const bool write = access == Access::kWrite;
  if (!write && !fs::is_regular_file(path))
    throw FileError(path.string(), "no such results database");
  if (write && path.has_parent_path()) fs::create_directories(path.parent_path());
  // kRead opens read-write without creating (so that SQLite removes its -wal and -shm files
  // on close) and refuses every write (query_only)
  const int flags = SQLITE_OPEN_READWRITE | (write ? SQLITE_OPEN_CREATE : 0);
  if (sqlite3_open_v2(path.string().c_str(), &db_, flags, nullptr) != SQLITE_OK) {
    const std::string message = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw FileError(path.string(), "cannot open the results database: " + message);
  }
  sqlite3_busy_timeout(db_, kBusyTimeoutMs);
  try {
    if (!write) {
      exec("PRAGMA query_only=1");
      bool has_table = false;
      try {
        Statement st(db_, "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = 'tasks'",
                     path_);
        has_table = st.step();
      } catch (const FileError&) {
        throw FileError(path.string(), std::string("is not a clbench results database (") +
                                           sqlite3_errmsg(db_) + ")");
      }
      if (!has_table)
        throw FileError(path.string(),
                        "is not a clbench results database (it has no table 'tasks')");
      return;
    }
    exec("PRAGMA journal_mode=WAL");
    exec("PRAGMA synchronous=NORMAL");  // in WAL mode: never corrupt, at most the last commits lost
                                        // on power loss
    exec(
        "CREATE TABLE IF NOT EXISTS tasks (task_id TEXT PRIMARY KEY, task_index INTEGER, sweep "
        "TEXT, task_label TEXT, "
        "task_status TEXT, task_failure TEXT, task_host TEXT, task_load1 REAL, task_jobs INTEGER, "
        "task_started_utc TEXT, "
        "task_finished_utc TEXT, task_wall_s REAL, task_run_dir TEXT, task_overrides TEXT, "
        "task_config TEXT)");
    exec("CREATE TABLE IF NOT EXISTS runs (run_id TEXT PRIMARY KEY)");
  } catch (...) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw;
  }
}

ResultsDb::~ResultsDb() { sqlite3_close(db_); }

void ResultsDb::exec(const std::string& sql) const {
  char* message = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &message) != SQLITE_OK) {
    const std::string text = message ? message : "unknown error";
    sqlite3_free(message);
    throw FileError(path_.string(), "sqlite: " + text + " in: " + sql);
  }
}

std::vector<std::string> ResultsDb::columns(const char* table) const {
  Statement st(db_, std::string("PRAGMA table_info(") + table + ")", path_);
  std::vector<std::string> out;
  while (st.step()) out.push_back(reinterpret_cast<const char*>(sqlite3_column_text(st.get(), 1)));
  return out;
}

void ResultsDb::insertOrReplace(const char* table, const nlohmann::json& row) {
  const std::vector<std::string> have = columns(table);
  const std::set<std::string> existing(have.begin(), have.end());
  for (const auto& [key, value] : row.items()) {
    if (!existing.count(key))
      exec(std::string("ALTER TABLE ") + table + " ADD COLUMN " + quoted(key));
  }
  std::string names, marks;
  for (const auto& [key, value] : row.items()) {
    names += (names.empty() ? "" : ", ") + quoted(key);
    marks += marks.empty() ? "?" : ", ?";
  }
  Statement st(
      db_,
      std::string("INSERT OR REPLACE INTO ") + table + " (" + names + ") VALUES (" + marks + ")",
      path_);
  int i = 1;
  for (const auto& [key, value] : row.items()) st.bind(i++, value);
  st.step();
}

std::vector<nlohmann::json> ResultsDb::select(const std::string& sql) const {
  Statement st(db_, sql, path_);
  std::vector<nlohmann::json> out;
  const int n = sqlite3_column_count(st.get());
  while (st.step()) {
    nlohmann::json row = nlohmann::json::object();
    for (int i = 0; i < n; ++i) row[sqlite3_column_name(st.get(), i)] = st.column(i);
    out.push_back(std::move(row));
  }
  return out;
}

template <class F>
void ResultsDb::inTransaction(F&& body) {
  exec("BEGIN IMMEDIATE");
  try {
    body();
    exec("COMMIT");
  } catch (...) {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

bool ResultsDb::writeRow(const nlohmann::json& row, bool only_if_newer) {
  CLB_CHECK(row.is_object() && row.contains("task_id") && row["task_id"].is_string(),
            "a row needs a task_id");
  if (only_if_newer) {
    Statement st(db_, "SELECT task_status, task_finished_utc FROM tasks WHERE task_id = ?", path_);
    st.bind(1, row["task_id"]);
    if (st.step()) {
      const nlohmann::json stored_status = st.column(0);
      const nlohmann::json stored_end = st.column(1);
      const bool row_running = row.value("task_status", std::string()) == "running";
      const bool stored_running = stored_status == "running";
      if (row_running) return false;  // a running row never replaces a stored one
      if (!stored_running && stored_end.is_string() &&
          row.value("task_finished_utc", nlohmann::json()).is_string() &&
          !(row["task_finished_utc"].get<std::string>() > stored_end.get<std::string>())) {
        return false;
      }
    }
  }
  insertOrReplace("tasks", row);
  return true;
}

void ResultsDb::put(const nlohmann::json& row) {
  inTransaction([&] { writeRow(row, false); });
}

bool ResultsDb::merge(const nlohmann::json& row) {
  bool written = false;
  inTransaction([&] { written = writeRow(row, true); });
  return written;
}

int ResultsDb::mergeAll(const std::vector<nlohmann::json>& rows,
                        const std::vector<nlohmann::json>& runs) {
  int written = 0;
  inTransaction([&] {
    for (const nlohmann::json& row : rows) written += writeRow(row, true) ? 1 : 0;
    for (const nlohmann::json& run : runs) insertOrReplace("runs", run);
  });
  return written;
}

std::vector<nlohmann::json> ResultsDb::rows() const {
  return select("SELECT * FROM tasks ORDER BY task_index, task_id");
}

void ResultsDb::putRun(const nlohmann::json& run) {
  CLB_CHECK(run.is_object() && run.contains("run_id") && run["run_id"].is_string(),
            "a run needs a run_id");
  inTransaction([&] { insertOrReplace("runs", run); });
}

std::vector<nlohmann::json> ResultsDb::runs() const {
  // a database written before the table existed has none
  if (select("SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = 'runs'").empty())
    return {};
  // by start time, then id; a table whose runs recorded no start time (or none yet) has
  // no such column, so the order is taken here rather than in SQL
  std::vector<nlohmann::json> out = select("SELECT * FROM runs");
  const auto key = [](const nlohmann::json& r) {
    const auto it = r.find("run_started_utc");
    return std::make_pair(it != r.end() && it->is_string() ? it->get<std::string>() : "",
                          r.value("run_id", std::string()));
  };
  std::stable_sort(out.begin(), out.end(), [&](const nlohmann::json& a, const nlohmann::json& b) {
    return key(a) < key(b);
  });
  return out;
}

fs::path databaseLockFile(const fs::path& db) {
  return normalizedOutputPath(db).string() + ".lock";
}

FileLock lockDatabase(const fs::path& db) {
  return FileLock(databaseLockFile(db), normalizedOutputPath(db).string());
}

bool databaseInUse(const fs::path& db) { return FileLock::isHeld(databaseLockFile(db)); }

namespace {

/// Removes a database file and SQLite's files beside it.
void removeDatabaseFiles(const fs::path& file) {
  std::error_code ec;
  for (const char* suffix : {"", "-wal", "-shm", "-journal"})
    fs::remove(file.string() + suffix, ec);
}

}  // namespace

int mergeDatabases(const fs::path& output, const std::vector<fs::path>& inputs) {
  const fs::path out = normalizedOutputPath(output);
  // every input read and checked before anything is written
  std::vector<nlohmann::json> rows, runs;
  for (const fs::path& input : inputs) {
    if (!fs::is_regular_file(input)) throw FileError(input.string(), "no such results database");
    if (fs::exists(out) && fs::equivalent(input, out)) continue;
    const ResultsDb in(input, ResultsDb::Access::kRead);
    for (nlohmann::json& row : in.rows()) {
      if (!row.contains("task_id") || !row["task_id"].is_string()) {
        throw FileError(input.string(),
                        "is not a clbench results database (a row without a task_id)");
      }
      rows.push_back(std::move(row));
    }
    for (nlohmann::json& run : in.runs()) runs.push_back(std::move(run));
  }
  CreatedParents parents(out);  // missing folders, removed again when the merge fails
  parents.create();
  const FileLock lock = lockDatabase(out);
  if (fs::exists(out)) {
    ResultsDb db(out);
    return db.mergeAll(rows, runs);  // one transaction: all rows or none
  }
  // a new database: built beside it and renamed into place when complete
  const fs::path tmp = out.string() + ".merging." + std::to_string(::getpid());
  removeDatabaseFiles(tmp);
  try {
    int written = 0;
    {
      ResultsDb db(tmp);
      written = db.mergeAll(rows, runs);
    }  // closed: SQLite checkpoints the WAL into the file and removes it
    fs::rename(tmp, out);
    removeDatabaseFiles(tmp);
    parents.keep();
    return written;
  } catch (const fs::filesystem_error& e) {
    removeDatabaseFiles(tmp);
    throw FileError(out.string(), std::string("cannot move the merged database into place: ") +
                                      e.code().message());
  } catch (...) {
    removeDatabaseFiles(tmp);
    throw;
  }
}

std::vector<TaskState> taskStates(const Sweep& sweep, const std::vector<nlohmann::json>& rows,
                                  const fs::path& out_dir, bool writer_alive) {
  std::map<std::string, const nlohmann::json*> by_id;
  for (const nlohmann::json& row : rows) {
    if (row.contains("task_id") && row["task_id"].is_string())
      by_id[row["task_id"].get<std::string>()] = &row;
  }
  const auto text = [](const nlohmann::json& row, const char* key) {
    return row.contains(key) && row[key].is_string() ? row[key].get<std::string>() : std::string();
  };
  std::vector<TaskState> states;
  for (const Task& t : sweep.tasks) {
    TaskState s{.index = t.index, .id = t.id, .label = t.label(), .status = "missing"};
    if (const auto it = by_id.find(t.id); it != by_id.end()) {
      const nlohmann::json& row = *it->second;
      s.status = text(row, "task_status");
      s.failure = text(row, "task_failure");
      s.host = text(row, "task_host");
      if (row.contains("task_wall_s") && row["task_wall_s"].is_number())
        s.wall_s = row["task_wall_s"].get<double>();
      if (!out_dir.empty() && (s.status == "ok" || s.status == "failed")) {
        const std::string run_dir = text(row, "task_run_dir");
        const fs::path dir = run_dir.empty() ? taskDirectory(out_dir, t) : out_dir / run_dir;
        if (const std::string problem = runDirectoryProblem(dir); !problem.empty()) {
          s.status = "incomplete";
          s.failure = problem;
        }
      }
      if (!writer_alive && s.status == "running") {
        s.status = "interrupted";
        s.failure =
            "recorded as running, but no sweep run holds the database: it ended before the task "
            "did";
      }
    }
    states.push_back(std::move(s));
  }
  return states;
}

}  // namespace clb::sweep
