#include <cmath>
#include <sstream>

#include "clbench/config/visitor.hpp"

namespace clb::config {
namespace {
std::string num(double x) {
  std::ostringstream os;
  os << x;
  return os.str();
}
}  // namespace

std::string Rule::checkNumber(double x) const {
  if (std::isnan(x)) return "must be a number, not NaN";
  const bool low_ok = min_inclusive ? x >= min : x > min;
  const bool high_ok = max_inclusive ? x <= max : x < max;
  if (low_ok && high_ok) return {};
  return "must be " + describe();
}

std::string Rule::checkString(const std::string& s) const {
  if (choices.empty()) return {};
  for (const auto& c : choices) {
    if (c == s) return {};
  }
  return "must be " + describe();
}

std::string Rule::describe() const {
  if (!choices.empty()) {
    std::string out = "one of: ";
    for (std::size_t i = 0; i < choices.size(); ++i) out += (i ? ", " : "") + choices[i];
    return out;
  }
  const bool has_min = std::isfinite(min);
  const bool has_max = std::isfinite(max);
  if (has_min && has_max) {
    return std::string(min_inclusive ? "[" : "(") + num(min) + ", " + num(max) +
           (max_inclusive ? "]" : ")");
  }
  if (has_min) return std::string(min_inclusive ? ">= " : "> ") + num(min);
  if (has_max) return std::string(max_inclusive ? "<= " : "< ") + num(max);
  return {};
}

}  // namespace clb::config
