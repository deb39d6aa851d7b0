#include "clbench/sweep/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include "clbench/core/error.hpp"

namespace clb::sweep {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string text(const nlohmann::json& row, const char* key) {
  const auto it = row.find(key);
  return it != row.end() && it->is_string() ? it->get<std::string>() : std::string("?");
}

double number(const nlohmann::json& row, const std::string& key) {
  const auto it = row.find(key);
  return it != row.end() && it->is_number() ? it->get<double>() : kNaN;
}

std::string fixed(double x, const char* fmt) {
  if (!std::isfinite(x)) return "-";
  char buf[48];
  std::snprintf(buf, sizeof buf, fmt, x);
  return buf;
}

std::string speedText(double speed) { return fixed(speed, "%.1f"); }

std::string cellText(const ReportCell& c) { return c.dash ? "-" : fixed(c.mean, "%.3f"); }

template <class T>
std::size_t indexOf(std::vector<T>& list, const T& item) {
  const auto it = std::find(list.begin(), list.end(), item);
  if (it != list.end()) return static_cast<std::size_t>(it - list.begin());
  list.push_back(item);
  return list.size() - 1;
}

double meanOf(const std::vector<double>& xs) {
  double sum = 0.0;
  int n = 0;
  for (double x : xs) {
    if (!std::isfinite(x)) continue;
    sum += x;
    ++n;
  }
  return n > 0 ? sum / n : kNaN;
}

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string latexEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '_' || c == '%' || c == '&' || c == '#') out += '\\';
    out += c;
  }
  return out;
}

}  // namespace

std::vector<ReportTable> buildTables(const std::vector<nlohmann::json>& rows, double max_rmse_m) {
  struct Sample {
    double metric;
    double latency_ms;
    bool ok;
  };
  std::vector<ReportTable> tables;
  std::vector<std::map<std::pair<std::size_t, std::size_t>, std::vector<Sample>>> samples;  // per table: (row, estimator)
  for (const nlohmann::json& row : rows) {
    const std::string status = text(row, "task_status");
    if (status != "ok" && status != "failed" && status != "error") continue;
    const std::string mode = text(row, "mode"), imu = text(row, "imu");
    auto t = std::find_if(tables.begin(), tables.end(), [&](const ReportTable& x) { return x.mode == mode && x.imu == imu; });
    if (t == tables.end()) {
      ReportTable fresh;
      fresh.mode = mode;
      fresh.imu = imu;
      fresh.metric = mode == "open" ? "estimation.aligned_rmse_m" : "tracking.rmse_m";
      fresh.title = mode == "open" ? "Open-loop estimation error (aligned RMSE in m; latency in ms), IMU " + imu
                                   : "Closed-loop tracking RMSE (m; latency in ms), IMU " + imu;
      tables.push_back(fresh);
      samples.emplace_back();
      t = tables.end() - 1;
    }
    const std::size_t r = indexOf(t->rows, std::make_pair(text(row, "trajectory"), number(row, "speed_mps")));
    const std::size_t e = indexOf(t->estimators, text(row, "estimator"));
    samples[static_cast<std::size_t>(t - tables.begin())][{r, e}].push_back(
        {number(row, t->metric), number(row, "latency_ms.mean"), status == "ok"});
  }
  for (std::size_t ti = 0; ti < tables.size(); ++ti) {
    ReportTable& t = tables[ti];
    t.cells.assign(t.rows.size(), std::vector<ReportCell>(t.estimators.size()));
    std::vector<std::vector<double>> latencies(t.estimators.size());
    for (const auto& [where, list] : samples[ti]) {
      ReportCell& c = t.cells[where.first][where.second];
      std::vector<double> xs;
      for (const Sample& x : list) {
        xs.push_back(x.metric);
        latencies[where.second].push_back(x.latency_ms);
      }
      c.repeats = static_cast<int>(list.size());
      c.values = static_cast<int>(std::count_if(xs.begin(), xs.end(), [](double x) { return std::isfinite(x); }));
      c.mean = meanOf(xs);
      const bool all_ok = std::all_of(list.begin(), list.end(), [](const Sample& x) { return x.ok; });
      c.dash = c.values < c.repeats || (t.mode == "open" ? !all_ok : !(c.mean <= max_rmse_m));
    }
    for (std::size_t e = 0; e < t.estimators.size(); ++e) {
      std::vector<double> column;
      for (std::size_t r = 0; r < t.rows.size(); ++r) column.push_back(t.cells[r][e].dash ? kNaN : t.cells[r][e].mean);
      t.average.push_back(meanOf(column));
      t.latency_ms.push_back(meanOf(latencies[e]));
    }
  }
  return tables;
}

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
    }
  } else if (format == "latex") {
    for (const ReportTable& t : tables) {
      out += "\\begin{table}[tb]\n  \\centering\n  \\caption{" + latexEscape(t.title) + "}\n  \\begin{tabular}{ll";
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
      out += " \\\\\n    \\hline\n  \\end{tabular}\n\\end{table}\n\n";
    }
  } else if (format == "csv") {
    out = "mode,imu,metric,trajectory,speed_mps,estimator,repeats,values,mean,cell\n";
    for (const ReportTable& t : tables) {
      for (std::size_t r = 0; r < t.rows.size(); ++r) {
        for (std::size_t e = 0; e < t.estimators.size(); ++e) {
          const ReportCell& c = t.cells[r][e];
          out += csvField(t.mode) + "," + csvField(t.imu) + "," + t.metric + "," + csvField(t.rows[r].first) + "," +
                 speedText(t.rows[r].second) + "," + csvField(t.estimators[e]) + "," + std::to_string(c.repeats) + "," +
                 std::to_string(c.values) + "," + (c.values > 0 ? fixed(c.mean, "%.6f") : "") + "," + cellText(c) + "\n";
        }
      }
    }
  } else {
    throw InvalidArgument("report format '" + format + "' must be md, latex or csv");
  }
  return out;
}

}  // namespace clb::sweep
