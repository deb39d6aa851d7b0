// The desired trajectories end to end: tracking on all six trajectories at three speeds
// with a kinematic unicycle and with the ODE robot, and the `clbench trajectory` commands
// run as a user would.
#include <gtest/gtest.h>

#include "common/cli_runner.hpp"
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "clbench/control/closed_loop.hpp"
#include "clbench/control/desired_trajectory.hpp"
#include "clbench/core/files.hpp"

namespace clb::control {
namespace {
namespace fs = std::filesystem;

const fs::path kConfigs = fs::path(CLBENCH_SOURCE_DIR) / "configs";

// RMSE targets of issue 3 (set for the ODE robot; checked here on the kinematic plant)
double rmseTarget(double speed) { return speed <= 1.0 ? 0.05 : 0.10; }

void trackAllSix(double lag_s) {
  const ControllerParams params;
  std::ostringstream table;
  table
      << "kinematic unicycle, actuator lag " << lag_s << " s\n"
      << "| trajectory | speed (m/s) | spline (m) | RMSE (m) | max (m) |\n|---|---|---|---|---|\n";
  for (const char* name : {"s1", "s2", "m1", "m2", "l1", "l2"}) {
    const TrajectorySpec spec = loadTrajectorySpec(name, kConfigs);
    for (double speed : {0.5, 1.0, 1.5}) {
      const DesiredTrajectory desired = makeDesiredTrajectory(spec, speed, params);
      EXPECT_TRUE(desired.reference.summary().converged) << name << " " << speed;
      KinematicUnicycle robot(startPoseWorld(spec), lag_s);
      const ClosedLoopRun run =
          runClosedLoop(desired.reference, params.tracking, robot.pose(), robot.plant());
      const TrackingErrors e = trackingErrors(run.actual, desired.reference);
      EXPECT_LE(e.rmse, rmseTarget(speed)) << name << " at " << speed << " m/s";
      char row[160];
      std::snprintf(row, sizeof row, "| %s | %.1f | %.1f | %.4f | %.4f |\n", name, speed,
                    desired.path.length(), e.rmse, e.max);
      table << row;
    }
  }
  std::cout << table.str();
}

TEST(ControlIntegration, IdealUnicycleTracksAllTrajectories) { trackAllSix(0.0); }

TEST(ControlIntegration, LaggedUnicycleTracksAllTrajectories) { trackAllSix(0.1); }

// the offset alone: an ideal plant, whose error from a zero offset is about 1 mm
TEST(ControlIntegration, InitialOffsetDecaysAtEverySpeed) {
  const ControllerParams params;
  const TrajectorySpec spec = loadTrajectorySpec("s2", kConfigs);
  for (double speed : {0.5, 1.0, 1.5}) {
    const DesiredTrajectory desired = makeDesiredTrajectory(spec, speed, params);
    const Pose2 start = startPoseWorld(spec) * Pose2{0.0, -0.3, degToRad(-20.0)};
    KinematicUnicycle robot(start);
    const ClosedLoopRun run =
        runClosedLoop(desired.reference, params.tracking, start, robot.plant());
    const std::vector<TimedPose2> late(run.actual.begin() + 1500, run.actual.end());  // after 15 s
    EXPECT_LT(trackingErrors(late, desired.reference).max, 0.02) << speed;
  }
}

// ---------------------------------------------------------------- the CLI
using Result = clb::testing::CommandResult;
Result run(const std::string& args) {
  return clb::testing::runCli(args, clb::testing::Stderr::kSeparate);
}

int lineCount(const std::string& s) {
  return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
}

fs::path scratchDir() {
  const fs::path dir =
      fs::temp_directory_path() / ("clbench_control_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

// parses TUM text; checks 8 numbers a line, increasing times, unit quaternions about z
std::vector<std::array<double, 8>> parseTum(const std::string& text) {
  std::vector<std::array<double, 8>> rows;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::array<double, 8> r{};
    for (double& f : r) EXPECT_TRUE(static_cast<bool>(fields >> f)) << line;
    std::string rest;
    EXPECT_FALSE(static_cast<bool>(fields >> rest)) << line;
    if (!rows.empty()) {
      EXPECT_GT(r[0], rows.back()[0]);
    }
    EXPECT_EQ(r[3], 0.0);
    EXPECT_NEAR(r[4] * r[4] + r[5] * r[5] + r[6] * r[6] + r[7] * r[7], 1.0, 1e-8);
    EXPECT_EQ(r[4], 0.0);
    EXPECT_EQ(r[5], 0.0);
    rows.push_back(r);
  }
  return rows;
}

TEST(TrajectoryCli, ExportWritesTheDesiredTrajectoryAsTum) {
  const fs::path file = scratchDir() / "s1.tum";
  const Result to_file = run("trajectory export s1 --speed 0.5 --out " + file.string());
  ASSERT_EQ(to_file.code, 0) << to_file.err;
  const std::string text = readFile(file);
  const auto rows = parseTum(text);
  ASSERT_GT(rows.size(), 1000u);
  EXPECT_EQ(rows[0][0], 0.0);
  EXPECT_NEAR(rows[1][0] - rows[0][0], 0.01, 1e-9);  // 100 Hz
  EXPECT_NEAR(rows[0][1], 9.0, 1e-9);                // the start pose in the world
  EXPECT_NEAR(rows[0][2], -5.0, 1e-9);
  EXPECT_NEAR(std::abs(rows[0][6]), 1.0, 1e-9);  // yaw 180 deg
  // the end: last waypoint (1, 0) of the start frame = (8, -5) in the world
  EXPECT_NEAR(rows.back()[1], 8.0, 0.03);
  EXPECT_NEAR(rows.back()[2], -5.0, 0.03);
  // standard output gives the same bytes
  const Result to_stdout = run("trajectory export s1 --speed 0.5");
  ASSERT_EQ(to_stdout.code, 0);
  EXPECT_EQ(to_stdout.out, text);
}

TEST(TrajectoryCli, ShowDrawsAPng) {
  const fs::path file = scratchDir() / "m1.png";
  const Result r = run("trajectory show m1 --speed 1.0 --out " + file.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string png = readFile(file);
  ASSERT_GT(png.size(), 1000u);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
}

TEST(TrajectoryCli, AcceptsAUserTrajectoryFile) {
  const fs::path file = scratchDir() / "mine.yaml";
  std::ofstream(file) << "name: mine\nwaypoints:\n  - [0, 0, 0]\n  - [3, 1, 30]\n  - [5, 0, -45]\n";
  const Result r = run("trajectory export " + file.string() + " --speed 1.0");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_GT(parseTum(r.out).size(), 100u);
  const Result stats = run("trajectory stats " + file.string() + " --speeds 0.5,1.0");
  ASSERT_EQ(stats.code, 0) << stats.err;
  EXPECT_EQ(lineCount(stats.out), 4) << stats.out;  // header, rule, two rows
  EXPECT_NE(stats.out.find("| mine | 0.5 |"), std::string::npos) << stats.out;
}

// the check on the ODE robot: all six trajectories at three speeds, true-pose
// feedback, through `clbench trajectory stats --plant ode` (one Markdown row each)
TEST(TrajectoryCli, OdeRobotMeetsTheTrackingTargets) {
  const Result r = run("trajectory stats --plant ode");
  ASSERT_EQ(r.code, 0) << r.err;
  std::cout << "ODE TurtleBot2\n" << r.out;
  std::istringstream in(r.out);
  std::string line;
  int rows = 0;
  while (std::getline(in, line)) {
    if (line.rfind("| ", 0) != 0 || line.find("trajectory") != std::string::npos) continue;
    std::vector<std::string> cells;
    std::istringstream fields(line.substr(1));
    std::string cell;
    while (std::getline(fields, cell, '|')) cells.push_back(cell);
    ASSERT_EQ(cells.size(), 9u) << line;
    const double speed = std::stod(cells[1]);
    const double rmse = std::stod(cells[7]);
    EXPECT_EQ(cells[5], " yes ") << line;
    EXPECT_LE(rmse, rmseTarget(speed)) << line;
    ++rows;
  }
  EXPECT_EQ(rows, 18);
}

TEST(TrajectoryCli, BadArgumentsExitTwoWithOneLine) {
  const std::string png = (scratchDir() / "x.png").string();
  for (const std::string& args : std::vector<std::string>{
           "trajectory", "trajectory show s1", "trajectory show s1 --speed -1 --out " + png,
           "trajectory show s1 --out plot.jpg", "trajectory export",
           "trajectory export s1 --speed fast", "trajectory stats --speeds 0",
           "trajectory stats --plant bicycle"}) {
    const Result r = run(args);
    EXPECT_EQ(r.code, 2) << args << ": " << r.err;
    EXPECT_EQ(lineCount(r.err), 1) << args << ": " << r.err;
  }
  const Result missing = run("trajectory export no_such_trajectory");
  EXPECT_EQ(missing.code, 1);
  EXPECT_EQ(lineCount(missing.err), 1) << missing.err;
  EXPECT_NE(missing.err.find("no_such_trajectory"), std::string::npos);
}

}  // namespace
}  // namespace clb::control
