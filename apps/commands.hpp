#pragma once
// The CLI's subcommands. Each add*Commands registers its subcommands on the app; the
// callbacks call the library and throw clb::Error (exit 1) or UsageError (exit 2).
#include <CLI/CLI.hpp>

#include "clbench/core/error.hpp"

namespace clb::cli {

/// A command line that is well formed for CLI11 but makes no sense (exit code 2).
class UsageError : public Error {
 public:
  using Error::Error;
};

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
