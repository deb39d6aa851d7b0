#include "clbench/sweep/estimate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "clbench/config/config.hpp"
#include "clbench/core/error.hpp"
#include "clbench/sim/episode.hpp"
#include "sweep/report_text.hpp"

namespace clb::sweep {
namespace {

using internal::number;
using internal::text;

double median(std::vector<double> xs) {
  if (xs.empty()) return internal::kNaN;
  std::sort(xs.begin(), xs.end());
  const std::size_t n = xs.size();
  return n % 2 == 1 ? xs[n / 2] : 0.5 * (xs[n / 2 - 1] + xs[n / 2]);
}

std::string hours(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f h", s / 3600.0);
  return buf;
}

}  // namespace

SweepEstimate estimateSweep(const Sweep& sweep, const std::vector<nlohmann::json>& rows,
                            EstimateTasks which) {
  SweepEstimate out;
  out.sweep = sweep.spec.name;
  out.sweep_tasks = static_cast<int>(sweep.tasks.size());
  out.unfinished_only = which == EstimateTasks::kUnfinished;
  std::set<std::string> finished;
  if (out.unfinished_only) {
    for (const nlohmann::json& row : rows)
      if (internal::isFinished(row)) finished.insert(text(row, "task_id"));
  }
  // tasks that differ only in IMU, estimator or seed share their planned time: made once
  // per (trajectory, controller, speed, start phase), as the desired trajectory is dear
  std::map<std::string, double> planned_s;
  for (const Task& t : sweep.tasks) {
    if (finished.contains(t.id)) continue;
    const sim::Experiment& e = t.experiment;
    const std::string key = config::toYaml(e.trajectory) + config::toYaml(e.controller) +
                            std::to_string(e.speed) + "/" +
                            std::to_string(e.estimator.start_duration_s);
    auto [planned, fresh] = planned_s.try_emplace(key, 0.0);
    if (fresh) planned->second = toSeconds(sim::plannedEndNs(e));
    const std::string& id = e.estimator.id;
    auto it = std::find_if(out.estimators.begin(), out.estimators.end(),
                           [&](const EstimatorCost& c) { return c.estimator == id; });
    if (it == out.estimators.end()) {
      out.estimators.push_back({.estimator = id});
      it = out.estimators.end() - 1;
    }
    ++it->tasks;
    const double sim_s = planned->second;
    it->sim_s += sim_s;
    out.sim_s += sim_s;
  }
  for (EstimatorCost& c : out.estimators) {
    double wall_s = 0.0, sim_s = 0.0;
    std::vector<double> loads;
    for (const nlohmann::json& row : rows) {
      if (text(row, "estimator") != c.estimator || !internal::isFinished(row)) continue;
      const double w = number(row, "task_wall_s"), s = number(row, "timing.sim_s");
      if (!std::isfinite(w) || !(s > 0.0)) continue;
      ++c.measured;
      wall_s += w;
      sim_s += s;
      if (const double load = number(row, "task_load1"); std::isfinite(load)) loads.push_back(load);
    }
    if (c.measured == 0) {
      out.complete = false;
      continue;
    }
    c.wall_per_sim_s = wall_s / sim_s;
    c.load1 = median(loads);
    c.wall_s = c.sim_s * c.wall_per_sim_s;
    out.wall_s += c.wall_s;
  }
  return out;
}

std::string formatEstimate(const SweepEstimate& e, int jobs) {
  if (jobs < 1)
    throw InvalidArgument("estimate: jobs must be at least 1, got " + std::to_string(jobs));
  std::string out =
      "| estimator | tasks | simulated | measured tasks | wall s per simulated s | load1 | "
      "estimated wall |\n";
  out += "|---|---:|---:|---:|---:|---:|---:|\n";
  char buf[256];
  for (const EstimatorCost& c : e.estimators) {
    if (c.measured == 0) {
      std::snprintf(buf, sizeof buf, "| %s | %d | %s | 0 | - | - | no measurement |\n",
                    c.estimator.c_str(), c.tasks, hours(c.sim_s).c_str());
    } else {
      std::snprintf(buf, sizeof buf, "| %s | %d | %s | %d | %.3f | %.1f | %s |\n",
                    c.estimator.c_str(), c.tasks, hours(c.sim_s).c_str(), c.measured,
                    c.wall_per_sim_s, c.load1, hours(c.wall_s).c_str());
    }
    out += buf;
  }
  const int tasks = e.tasks();
  const std::string which = e.unfinished_only ? std::to_string(tasks) + " of its " +
                                                    std::to_string(e.sweep_tasks) +
                                                    " tasks not finished in the database"
                                              : std::to_string(tasks) + " tasks";
  std::snprintf(buf, sizeof buf,
                "\nsweep '%s': %s, %s simulated; %s one task after another, %s on %d at once%s\n",
                e.sweep.c_str(), which.c_str(), hours(e.sim_s).c_str(), hours(e.wall_s).c_str(),
                hours(e.wall_s / jobs).c_str(), jobs,
                e.complete ? "" : " (without the estimators that have no measurement)");
  out += buf;
  return out;
}

}  // namespace clb::sweep
