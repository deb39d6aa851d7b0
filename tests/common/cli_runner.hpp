#pragma once
// Runs the built `clbench` program (CLBENCH_CLI) as a user would, for integration tests.
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace clb::testing {

struct CommandResult {
  int code = -1;    ///< exit code (-1: did not exit normally)
  std::string out;  ///< standard output (and standard error, when merged)
  std::string err;  ///< standard error, when kept separate
};

enum class Stderr { kMerged, kSeparate };

/// Runs `clbench ARGS` through the shell (ARGS may quote), waits, and captures its output.
inline CommandResult runCli(const std::string& args, Stderr mode = Stderr::kMerged) {
  static int counter = 0;
  const std::filesystem::path err_file =
      std::filesystem::temp_directory_path() /
      ("clbench_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + ".err");
  const std::string redirect = mode == Stderr::kMerged ? " 2>&1" : " 2>" + err_file.string();
  CommandResult r;
  FILE* pipe = ::popen((std::string(CLBENCH_CLI) + " " + args + redirect).c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), static_cast<int>(buf.size()), pipe) != nullptr) r.out += buf.data();
  const int status = ::pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (mode == Stderr::kSeparate) {
    std::ifstream in(err_file);
    std::ostringstream os;
    os << in.rdbuf();
    r.err = os.str();
    std::filesystem::remove(err_file);
  }
  return r;
}

}  // namespace clb::testing
