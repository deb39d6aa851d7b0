#pragma once
// The CLI's subcommands. Each add*Commands registers its subcommands on the app; the
// callbacks call the library and throw clb::Error (exit 1) or UsageError (exit 2).
#include <string>

#include <CLI/CLI.hpp>

#include "clbench/core/error.hpp"

namespace clb::cli {

/// A command line that is well formed for CLI11 but makes no sense (exit code 2).
class UsageError : public Error {
 public:
  using Error::Error;
};

/// `--out` (required) and `--force` of a command that writes a run directory
/// (sim::openRunDirectory).
inline void addRunDirectoryOptions(CLI::App& cmd, std::string& out, bool& force) {
  cmd.add_option("--out", out,
                 "run directory to write: a new or empty folder, or an earlier run directory "
                 "(replaced whole)")
      ->required();
  cmd.add_flag("--force", force,
               "replace a non-empty --out folder that is not a run directory, as a whole");
}

void addConfigCommands(CLI::App& app);
void addBenchCommands(CLI::App& app);
void addRunCommands(CLI::App& app);
void addTrajectoryCommands(CLI::App& app);
void addRenderCommands(CLI::App& app);
void addWorldCommands(CLI::App& app);
void addSweepCommands(CLI::App& app);
void addEvalCommands(CLI::App& app);
void addDatasetCommands(CLI::App& app);

}  // namespace clb::cli
