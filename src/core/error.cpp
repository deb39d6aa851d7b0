#include "clbench/core/error.hpp"

#include <cstdio>
#include <cstdlib>

namespace clb {
namespace {
std::string formatConfigError(const std::string& file, int line, const std::string& field,
                              const std::string& problem) {
  std::ostringstream os;  // (a stream: g++ 12 flags string += chains with -Wrestrict)
  os << (file.empty() ? std::string("<config>") : file);
  if (line > 0) os << ':' << line;
  os << ": ";
  if (!field.empty()) os << "field '" << field << "': ";
  os << problem;
  return os.str();
}
}  // namespace

ConfigError::ConfigError(std::string file, int line, std::string field, std::string what_is_wrong)
    : Error(formatConfigError(file, line, field, what_is_wrong)),
      file_(std::move(file)),
      line_(line),
      field_(std::move(field)),
      problem_(std::move(what_is_wrong)) {}

FileError::FileError(const std::string& path, const std::string& what_is_wrong)
    : Error(path + ": " + what_is_wrong) {}

namespace internal {
void checkFailed(const char* condition, const char* file, int line, const std::string& message) {
  std::fprintf(stderr, "clbench: internal check failed: %s at %s:%d%s%s\n", condition, file, line,
               message.empty() ? "" : ": ", message.c_str());
  std::fflush(stderr);
  std::abort();
}
}  // namespace internal
}  // namespace clb
