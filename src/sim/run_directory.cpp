#include "clbench/sim/run_directory.hpp"

#include <algorithm>
#include <cmath>

#include "clbench/control/top_view_plot.hpp"
#include "clbench/core/error.hpp"
#include "clbench/core/files.hpp"
#include "clbench/core/version.hpp"
#include "clbench/io/tum.hpp"
#include "clbench/metrics/alignment.hpp"
#include "clbench/metrics/error_plot.hpp"
#include "clbench/metrics/relative_error.hpp"
#include "clbench/metrics/tracking_metrics.hpp"

namespace clb::sim {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// the failures judged on a finished episode, as summary.json begins their reasons
const std::string kTrackLoss = "track loss ";
const std::string kRmseBound = "navigation failure: tracking RMSE above ";

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = p * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

DurationStats durationStats(const std::vector<double>& values) {
  if (values.empty()) return {};
  double sum = 0.0;
  for (double x : values) sum += x;
  return {.mean_ms = sum / static_cast<double>(values.size()),
          .p50_ms = percentile(values, 0.5),
          .p95_ms = percentile(values, 0.95),
          .max_ms = *std::max_element(values.begin(), values.end())};
}

/// Only the trajectory phase is scored.
Trajectory fromTime(const Trajectory& t, TimeNs t0) {
  Trajectory out;
  for (const StampedPose& p : t) {
    if (p.t_ns >= t0) out.push_back(p);
  }
  return out;
}

ErrorSummary errorSummary(const Trajectory& reference, const Trajectory& estimate) {
  const auto pairs = metrics::associate(reference, estimate, metrics::kDefaultMaxPairingDtNs);
  const metrics::ErrorStats pos =
      metrics::errorStats(metrics::positionErrors(reference, estimate, pairs));
  const metrics::ErrorStats rot =
      metrics::errorStats(metrics::orientationErrorsDeg(reference, estimate, pairs));
  if (pos.count == 0) return {};
  return {.rmse_m = pos.rmse,
          .max_m = pos.max,
          .median_m = pos.median,
          .orientation_rmse_deg = rot.rmse,
          .pairs = static_cast<std::int64_t>(pos.count),
          .unpaired = static_cast<std::int64_t>(pairs.unmatched)};
}

}  // namespace

bool stoppedEarly(const std::string& failure) {
  return !failure.empty() && !failure.starts_with(kTrackLoss) && !failure.starts_with(kRmseBound);
}

Summary summarize(const Experiment& e, const EpisodeRecord& r) {
  Summary s;
  const Trajectory desired = fromTime(r.desired, r.trajectory_start_ns);
  const Trajectory actual = fromTime(r.actual, r.trajectory_start_ns);
  const Trajectory estimate = fromTime(r.estimate, r.trajectory_start_ns);

  s.tracking = errorSummary(desired, actual);
  static_cast<ErrorSummary&>(s.estimation) = errorSummary(actual, estimate);
  // the estimate aligned to the truth (by the named method), and its relative error
  const auto pairs = metrics::associate(actual, estimate, metrics::kDefaultMaxPairingDtNs);
  s.estimation.alignment = e.scoring.alignment;
  try {
    const auto fit =
        metrics::align(actual, estimate, pairs, metrics::parseAlignment(e.scoring.alignment));
    const Trajectory aligned = metrics::applyAlignment(estimate, fit);
    s.estimation.aligned_rmse_m = errorSummary(actual, aligned).rmse_m;
  } catch (const InvalidArgument& err) {
    s.estimation.alignment_error = err.what();  // too few or degenerate pairs
  }
  if (!pairs.pairs.empty()) {
    for (const auto& r : metrics::relativeErrors(actual, estimate, pairs, e.scoring.segments_m)) {
      s.estimation.relative.push_back({.segment_m = r.segment_m,
                                       .count = static_cast<std::int64_t>(r.count),
                                       .trans_rmse_m = r.trans_rmse_m,
                                       .trans_mean_percent = r.trans_mean_percent,
                                       .rot_mean_deg = r.rot_mean_deg});
    }
  }

  std::vector<double> latency_ms, wait_ms, compute_ms;
  std::int64_t processed = 0, dropped = 0;
  for (const FrameTiming& f : r.frames) {
    if (f.dropped) ++dropped;
    if (f.deliver_ns < 0) continue;
    ++processed;
    latency_ms.push_back(toSeconds(f.latencyNs()) * 1e3);
    wait_ms.push_back(toSeconds(f.queueWaitNs()) * 1e3);
    compute_ms.push_back(toSeconds(f.compute.ready_ns) * 1e3);
  }
  s.latency_ms = durationStats(latency_ms);
  s.queue_wait_ms = durationStats(wait_ms);
  s.compute_ms = durationStats(compute_ms);
  s.frames = {.captured = static_cast<std::int64_t>(r.frames.size()),
              .processed = processed,
              .dropped = dropped};
  const double track_loss =
      metrics::trackLoss(r.valid_estimate_ns, r.planned_end_ns - r.trajectory_start_ns);
  s.track_loss_ratio = track_loss;
  s.loss = LossSummary{.count = r.loss.count,
                       .lost_s = toSeconds(r.loss.lost_ns),
                       .longest_s = toSeconds(r.loss.longest_ns),
                       .dead_reckoned_s = toSeconds(r.loss.dead_reckoned_ns)};

  std::string failure = r.failure;  // the scheduler's: it stopped the episode
  if (failure.empty() && track_loss >= e.failure.track_loss_threshold) {
    failure = kTrackLoss + std::to_string(track_loss) +
              " >= " + std::to_string(e.failure.track_loss_threshold);
  }
  if (failure.empty() && s.tracking.rmse_m && *s.tracking.rmse_m > e.failure.max_tracking_rmse_m) {
    failure = kRmseBound + std::to_string(e.failure.max_tracking_rmse_m) + " m";
  }
  if (!r.desired.empty() && !r.actual.empty()) {
    const double d = (r.actual.back().T_w_b.translation().head<2>() -
                      r.desired.back().T_w_b.translation().head<2>())
                         .norm();
    s.goal = GoalSummary{.final_error_m = d, .reached = d <= e.failure.goal_radius_m};
  }
  s.status = failure.empty() ? "ok" : "failed";
  if (!failure.empty()) s.failure = failure;

  s.experiment = e.name;
  s.trajectory = e.trajectory.name;
  s.speed_mps = e.speed;
  s.estimator = e.estimator.id;
  s.imu = e.imu.name;
  s.mode = e.mode == LoopMode::kClosed ? "closed" : "open";
  const char* models[] = {"measured", "constant", "distribution", "replay"};
  s.latency_model = models[static_cast<int>(e.latency.model)];
  s.seed = e.seed;
  s.start_motion = r.start_motion;
  s.rendered = r.rendered;
  s.warnings = {.ode_messages = r.ode_messages, .embree_errors = r.embree_errors};
  const double sim_s = toSeconds(r.end_ns);
  s.timing = Timing{.sim_s = sim_s,
                    .wall_s = r.wall_s,
                    .real_time_factor = r.wall_s > 0 ? sim_s / r.wall_s : 0.0};
  s.version =
      BuildVersion{.clbench = std::string(versionString()), .git = std::string(gitRevision())};
  return s;
}

json withoutTiming(json summary) {
  summary.erase("timing");
  summary.erase("version");
  return summary;
}

const std::vector<std::string>& runDirectoryFiles() {
  static const std::vector<std::string> files{"config.yaml", "summary.json",  "desired.tum",
                                              "actual.tum",  "estimate.tum",  "latency.csv",
                                              "events.log",  "trajectory.png"};
  return files;
}

std::vector<std::string> missingRunFiles(const fs::path& dir) {
  std::vector<std::string> missing;
  std::error_code ec;
  for (const std::string& f : runDirectoryFiles()) {
    if (!fs::is_regular_file(dir / f, ec)) missing.push_back(f);
  }
  return missing;
}

bool isRunDirectory(const fs::path& dir) {
  std::error_code ec;
  const auto& known = runDirectoryFiles();
  bool any = false;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (!entry.is_regular_file(ec)) return false;
    if (name != "error.png" && std::find(known.begin(), known.end(), name) == known.end())
      return false;
    any = true;
  }
  return any && !ec;
}

OutputDirectory openRunDirectory(const fs::path& dir, bool force) {
  return OutputDirectory(dir, "run directory", isRunDirectory, force);
}

void writeRunDirectory(const fs::path& dir, const Experiment& e, const EpisodeRecord& r,
                       const Summary& summary) {
  OutputDirectory out = openRunDirectory(dir);
  writeRunFiles(out.staging(), e, r, summary);
  out.commit();
}

void writeRunFiles(const fs::path& partial, const Experiment& e, const EpisodeRecord& r,
                   const Summary& summary) {
  writeFileAtomic(partial / "config.yaml", config::toYaml(e));
  writeFileAtomic(partial / "summary.json", summary.toText());
  io::writeTum(partial / "desired.tum", r.desired);
  io::writeTum(partial / "actual.tum", r.actual);
  io::writeTum(partial / "estimate.tum", r.estimate);
  writeFileAtomic(partial / "latency.csv", latencyCsv(r.frames));
  std::string events;
  for (const std::string& line : r.events) events += line + "\n";
  writeFileAtomic(partial / "events.log", events);

  auto series = [](const std::string& label, const Trajectory& t, std::array<std::uint8_t, 3> rgb,
                   int px) {
    control::PlotSeries s{.label = label, .rgb = rgb, .thickness_px = px};
    for (const StampedPose& p : t)
      s.points.emplace_back(p.T_w_b.translation().x(), p.T_w_b.translation().y());
    return s;
  };
  control::TopViewPlot plot{.title = e.name + ": " + e.trajectory.name + " at " +
                                     std::to_string(e.speed).substr(0, 4) + " m/s, " +
                                     e.estimator.id,
                            .series = {series("desired", r.desired, {30, 30, 30}, 2),
                                       series("actual", r.actual, {20, 90, 220}, 2)}};
  if (!r.estimate.empty()) plot.series.push_back(series("estimate", r.estimate, {220, 60, 30}, 1));
  writeFileAtomic(partial / "trajectory.png", control::renderTopViewPng(plot));

  // errors over time: tracking (actual vs desired) and estimation (estimate vs actual)
  auto errorSeries = [&](const std::string& label, const Trajectory& ref, const Trajectory& est,
                         std::array<std::uint8_t, 3> rgb) {
    metrics::ErrorSeries out{.label = label, .rgb = rgb};
    const auto pairs = metrics::associate(ref, est, metrics::kDefaultMaxPairingDtNs);
    const auto err = metrics::positionErrors(ref, est, pairs);
    for (std::size_t i = 0; i < err.size(); ++i) {
      out.t_s.push_back(toSeconds(est[pairs.pairs[i].second].t_ns));
      out.value.push_back(err[i]);
    }
    return out;
  };
  std::vector<metrics::ErrorSeries> errors{
      errorSeries("tracking (actual - desired)", r.desired, r.actual, {20, 90, 220}),
      errorSeries("estimation (estimate - actual)", r.actual, r.estimate, {220, 60, 30})};
  std::erase_if(errors, [](const metrics::ErrorSeries& s) { return s.t_s.empty(); });
  if (!errors.empty()) {
    const std::vector<unsigned char> png =
        metrics::renderErrorPlotPng(errors, e.name + ": position errors");
    writeFileAtomic(partial / "error.png",
                    std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
  }
}

}  // namespace clb::sim
