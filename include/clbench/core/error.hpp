#pragma once
/// \file Typed errors for bad input, and an always-on invariant check.
///
/// Bad input (configuration, files, assets, command-line arguments) throws one of the
/// exceptions below with a message a user can act on. Broken invariants inside the
/// library are bugs: `CLB_CHECK` reports file and line and aborts, in every build type.
#include <sstream>
#include <stdexcept>
#include <string>

namespace clb {

/// Base of every exception that clbench throws on purpose.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A function argument outside its documented domain.
class InvalidArgument : public Error {
 public:
  using Error::Error;
};

/// A configuration that cannot be used: names the file, the line, the field and the rule.
class ConfigError : public Error {
 public:
  ConfigError(std::string file, int line, std::string field, std::string what_is_wrong);
  const std::string& file() const { return file_; }
  int line() const { return line_; }  ///< 1-based; 0 when unknown
  const std::string& field() const { return field_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string file_;
  int line_;
  std::string field_;
  std::string problem_;
};

/// A data file or asset that is missing or malformed.
class FileError : public Error {
 public:
  FileError(const std::string& path, const std::string& what_is_wrong);
};

namespace internal {
[[noreturn]] void checkFailed(const char* condition, const char* file, int line,
                              const std::string& message);

/// Concatenates any streamable values into a string.
template <class... Args>
std::string concat(const Args&... args) {
  std::ostringstream os;
  (os << ... << args);
  return os.str();
}
}  // namespace internal

}  // namespace clb

/// Always-on invariant check (also in Release builds): on failure prints the condition,
/// file, line and the optional streamed message to stderr, then aborts.
#define CLB_CHECK(cond, ...)                                                                \
  do {                                                                                      \
    if (!(cond)) [[unlikely]] {                                                             \
      ::clb::internal::checkFailed(#cond, __FILE__, __LINE__,                               \
                                   ::clb::internal::concat("" __VA_OPT__(, ) __VA_ARGS__)); \
    }                                                                                       \
  } while (false)
