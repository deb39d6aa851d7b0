#include "clbench/sweep/paper_compare.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "clbench/core/error.hpp"
#include "plot/plot_drawing.hpp"
#include "sweep/report_text.hpp"

namespace clb::sweep {
namespace {

using internal::csvField;
using internal::fixed;
using internal::kNaN;
using internal::latexEscape;
using internal::meanOf;
using internal::speedText;

const std::string kNotAvailable = "n/a";

template <class T>
std::ptrdiff_t indexIn(const std::vector<T>& list, const T& item) {
  const auto it = std::find(list.begin(), list.end(), item);
  return it == list.end() ? -1 : it - list.begin();
}

template <class T>
void addOnce(std::vector<T>& list, const T& item) {
  if (indexIn(list, item) < 0) list.push_back(item);
}

ComparisonTable compare(const ReportTable& ours, const PaperTable& paper, bool rows_run_only) {
  ComparisonTable t{.label = paper.label,
                    .caption = paper.caption,
                    .mode = ours.mode,
                    .imu = ours.imu,
                    .metric = ours.metric};
  for (std::size_t d = 0; d < paper.estimators.size(); ++d) {
    const std::size_t before = t.columns.size();
    for (const std::string& label : ours.estimators) {
      if (estimatorOfColumn(label) == paper.estimators[d])
        t.columns.push_back({paper.estimators[d], label, paper.designs[d]});
    }
    if (t.columns.size() == before)
      t.columns.push_back({paper.estimators[d], paper.estimators[d], paper.designs[d]});
  }
  for (const std::string& label : ours.estimators) {
    const std::string id = estimatorOfColumn(label);
    if (indexIn(paper.estimators, id) < 0) t.columns.push_back({id, label, ""});
  }
  if (!rows_run_only) t.speeds_mps = paper.speeds_mps;
  for (const auto& row : ours.rows) addOnce(t.speeds_mps, row.second);

  // rows speed group by speed group: the paper's trajectories, then the results' others
  std::vector<std::size_t> row_group;
  for (std::size_t g = 0; g < t.speeds_mps.size(); ++g) {
    const double speed = t.speeds_mps[g];
    std::vector<std::string> trajectories;
    if (indexIn(paper.speeds_mps, speed) >= 0) {
      for (const std::string& trajectory : paper.trajectories) {
        if (!rows_run_only || indexIn(ours.rows, std::make_pair(trajectory, speed)) >= 0)
          trajectories.push_back(trajectory);
      }
    }
    for (const auto& row : ours.rows) {
      if (row.second == speed) addOnce(trajectories, row.first);
    }
    for (const std::string& trajectory : trajectories) {
      t.rows.emplace_back(trajectory, speed);
      row_group.push_back(g);
    }
  }

  for (const auto& [trajectory, speed] : t.rows) {
    const std::ptrdiff_t r = indexIn(ours.rows, std::make_pair(trajectory, speed));
    std::vector<ComparisonCell> line;
    for (const ComparisonColumn& column : t.columns) {
      ComparisonCell cell;
      const std::ptrdiff_t e = indexIn(ours.estimators, column.label);
      if (r >= 0 && e >= 0)
        cell.ours = ours.cells[static_cast<std::size_t>(r)][static_cast<std::size_t>(e)];
      if (const PaperValue* p = paper.cell(trajectory, speed, column.estimator)) cell.paper = *p;
      line.push_back(cell);
    }
    t.cells.push_back(std::move(line));
  }

  t.groups.assign(t.speeds_mps.size(), std::vector<ComparisonGroup>(t.columns.size()));
  for (std::size_t g = 0; g < t.speeds_mps.size(); ++g) {
    for (std::size_t c = 0; c < t.columns.size(); ++c) {
      ComparisonGroup& s = t.groups[g][c];
      std::vector<double> means, paper_values;
      double latency_sum_ms = 0.0, compute_sum_ms = 0.0;
      int latencies = 0, computes = 0;
      for (std::size_t r = 0; r < t.rows.size(); ++r) {
        if (row_group[r] != g) continue;
        const ComparisonCell& cell = t.cells[r][c];
        if (cell.ours.repeats > 0) {
          ++s.cells_run;
          s.failures += cell.ours.dash ? 1 : 0;
          means.push_back(cell.ours.dash ? kNaN : cell.ours.mean);
          if (cell.ours.latencies > 0) {
            latency_sum_ms += cell.ours.latency_ms * cell.ours.latencies;
            latencies += cell.ours.latencies;
          }
          if (cell.ours.computes > 0) {
            compute_sum_ms += cell.ours.compute_ms * cell.ours.computes;
            computes += cell.ours.computes;
          }
        }
        if (cell.paper.present()) {
          ++s.paper_cells;
          s.paper_failures += cell.paper.dash() ? 1 : 0;
          if (!cell.paper.dash()) paper_values.push_back(cell.paper.value);
        }
      }
      s.average = meanOf(means);
      s.latency_ms = latencies > 0 ? latency_sum_ms / latencies : kNaN;
      s.compute_ms = computes > 0 ? compute_sum_ms / computes : kNaN;
      const int column = paper.column(t.speeds_mps[g], t.columns[c].estimator);
      if (column >= 0) {
        s.paper_average = paper.average[static_cast<std::size_t>(column)];
        s.paper_latency_ms = paper.latency_ms[static_cast<std::size_t>(column)];
      }
      // a slice's average is over the slice's cells, the paper's too (its printed average
      // is over all its rows)
      if (rows_run_only && s.paper_cells > 0) {
        const double v = meanOf(paper_values);
        s.paper_average = PaperValue{.printed = paper_values.empty() ? "-" : fixed(v, "%.2f"),
                                     .value = v,
                                     .source = paper.label + ", the mean of the slice's cells"};
      }
    }
  }
  return t;
}

std::string paperText(const PaperValue& v) { return v.present() ? v.printed : kNotAvailable; }

std::string oursText(const ReportCell& c) {
  if (c.repeats == 0) return kNotAvailable;
  if (c.dash) return "-";
  return fixed(c.mean, "%.3f") + goalMark(c) + " (" + fixed(c.min, "%.3f") + "-" +
         fixed(c.max, "%.3f") + ")";
}

std::string averageText(const ComparisonGroup& s) {
  return s.cells_run == 0 ? kNotAvailable : fixed(s.average, "%.3f");
}

std::string millisecondsText(const ComparisonGroup& s, double ms) {
  return s.cells_run == 0 ? kNotAvailable : fixed(ms, "%.1f");
}

std::string failuresText(int failures, int cells) {
  return cells == 0 ? kNotAvailable : std::to_string(failures) + " of " + std::to_string(cells);
}

std::string versus(const std::string& ours, const std::string& paper) {
  return ours + " vs " + paper;
}

std::string columnTitle(const ComparisonColumn& c) {
  return c.paper_design.empty() ? c.label : c.label + " (" + c.paper_design + ")";
}

std::string heading(const ComparisonTable& t) {
  return t.label + ": " + t.caption + "; clbench " + (t.mode == "open" ? "open" : "closed") +
         " loop, IMU " + t.imu + ", " + t.metric;
}

/// The lines of one table as text cells: the row's two leading cells, then one per column.
struct TextLine {
  std::string first, speed;
  std::vector<std::string> cells;
  bool group_end = false;  ///< the last line of a speed group
};

std::vector<TextLine> textLines(const ComparisonTable& t) {
  std::vector<TextLine> out;
  for (std::size_t g = 0; g < t.speeds_mps.size(); ++g) {
    const std::string speed = speedText(t.speeds_mps[g]);
    for (std::size_t r = 0; r < t.rows.size(); ++r) {
      if (t.rows[r].second != t.speeds_mps[g]) continue;
      TextLine line{t.rows[r].first, speed, {}};
      for (const ComparisonCell& c : t.cells[r])
        line.cells.push_back(versus(oursText(c.ours), paperText(c.paper)));
      out.push_back(std::move(line));
    }
    TextLine average{"average", speed, {}}, failures{"failures", speed, {}},
        latency{"latency (ms)", speed, {}}, processing{"processing (ms)", speed, {}};
    for (const ComparisonGroup& s : t.groups[g]) {
      average.cells.push_back(versus(averageText(s), paperText(s.paper_average)));
      failures.cells.push_back(versus(failuresText(s.failures, s.cells_run),
                                      failuresText(s.paper_failures, s.paper_cells)));
      latency.cells.push_back(
          versus(millisecondsText(s, s.latency_ms), paperText(s.paper_latency_ms)));
      processing.cells.push_back(
          versus(millisecondsText(s, s.compute_ms), paperText(s.paper_latency_ms)));
    }
    processing.group_end = true;
    out.push_back(std::move(average));
    out.push_back(std::move(failures));
    out.push_back(std::move(latency));
    out.push_back(std::move(processing));
  }
  return out;
}

bool anyGoalMark(const ComparisonTable& t) {
  return internal::anyGoalMark(t.cells,
                               [](const ComparisonCell& c) -> const ReportCell& { return c.ours; });
}

std::string csvLine(const ComparisonTable& t, const std::string& kind,
                    const std::string& trajectory, double speed, const ComparisonColumn& column,
                    const std::string& numbers, const std::string& ours, const PaperValue& paper) {
  return csvField(t.label) + "," + t.mode + "," + csvField(t.imu) + "," + t.metric + "," + kind +
         "," + csvField(trajectory) + "," + speedText(speed) + "," + csvField(column.label) + "," +
         csvField(column.paper_design) + "," + numbers + "," + csvField(ours) + "," +
         csvField(paperText(paper)) + "," + csvField(paper.source) + "\n";
}

}  // namespace

std::vector<ComparisonTable> compareWithPaper(const std::vector<ReportTable>& ours,
                                              const std::vector<PaperTable>& paper,
                                              bool rows_run_only) {
  std::vector<ComparisonTable> out;
  for (const PaperTable& p : paper) {
    for (const ReportTable& t : ours) {
      if (t.mode == p.mode && (p.imu.empty() || t.imu == p.imu))
        out.push_back(compare(t, p, rows_run_only));
    }
  }
  if (out.empty()) {
    std::string theirs, mine;
    for (const PaperTable& p : paper)
      theirs += (theirs.empty() ? "" : ", ") + p.mode + " loop" +
                (p.imu.empty() ? std::string(" (any IMU)") : " IMU " + p.imu);
    for (const ReportTable& t : ours)
      mine += (mine.empty() ? "" : ", ") + t.mode + " loop IMU " + t.imu;
    throw InvalidArgument("compare with the paper: no table of the results (" +
                          (mine.empty() ? std::string("none") : mine) + ") has a paper table (" +
                          theirs + ")");
  }
  return out;
}

std::string formatComparison(const std::vector<ComparisonTable>& tables,
                             const std::string& format) {
  std::string out;
  if (format == "md") {
    for (const ComparisonTable& t : tables) {
      out += "### " + heading(t) + "\n\n| trajectory | speed (m/s) |";
      for (const ComparisonColumn& c : t.columns) out += " " + columnTitle(c) + " |";
      out += "\n|---|---|";
      for (std::size_t c = 0; c < t.columns.size(); ++c) out += "---|";
      out += "\n";
      for (const TextLine& line : textLines(t)) {
        out += "| " + line.first + " | " + line.speed + " |";
        for (const std::string& cell : line.cells) out += " " + cell + " |";
        out += "\n";
      }
      out += "\n";
      if (anyGoalMark(t)) out += std::string(kGoalNote) + ".\n\n";
    }
  } else if (format == "latex") {
    for (const ComparisonTable& t : tables) {
      out += "\\begin{table}[tb]\n  \\centering\n  \\caption{" + latexEscape(heading(t)) +
             "}\n  \\begin{tabular}{ll";
      for (std::size_t c = 0; c < t.columns.size(); ++c) out += "l";
      out += "}\n    \\hline\n    Trajectory & Speed";
      for (const ComparisonColumn& c : t.columns) out += " & " + latexEscape(columnTitle(c));
      out += " \\\\\n    \\hline\n";
      for (const TextLine& line : textLines(t)) {
        out += "    " + latexEscape(line.first) + " & " + line.speed;
        for (const std::string& cell : line.cells) out += " & " + cell;
        out += line.group_end ? " \\\\\n    \\hline\n" : " \\\\\n";
      }
      out += "  \\end{tabular}\n";
      if (anyGoalMark(t)) out += "  \\par\\footnotesize " + latexEscape(kGoalNote) + ".\n";
      out += "\\end{table}\n\n";
    }
  } else if (format == "csv") {
    out =
        "table,mode,imu,metric,kind,trajectory,speed_mps,estimator,paper_design,repeats,values,"
        "mean,min,max,ours,paper,paper_source\n";
    for (const ComparisonTable& t : tables) {
      for (std::size_t g = 0; g < t.speeds_mps.size(); ++g) {
        const double speed = t.speeds_mps[g];
        for (std::size_t r = 0; r < t.rows.size(); ++r) {
          if (t.rows[r].second != speed) continue;
          for (std::size_t c = 0; c < t.columns.size(); ++c) {
            const ComparisonCell& cell = t.cells[r][c];
            const bool any = cell.ours.values > 0;
            const std::string numbers =
                std::to_string(cell.ours.repeats) + "," + std::to_string(cell.ours.values) + "," +
                (any ? fixed(cell.ours.mean, "%.6f") + "," + fixed(cell.ours.min, "%.6f") + "," +
                           fixed(cell.ours.max, "%.6f")
                     : std::string(",,"));
            out += csvLine(t, "cell", t.rows[r].first, speed, t.columns[c], numbers,
                           oursText(cell.ours), cell.paper);
          }
        }
        for (std::size_t c = 0; c < t.columns.size(); ++c) {
          const ComparisonGroup& s = t.groups[g][c];
          const auto mean = [&](double x) {
            return ",," + (s.cells_run > 0 && std::isfinite(x) ? fixed(x, "%.6f") : "") + ",,";
          };
          out += csvLine(t, "average", "", speed, t.columns[c], mean(s.average), averageText(s),
                         s.paper_average);
          // the failures' paper side has no single source: the column's cells
          PaperValue paper_failures{
              .printed = s.paper_cells > 0 ? std::to_string(s.paper_failures) : std::string(),
              .value = static_cast<double>(s.paper_failures),
              .source = s.paper_cells > 0 ? t.label + ", the dashes of the column" : std::string()};
          out += csvLine(t, "failures", "", speed, t.columns[c],
                         std::to_string(s.cells_run) + ",," + std::to_string(s.failures) + ",,",
                         failuresText(s.failures, s.cells_run), paper_failures);
          out += csvLine(t, "latency_ms", "", speed, t.columns[c], mean(s.latency_ms),
                         millisecondsText(s, s.latency_ms), s.paper_latency_ms);
          out += csvLine(t, "processing_ms", "", speed, t.columns[c], mean(s.compute_ms),
                         millisecondsText(s, s.compute_ms), s.paper_latency_ms);
        }
      }
    }
  } else {
    throw InvalidArgument("comparison format '" + format + "' must be md, latex or csv");
  }
  return out;
}

std::vector<unsigned char> renderComparisonPng(const ComparisonTable& table) {
  struct Point {
    double paper, ours;
    std::size_t column;
  };
  std::vector<Point> points;
  double v_max = 0.0;
  for (const auto& line : table.cells) {
    for (std::size_t c = 0; c < line.size(); ++c) {
      const ComparisonCell& cell = line[c];
      if (cell.ours.repeats == 0 || cell.ours.dash || !cell.paper.present() || cell.paper.dash())
        continue;
      points.push_back({cell.paper.value, cell.ours.mean, c});
      v_max = std::max({v_max, cell.paper.value, cell.ours.mean});
    }
  }
  const int w = 700, h = 700, left = 80, right = 40, top = 60, bottom = 60;
  const plot::TickAxis axis = plot::niceAxis(0.0, v_max > 0.0 ? v_max * 1.05 : 1.0, 6);
  const auto toX = [&](double v) {
    return static_cast<int>(
        std::lround(left + (v - axis.lo) * (w - left - right) / (axis.hi - axis.lo)));
  };
  const auto toY = [&](double v) {
    return static_cast<int>(
        std::lround(h - bottom - (v - axis.lo) * (h - top - bottom) / (axis.hi - axis.lo)));
  };
  cv::Mat image(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  for (double v = axis.lo; v <= axis.hi + 1e-9 * axis.step; v += axis.step) {
    const double tick = std::abs(v) < 1e-9 * axis.step ? 0.0 : v;
    const std::string label = plot::formatNumber(tick);
    plot::drawYGridLine(image, toY(tick), left, w - right, label);
    cv::line(image, cv::Point(toX(tick), top), cv::Point(toX(tick), h - bottom),
             plot::kMajorGridColor, 1);
    int baseline = 0;
    const int tw = cv::getTextSize(label, plot::kFont, 0.45, 1, &baseline).width;
    cv::putText(image, label, cv::Point(toX(tick) - tw / 2, h - bottom + 20), plot::kFont, 0.45,
                plot::kTextColor, 1, cv::LINE_AA);
  }
  cv::line(image, cv::Point(toX(axis.lo), toY(axis.lo)), cv::Point(toX(axis.hi), toY(axis.hi)),
           plot::kFrameColor, 1, cv::LINE_AA);  // y = x: clbench as the paper
  cv::rectangle(image, cv::Point(left, top), cv::Point(w - right, h - bottom), plot::kFrameColor,
                1);
  for (const Point& p : points) {
    cv::circle(image, cv::Point(toX(p.paper), toY(p.ours)), 5, plot::bgr(estimatorColor(p.column)),
               cv::FILLED, cv::LINE_AA);
  }
  const std::string unit = table.mode == "open" ? "aligned RMSE" : "tracking RMSE";
  cv::putText(image, "clbench, " + unit + " (m), per cell", cv::Point(10, top - 12), plot::kFont,
              0.5, plot::kTextColor, 1, cv::LINE_AA);
  const std::string x_label = "paper, " + unit + " (m)";
  int baseline = 0;
  const int tw = cv::getTextSize(x_label, plot::kFont, 0.5, 1, &baseline).width;
  cv::putText(image, x_label, cv::Point(left + (w - left - right - tw) / 2, h - 15), plot::kFont,
              0.5, plot::kTextColor, 1, cv::LINE_AA);
  plot::drawTitle(image, table.label + ", IMU " + table.imu, left);
  std::vector<plot::LegendEntry> legend;
  for (std::size_t c = 0; c < table.columns.size(); ++c) {
    if (table.columns[c].paper_design.empty()) continue;  // no paper value, no point
    legend.push_back({columnTitle(table.columns[c]), estimatorColor(c), true, 4});
  }
  plot::drawLegend(image, cv::Point(left + 10, top + 10), legend);
  return plot::encodePng(image);
}

}  // namespace clb::sweep
