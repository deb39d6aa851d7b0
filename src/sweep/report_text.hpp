#pragma once
// Text and statistics helpers shared by the report's tables (report.cpp), the
// comparison with the paper (paper_compare.cpp) and the sweep estimate (estimate.cpp).
// Private to the library.
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "clbench/sweep/report.hpp"

namespace clb::sweep::internal {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// The string column `key` of a database row; "?" when the row has none.
inline std::string text(const nlohmann::json& row, const char* key) {
  const auto it = row.find(key);
  return it != row.end() && it->is_string() ? it->get<std::string>() : std::string("?");
}

/// The number column `key` of a database row; NaN when the row has none.
inline double number(const nlohmann::json& row, const std::string& key) {
  const auto it = row.find(key);
  return it != row.end() && it->is_number() ? it->get<double>() : kNaN;
}

/// A database row's task ran to its end (`task_status` ok or failed), not crashed or running.
inline bool isFinished(const nlohmann::json& row) {
  const std::string status = text(row, "task_status");
  return status == "ok" || status == "failed";
}

/// `x` printed with the printf format `fmt`; "-" when not finite.
inline std::string fixed(double x, const char* fmt) {
  if (!std::isfinite(x)) return "-";
  char buf[48];
  std::snprintf(buf, sizeof buf, fmt, x);
  return buf;
}

/// A speed in m/s as the tables print it ("1.0").
inline std::string speedText(double speed) { return fixed(speed, "%.1f"); }

/// The mean of the finite values of `xs`; NaN when none.
inline double meanOf(const std::vector<double>& xs) {
  double sum = 0.0;
  int n = 0;
  for (double x : xs) {
    if (!std::isfinite(x)) continue;
    sum += x;
    ++n;
  }
  return n > 0 ? sum / n : kNaN;
}

/// A CSV field, quoted when it holds a comma, a quote or a newline.
inline std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

/// `s` with LaTeX's special characters _ % & # escaped.
inline std::string latexEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '_' || c == '%' || c == '&' || c == '#') out += '\\';
    out += c;
  }
  return out;
}

/// Whether any cell of `cells` (rows of cells) carries the goal mark (goalMark of the
/// ReportCell that `ours` gives for a cell): then the table gets kGoalNote under it.
template <class Cells, class Ours>
bool anyGoalMark(const Cells& cells, Ours ours) {
  for (const auto& row : cells) {
    for (const auto& c : row) {
      if (!goalMark(ours(c)).empty()) return true;
    }
  }
  return false;
}

}  // namespace clb::sweep::internal
