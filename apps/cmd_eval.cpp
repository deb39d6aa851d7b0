// clbench eval: a trajectory estimate against a reference (TUM, EuRoC or KITTI files).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "clbench/io/trajectory_file.hpp"
#include "clbench/metrics/alignment.hpp"
#include "clbench/metrics/relative_error.hpp"
#include "clbench/metrics/tracking_metrics.hpp"
#include "clbench/sim/experiment.hpp"
#include "commands.hpp"

namespace clb::cli {
namespace {
using nlohmann::json;

json statsJson(const metrics::ErrorStats& s) {
  return {{"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median},
          {"std", s.std},   {"min", s.min},   {"max", s.max}};
}

/// Pairs (reference, estimate): by index when either file has no stamps (KITTI), else
/// as evo pairs them (`metrics::associate`: each pose of the shorter file with the
/// nearest stamp of the other within `max_dt_ns`).
metrics::Association pairPoses(const io::TrajectoryFile& ref, const io::TrajectoryFile& est,
                               TimeNs max_dt_ns, bool& by_index) {
  by_index =
      ref.format == io::TrajectoryFormat::kKitti || est.format == io::TrajectoryFormat::kKitti;
  if (!by_index) return metrics::associate(ref.trajectory, est.trajectory, max_dt_ns);
  metrics::Association a;
  const std::size_t n = std::min(ref.trajectory.size(), est.trajectory.size());
  for (std::size_t i = 0; i < n; ++i) a.pairs.emplace_back(i, i);
  a.unmatched = est.trajectory.size() - n;
  return a;
}

/// Poses whose stamp equals the previous pose's (the readers warn about them).
std::size_t repeatedStamps(const Trajectory& t) {
  std::size_t n = 0;
  for (std::size_t i = 1; i < t.size(); ++i) n += t[i].t_ns == t[i - 1].t_ns ? 1 : 0;
  return n;
}

json evaluate(const std::string& ref_path, const std::string& est_path,
              std::optional<io::TrajectoryFormat> format, metrics::Alignment kind,
              const std::vector<double>& deltas_m, double max_dt_s) {
  const io::TrajectoryFile ref = io::readTrajectory(ref_path, format);
  const io::TrajectoryFile est = io::readTrajectory(est_path, format);
  bool by_index = false;
  const metrics::Association pairs = pairPoses(ref, est, fromSeconds(max_dt_s), by_index);
  if (pairs.pairs.empty()) {
    throw FileError(est_path,
                    "no pose pairs with the reference " + ref_path +
                        (by_index ? "" : " within --max-dt " + std::to_string(max_dt_s) + " s"));
  }
  const metrics::AlignmentResult fit = metrics::align(ref.trajectory, est.trajectory, pairs, kind);
  const Trajectory aligned = metrics::applyAlignment(est.trajectory, fit);

  json out;
  out["reference"] = {{"file", ref_path},
                      {"format", io::trajectoryFormatName(ref.format)},
                      {"poses", ref.trajectory.size()},
                      {"repeated_stamps", repeatedStamps(ref.trajectory)}};
  out["estimate"] = {{"file", est_path},
                     {"format", io::trajectoryFormatName(est.format)},
                     {"poses", est.trajectory.size()},
                     {"repeated_stamps", repeatedStamps(est.trajectory)}};
  out["association"] = {{"by", by_index ? "index" : "time"},
                        {"max_dt_s", by_index ? json(nullptr) : json(max_dt_s)},
                        {"pairs", pairs.pairs.size()},
                        {"unpaired_estimate_poses", pairs.unmatched}};
  const Quat q(fit.T_ref_est.linear());
  const Vec3 t = fit.T_ref_est.translation();
  out["alignment"] = {
      {"method", metrics::alignmentName(kind)},
      {"translation_m", {t.x(), t.y(), t.z()}},
      {"rotation_wxyz", {q.w(), q.x(), q.y(), q.z()}},
      {"yaw_deg", radToDeg(std::atan2(fit.T_ref_est.linear()(1, 0), fit.T_ref_est.linear()(0, 0)))},
      {"scale", fit.scale}};
  out["ate"] = {
      {"translation_m",
       statsJson(metrics::errorStats(metrics::positionErrors(ref.trajectory, aligned, pairs)))},
      {"rotation_deg", statsJson(metrics::errorStats(
                           metrics::orientationErrorsDeg(ref.trajectory, aligned, pairs)))}};
  json relative = json::array();
  for (const metrics::RelativeErrorStats& r :
       metrics::relativeErrors(ref.trajectory, aligned, pairs, deltas_m)) {
    relative.push_back({{"segment_m", r.segment_m},
                        {"count", r.count},
                        {"trans_rmse_m", r.trans_rmse_m},
                        {"trans_mean_percent", r.trans_mean_percent},
                        {"rot_mean_deg", r.rot_mean_deg},
                        {"rot_deg_per_100m", r.rot_mean_deg * 100.0 / r.segment_m},
                        {"yaw_mean_deg", r.yaw_mean_deg}});
  }
  out["relative"] = relative;
  out["reference_length_m"] = metrics::travelledDistance(ref.trajectory);
  return out;
}

/// A finite number, > 0 (`positive`) or >= 0, at most `max`: CLI11's PositiveNumber and
/// NonNegativeNumber let "nan" and "inf" through.
CLI::Validator finiteNumber(bool positive, double max) {
  return CLI::Validator(
      [positive, max](std::string& text) -> std::string {
        double x = 0.0;
        if (!CLI::detail::lexical_cast(text, x)) return "'" + text + "' is not a number";
        if (!std::isfinite(x)) return "'" + text + "' is not a finite number";
        if (positive ? !(x > 0.0) : !(x >= 0.0))
          return "'" + text + "' must be " + (positive ? "> 0" : ">= 0");
        if (x > max) {
          char limit[32];
          std::snprintf(limit, sizeof limit, "%g", max);
          return "'" + text + "' is above " + limit;
        }
        return {};
      },
      positive ? "POSITIVE" : "NON-NEGATIVE");
}

std::string number(const json& j, const char* fmt) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, j.get<double>());
  return buf;
}

std::string table(const json& r) {
  std::string out;
  const json& as = r["association"];
  out += "reference: " + r["reference"]["file"].get<std::string>() + " (" +
         r["reference"]["format"].get<std::string>() + ", " +
         std::to_string(r["reference"]["poses"].get<int>()) + " poses, " +
         number(r["reference_length_m"], "%.3f") + " m)\n";
  out += "estimate:  " + r["estimate"]["file"].get<std::string>() + " (" +
         r["estimate"]["format"].get<std::string>() + ", " +
         std::to_string(r["estimate"]["poses"].get<int>()) + " poses)\n";
  out += "pairs:     " + std::to_string(as["pairs"].get<int>()) + " by " +
         as["by"].get<std::string>() +
         (as["max_dt_s"].is_null() ? std::string()
                                   : " within " + number(as["max_dt_s"], "%g") + " s") +
         ", " + std::to_string(as["unpaired_estimate_poses"].get<int>()) +
         " estimate poses unpaired\n";
  const json& al = r["alignment"];
  out += "alignment: " + al["method"].get<std::string>() + ", t = (" +
         number(al["translation_m"][0], "%.6f") + ", " + number(al["translation_m"][1], "%.6f") +
         ", " + number(al["translation_m"][2], "%.6f") + ") m, q_wxyz = (" +
         number(al["rotation_wxyz"][0], "%.6f") + ", " + number(al["rotation_wxyz"][1], "%.6f") +
         ", " + number(al["rotation_wxyz"][2], "%.6f") + ", " +
         number(al["rotation_wxyz"][3], "%.6f") + "), scale = " + number(al["scale"], "%.6f") +
         "\n\n";
  out +=
      "| absolute error | rmse | mean | median | std | min | max "
      "|\n|---|---|---|---|---|---|---|\n";
  for (const auto& [key, label] :
       {std::pair{"translation_m", "translation (m)"}, {"rotation_deg", "rotation (deg)"}}) {
    const json& s = r["ate"][key];
    out += std::string("| ") + label;
    for (const char* f : {"rmse", "mean", "median", "std", "min", "max"})
      out += " | " + number(s[f], "%.6f");
    out += " |\n";
  }
  out +=
      "\n| segment (m) | count | trans rmse (m) | trans mean (%) | rot mean (deg) | rot (deg/100 "
      "m) |\n"
      "|---|---|---|---|---|---|\n";
  for (const json& s : r["relative"]) {
    out += "| " + number(s["segment_m"], "%g") + " | " + std::to_string(s["count"].get<int>()) +
           " | " + number(s["trans_rmse_m"], "%.6f") + " | " +
           number(s["trans_mean_percent"], "%.4f") + " | " + number(s["rot_mean_deg"], "%.6f") +
           " | " + number(s["rot_deg_per_100m"], "%.4f") + " |\n";
  }
  return out;
}

}  // namespace

void addEvalCommands(CLI::App& app) {
  struct Args {
    std::string ref, est, format, align = "posyaw";
    std::vector<double> deltas_m = sim::ScoringParams{}.segments_m;
    double max_dt_s = toSeconds(metrics::kEvoMaxPairingDtNs);
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "eval", "Score a trajectory estimate against a reference (TUM, EuRoC, KITTI)");
  cmd->add_option("--ref", a->ref, "reference trajectory file")->required();
  cmd->add_option("--est", a->est, "estimated trajectory file")->required();
  cmd->add_option("--format", a->format,
                  "force the format of both files (default: recognised from the content)")
      ->check(CLI::IsMember({"tum", "euroc", "kitti"}));
  cmd->add_option("--align", a->align, "alignment of the estimate before the absolute error")
      ->check(CLI::IsMember({"none", "se3", "posyaw", "sim3"}))
      ->capture_default_str();
  cmd->add_option("--delta", a->deltas_m, "relative-error segment lengths in m (repeatable)")
      ->check(finiteNumber(true, 1e9))
      ->capture_default_str();
  cmd->add_option("--max-dt", a->max_dt_s,
                  "s, largest stamp difference of a time pair (evo's max_diff)")
      ->check(finiteNumber(false, 1e6))
      ->capture_default_str();
  cmd->add_flag("--json", a->json, "print one JSON object instead of the tables");
  cmd->callback([a] {
    std::optional<io::TrajectoryFormat> format;
    if (!a->format.empty()) format = io::parseTrajectoryFormat(a->format);
    const json result = evaluate(a->ref, a->est, format, metrics::parseAlignment(a->align),
                                 a->deltas_m, a->max_dt_s);
    std::cout << (a->json ? result.dump() + "\n" : table(result));
  });
}

}  // namespace clb::cli
