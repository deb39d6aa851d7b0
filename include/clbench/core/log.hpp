#pragma once
/// \file Leveled logging and a progress display for long work.
///
/// Messages go to a process-wide sink (stderr by default). The progress display draws
/// on a terminal only: in CI (CI env set), in pipes and in files it stays quiet.
#include <chrono>
#include <functional>
#include <string>
#include <string_view>

#include "clbench/core/error.hpp"

namespace clb::log {

enum class Level { kDebug = 0, kInfo = 1, kWarning = 2, kError = 3, kOff = 4 };

/// Parses "debug", "info", "warning", "error" or "off"; throws InvalidArgument otherwise.
Level parseLevel(std::string_view name);
std::string_view levelName(Level level);

/// Messages below this level are dropped. Default: kInfo, or CLBENCH_LOG_LEVEL.
void setLevel(Level level);
Level level();

/// Where messages go. The default writes "[clbench] warning: text" lines to stderr.
using Sink = std::function<void(Level, std::string_view)>;
/// Replaces the sink; returns the previous one (pass it back to restore).
Sink setSink(Sink sink);

/// Emits one message (thread-safe).
void write(Level level, std::string_view text);

template <class... Args>
void debug(const Args&... args) {
  if (level() <= Level::kDebug) write(Level::kDebug, internal::concat(args...));
}
template <class... Args>
void info(const Args&... args) {
  if (level() <= Level::kInfo) write(Level::kInfo, internal::concat(args...));
}
template <class... Args>
void warning(const Args&... args) {
  if (level() <= Level::kWarning) write(Level::kWarning, internal::concat(args...));
}
template <class... Args>
void error(const Args&... args) {
  if (level() <= Level::kError) write(Level::kError, internal::concat(args...));
}

/// A duration for people: "42 s", "17 min", "2.5 h" (ETAs of progress lines).
std::string formatDuration(double seconds);

/// True when stderr is a terminal and the CI variable is not set.
bool interactiveTerminal();

/// A one-line progress display of simulated work: "sim 12.3/60.0 s  RTF 4.2x  ETA 11 s".
/// Redraws at most every `min_interval` and only on an interactive terminal; `finish()`
/// clears the line. Not thread-safe: one owner updates it.
class Progress {
 public:
  /// `total_sim_s` > 0: the simulated seconds the job will cover; `label` prefixes the line.
  Progress(std::string label, double total_sim_s, bool enabled = interactiveTerminal(),
           std::chrono::milliseconds min_interval = std::chrono::milliseconds(200));
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  /// Reports that `sim_s` simulated seconds are done.
  void update(double sim_s);
  void finish();
  /// The text the display would show now (also when it is disabled; used by tests).
  std::string line(double sim_s) const;

 private:
  std::string label_;
  double total_sim_s_;
  bool enabled_;
  bool drawn_ = false;
  std::chrono::milliseconds min_interval_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

}  // namespace clb::log
