#pragma once
// Internal to clb::io: how the file readers phrase their errors.
#include <string>
#include <string_view>

#include "clbench/core/error.hpp"

namespace clb::io::internal {

/// `text` in single quotes, for messages.
inline std::string inQuotes(std::string_view text) {
  std::string out(1, '\'');
  out.append(text);
  out.push_back('\'');
  return out;
}

/// Throws FileError "<origin>: line N: what" (without the line part when `line` <= 0).
[[noreturn]] inline void fail(const std::string& origin, int line, const std::string& what) {
  throw FileError(origin,
                  (line > 0 ? "line " + std::to_string(line) + ": " : std::string()) + what);
}

}  // namespace clb::io::internal
