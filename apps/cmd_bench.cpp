// clbench bench <thing>: performance benchmarks, each printing one JSON line.
#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "clbench/dynamics/robot_dynamics.hpp"
#include "clbench/sim/experiment.hpp"
#include "commands.hpp"

namespace clb::cli {
namespace {

struct DynamicsBenchArgs {
  double duration_s = 60.0;
  std::string experiment = "default";
};

/// Drives the experiment's robot for the given simulated time with a varying command at
/// 100 Hz and reads the base state every step, as an episode does.
void benchDynamics(const DynamicsBenchArgs& args) {
  const sim::Experiment e = sim::loadExperiment(args.experiment);
  dynamics::RobotDynamics robot(e.robot, Pose2{0.0, 0.0, 0.0}, 0, e.seed);
  const TimeNs end_ns = fromSeconds(args.duration_s);
  const TimeNs command_period_ns = 10 * kNsPerMs;
  double checksum = 0.0;  // keeps the state reads observable
  const auto start = std::chrono::steady_clock::now();
  while (robot.time() < end_ns) {
    if (robot.time() % command_period_ns == 0) {
      const double t = toSeconds(robot.time());
      robot.command(0.5 + 0.4 * std::sin(0.5 * t), 0.6 * std::sin(0.3 * t));
    }
    robot.step();
    checksum += robot.baseState().v_w.x();
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double sim_s = static_cast<double>(robot.time()) / static_cast<double>(kNsPerSecond);
  const nlohmann::json out = {
      {"bench", "dynamics"},
      {"robot", e.robot.name},
      {"sim_s", sim_s},
      {"wall_s", wall_s},
      {"real_time_factor", sim_s / wall_s},
      {"steps", robot.time() / robot.stepNs()},
      {"us_per_step", 1e6 * wall_s / static_cast<double>(robot.time() / robot.stepNs())},
      {"ode_messages", robot.odeMessageCount()},
      {"checksum", checksum},
  };
  std::cout << out.dump() << "\n";
}

}  // namespace

void addBenchCommands(CLI::App& app) {
  CLI::App* bench =
      app.add_subcommand("bench", "Performance benchmarks; each prints one JSON line");
  bench->require_subcommand(1);

  auto dyn = std::make_shared<DynamicsBenchArgs>();
  CLI::App* dyn_cmd =
      bench->add_subcommand("dynamics", "Step the ODE robot with a varying command");
  dyn_cmd->add_option("--duration", dyn->duration_s, "simulated seconds")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  dyn_cmd->add_option("--experiment", dyn->experiment, "experiment whose robot to use")
      ->capture_default_str();
  dyn_cmd->callback([dyn] { benchDynamics(*dyn); });
}

}  // namespace clb::cli
