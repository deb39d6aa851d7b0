#include "clbench/sweep/runner.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <map>
#include <thread>

#include "clbench/config/config.hpp"
#include "clbench/core/files.hpp"
#include "clbench/core/log.hpp"
#include "clbench/core/version.hpp"
#include "clbench/sim/run_directory.hpp"
#include "clbench/sweep/results_db.hpp"

namespace clb::sweep {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
namespace {

std::string utcNow() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  const auto ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[96];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(ms));
  return buf;
}

std::string hostName() {
  char buf[256] = {};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

double loadAverage1() {
  double load[1] = {0.0};
  return ::getloadavg(load, 1) == 1 ? load[0] : -1.0;
}

/// The last non-empty line of a child's log, for the failure reason.
std::string lastLine(const fs::path& log_file) {
  std::string text;
  try {
    text = readFile(log_file);
  } catch (const FileError&) {
    return {};
  }
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r' || text.back() == ' '))
    text.pop_back();
  const auto nl = text.rfind('\n');
  return nl == std::string::npos ? text : text.substr(nl + 1);
}

/// The progress line, redrawn on a terminal only.
class TaskProgress {
 public:
  explicit TaskProgress(bool enabled) : enabled_(enabled) {}
  ~TaskProgress() { clear(); }
  TaskProgress(const TaskProgress&) = delete;
  TaskProgress& operator=(const TaskProgress&) = delete;
  /// Redraws at most every 200 ms.
  void draw(const std::string& line) {
    if (!enabled_) return;
    const auto now = Clock::now();
    if (drawn_ && now - last_draw_ < std::chrono::milliseconds(200)) return;
    last_draw_ = now;
    std::fprintf(stderr, "\r\033[K%s", line.c_str());
    std::fflush(stderr);
    drawn_ = true;
  }
  void clear() {
    if (!drawn_) return;
    std::fprintf(stderr, "\r\033[K");
    std::fflush(stderr);
    drawn_ = false;
  }

 private:
  bool enabled_;
  bool drawn_ = false;
  Clock::time_point last_draw_;
};

struct Child {
  pid_t pid = -1;
  const Task* task = nullptr;
  nlohmann::json row;
  Clock::time_point start;
  bool timed_out = false;
};

/// Forks and execs `args` (args[0] the program), its output into `log_file`.
pid_t spawn(std::vector<std::string> args, const fs::path& log_file) {
  const fs::path program = args.front();
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const int fd = ::open(log_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0)
    throw FileError(log_file.string(),
                    std::string("cannot open the task log: ") + std::strerror(errno));
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fd);
    throw FileError(program.string(), std::string("fork failed: ") + std::strerror(errno));
  }
  if (pid == 0) {
    // child: only async-signal-safe calls until exec
    ::dup2(fd, STDOUT_FILENO);
    ::dup2(fd, STDERR_FILENO);
    ::execv(argv[0], argv.data());
    static const char kMessage[] = "clbench sweep: exec failed\n";
    [[maybe_unused]] const ssize_t n = ::write(STDERR_FILENO, kMessage, sizeof kMessage - 1);
    ::_exit(127);
  }
  ::close(fd);
  return pid;
}

/// Forks and execs `program run ...` for `task`, its output into `log_file`.
pid_t launch(const fs::path& program, const fs::path& experiment_file, const Task& task,
             const fs::path& run_dir, const fs::path& log_file) {
  std::vector<std::string> args{program.string(), "run", experiment_file.string()};
  for (const std::string& o : task.overrides) {
    args.push_back("--set");
    args.push_back(o);
  }
  args.push_back("--out");
  args.push_back(run_dir.string());
  return spawn(std::move(args), log_file);
}

/// The first line of `command`'s standard output, or empty when it fails.
std::string firstLineOf(const std::string& command) {
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return {};
  char buf[256] = {};
  const bool read = std::fgets(buf, sizeof buf, pipe) != nullptr;
  const int status = ::pclose(pipe);
  if (!read || status != 0) return {};
  std::string line = buf;
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
  return line;
}

/// The commit of the git checkout that holds `sweep_file` when that checkout is at the
/// build's revision (`git describe` equal to gitRevision(), so not dirty); else empty.
std::string sourceCommit(const fs::path& sweep_file) {
  const std::string dir = "'" + sweep_file.parent_path().string() + "'";
  const std::string described =
      firstLineOf("git -C " + dir + " describe --always --dirty --abbrev=12 2>/dev/null");
  if (described.empty() || described != gitRevision() || described.ends_with("-dirty")) return {};
  return firstLineOf("git -C " + dir + " rev-parse HEAD 2>/dev/null");
}

/// Empty when `run_dir` is a complete run directory, with its summary in `summary`;
/// else what is wrong (see runDirectoryProblem).
std::string checkRunDirectory(const fs::path& run_dir, sim::Summary& summary) {
  std::error_code ec;
  if (!fs::is_directory(run_dir, ec)) return "no run directory " + run_dir.string();
  const std::vector<std::string> missing = sim::missingRunFiles(run_dir);
  if (!missing.empty()) {
    std::string names;
    for (const std::string& m : missing) names += (names.empty() ? "" : ", ") + m;
    return "missing " + names + " in " + run_dir.string();
  }
  try {
    summary = sim::readSummary(run_dir / "summary.json");
  } catch (const FileError& e) {
    return e.what();
  } catch (const sim::SummaryError& e) {
    return e.what();
  }
  return {};
}

/// True when `stored` holds a finished row (ok or failed) of task `id` written by this
/// build (its `version.git` equal to gitRevision()).
bool recordedByThisBuild(const std::map<std::string, nlohmann::json>& stored,
                         const std::string& id) {
  const auto it = stored.find(id);
  if (it == stored.end()) return false;
  const nlohmann::json& row = it->second;
  const auto text = [&row](const char* key) {
    return row.contains(key) && row[key].is_string() ? row[key].get<std::string>() : std::string();
  };
  const std::string status = text("task_status");
  return (status == "ok" || status == "failed") && text("version.git") == gitRevision();
}

/// The launch columns of a row: kept when a row is recovered after a crash (the load
/// audit of measured latencies reads them).
constexpr const char* kLaunchColumns[] = {"task_host", "task_load1", "task_jobs",
                                          "task_started_utc"};

/// Fills the outcome columns of a finished child's row; returns its task_status.
std::string finishRow(nlohmann::json& row, int wait_status, bool timed_out, double timeout_s,
                      const fs::path& run_dir, const fs::path& log_file) {
  const bool exited_ok = WIFEXITED(wait_status) && WEXITSTATUS(wait_status) == 0;
  sim::Summary summary;
  const std::string problem =
      exited_ok && !timed_out ? checkRunDirectory(run_dir, summary) : std::string();
  if (exited_ok && !timed_out && problem.empty()) {
    row.update(flattenSummary(summary));
    row["task_status"] = summary.ok() ? "ok" : "failed";
    row["task_failure"] =
        summary.failure ? nlohmann::json(*summary.failure) : nlohmann::json(nullptr);
  } else {
    std::string reason;
    if (timed_out) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "timed out after %g s (killed)", timeout_s);
      reason = buf;
    } else if (WIFSIGNALED(wait_status)) {
      reason = "killed by signal " + std::to_string(WTERMSIG(wait_status)) + " (" +
               strsignal(WTERMSIG(wait_status)) + ")";
    } else if (WIFEXITED(wait_status) && WEXITSTATUS(wait_status) != 0) {
      reason = "exit code " + std::to_string(WEXITSTATUS(wait_status));
    } else {
      reason = "exit code 0, but " + problem;
    }
    const std::string last = lastLine(log_file);
    if (!last.empty()) reason += ": " + last;
    row["task_status"] = "error";
    row["task_failure"] = reason;
  }
  row["task_finished_utc"] = utcNow();
  return row["task_status"].get<std::string>();
}

}  // namespace

std::string progressLine(const std::string& sweep_name, int done, int total, int failed,
                         int running, double eta_s) {
  std::string line = "sweep " + sweep_name + "  " + std::to_string(done) + "/" +
                     std::to_string(total) + " done  " + std::to_string(failed) + " failed  " +
                     std::to_string(running) + " running";
  if (eta_s >= 0) line += "  ETA " + log::formatDuration(eta_s);
  return line;
}

fs::path taskDirectory(const fs::path& out_dir, const Task& task) {
  return out_dir / "tasks" / task.id;
}

std::string runDirectoryProblem(const fs::path& run_dir) {
  sim::Summary summary;
  return checkRunDirectory(run_dir, summary);
}

nlohmann::json renderBench(const fs::path& program, const fs::path& experiment_file,
                           const fs::path& log_dir) {
  fs::create_directories(log_dir);
  const fs::path log_file = log_dir / "render_bench.log";
  const pid_t pid = spawn({program.string(), "bench", "render", "--experiment",
                           experiment_file.string(), "--repeats", "1"},
                          log_file);
  int wait_status = 0;
  while (::waitpid(pid, &wait_status, 0) < 0 && errno == EINTR) {
  }
  const std::string last = lastLine(log_file);
  nlohmann::json bench = nlohmann::json::parse(last, nullptr, /*allow_exceptions=*/false);
  if (!WIFEXITED(wait_status) || WEXITSTATUS(wait_status) != 0 || !bench.is_object() ||
      !bench.contains("ms_per_stereo_pair") || !bench["ms_per_stereo_pair"].is_number()) {
    log::warning("the render bench failed (", log_file.string(), "): ", last,
                 "; the run is recorded without it");
    return nullptr;
  }
  return bench;
}

fs::path selfExecutable() { return fs::read_symlink("/proc/self/exe"); }

double freeCores() {
  return static_cast<double>(std::thread::hardware_concurrency()) - std::max(0.0, loadAverage1());
}

nlohmann::json taskRow(const Sweep& sweep, const Task& task, const fs::path& out_dir) {
  nlohmann::json row = nlohmann::json::object();
  row["task_id"] = task.id;
  row["task_index"] = task.index;
  row["sweep"] = sweep.spec.name;
  row["task_label"] = task.label();
  row["task_run_dir"] = fs::relative(taskDirectory(out_dir, task), out_dir).string();
  row["task_overrides"] = nlohmann::json(task.overrides).dump();
  row["task_config"] = config::toYaml(task.experiment);
  for (const auto& [key, value] : task.axis_values) row["axis." + key] = value;
  // the identifying fields of summary.json, known before the run (so rows of crashed tasks have
  // them)
  const sim::Experiment& e = task.experiment;
  row["trajectory"] = e.trajectory.name;
  row["speed_mps"] = e.speed;
  row["estimator"] = e.estimator.id;
  row["imu"] = e.imu.name;
  row["mode"] = e.mode == sim::LoopMode::kClosed ? "closed" : "open";
  row["seed"] = e.seed;
  return row;
}

RunStats runSweep(const Sweep& sweep, const RunOptions& options) {
  if (options.jobs < 1) throw InvalidArgument("--jobs must be at least 1");
  if (options.timeout_s < 0) throw InvalidArgument("--timeout must be >= 0");
  std::vector<const Task*> selected;
  if (options.selection.empty()) {
    for (const Task& t : sweep.tasks) selected.push_back(&t);
  } else {
    for (int i : options.selection) {
      if (i < 0 || i >= static_cast<int>(sweep.tasks.size())) {
        throw InvalidArgument("task index " + std::to_string(i) + " out of range: the sweep has " +
                              std::to_string(sweep.tasks.size()) + " tasks");
      }
      selected.push_back(&sweep.tasks[static_cast<std::size_t>(i)]);
    }
  }
  const auto t_start = Clock::now();
  const fs::path db_file = options.db.empty() ? options.out_dir / "results.sqlite" : options.db;
  fs::create_directories(options.out_dir);
  if (db_file.has_parent_path()) fs::create_directories(db_file.parent_path());
  const FileLock lock = lockDatabase(db_file);  // one sweep run per database; fails at once
  fs::create_directories(options.out_dir / "tasks");
  fs::create_directories(options.out_dir / "logs");
  ResultsDb db(db_file);
  std::map<std::string, nlohmann::json> stored;
  for (nlohmann::json& row : db.rows()) {
    if (!row["task_id"].is_string()) continue;
    const std::string id =
        row["task_id"].get<std::string>();  // (json's operator= takes its argument by value)
    stored[id] = std::move(row);
  }
  const std::string host = hostName();

  // resume: complete tasks are skipped; one finished while no parent recorded it is recorded now
  RunStats stats;
  stats.selected = static_cast<int>(selected.size());
  std::vector<const Task*> pending;
  for (const Task* t : selected) {
    const fs::path run_dir = taskDirectory(options.out_dir, *t);
    if (const std::string problem = runDirectoryProblem(run_dir); !problem.empty()) {
      if (options.keep_recorded && recordedByThisBuild(stored, t->id)) {
        ++stats.skipped;
        continue;
      }
      std::error_code ec;
      if (fs::exists(run_dir, ec)) {
        log::warning("task ", t->index, " (", t->label(), ") is incomplete: ", problem,
                     "; it runs again");
      }
      pending.push_back(t);
      continue;
    }
    ++stats.skipped;
    const auto it = stored.find(t->id);
    const std::string stored_status = it != stored.end() && it->second["task_status"].is_string()
                                          ? it->second["task_status"].get<std::string>()
                                          : "";
    if (stored_status != "ok" && stored_status != "failed") {
      // finished while no parent recorded it (the parent died): recorded now, with the
      // launch data of the row its parent wrote
      nlohmann::json row = taskRow(sweep, *t, options.out_dir);
      row["task_host"] = host;
      if (it != stored.end()) {
        for (const char* column : kLaunchColumns) {
          if (it->second.contains(column) && !it->second[column].is_null())
            row[column] = it->second[column];
        }
      }
      finishRow(row, /*wait_status=*/0, false, 0.0, run_dir,
                options.out_dir / "logs" / (t->id + ".log"));  // as exited 0
      db.put(row);
    }
  }

  const bool measured = std::any_of(pending.begin(), pending.end(), [](const Task* t) {
    return t->experiment.latency.model == sim::LatencyKind::kMeasured;
  });
  const double free_cores = freeCores();
  if (measured && options.jobs > free_cores) {
    log::warning("--jobs ", options.jobs, " exceeds the ", std::max(0.0, std::floor(free_cores)),
                 " free cores: measured latencies will include the load of the machine and of the "
                 "other tasks");
  }

  nlohmann::json run = nlohmann::json::object();
  if (!pending.empty()) {
    // the machine of this run, with its render bench measured before the tasks start
    run["run_started_utc"] = utcNow();
    run["run_id"] =
        host + ":" + std::to_string(::getpid()) + ":" + run["run_started_utc"].get<std::string>();
    run["run_sweep"] = sweep.spec.name;
    run["run_host"] = host;
    run["run_cores"] = static_cast<int>(std::thread::hardware_concurrency());
    run["run_load1"] = loadAverage1();
    run["run_jobs"] = options.jobs;
    run["run_tasks"] = static_cast<int>(pending.size());
    run["run_clbench"] = std::string(versionString());
    run["run_git"] = std::string(gitRevision());
    const std::string commit = sourceCommit(sweep.file);
    run["run_commit"] = commit.empty() ? nlohmann::json(nullptr) : nlohmann::json(commit);
    const nlohmann::json bench =
        options.render_bench
            ? renderBench(options.program, sweep.experiment_file, options.out_dir / "logs")
            : nlohmann::json(nullptr);
    run["run_render_bench"] =
        bench.is_null() ? nlohmann::json(nullptr) : nlohmann::json(bench.dump());
    run["run_render_ms_per_stereo_pair"] = bench.is_object() && bench.contains("ms_per_stereo_pair")
                                               ? bench["ms_per_stereo_pair"]
                                               : nlohmann::json(nullptr);
    db.putRun(run);
  }

  TaskProgress progress(options.progress && log::interactiveTerminal());
  std::vector<Child> running;
  std::size_t next = 0;
  double finished_wall_s = 0.0;
  int finished = 0;
  while (next < pending.size() || !running.empty()) {
    while (next < pending.size() && static_cast<int>(running.size()) < options.jobs) {
      const Task& task = *pending[next++];
      const fs::path run_dir = taskDirectory(options.out_dir, task);
      Child c;
      c.task = &task;
      c.row = taskRow(sweep, task, options.out_dir);
      c.row["task_status"] = "running";
      c.row["task_host"] = host;
      c.row["task_load1"] = loadAverage1();
      c.row["task_jobs"] = options.jobs;
      c.row["task_started_utc"] = utcNow();
      db.put(c.row);
      c.start = Clock::now();
      c.pid = launch(options.program, sweep.experiment_file, task, run_dir,
                     options.out_dir / "logs" / (task.id + ".log"));
      running.push_back(std::move(c));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    for (auto it = running.begin(); it != running.end();) {
      const double elapsed_s = std::chrono::duration<double>(Clock::now() - it->start).count();
      if (options.timeout_s > 0 && elapsed_s > options.timeout_s && !it->timed_out) {
        ::kill(it->pid, SIGKILL);
        it->timed_out = true;
      }
      int wait_status = 0;
      if (::waitpid(it->pid, &wait_status, WNOHANG) != it->pid) {
        ++it;
        continue;
      }
      const fs::path run_dir = taskDirectory(options.out_dir, *it->task);
      it->row["task_wall_s"] = elapsed_s;
      const std::string status =
          finishRow(it->row, wait_status, it->timed_out, options.timeout_s, run_dir,
                    options.out_dir / "logs" / (it->task->id + ".log"));
      db.put(it->row);
      if (status == "ok") ++stats.ok;
      if (status == "failed") ++stats.failed;
      if (status == "error") {
        ++stats.errors;
        log::warning("task ", it->task->index, " (", it->task->label(),
                     "): ", it->row["task_failure"].get<std::string>());
      }
      finished_wall_s += elapsed_s;
      ++finished;
      it = running.erase(it);
    }
    const int remaining = static_cast<int>(pending.size() - next + running.size());
    const double eta_s = finished > 0 ? finished_wall_s / finished * remaining /
                                            std::min(options.jobs, std::max(remaining, 1))
                                      : -1.0;
    progress.draw(progressLine(
        sweep.spec.name, stats.skipped + stats.ok + stats.failed + stats.errors, stats.selected,
        stats.failed + stats.errors, static_cast<int>(running.size()), eta_s));
  }
  progress.clear();
  if (!pending.empty()) {
    run["run_finished_utc"] = utcNow();
    db.putRun(run);
  }
  stats.wall_s = std::chrono::duration<double>(Clock::now() - t_start).count();
  return stats;
}

}  // namespace clb::sweep
