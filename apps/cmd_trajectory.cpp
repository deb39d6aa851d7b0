// clbench trajectory show | export | stats
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "clbench/control/closed_loop.hpp"
#include "clbench/control/desired_trajectory.hpp"
#include "clbench/control/top_view_plot.hpp"
#include "clbench/core/files.hpp"
#include "clbench/dynamics/robot_dynamics.hpp"
#include "clbench/sim/experiment.hpp"
#include "commands.hpp"

namespace clb::cli {
namespace {

struct TrajectoryArgs {
  std::string name;
  double speed = 1.0;
  std::string controller = "near_identity";
  std::string out;
};

// the options every trajectory subcommand shares
void addCommonOptions(CLI::App* cmd, TrajectoryArgs& args) {
  cmd->add_option("name", args.name, "trajectory name (configs/trajectories/NAME.yaml) or path")
      ->required();
  cmd->add_option("--speed", args.speed, "desired speed (m/s)")
      ->capture_default_str()
      ->check(CLI::Range(0.05, 5.0));
  cmd->add_option("--controller", args.controller,
                  "controller parameters: name (configs/controllers/NAME.yaml) or path")
      ->capture_default_str();
}

struct Loaded {
  control::TrajectorySpec spec;
  control::DesiredTrajectory desired;
};

Loaded load(const TrajectoryArgs& args) {
  control::TrajectorySpec spec = control::loadTrajectorySpec(args.name);
  control::DesiredTrajectory desired = control::makeDesiredTrajectory(
      spec, args.speed, control::loadControllerParams(args.controller));
  return {std::move(spec), std::move(desired)};
}

void show(const TrajectoryArgs& args) {
  if (!args.out.ends_with(".png")) {
    throw UsageError("--out must name a .png file, got '" + args.out + "'");
  }
  const Loaded loaded = load(args);
  const control::DesiredTrajectory& d = loaded.desired;
  char title[200];
  std::snprintf(title, sizeof title, "%s at %.2f m/s: spline %.1f m, reference %.1f m in %.1f s",
                loaded.spec.name.c_str(), args.speed, d.path.length(), d.reference.pathLength(),
                toSeconds(d.reference.endTime() - d.reference.startTime()));
  writeFileAtomic(args.out, control::renderTopViewPng(control::topView(d, title)));
}

void exportTum(const TrajectoryArgs& args) {
  const std::string tum = control::formatTum(load(args).desired.reference);
  if (args.out.empty()) {
    std::cout << tum;
  } else {
    writeFileAtomic(args.out, tum);
  }
}

struct StatsArgs {
  std::vector<std::string> names{"s1", "s2", "m1", "m2", "l1", "l2"};
  std::vector<double> speeds{0.5, 1.0, 1.5};
  std::string experiment = "default";
  std::string plant = "unicycle";
  double lag_s = 0.0;
};

// the tracked poses of one closed-loop run on the chosen plant, from the start pose
control::ClosedLoopRun trackOnPlant(const StatsArgs& args, const sim::Experiment& e,
                                    const control::ReferenceTrajectory& reference,
                                    const Pose2& start) {
  if (args.plant == "ode") {
    dynamics::RobotDynamics robot(e.robot, start, reference.startTime(), e.seed);
    return control::runClosedLoop(
        reference, e.controller.tracking, start,
        [&robot](const control::VelocityCommand& cmd, TimeNs, TimeNs t_to_ns) {
          robot.command(cmd.v, cmd.w);
          robot.stepTo(t_to_ns);
          return Pose2::fromSE3(robot.baseState().T_w_f);
        });
  }
  control::KinematicUnicycle robot(start, args.lag_s);
  return control::runClosedLoop(reference, e.controller.tracking, start, robot.plant());
}

// one Markdown row per trajectory and speed: lengths, duration and tracking error
void stats(const StatsArgs& args) {
  const sim::Experiment e = sim::loadExperiment(args.experiment);
  std::printf(
      "| trajectory | speed (m/s) | spline (m) | reference (m) | duration (s) | converged | "
      "max carrot distance (m) | RMSE (m) | max error (m) "
      "|\n|---|---|---|---|---|---|---|---|---|\n");
  for (const std::string& name : args.names) {
    const control::TrajectorySpec spec = control::loadTrajectorySpec(name);
    for (double speed : args.speeds) {
      const control::DesiredTrajectory desired =
          control::makeDesiredTrajectory(spec, speed, e.controller);
      const control::ClosedLoopRun run =
          trackOnPlant(args, e, desired.reference, control::startPoseWorld(spec));
      const control::TrackingErrors errors = control::trackingErrors(run.actual, desired.reference);
      const control::ReferenceSummary& summary = desired.reference.summary();
      std::printf("| %s | %.1f | %.1f | %.1f | %.1f | %s | %.2f | %.4f | %.4f |\n",
                  spec.name.c_str(), speed, desired.path.length(), desired.reference.pathLength(),
                  toSeconds(desired.reference.endTime() - desired.reference.startTime()),
                  summary.converged ? "yes" : "no", summary.max_carrot_distance, errors.rmse,
                  errors.max);
      std::fflush(stdout);
    }
  }
}

}  // namespace

void addTrajectoryCommands(CLI::App& app) {
  CLI::App* trajectory =
      app.add_subcommand("trajectory", "Desired trajectories: plot, export, statistics");
  trajectory->require_subcommand(1);

  auto show_args = std::make_shared<TrajectoryArgs>();
  CLI::App* show_cmd = trajectory->add_subcommand(
      "show", "Draw the waypoints, the spline and the reference path from above (PNG)");
  addCommonOptions(show_cmd, *show_args);
  show_cmd->add_option("--out", show_args->out, "PNG file to write")->required();
  show_cmd->callback([show_args] { show(*show_args); });

  auto export_args = std::make_shared<TrajectoryArgs>();
  CLI::App* export_cmd = trajectory->add_subcommand(
      "export", "Write the desired trajectory as TUM (t x y z qx qy qz qw; s, world frame)");
  addCommonOptions(export_cmd, *export_args);
  export_cmd->add_option("--out", export_args->out, "file to write (default: standard output)");
  export_cmd->callback([export_args] { exportTum(*export_args); });

  auto stats_args = std::make_shared<StatsArgs>();
  CLI::App* stats_cmd =
      trajectory->add_subcommand("stats",
                                 "Markdown table: spline and reference lengths, closed-loop "
                                 "tracking error (true-pose feedback)");
  stats_cmd->add_option("names", stats_args->names, "trajectory names or paths")
      ->capture_default_str();
  stats_cmd->add_option("--speeds", stats_args->speeds, "desired speeds (m/s)")
      ->capture_default_str()
      ->delimiter(',')
      ->check(CLI::Range(0.05, 5.0));
  stats_cmd
      ->add_option("--experiment", stats_args->experiment,
                   "experiment whose robot and controller to use: name or path")
      ->capture_default_str();
  stats_cmd
      ->add_option("--plant", stats_args->plant,
                   "unicycle: kinematic, exact; ode: the experiment's ODE robot")
      ->capture_default_str()
      ->check(CLI::IsMember({"unicycle", "ode"}));
  stats_cmd
      ->add_option("--lag", stats_args->lag_s, "first-order actuator lag of the unicycle plant (s)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 10.0));
  stats_cmd->callback([stats_args] { stats(*stats_args); });
}

}  // namespace clb::cli
