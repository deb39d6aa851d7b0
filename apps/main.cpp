// clbench: closed-loop benchmarking of stereo visual-inertial SLAM.
// Thin front end: parses arguments, calls libclbench, turns errors into one line.
#include <iostream>
#include <string>

#include "clbench/core/log.hpp"
#include "clbench/core/version.hpp"
#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"clbench: closed-loop benchmarking of stereo visual-inertial SLAM", "clbench"};
  app.set_version_flag("--version", std::string("clbench ") + std::string(clb::versionString()) +
                                        " (git " + std::string(clb::gitRevision()) + ")");
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "debug, info, warning, error or off")
      ->check(CLI::IsMember({"debug", "info", "warning", "error", "off"}));
  app.require_subcommand(1);
  app.parse_complete_callback([&] { clb::log::setLevel(clb::log::parseLevel(log_level)); });

  clb::cli::addConfigCommands(app);
  clb::cli::addBenchCommands(app);
  clb::cli::addRunCommands(app);
  clb::cli::addTrajectoryCommands(app);
  clb::cli::addRenderCommands(app);
  clb::cli::addWorldCommands(app);
  clb::cli::addSweepCommands(app);
  clb::cli::addEvalCommands(app);
  clb::cli::addDatasetCommands(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "clbench: usage error: " << e.what() << " (see clbench --help)\n";
    return 2;
  } catch (const clb::cli::UsageError& e) {
    std::cerr << "clbench: usage error: " << e.what() << "\n";
    return 2;
  } catch (const clb::Error& e) {
    std::cerr << "clbench: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "clbench: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
