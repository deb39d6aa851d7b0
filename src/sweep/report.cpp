#include "clbench/sweep/report.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>

#include <opencv2/imgproc.hpp>

#include "clbench/config/config.hpp"
#include "clbench/control/top_view_plot.hpp"
#include "clbench/core/error.hpp"
#include "clbench/io/tum.hpp"
#include "clbench/metrics/error_plot.hpp"
#include "clbench/sim/experiment.hpp"
#include "clbench/sim/run_directory.hpp"
#include "clbench/sweep/results_db.hpp"
#include "plot/plot_drawing.hpp"
#include "clbench/sweep/estimate.hpp"
#include "clbench/sweep/paper_compare.hpp"
#include "sweep/report_text.hpp"

namespace clb::sweep {
namespace {

using internal::csvField;
using internal::fixed;
using internal::isFinished;
using internal::kNaN;
using internal::latexEscape;
using internal::meanOf;
using internal::number;
using internal::speedText;
using internal::text;

/// A database row as the report reads it: the task's outcome and the summary.json fields
/// (sim::Summary members, in the columns flattenSummary names) that the tables use. "?"
/// and NaN where the row has none: a task that crashed has only the fields known before
/// the run (mode, imu, trajectory, speed, estimator).
struct ResultRow {
  std::string status;           ///< task_status
  std::string run_dir;          ///< task_run_dir
  std::string config;           ///< task_config
  std::string mode;             ///< Summary::mode
  std::string imu;              ///< Summary::imu
  std::string trajectory;       ///< Summary::trajectory
  std::string estimator;        ///< the report's column: Summary::estimator and the other axes
  std::string series;           ///< the column without the latency model's axes
  std::string map_series;       ///< the column without the drift-latency map's two axes
  std::string latency_setting;  ///< the values of the latency axes; empty without one
  double speed_mps;             ///< m/s, Summary::speed_mps
  double latency_mean_ms;       ///< ms, Summary::latency_ms.mean_ms
  double compute_mean_ms;       ///< ms, Summary::compute_ms.mean_ms
  double tracking_rmse_m;       ///< m, Summary::tracking.rmse_m
  double aligned_rmse_m;        ///< m, Summary::estimation.aligned_rmse_m
  double goal_reached;          ///< Summary::goal.reached: 1, 0, or NaN when not recorded
  bool stopped_early;           ///< sim::stoppedEarly(Summary::failure)

  /// The task ran to its end (ok or failed), not crashed or still running.
  bool finished() const { return status == "ok" || status == "failed"; }
  /// The headline metric of a table of `table_mode`: the aligned estimation error open
  /// loop, the tracking error closed loop. A closed-loop episode stopped before its path's
  /// end (diverged, left the world, dead reckoning past its bound) has none: its RMSE up
  /// to the stop is not the path's, and the robot did not navigate it (a navigation
  /// failure, so its cell is a dash).
  double metric(const std::string& table_mode) const {
    if (table_mode == "open") return aligned_rmse_m;
    return stopped_early ? kNaN : tracking_rmse_m;
  }
};

/// The column of the results database that ResultRow::metric reads.
const char* metricColumn(const std::string& table_mode) {
  return table_mode == "open" ? "estimation.aligned_rmse_m" : "tracking.rmse_m";
}

/// The drift axis of the drift-latency maps.
constexpr const char* kDriftAxis = "estimator.drift_percent";
/// The latency axis of the drift-latency maps.
constexpr const char* kConstantLatencyAxis = "latency.constant_ms";

bool isLatencyAxis(const std::string& key) {
  return key == "latency" || key.starts_with("latency.");
}

/// An axis value as the labels print it.
std::string axisText(const nlohmann::json& value) {
  return value.is_string() ? value.get<std::string>() : value.dump();
}

/// Which of a row's other axes a label leaves out.
enum class Without {
  kNothing,          ///< the report's column
  kLatency,          ///< a line of the latency plot
  kDriftAndLatency,  ///< a drift-latency map (its two axes; other latency axes stay)
};

/// The report's column of a database row: its estimator, then "key=value" for each axis
/// of the sweep that is not a table, a row, the estimator or the repeat (say
/// `estimator.tracking_prior` or `latency.cpu_scale`), so that no cell averages tasks of
/// different settings; without the latency model's axes (`latency`, `latency.*`) for one
/// line of the latency plot; without the drift axis and `latency.constant_ms` for one
/// drift-latency map.
std::string columnLabel(const nlohmann::json& row, Without without) {
  std::string label = text(row, "estimator");
  for (const auto& [column, value] : row.items()) {
    if (!column.starts_with("axis.") || value.is_null()) continue;
    const std::string key = column.substr(5);
    if (key == "imu" || key == "trajectory" || key == "speed" || key == "estimator" ||
        key == "mode" || key == "repeat")
      continue;
    if (without == Without::kLatency && isLatencyAxis(key)) continue;
    if (without == Without::kDriftAndLatency && (key == kDriftAxis || key == kConstantLatencyAxis))
      continue;
    label += " " + key + "=" + axisText(value);
  }
  return label;
}

/// The values of a row's latency axes ("latency.constant_ms=50"); empty without one.
std::string latencySetting(const nlohmann::json& row) {
  std::string out;
  for (const auto& [column, value] : row.items()) {
    if (!column.starts_with("axis.") || value.is_null() || !isLatencyAxis(column.substr(5)))
      continue;
    out += (out.empty() ? "" : " ") + column.substr(5) + "=" + axisText(value);
  }
  return out;
}

/// The number axis `key` of a row: NaN when the row has no such axis; throws InvalidArgument
/// when its value is not a number.
double axisNumber(const nlohmann::json& row, const std::string& key) {
  const auto it = row.find("axis." + key);
  if (it == row.end() || it->is_null()) return kNaN;
  if (it->is_number()) return it->get<double>();
  const std::string value = axisText(*it);
  std::size_t used = 0;
  double x = kNaN;
  try {
    x = std::stod(value, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != value.size() || !std::isfinite(x)) {
    throw InvalidArgument("drift-latency map: the task '" + text(row, "task_label") +
                          "' has axis." + key + " = '" + value + "', which is not a number");
  }
  return x;
}

}  // namespace

std::string estimatorOfColumn(const std::string& label) { return label.substr(0, label.find(' ')); }

std::string goalMark(const ReportCell& c) { return !c.dash && c.goal_missed > 0 ? "*" : ""; }

const char* const kGoalNote =
    "*: in at least one repeat the robot ended more than failure.goal_radius_m (1 m) from the "
    "desired path's end (summary goal.reached false): it did not arrive, though the tracking "
    "RMSE stayed under the dash rule";

namespace {

/// A failed task whose summary's failure stopped the episode early (sim::stoppedEarly).
bool stoppedEarly(const nlohmann::json& row) {
  const auto failure = row.find("failure");
  return text(row, "task_status") == "failed" && failure != row.end() && failure->is_string() &&
         sim::stoppedEarly(failure->get<std::string>());
}

std::vector<ResultRow> resultRows(const std::vector<nlohmann::json>& rows) {
  std::vector<ResultRow> out;
  for (const nlohmann::json& row : rows) {
    out.push_back({.status = text(row, "task_status"),
                   .run_dir = text(row, "task_run_dir"),
                   .config = text(row, "task_config"),
                   .mode = text(row, "mode"),
                   .imu = text(row, "imu"),
                   .trajectory = text(row, "trajectory"),
                   .estimator = columnLabel(row, Without::kNothing),
                   .series = columnLabel(row, Without::kLatency),
                   .map_series = columnLabel(row, Without::kDriftAndLatency),
                   .latency_setting = latencySetting(row),
                   .speed_mps = number(row, "speed_mps"),
                   .latency_mean_ms = number(row, "latency_ms.mean"),
                   .compute_mean_ms = number(row, "compute_ms.mean"),
                   .tracking_rmse_m = number(row, metricColumn("closed")),
                   .aligned_rmse_m = number(row, metricColumn("open")),
                   .goal_reached = number(row, "goal.reached"),
                   .stopped_early = stoppedEarly(row)});
  }
  return out;
}

std::string cellText(const ReportCell& c) {
  return c.dash ? "-" : fixed(c.mean, "%.3f") + goalMark(c);
}

template <class T>
std::size_t indexOf(std::vector<T>& list, const T& item) {
  const auto it = std::find(list.begin(), list.end(), item);
  if (it != list.end()) return static_cast<std::size_t>(it - list.begin());
  list.push_back(item);
  return list.size() - 1;
}

/// The p-quantile (0..1) of sorted `xs`, linear between order statistics.
double quantile(const std::vector<double>& xs, double p) {
  const double h = (static_cast<double>(xs.size()) - 1.0) * p;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const auto hi = static_cast<std::size_t>(std::ceil(h));
  return xs[lo] + (h - std::floor(h)) * (xs[hi] - xs[lo]);
}

/// One repeat of a cell.
struct Sample {
  double metric;
  double latency_ms;
  double compute_ms;
  bool ok;
  bool goal_missed;  ///< the robot ended outside the goal radius (Summary::goal.reached false)
};

/// The cell of `samples` (one cell's repeats) in a table of `mode`, under the tables' rules.
ReportCell makeCell(const std::vector<Sample>& samples, const std::string& mode,
                    double max_rmse_m) {
  ReportCell c;
  std::vector<double> xs, latencies, computes;
  for (const Sample& x : samples) {
    xs.push_back(x.metric);
    latencies.push_back(x.latency_ms);
    computes.push_back(x.compute_ms);
  }
  const auto finite = [](double x) { return std::isfinite(x); };
  c.repeats = static_cast<int>(samples.size());
  c.values = static_cast<int>(std::count_if(xs.begin(), xs.end(), finite));
  c.mean = meanOf(xs);
  c.min = c.max = kNaN;
  for (double x : xs) {
    if (!std::isfinite(x)) continue;
    c.min = std::isnan(c.min) ? x : std::min(c.min, x);
    c.max = std::isnan(c.max) ? x : std::max(c.max, x);
  }
  c.latencies = static_cast<int>(std::count_if(latencies.begin(), latencies.end(), finite));
  c.latency_ms = meanOf(latencies);
  c.computes = static_cast<int>(std::count_if(computes.begin(), computes.end(), finite));
  c.compute_ms = meanOf(computes);
  c.goal_missed = static_cast<int>(
      std::count_if(samples.begin(), samples.end(), [](const Sample& x) { return x.goal_missed; }));
  const bool all_ok =
      std::all_of(samples.begin(), samples.end(), [](const Sample& x) { return x.ok; });
  c.dash = c.values < c.repeats || (mode == "open" ? !all_ok : !(c.mean <= max_rmse_m));
  return c;
}

}  // namespace

std::vector<ReportTable> buildTables(const std::vector<nlohmann::json>& rows, double max_rmse_m) {
  std::vector<ReportTable> tables;
  std::vector<std::map<std::pair<std::size_t, std::size_t>, std::vector<Sample>>>
      samples;  // per table: (row, estimator)
  for (const ResultRow& row : resultRows(rows)) {
    if (!row.finished() && row.status != "error") continue;
    const std::string& mode = row.mode;
    const std::string& imu = row.imu;
    auto t = std::find_if(tables.begin(), tables.end(),
                          [&](const ReportTable& x) { return x.mode == mode && x.imu == imu; });
    if (t == tables.end()) {
      ReportTable fresh;
      fresh.mode = mode;
      fresh.imu = imu;
      fresh.metric = metricColumn(mode);
      fresh.title =
          mode == "open"
              ? "Open-loop estimation error (aligned RMSE in m; latency in ms), IMU " + imu
              : "Closed-loop tracking RMSE (m; latency in ms), IMU " + imu;
      tables.push_back(fresh);
      samples.emplace_back();
      t = tables.end() - 1;
    }
    const std::size_t r = indexOf(t->rows, std::make_pair(row.trajectory, row.speed_mps));
    const std::size_t e = indexOf(t->estimators, row.estimator);
    samples[static_cast<std::size_t>(t - tables.begin())][{r, e}].push_back(
        {row.metric(mode), row.latency_mean_ms, row.compute_mean_ms, row.status == "ok",
         row.goal_reached == 0.0});
  }
  for (std::size_t ti = 0; ti < tables.size(); ++ti) {
    ReportTable& t = tables[ti];
    t.cells.assign(t.rows.size(), std::vector<ReportCell>(t.estimators.size()));
    std::vector<std::vector<double>> latencies(t.estimators.size());
    for (const auto& [where, list] : samples[ti]) {
      t.cells[where.first][where.second] = makeCell(list, t.mode, max_rmse_m);
      for (const Sample& x : list) latencies[where.second].push_back(x.latency_ms);
    }
    for (std::size_t e = 0; e < t.estimators.size(); ++e) {
      std::vector<double> column;
      for (std::size_t r = 0; r < t.rows.size(); ++r)
        column.push_back(t.cells[r][e].dash ? kNaN : t.cells[r][e].mean);
      t.average.push_back(meanOf(column));
      t.latency_ms.push_back(meanOf(latencies[e]));
    }
  }
  return tables;
}

namespace {

bool anyGoalMark(const ReportTable& t) {
  return internal::anyGoalMark(t.cells, [](const ReportCell& c) -> const ReportCell& { return c; });
}

}  // namespace

std::string formatTables(const std::vector<ReportTable>& tables, const std::string& format) {
  std::string out;
  if (format == "md") {
    for (const ReportTable& t : tables) {
      out += "### " + t.title + "\n\n| trajectory | speed (m/s) |";
      for (const auto& e : t.estimators) out += " " + e + " |";
      out += "\n|---|---|";
      for (std::size_t e = 0; e < t.estimators.size(); ++e) out += "---|";
      out += "\n";
      for (std::size_t r = 0; r < t.rows.size(); ++r) {
        out += "| " + t.rows[r].first + " | " + speedText(t.rows[r].second) + " |";
        for (const ReportCell& c : t.cells[r]) out.append(" ").append(cellText(c)).append(" |");
        out += "\n";
      }
      out += "| average | |";
      for (double a : t.average) out.append(" ").append(fixed(a, "%.3f")).append(" |");
      out += "\n| latency (ms) | |";
      for (double l : t.latency_ms) out.append(" ").append(fixed(l, "%.1f")).append(" |");
      out += "\n\n";
      if (anyGoalMark(t)) out += std::string(kGoalNote) + ".\n\n";
    }
  } else if (format == "latex") {
    for (const ReportTable& t : tables) {
      out += "\\begin{table}[tb]\n  \\centering\n  \\caption{" + latexEscape(t.title) +
             "}\n  \\begin{tabular}{ll";
      for (std::size_t e = 0; e < t.estimators.size(); ++e) out += "r";
      out += "}\n    \\hline\n    Trajectory & Speed";
      for (const auto& e : t.estimators) out += " & " + latexEscape(e);
      out += " \\\\\n    \\hline\n";
      for (std::size_t r = 0; r < t.rows.size(); ++r) {
        out += "    " + latexEscape(t.rows[r].first) + " & " + speedText(t.rows[r].second);
        for (const ReportCell& c : t.cells[r]) out.append(" & ").append(cellText(c));
        out += " \\\\\n";
      }
      out += "    \\hline\n    Average &";
      for (double a : t.average) out.append(" & ").append(fixed(a, "%.3f"));
      out += " \\\\\n    Latency (ms) &";
      for (double l : t.latency_ms) out.append(" & ").append(fixed(l, "%.1f"));
      out += " \\\\\n    \\hline\n  \\end{tabular}\n";
      if (anyGoalMark(t)) out += "  \\par\\footnotesize " + latexEscape(kGoalNote) + ".\n";
      out += "\\end{table}\n\n";
    }
  } else if (format == "csv") {
    out = "mode,imu,metric,trajectory,speed_mps,estimator,repeats,values,mean,goal_missed,cell\n";
    for (const ReportTable& t : tables) {
      for (std::size_t r = 0; r < t.rows.size(); ++r) {
        for (std::size_t e = 0; e < t.estimators.size(); ++e) {
          const ReportCell& c = t.cells[r][e];
          out += csvField(t.mode) + "," + csvField(t.imu) + "," + t.metric + "," +
                 csvField(t.rows[r].first) + "," + speedText(t.rows[r].second) + "," +
                 csvField(t.estimators[e]) + "," + std::to_string(c.repeats) + "," +
                 std::to_string(c.values) + "," + (c.values > 0 ? fixed(c.mean, "%.6f") : "") +
                 "," + std::to_string(c.goal_missed) + "," + cellText(c) + "\n";
        }
      }
    }
  } else {
    throw InvalidArgument("report format '" + format + "' must be md, latex or csv");
  }
  return out;
}

std::array<std::uint8_t, 3> estimatorColor(std::size_t i) {
  static constexpr std::array<std::array<std::uint8_t, 3>, 8> kPalette{{{31, 119, 180},
                                                                        {214, 39, 40},
                                                                        {44, 160, 44},
                                                                        {255, 127, 14},
                                                                        {148, 103, 189},
                                                                        {140, 86, 75},
                                                                        {227, 119, 194},
                                                                        {23, 190, 207}}};
  return kPalette[i % kPalette.size()];
}

std::vector<unsigned char> renderBoxPlotPng(const std::vector<nlohmann::json>& rows,
                                            const ReportTable& table) {
  // values per (speed, estimator)
  std::vector<double> speeds;
  for (const auto& r : table.rows) speeds.push_back(r.second);
  std::sort(speeds.begin(), speeds.end());
  speeds.erase(std::unique(speeds.begin(), speeds.end()), speeds.end());
  std::map<std::pair<std::size_t, std::size_t>, std::vector<double>> groups;
  double v_max = 0.0;
  for (const ResultRow& row : resultRows(rows)) {
    if (!row.finished() || row.mode != table.mode || row.imu != table.imu) continue;
    const double v = row.metric(table.mode);
    const auto s = std::find(speeds.begin(), speeds.end(), row.speed_mps);
    const auto e = std::find(table.estimators.begin(), table.estimators.end(), row.estimator);
    if (!std::isfinite(v) || s == speeds.end() || e == table.estimators.end()) continue;
    groups[{static_cast<std::size_t>(s - speeds.begin()),
            static_cast<std::size_t>(e - table.estimators.begin())}]
        .push_back(v);
    v_max = std::max(v_max, v);
  }
  if (groups.empty()) throw InvalidArgument("box plot: table '" + table.title + "' has no value");

  const int w = 900, h = 500, left = 80, right = 20, top = 60, bottom = 60;
  const plot::TickAxis y = plot::niceAxis(0.0, v_max * 1.25, 6);  // headroom for the legend
  const auto toY = [&](double v) {
    return static_cast<int>(
        std::lround(h - bottom - (v - y.lo) * (h - top - bottom) / (y.hi - y.lo)));
  };
  cv::Mat image(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  for (double v = y.lo; v <= y.hi + 1e-9 * y.step; v += y.step) {
    const double tick = std::abs(v) < 1e-9 * y.step ? 0.0 : v;
    plot::drawYGridLine(image, toY(tick), left, w - right, plot::formatNumber(tick));
  }
  const double group_w = static_cast<double>(w - left - right) / static_cast<double>(speeds.size());
  const double box_w = std::min(90.0, group_w * 0.8 / static_cast<double>(table.estimators.size()));
  for (std::size_t s = 0; s < speeds.size(); ++s) {
    const int group_left = left + static_cast<int>(std::lround(group_w * static_cast<double>(s)));
    const std::string label = speedText(speeds[s]) + " m/s";
    int baseline = 0;
    const int tw = cv::getTextSize(label, plot::kFont, 0.5, 1, &baseline).width;
    cv::putText(image, label,
                cv::Point(group_left + static_cast<int>(group_w / 2) - tw / 2, h - bottom + 22),
                plot::kFont, 0.5, plot::kTextColor, 1, cv::LINE_AA);
    for (std::size_t e = 0; e < table.estimators.size(); ++e) {
      const auto it = groups.find({s, e});
      if (it == groups.end()) continue;
      std::vector<double> xs = it->second;
      std::sort(xs.begin(), xs.end());
      const double boxes_left =
          (group_w - box_w * static_cast<double>(table.estimators.size())) / 2;
      const int x0 =
          group_left +
          static_cast<int>(std::lround(boxes_left + box_w * static_cast<double>(e) + box_w * 0.1));
      const int x1 = x0 + std::max(2, static_cast<int>(std::lround(box_w * 0.8)));
      const int xm = (x0 + x1) / 2;
      const cv::Scalar colour = plot::bgr(estimatorColor(e));
      cv::line(image, cv::Point(xm, toY(xs.front())), cv::Point(xm, toY(xs.back())), colour, 1,
               cv::LINE_AA);
      cv::line(image, cv::Point(x0 + (x1 - x0) / 4, toY(xs.front())),
               cv::Point(x1 - (x1 - x0) / 4, toY(xs.front())), colour, 1);
      cv::line(image, cv::Point(x0 + (x1 - x0) / 4, toY(xs.back())),
               cv::Point(x1 - (x1 - x0) / 4, toY(xs.back())), colour, 1);
      cv::rectangle(image, cv::Point(x0, toY(quantile(xs, 0.75))),
                    cv::Point(x1, toY(quantile(xs, 0.25))), colour, cv::FILLED);
      cv::line(image, cv::Point(x0, toY(quantile(xs, 0.5))), cv::Point(x1, toY(quantile(xs, 0.5))),
               cv::Scalar(0, 0, 0), 2);
    }
  }
  cv::rectangle(image, cv::Point(left, toY(y.hi)), cv::Point(w - right, toY(y.lo)),
                plot::kFrameColor, 1);
  cv::putText(image, table.metric + " (m)", cv::Point(10, top - 12), plot::kFont, 0.5,
              plot::kTextColor, 1, cv::LINE_AA);
  plot::drawTitle(image,
                  (table.mode == "open" ? "Open loop, IMU " : "Closed loop, IMU ") + table.imu +
                      ": spread over trajectories and repeats",
                  left);
  std::vector<plot::LegendEntry> legend;
  for (std::size_t e = 0; e < table.estimators.size(); ++e)
    legend.push_back({table.estimators[e], estimatorColor(e), false, 8});
  plot::drawLegend(image, cv::Point(w - right - 10, top + 10), legend, true);
  return plot::encodePng(image);
}

std::vector<unsigned char> renderLatencyPlotPng(const std::vector<nlohmann::json>& rows,
                                                const ReportTable& table) {
  // per line (a column without its latency axes) and point (the values of those axes, or
  // without them the latency in 0.1 ms steps): the latencies and the metric values
  struct Point {
    std::vector<double> latency_ms, values;
  };
  std::vector<std::string> lines;
  std::vector<std::map<std::string, Point>> points;
  std::set<std::string> settings;
  for (const ResultRow& row : resultRows(rows)) {
    if (!row.finished() || row.mode != table.mode || row.imu != table.imu) continue;
    const double v = row.metric(table.mode), latency_ms = row.latency_mean_ms;
    const bool in_table = std::find(table.estimators.begin(), table.estimators.end(),
                                    row.estimator) != table.estimators.end();
    if (!std::isfinite(v) || !std::isfinite(latency_ms) || !in_table) continue;
    const std::string key = !row.latency_setting.empty()
                                ? row.latency_setting
                                : std::to_string(std::lround(latency_ms * 10.0));
    const std::size_t line = indexOf(lines, row.series);
    points.resize(lines.size());
    points[line][key].latency_ms.push_back(latency_ms);
    points[line][key].values.push_back(v);
    settings.insert(key);
  }
  if (settings.size() < 2) return {};
  std::vector<metrics::ErrorSeries> series;
  for (std::size_t e = 0; e < lines.size(); ++e) {
    std::vector<std::pair<double, double>> xy;  // (mean latency, mean metric), by latency
    for (const auto& [key, p] : points[e]) xy.emplace_back(meanOf(p.latency_ms), meanOf(p.values));
    std::sort(xy.begin(), xy.end());
    metrics::ErrorSeries s{.label = lines[e], .rgb = estimatorColor(e)};
    for (const auto& [x, y] : xy) {
      s.t_s.push_back(x);
      s.value.push_back(y);
    }
    series.push_back(std::move(s));
  }
  return metrics::renderErrorPlotPng(
      series,
      (table.mode == "open" ? "Open loop, IMU " : "Closed loop, IMU ") + table.imu +
          ": mean over trajectories, speeds and repeats",
      {.x_label = "mean latency [ms]", .y_label = table.metric + " [m]"});
}

std::string DriftLatencyMap::stem() const {
  std::string out = mode + "_" + imu + "_" + trajectory + "_" + speedText(speed_mps);
  // the other axes, " key=value" each after the estimator
  for (std::size_t at = series.find(' '); at != std::string::npos;) {
    const std::size_t next = series.find(' ', at + 1);
    const std::string part =
        series.substr(at + 1, next == std::string::npos ? next : next - at - 1);
    const std::size_t eq = part.find('=');
    const std::string key = part.substr(0, eq);
    out += "_" + key.substr(key.rfind('.') + 1) + "-" + part.substr(eq + 1);
    at = next;
  }
  for (char& c : out) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '_' && c != '-') c = '_';
  }
  return out;
}

std::vector<DriftLatencyMap> buildDriftLatencyMaps(const std::vector<nlohmann::json>& rows,
                                                   double max_rmse_m) {
  std::vector<DriftLatencyMap> maps;
  std::vector<std::map<std::pair<double, double>, std::vector<Sample>>> samples;  // per map
  const std::vector<ResultRow> results = resultRows(rows);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const ResultRow& row = results[i];
    if (!row.finished() && row.status != "error") continue;
    const double drift = axisNumber(rows[i], kDriftAxis);
    const double latency = axisNumber(rows[i], kConstantLatencyAxis);
    if (std::isnan(drift) || std::isnan(latency)) continue;
    auto m = std::find_if(maps.begin(), maps.end(), [&](const DriftLatencyMap& x) {
      return x.mode == row.mode && x.imu == row.imu && x.trajectory == row.trajectory &&
             x.speed_mps == row.speed_mps && x.series == row.map_series;
    });
    if (m == maps.end()) {
      maps.push_back({.mode = row.mode,
                      .imu = row.imu,
                      .trajectory = row.trajectory,
                      .speed_mps = row.speed_mps,
                      .series = row.map_series,
                      .metric = metricColumn(row.mode)});
      samples.emplace_back();
      m = maps.end() - 1;
    }
    indexOf(m->drift_percent, drift);
    indexOf(m->latency_ms, latency);
    samples[static_cast<std::size_t>(m - maps.begin())][{drift, latency}].push_back(
        {row.metric(row.mode), row.latency_mean_ms, row.compute_mean_ms, row.status == "ok"});
  }
  for (std::size_t k = 0; k < maps.size(); ++k) {
    DriftLatencyMap& m = maps[k];
    std::sort(m.drift_percent.begin(), m.drift_percent.end());
    std::sort(m.latency_ms.begin(), m.latency_ms.end());
    m.cells.assign(m.drift_percent.size(), std::vector<ReportCell>(m.latency_ms.size()));
    for (const auto& [where, list] : samples[k]) {
      const auto d = std::find(m.drift_percent.begin(), m.drift_percent.end(), where.first);
      const auto l = std::find(m.latency_ms.begin(), m.latency_ms.end(), where.second);
      m.cells[static_cast<std::size_t>(d - m.drift_percent.begin())]
             [static_cast<std::size_t>(l - m.latency_ms.begin())] =
          makeCell(list, m.mode, max_rmse_m);
    }
  }
  return maps;
}

namespace {

/// A task's drift: its relative translation error (%) over its longest evaluated segment
/// and that segment's length (m); NaN when it has none.
std::pair<double, double> longestSegmentDrift(const nlohmann::json& row) {
  double drift = kNaN, segment = kNaN;
  for (int k = 0;; ++k) {
    const std::string prefix = "estimation.relative." + std::to_string(k) + ".";
    if (!row.contains(prefix + "segment_m")) break;
    const double m = number(row, prefix + "segment_m");
    const double percent = number(row, prefix + "trans_mean_percent");
    if (std::isfinite(m) && std::isfinite(percent) && !(m <= segment)) {
      segment = m;
      drift = percent;
    }
  }
  return {drift, segment};
}

}  // namespace

void markDesigns(std::vector<DriftLatencyMap>& maps, const std::vector<nlohmann::json>& rows) {
  const std::vector<ResultRow> results = resultRows(rows);
  for (DriftLatencyMap& m : maps) {
    struct Sum {
      double drift = 0, segment = 0, latency = 0, metric = 0;
      int tasks = 0, metrics = 0;
    };
    std::vector<std::pair<std::string, Sum>> sums;  // per column, in the rows' order
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const ResultRow& r = results[i];
      if (!r.finished() || r.mode != m.mode || r.imu != m.imu || r.trajectory != m.trajectory ||
          r.speed_mps != m.speed_mps || text(rows[i], "estimator") == "synthetic")
        continue;
      const auto [drift, segment] = longestSegmentDrift(rows[i]);
      if (!std::isfinite(drift) || !std::isfinite(r.latency_mean_ms)) continue;
      auto it = std::find_if(sums.begin(), sums.end(),
                             [&](const auto& s) { return s.first == r.estimator; });
      if (it == sums.end()) it = sums.insert(sums.end(), {r.estimator, Sum{}});
      Sum& sum = it->second;
      sum.drift += drift;
      sum.segment = std::max(sum.segment, segment);
      sum.latency += r.latency_mean_ms;
      ++sum.tasks;
      if (const double v = r.metric(m.mode); std::isfinite(v)) {
        sum.metric += v;
        ++sum.metrics;
      }
    }
    for (const auto& [label, sum] : sums) {
      m.marks.push_back({.label = label,
                         .drift_percent = sum.drift / sum.tasks,
                         .segment_m = sum.segment,
                         .latency_ms = sum.latency / sum.tasks,
                         .metric = sum.metrics > 0 ? sum.metric / sum.metrics : kNaN,
                         .tasks = sum.tasks});
    }
  }
}

namespace {

/// Where `v` falls on a grid of ascending `values` whose i-th value is at index i:
/// linear between neighbours (in `transform`ed values), clamped to [0, size - 1].
template <typename F>
double gridPosition(const std::vector<double>& values, double v, F transform) {
  if (values.size() < 2 || v <= values.front()) return 0.0;
  if (v >= values.back()) return static_cast<double>(values.size() - 1);
  std::size_t i = 1;
  while (values[i] < v) ++i;
  const double a = transform(values[i - 1]), b = transform(values[i]);
  return static_cast<double>(i - 1) + (transform(v) - a) / (b - a);
}

/// The colour (RGB) of `t` in [0, 1] on the viridis scale (dark blue to yellow).
std::array<std::uint8_t, 3> viridis(double t) {
  static constexpr std::array<std::array<double, 3>, 6> kStops{
      {{68, 1, 84}, {65, 68, 135}, {42, 120, 142}, {34, 168, 132}, {122, 209, 81}, {253, 231, 37}}};
  const double x = std::clamp(t, 0.0, 1.0) * static_cast<double>(kStops.size() - 1);
  const auto i = std::min(static_cast<std::size_t>(x), kStops.size() - 2);
  const double f = x - static_cast<double>(i);
  std::array<std::uint8_t, 3> rgb{};
  for (std::size_t c = 0; c < 3; ++c)
    rgb[c] = static_cast<std::uint8_t>(
        std::lround(kStops[i][c] + f * (kStops[i + 1][c] - kStops[i][c])));
  return rgb;
}

void centredText(cv::Mat& image, const std::string& label, cv::Point centre, double scale,
                 const cv::Scalar& colour) {
  int baseline = 0;
  const cv::Size size = cv::getTextSize(label, plot::kFont, scale, 1, &baseline);
  cv::putText(image, label, centre + cv::Point(-size.width / 2, size.height / 2), plot::kFont,
              scale, colour, 1, cv::LINE_AA);
}

}  // namespace

std::vector<unsigned char> renderDriftLatencyMapPng(const DriftLatencyMap& map) {
  // the colour scale: log10 of the metric over the cells with a value
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& cells : map.cells) {
    for (const ReportCell& c : cells) {
      if (c.dash || !(c.mean > 0.0)) continue;
      lo = std::min(lo, std::log10(c.mean));
      hi = std::max(hi, std::log10(c.mean));
    }
  }
  if (!(hi >= lo))
    throw InvalidArgument("drift-latency map " + map.stem() + ": no cell has a value");
  if (hi - lo < 1e-6) {  // one value: a unit-wide scale around it
    lo -= 0.5;
    hi += 0.5;
  }
  const auto scaleOf = [&](double v) { return (std::log10(v) - lo) / (hi - lo); };

  const int n_lat = static_cast<int>(map.latency_ms.size());
  const int n_drift = static_cast<int>(map.drift_percent.size());
  const int left = 90, top = 100, bottom = 60, bar_w = 24, bar_gap = 30, bar_labels = 80;
  const int cell_w = std::max(60, 720 / std::max(1, n_lat));
  const int cell_h = std::max(40, 360 / std::max(1, n_drift));
  const int grid_w = cell_w * n_lat, grid_h = cell_h * n_drift;
  const int w = left + grid_w + bar_gap + bar_w + bar_labels, h = top + grid_h + bottom;
  cv::Mat image(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Scalar grey(190, 190, 190), black(0, 0, 0), white(255, 255, 255);

  for (int d = 0; d < n_drift; ++d) {
    // drift grows upwards
    const int y0 = top + (n_drift - 1 - d) * cell_h;
    for (int l = 0; l < n_lat; ++l) {
      const int x0 = left + l * cell_w;
      const cv::Rect rect(x0, y0, cell_w, cell_h);
      const ReportCell& c = map.cells[static_cast<std::size_t>(d)][static_cast<std::size_t>(l)];
      const cv::Point centre(x0 + cell_w / 2, y0 + cell_h / 2);
      if (c.repeats == 0) {  // no task
        cv::rectangle(image, rect, cv::Scalar(245, 245, 245), cv::FILLED);
        centredText(image, "n/a", centre, 0.45, plot::kTextColor);
      } else if (c.dash || !(c.mean > 0.0)) {  // a failure under the tables' rules
        cv::rectangle(image, rect, grey, cv::FILLED);
        cv::line(image, rect.tl() + cv::Point(4, 4), rect.br() - cv::Point(4, 4), white, 2,
                 cv::LINE_AA);
        cv::line(image, cv::Point(rect.x + 4, rect.y + rect.height - 4),
                 cv::Point(rect.x + rect.width - 4, rect.y + 4), white, 2, cv::LINE_AA);
        centredText(image, "- " + std::to_string(c.values) + "/" + std::to_string(c.repeats),
                    centre, 0.45, black);
      } else {
        const auto rgb = viridis(scaleOf(c.mean));
        cv::rectangle(image, rect, plot::bgr(rgb), cv::FILLED);
        const double luminance = 0.299 * rgb[0] + 0.587 * rgb[1] + 0.114 * rgb[2];
        centredText(image, fixed(c.mean, c.mean < 10.0 ? "%.3f" : "%.1f"), centre, 0.45,
                    luminance > 140 ? black : white);
      }
      cv::rectangle(image, rect, white, 1);
    }
    centredText(image, plot::formatNumber(map.drift_percent[static_cast<std::size_t>(d)]),
                cv::Point(left - 30, y0 + cell_h / 2), 0.5, plot::kTextColor);
  }
  for (int l = 0; l < n_lat; ++l) {
    centredText(image, plot::formatNumber(map.latency_ms[static_cast<std::size_t>(l)]),
                cv::Point(left + l * cell_w + cell_w / 2, top + grid_h + 14), 0.5,
                plot::kTextColor);
  }
  centredText(image, "modelled latency per frame (latency.constant_ms) [ms]",
              cv::Point(left + grid_w / 2, top + grid_h + 40), 0.5, plot::kTextColor);
  cv::putText(image, "drift [% of distance]", cv::Point(10, top - 12), plot::kFont, 0.5,
              plot::kTextColor, 1, cv::LINE_AA);

  // the colour scale legend: a bar with ticks at 1, 2 and 5 times powers of ten
  const int bx = left + grid_w + bar_gap;
  for (int y = 0; y < grid_h; ++y) {
    const auto rgb = viridis(1.0 - static_cast<double>(y) / std::max(1, grid_h - 1));
    cv::line(image, cv::Point(bx, top + y), cv::Point(bx + bar_w, top + y), plot::bgr(rgb), 1);
  }
  cv::rectangle(image, cv::Rect(bx, top, bar_w, grid_h), plot::kFrameColor, 1);
  const auto barY = [&](double log_v) {
    return top + static_cast<int>(std::lround((1.0 - (log_v - lo) / (hi - lo)) * (grid_h - 1)));
  };
  std::vector<double> ticks;
  for (int e = static_cast<int>(std::floor(lo)) - 1; e <= static_cast<int>(std::ceil(hi)); ++e) {
    for (double f : {1.0, 2.0, 5.0}) {
      const double v = f * std::pow(10.0, e);
      if (std::log10(v) >= lo - 1e-9 && std::log10(v) <= hi + 1e-9) ticks.push_back(v);
    }
  }
  if (ticks.size() < 2) ticks = {std::pow(10.0, lo), std::pow(10.0, hi)};
  for (double v : ticks) {
    const int y = barY(std::log10(v));
    cv::line(image, cv::Point(bx + bar_w, y), cv::Point(bx + bar_w + 5, y), plot::kFrameColor, 1);
    cv::putText(image, plot::formatNumber(std::stod(fixed(v, "%.3g"))),
                cv::Point(bx + bar_w + 8, y + 5), plot::kFont, 0.45, plot::kTextColor, 1,
                cv::LINE_AA);
  }
  const std::string unit_label = map.metric + " [m]";
  int baseline = 0;
  const int unit_w = cv::getTextSize(unit_label, plot::kFont, 0.45, 1, &baseline).width;
  cv::putText(image, unit_label, cv::Point(std::min(bx, w - 10 - unit_w), top - 12), plot::kFont,
              0.45, plot::kTextColor, 1, cv::LINE_AA);

  // the designs: a ringed dot at their (drift, latency) between the cells' centres
  // the columns' latency as the marks measure it: capture to delivery (above the camera
  // period, a frame also waits for the busy estimator), the mean over each column's cells
  std::vector<double> delivered(map.latency_ms);
  for (std::size_t l = 0; l < delivered.size(); ++l) {
    double sum = 0.0;
    int n = 0;
    for (const auto& cells : map.cells) {
      if (cells[l].latencies == 0) continue;
      sum += cells[l].latency_ms;
      ++n;
    }
    if (n > 0) delivered[l] = sum / n;
  }
  for (const DriftLatencyMap::Mark& mark : map.marks) {
    const double col = gridPosition(delivered, mark.latency_ms, [](double x) { return x; });
    // drift in log: the rows double; a drift of zero or below sits on the first row
    const double row = mark.drift_percent > 0.0
                           ? gridPosition(map.drift_percent, mark.drift_percent,
                                          [](double x) { return std::log(std::max(x, 1e-9)); })
                           : 0.0;
    const cv::Point at(left + static_cast<int>(std::lround((col + 0.5) * cell_w)),
                       top + static_cast<int>(std::lround((n_drift - 0.5 - row) * cell_h)));
    const bool outside = mark.latency_ms < delivered.front() ||
                         mark.latency_ms > delivered.back() ||
                         mark.drift_percent < map.drift_percent.front() ||
                         mark.drift_percent > map.drift_percent.back();
    cv::circle(image, at, 7, white, cv::FILLED, cv::LINE_AA);
    cv::circle(image, at, 7, black, 2, cv::LINE_AA);
    cv::circle(image, at, 3, outside ? white : black, cv::FILLED, cv::LINE_AA);
    const std::string label = mark.label +
                              (std::isfinite(mark.metric) ? " " + fixed(mark.metric, "%.3f") : "") +
                              (outside ? " (beyond the map)" : "");
    int baseline = 0;
    const cv::Size size = cv::getTextSize(label, plot::kFont, 0.45, 1, &baseline);
    const cv::Point text_at = at + cv::Point(10, -8);
    cv::rectangle(image,
                  cv::Rect(text_at.x - 2, text_at.y - size.height - 2, size.width + 4,
                           size.height + baseline + 4),
                  white, cv::FILLED);
    cv::putText(image, label, text_at, plot::kFont, 0.45, black, 1, cv::LINE_AA);
  }

  std::string title = (map.mode == "open" ? "Open loop, IMU " : "Closed loop, IMU ") + map.imu +
                      ", " + map.trajectory + " at " + speedText(map.speed_mps) + " m/s";
  if (map.series.find(' ') != std::string::npos)
    title += ", " + map.series.substr(map.series.find(' ') + 1);
  plot::drawTitle(image, title, 10);
  int repeats = 0;
  for (const auto& cells : map.cells)
    for (const ReportCell& c : cells) repeats = std::max(repeats, c.repeats);
  cv::putText(image,
              "mean over up to " + std::to_string(repeats) +
                  " repeats; grey, crossed: a failure (- repeats with a value/repeats)",
              cv::Point(10, 58), plot::kFont, 0.45, plot::kTextColor, 1, cv::LINE_AA);
  return plot::encodePng(image);
}

std::string renderPathOverlayPng(const std::vector<nlohmann::json>& rows, const ReportTable& table,
                                 std::size_t row, const std::filesystem::path& sweep_dir) {
  CLB_CHECK(row < table.rows.size(), "row ", row, " of a table with ", table.rows.size(), " rows");
  const auto& [trajectory, speed] = table.rows[row];
  auto pathSeries = [](const Trajectory& t, std::string label, std::array<std::uint8_t, 3> rgb,
                       int px) {
    control::PlotSeries s{.label = std::move(label), .rgb = rgb, .thickness_px = px};
    for (const StampedPose& p : t)
      s.points.emplace_back(p.T_w_b.translation().x(), p.T_w_b.translation().y());
    return s;
  };
  control::TopViewPlot plot;
  plot.title = (table.mode == "open" ? "Open loop, IMU " : "Closed loop, IMU ") + table.imu + ": " +
               trajectory + " at " + speedText(speed) + " m/s, actual paths of all repeats";
  std::vector<control::PlotSeries> paths;
  std::vector<bool> labelled(table.estimators.size(), false);
  for (const ResultRow& r : resultRows(rows)) {
    if (!r.finished() || r.mode != table.mode || r.imu != table.imu || r.trajectory != trajectory ||
        r.speed_mps != speed) {
      continue;
    }
    const auto e = std::find(table.estimators.begin(), table.estimators.end(), r.estimator);
    const std::filesystem::path run_dir = sweep_dir / r.run_dir;
    if (e == table.estimators.end() || !std::filesystem::is_regular_file(run_dir / "actual.tum"))
      continue;
    if (plot.series.empty()) {
      // the first task gives the walls and the desired path (the same for every task of the row)
      sim::Experiment experiment;
      config::loadText(r.config, (run_dir / "task_config").string(), experiment);
      for (const world::WallSpec& wall : experiment.world.walls) {
        const double yaw = degToRad(wall.yaw_deg);
        const Vec2 half = 0.5 * wall.length * Vec2(std::cos(yaw), std::sin(yaw));
        control::PlotSeries w{
            .label = plot.series.empty() ? "walls" : "", .rgb = {150, 150, 150}, .thickness_px = 3};
        w.points = {wall.center - half, wall.center + half};
        plot.series.push_back(std::move(w));
      }
      plot.series.push_back(
          pathSeries(io::readTum(run_dir / "desired.tum"), "desired", {30, 30, 30}, 2));
    }
    const auto ei = static_cast<std::size_t>(e - table.estimators.begin());
    paths.push_back(pathSeries(io::readTum(run_dir / "actual.tum"), labelled[ei] ? "" : *e,
                               estimatorColor(ei), 2));
    labelled[ei] = true;
  }
  if (paths.empty())
    throw InvalidArgument("path overlay: no run directory for " + trajectory + " at " +
                          speedText(speed) + " m/s");
  plot.series.insert(plot.series.end(), paths.begin(), paths.end());
  return control::renderTopViewPng(plot);
}

}  // namespace clb::sweep

namespace clb::sweep {
namespace {

/// `row[key]` as text: strings as they are, numbers with `fmt`, "-" when absent or null.
std::string field(const nlohmann::json& row, const std::string& key, const char* fmt = "%.3f") {
  const auto it = row.find(key);
  if (it == row.end() || it->is_null()) return "-";
  if (it->is_string()) return it->get<std::string>();
  if (it->is_number()) return fixed(it->get<double>(), fmt);
  return it->dump();
}

/// "2026-12-24 06:50" of an ISO-8601 UTC stamp "2026-12-24T06:50:12.345Z".
std::string minuteOf(const std::string& utc) {
  if (utc.size() < 16) return utc;
  return utc.substr(0, 10) + " " + utc.substr(11, 5);
}

/// The columns a row of the tasks table has that are not summary fields.
bool isTaskColumn(const std::string& column) {
  return column.starts_with("task_") || column.starts_with("axis.") || column == "sweep";
}

/// Sets the flattened `column` ("a.b.0.c") to `value` in the nested JSON `j`.
void unflattenInto(nlohmann::json& j, const std::string& column, const nlohmann::json& value) {
  nlohmann::json* at = &j;
  std::size_t begin = 0;
  while (true) {
    const std::size_t dot = column.find('.', begin);
    const std::string part = column.substr(begin, dot == std::string::npos ? dot : dot - begin);
    const bool index = !part.empty() && part.find_first_not_of("0123456789") == std::string::npos;
    nlohmann::json& next = index ? (*at)[static_cast<std::size_t>(std::stoul(part))] : (*at)[part];
    if (dot == std::string::npos) {
      next = value;
      return;
    }
    at = &next;
    begin = dot + 1;
  }
}

}  // namespace

std::vector<ReportFigure> reportFigures(const std::vector<nlohmann::json>& rows,
                                        const std::vector<PaperTable>& paper, double max_rmse_m,
                                        const std::vector<nlohmann::json>& mark_rows) {
  std::vector<ReportFigure> figures;
  const std::vector<ReportTable> tables = buildTables(rows, max_rmse_m);
  const bool latency_axis = std::any_of(rows.begin(), rows.end(), [](const nlohmann::json& row) {
    return !latencySetting(row).empty();
  });
  if (!paper.empty()) {
    for (const ComparisonTable& t : compareWithPaper(tables, paper)) {
      figures.push_back({.file = "compare_" + t.mode + "_" + t.imu + ".png",
                         .caption = "clbench's mean (up) against the paper's value (across) per "
                                    "cell of " +
                                    t.label + ", " + t.mode + " loop, IMU " + t.imu,
                         .png = renderComparisonPng(t)});
    }
  }
  std::vector<DriftLatencyMap> maps = buildDriftLatencyMaps(rows, max_rmse_m);
  // a drift-latency sweep's heat maps show both of its axes; a box or a line per drift
  // and latency setting would only crowd the tables' figures
  for (const ReportTable& t : maps.empty() ? tables : std::vector<ReportTable>{}) {
    const std::string stem = t.mode + "_" + t.imu;
    if (paper.empty()) {
      figures.push_back(
          {.file = "boxplot_" + stem + ".png",
           .caption = t.metric + " per estimator and speed, " + t.mode + " loop, IMU " + t.imu,
           .png = renderBoxPlotPng(rows, t)});
    }
    // against latency only where a sweep set it: measured latencies alone differ by trajectory,
    // and a line through them would read the trajectories' difficulty as latency's effect
    if (auto png = latency_axis ? renderLatencyPlotPng(rows, t) : std::vector<unsigned char>{};
        !png.empty()) {
      figures.push_back(
          {.file = "latency_" + stem + ".png",
           .caption = t.metric + " against the mean latency, " + t.mode + " loop, IMU " + t.imu,
           .png = std::move(png)});
    }
  }
  markDesigns(maps, mark_rows);
  for (const DriftLatencyMap& m : maps) {
    figures.push_back({.file = "heatmap_" + m.stem() + ".png",
                       .caption = m.metric + " over the synthetic drift and the latency, " +
                                  m.mode + " loop, IMU " + m.imu + ", " + m.trajectory + " at " +
                                  fixed(m.speed_mps, "%.1f") + " m/s, " + m.series,
                       .png = renderDriftLatencyMapPng(m)});
  }
  return figures;
}

std::string codeVersionOf(const std::vector<nlohmann::json>& rows, const std::string& db) {
  std::map<std::string, int> versions;
  for (const nlohmann::json& row : rows) {
    if (isFinished(row)) ++versions[text(row, "version.git")];
  }
  if (versions.empty()) throw InvalidArgument("results page: " + db + " has no finished task");
  if (versions.size() > 1) {
    std::string list;
    for (const auto& [v, n] : versions)
      list += (list.empty() ? "" : ", ") + v + " (" + std::to_string(n) + " tasks)";
    throw InvalidArgument("results page: the tasks of " + db + " ran on " +
                          std::to_string(versions.size()) + " code versions: " + list +
                          "; one page shows one code version: re-run the sweep on one build");
  }
  const std::string version = versions.begin()->first;
  if (version == "?" || version == "unknown" || version.ends_with("-dirty")) {
    throw InvalidArgument("results page: the tasks of " + db + " ran on the build '" + version +
                          "', which is not a committed code version: commit (and tag), rebuild "
                          "and re-run the sweep");
  }
  return version;
}

std::string formatPage(const std::vector<nlohmann::json>& rows,
                       const std::vector<nlohmann::json>& runs, const PageOptions& options) {
  const std::string version = codeVersionOf(rows, options.db);
  std::string clbench_version;
  for (const nlohmann::json& row : rows) {
    if (isFinished(row)) clbench_version = text(row, "version.clbench");
  }

  std::map<std::string, int> statuses;
  std::map<std::string, int> latency_models;
  std::vector<std::string> sweeps;
  std::string first_start, last_end;
  double sim_s = 0.0, wall_s = 0.0;
  for (const nlohmann::json& row : rows) {
    const std::string status = text(row, "task_status");
    ++statuses[status];
    if (const std::string s = text(row, "sweep"); s != "?") indexOf(sweeps, s);
    if (isFinished(row)) ++latency_models[text(row, "latency_model")];
    const std::string start = text(row, "task_started_utc"), end = text(row, "task_finished_utc");
    if (start != "?" && (first_start.empty() || start < first_start)) first_start = start;
    if (end != "?" && end > last_end) last_end = end;
    if (const double s = number(row, "timing.sim_s"); std::isfinite(s)) sim_s += s;
    if (const double w = number(row, "task_wall_s"); std::isfinite(w)) wall_s += w;
  }
  std::string commit;
  for (const nlohmann::json& run : runs) {
    if (text(run, "run_git") == version && text(run, "run_commit") != "?")
      commit = text(run, "run_commit");
  }
  const bool hash_only =
      version.size() >= 7 && version.find_first_not_of("0123456789abcdef") == std::string::npos;

  std::string sweep_list, status_list;
  for (const std::string& s : sweeps) sweep_list += (sweep_list.empty() ? "`" : ", `") + s + "`";
  for (const auto& [s, n] : statuses)
    status_list += (status_list.empty() ? "" : ", ") + std::to_string(n) + " " + s;
  const std::string sweep_name = sweeps.empty() ? "SWEEP" : sweeps.front();

  const std::string page_command = "clbench report " + options.db + " --format page" +
                                   (options.paper.empty() ? "" : " --compare paper") +
                                   (options.study.empty() ? "" : " --study " + options.study) +
                                   " --out " + options.page +
                                   (options.plots.empty() ? "" : " --plots " + options.plots) +
                                   (options.marks.empty() ? "" : " --marks " + options.marks);
  std::string out = "# " + options.title + "\n\n";
  out += "<!-- Generated by `" + page_command + "`; do not edit. A test (" + options.test +
         ") fails when this page differs from what its database gives. -->\n\n";
  out += "Every figure on this page comes from one results database, `" + options.db +
         "`, of one code version; the page is written from it by `clbench report`. " +
         (sweeps.size() > 1 ? "Sweeps " : "Sweep ") + sweep_list + ": " +
         std::to_string(rows.size()) + " tasks (" + status_list + ").\n\n";
  out += "| | |\n|---|---|\n";
  out += "| code version | `" + version + "` (`git describe` of the build that ran every task" +
         (hash_only ? "" : "; a tag") + ")" + (commit.empty() ? "" : ", commit `" + commit + "`") +
         ", clbench " + clbench_version + " |\n";
  out += "| ran | " + minuteOf(first_start) + " to " + minuteOf(last_end) + " UTC |\n";
  char cost[160];
  std::snprintf(cost, sizeof cost,
                "| cost | %zu episodes, %.2f h of simulated time, %.0f s of task wall time |\n",
                rows.size(), sim_s / 3600.0, wall_s);
  out += cost;
  std::string models;
  for (const auto& [m, n] : latency_models)
    models += (models.empty() ? "`" : ", `") + m + "` (" + std::to_string(n) + " tasks)";
  out += "| latency model | " + models + " |\n";
  int cores = 1;  // of the machine the database's runs measured
  for (const nlohmann::json& run : runs) {
    if (const auto it = run.find("run_cores"); it != run.end() && it->is_number())
      cores = std::max(cores, it->get<int>());
  }
  if (!options.study.empty()) {
    const Sweep study = loadSweep(options.study);
    const SweepEstimate rest = estimateSweep(study, rows, EstimateTasks::kUnfinished);
    const int left = rest.tasks();
    out += "| progress | " + std::to_string(rest.sweep_tasks - left) + " of the " +
           std::to_string(rest.sweep_tasks) + " tasks of `" + options.study + "` (by task id)";
    // rows of the sweep that its expansion here does not have: another code version
    // resolved its tasks to other experiments (new defaults, say)
    std::set<std::string> ids;
    for (const Task& t : study.tasks) ids.insert(t.id);
    const auto foreign = std::count_if(rows.begin(), rows.end(), [&](const nlohmann::json& row) {
      return isFinished(row) && text(row, "sweep") == options.study &&
             !ids.contains(text(row, "task_id"));
    });
    if (foreign > 0) {
      out += "; " + std::to_string(foreign) + " finished tasks of `" + options.study +
             "` in the database are not among them (its code version expanded the sweep to "
             "other experiments)";
    }
    if (left > 0) {
      out += "; left to run, " + std::to_string(left) + " tasks: " +
             (rest.complete ? "about " + fixed(rest.wall_s / 3600.0 / cores, "%.2f") + " h on " +
                                  std::to_string(cores) + " cores"
                            : std::string("not estimated, a design of theirs has no finished "
                                          "task")) +
             " (`clbench sweep estimate " + options.study + " --from " + options.db +
             " --remaining --jobs " + std::to_string(cores) + "`)";
    }
    out += " |\n";
  }
  out += "\n";
  if (!latency_models.contains("measured")) {
    out +=
        "No task measured its latency: the figures show each design's drift under a modelled "
        "delivery delay, and every task gives the same bytes for the same binary on any "
        "machine. Measured-latency figures are the paper study's "
        "(`configs/sweeps/paper_closed_loop.yaml`, `configs/sweeps/paper_open_loop.yaml`, "
        "run on idle cores), not this page's.\n\n";
  }

  out +=
      "## Machine\n\nEach `sweep run` that ran tasks measured the render bench (`clbench "
      "bench render`: thread CPU time per shaded 752 x 480 stereo pair of the sweep's world) "
      "before its first task.\n\n";
  out +=
      "| started (UTC) | host | cores | load average | jobs | tasks | render bench (ms per "
      "stereo pair) |\n|---|---|---|---|---|---|---|\n";
  for (const nlohmann::json& run : runs) {
    out += "| " + minuteOf(field(run, "run_started_utc")) + " | " + field(run, "run_host") + " | " +
           field(run, "run_cores", "%.0f") + " | " + field(run, "run_load1", "%.2f") + " | " +
           field(run, "run_jobs", "%.0f") + " | " + field(run, "run_tasks", "%.0f") + " | " +
           field(run, "run_render_ms_per_stereo_pair", "%.1f") + " |\n";
  }
  if (runs.empty()) out += "| - | - | - | - | - | - | - |\n";

  const std::string checkout = !commit.empty() ? commit : hash_only ? version : std::string();
  out += "\n## Reproduce\n\n```sh\n";
  if (!checkout.empty())
    out +=
        "git checkout " + checkout + "   # and build: cmake --build build --target clbench_cli\n";
  for (const std::string& name : sweeps.empty() ? std::vector<std::string>{sweep_name} : sweeps)
    out += "clbench sweep run " + name + " --out runs/" + sweep_name + " --jobs 1\n";
  out +=
      "cp runs/" + sweep_name + "/results.sqlite " + options.db + "\n" + page_command + "\n```\n\n";
  if (!options.study.empty()) {
    out += "The rest of `" + options.study +
           "` resumes from this database, on a build of that commit: `clbench sweep run " +
           options.study + " --out runs/" + options.study + " --db " + options.db +
           " --keep-recorded --jobs 1`" +
           (latency_models.contains("measured")
                ? " (measured latency: at most one task per free core).\n\n"
                : " (modelled latency: `--jobs` may use every core).\n\n");
  }
  out += latency_models.contains("measured")
             ? "The run directories are not kept with the database.\n\n"
             : "With the modelled latency, the build of that code version gives the same "
               "episodes; the run directories are not kept with the database.\n\n";

  if (!options.cost_sweeps.empty()) {
    out +=
        "## What the paper study costs on this machine\n\nEach sweep's tasks' planned "
        "simulated time times the wall time per simulated second of each estimator in this "
        "database (the load average as its tasks started is beside it: a busy machine "
        "slows them); the total on " +
        std::to_string(cores) +
        " tasks at once (the machine's cores) is the serial time over that, a bound that "
        "packing and shared cores only raise.\n\n";
    for (const std::string& name : options.cost_sweeps) {
      const SweepEstimate e = estimateSweep(loadSweep(name), rows);
      out += "`clbench sweep estimate " + name + " --from " + options.db + " --jobs " +
             std::to_string(cores) + "`:\n\n" + formatEstimate(e, cores) + "\n";
    }
  }
  out +=
      "## Tables\n\nCells: closed loop, the tracking RMSE (m) of the robot against its "
      "desired path; open loop, the estimation error after alignment (m). A dash: the "
      "episode crashed, the estimate failed (open loop), or, closed loop, a navigation "
      "failure: the mean tracking RMSE passed " +
      fixed(options.max_rmse_m, "%.0f") +
      " m, or a repeat stopped before its path's end (the estimate diverged, the robot left "
      "the world or dead-reckoned past its bound). The latency row is the mean "
      "capture-to-delivery latency.";
  if (options.paper.empty()) {
    out += "\n\n" + formatTables(buildTables(rows, options.max_rmse_m), "md");
  } else {
    out +=
        " Each cell reads `CLBENCH (MIN-MAX) vs PAPER`: clbench's mean over its repeats, the "
        "smallest and the largest repeat, then the paper's value as printed (`n/a`: that "
        "side has no such cell); the processing row is clbench's compute span of a frame, "
        "beside the paper's latency row, which does not say which of the two it "
        "measured.\n\n";
    out += formatComparison(compareWithPaper(buildTables(rows, options.max_rmse_m), options.paper),
                            "md");
  }

  if (!options.plots.empty()) {
    out += "## Figures\n\n";
    if (!options.marks.empty()) {
      out += "The heat maps mark each design of `" + options.marks +
             "` that ran the map's trajectory, speed and IMU: a ringed dot at its mean drift (its "
             "relative translation error over its longest evaluated segment, which for the "
             "synthetic estimator without heading drift reads its drift) and its mean "
             "capture-to-delivery latency, labelled with its mean tracking RMSE, to be read "
             "against the cell's colour.\n\n";
    }
    const std::filesystem::path page_dir = std::filesystem::path(options.page).parent_path();
    for (const ReportFigure& f : reportFigures(rows, options.paper, options.max_rmse_m)) {
      const std::string link =
          (std::filesystem::path(options.plots) / f.file).lexically_relative(page_dir).string();
      out += "![" + f.file + "](" + link + ")\n\n" + f.caption + ".\n\n";
    }
  }
  out +=
      "## Episodes\n\n| task | status | tracking RMSE (m) | estimation RMSE, aligned (m) | "
      "latency mean (ms) | frames dropped | track loss | wall (s) |\n"
      "|---|---|---|---|---|---|---|---|\n";
  for (const nlohmann::json& row : rows) {
    out += "| " + field(row, "task_label") + " | " + field(row, "task_status") + " | " +
           field(row, "tracking.rmse_m") + " | " + field(row, "estimation.aligned_rmse_m") + " | " +
           field(row, "latency_ms.mean", "%.1f") + " | " + field(row, "frames.dropped", "%.0f") +
           " | " + field(row, "track_loss_ratio", "%.2f") + " | " +
           field(row, "task_wall_s", "%.0f") + " |\n";
  }
  bool any_failure = false;
  for (const nlohmann::json& row : rows) {
    if (text(row, "task_status") == "ok") continue;
    if (!any_failure) out += "\nNot ok:\n\n";
    any_failure = true;
    out += "- " + field(row, "task_label") + ": " + field(row, "task_failure") + "\n";
  }
  return out;
}

std::string schemaMismatch(const std::vector<nlohmann::json>& rows, const sim::Summary& current) {
  std::set<std::string> have;
  std::map<std::string, nlohmann::json> sample;  // a value of each column, where a row has one
  for (const nlohmann::json& row : rows) {
    for (const auto& [column, value] : row.items()) {
      if (isTaskColumn(column)) continue;
      have.insert(column);
      if (!value.is_null() && !sample.contains(column)) sample[column] = value;
    }
  }
  const nlohmann::json written = flattenSummary(current);
  std::string problems;
  for (const auto& [column, value] : written.items()) {
    if (!have.contains(column))
      problems += "\n  the summary now writes '" + column + "', which the database lacks";
  }
  for (const std::string& column : have) {
    if (written.contains(column)) continue;
    // a column of an optional field parses when added to a current summary
    nlohmann::json j = current.toJson();
    unflattenInto(j, column, sample.contains(column) ? sample[column] : nlohmann::json(nullptr));
    try {
      (void)sim::Summary::fromJson(j);
    } catch (const InvalidArgument& e) {
      problems += "\n  the database's column '" + column + "' is not a field of the summary now (" +
                  e.what() + ")";
    }
  }
  return problems.empty() ? std::string() : "its columns no longer match the summary:" + problems;
}

}  // namespace clb::sweep
