#include "clbench/core/log.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <mutex>

namespace clb::log {
namespace {
std::mutex& sinkMutex() {
  static std::mutex m;
  return m;
}
Level initialLevel() {
  if (const char* env = std::getenv("CLBENCH_LOG_LEVEL")) {
    try {
      return parseLevel(env);
    } catch (const Error&) {
    }
  }
  return Level::kInfo;
}
Level& currentLevel() {
  static Level level = initialLevel();
  return level;
}
void defaultSink(Level level, std::string_view text) {
  std::cerr << "[clbench] " << levelName(level) << ": " << text << '\n';
}
Sink& currentSink() {
  static Sink sink = defaultSink;
  return sink;
}
}  // namespace

Level parseLevel(std::string_view name) {
  if (name == "debug") return Level::kDebug;
  if (name == "info") return Level::kInfo;
  if (name == "warning") return Level::kWarning;
  if (name == "error") return Level::kError;
  if (name == "off") return Level::kOff;
  throw InvalidArgument(internal::concat("unknown log level '", name,
                                         "'; expected debug, info, warning, error or off"));
}

std::string_view levelName(Level level) {
  switch (level) {
    case Level::kDebug:
      return "debug";
    case Level::kInfo:
      return "info";
    case Level::kWarning:
      return "warning";
    case Level::kError:
      return "error";
    case Level::kOff:
      return "off";
  }
  return "?";
}

void setLevel(Level level) { currentLevel() = level; }
Level level() { return currentLevel(); }

Sink setSink(Sink sink) {
  std::lock_guard lock(sinkMutex());
  Sink old = std::move(currentSink());
  currentSink() = sink ? std::move(sink) : Sink(defaultSink);
  return old;
}

void write(Level level, std::string_view text) {
  if (level < currentLevel() || level == Level::kOff) return;
  std::lock_guard lock(sinkMutex());
  currentSink()(level, text);
}

std::string formatDuration(double s) {
  char buf[32];
  if (s < 90.0) {
    std::snprintf(buf, sizeof buf, "%.0f s", s);
  } else if (s < 5400.0) {
    std::snprintf(buf, sizeof buf, "%.0f min", s / 60.0);
  } else {
    std::snprintf(buf, sizeof buf, "%.1f h", s / 3600.0);
  }
  return buf;
}

bool interactiveTerminal() {
  const char* ci = std::getenv("CI");
  if (ci != nullptr && *ci != '\0' && std::string_view(ci) != "false") return false;
  return ::isatty(STDERR_FILENO) == 1;
}

Progress::Progress(std::string label, double total_sim_s, bool enabled,
                   std::chrono::milliseconds min_interval)
    : label_(std::move(label)),
      total_sim_s_(total_sim_s),
      enabled_(enabled),
      min_interval_(min_interval),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_ - min_interval) {}

Progress::~Progress() { finish(); }

std::string Progress::line(double sim_s) const {
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  char buf[160];
  const int n =
      std::snprintf(buf, sizeof buf, "%s  sim %.1f/%.1f s", label_.c_str(), sim_s, total_sim_s_);
  std::string out(buf, static_cast<std::size_t>(std::max(n, 0)));
  if (wall_s > 0.05 && sim_s > 0.0) {
    const double rtf = sim_s / wall_s;
    std::snprintf(buf, sizeof buf, "  RTF %.2fx  ETA %s", rtf,
                  formatDuration(std::max(0.0, total_sim_s_ - sim_s) / rtf).c_str());
    out += buf;
  }
  return out;
}

void Progress::update(double sim_s) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_draw_ < min_interval_) return;
  last_draw_ = now;
  std::fprintf(stderr, "\r\033[K%s", line(sim_s).c_str());
  std::fflush(stderr);
  drawn_ = true;
}

void Progress::finish() {
  if (drawn_) {
    std::fprintf(stderr, "\r\033[K");
    std::fflush(stderr);
    drawn_ = false;
  }
}

}  // namespace clb::log
