// Runs the built `clbench` program as a user would and checks exit codes and output.
#include <gtest/gtest.h>

#include "common/cli_runner.hpp"

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <sys/wait.h>

namespace {
namespace fs = std::filesystem;
using clb::testing::runCli;
using Result = clb::testing::CommandResult;

int lineCount(const std::string& s) {
  return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
}

TEST(Cli, VersionAndHelp) {
  const Result v = runCli("--version");
  EXPECT_EQ(v.code, 0);
  EXPECT_EQ(v.out.rfind("clbench 0.", 0), 0u) << v.out;
  EXPECT_NE(v.out.find("(git "), std::string::npos);
  const Result h = runCli("--help");
  EXPECT_EQ(h.code, 0);
  EXPECT_NE(h.out.find("config"), std::string::npos);
  EXPECT_EQ(runCli("config check --help").code, 0);
}

TEST(Cli, UsageErrorsExitTwoWithOneLine) {
  for (const char* args : {"", "no-such-command", "config show --bogus", "config check"}) {
    const Result r = runCli(args);
    EXPECT_EQ(r.code, 2) << args << ": " << r.out;
    EXPECT_EQ(lineCount(r.out), 1) << args << ": " << r.out;
  }
}

TEST(Cli, ConfigCheckReportsUnknownKeyWithFileAndLine) {
  const fs::path dir = fs::temp_directory_path() / "clbench_cli_test" / "imus";
  fs::create_directories(dir);
  const fs::path file = dir / "typo.yaml";
  std::ofstream(file) << "update_rate: 200\ngyroscope_noise_densty: 1e-4\n";
  const Result r = runCli("config check " + file.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(lineCount(r.out), 1) << r.out;
  EXPECT_NE(r.out.find(file.string() + ":2: field 'gyroscope_noise_densty': unknown key"),
            std::string::npos)
      << r.out;
  const Result ok =
      runCli("config check " + std::string(CLBENCH_SOURCE_DIR) + "/configs/imus/adis16448.yaml");
  EXPECT_EQ(ok.code, 0) << ok.out;
  fs::remove_all(dir.parent_path());
}

TEST(Cli, ConfigShowResolvesAndOverrides) {
  const Result r = runCli("config show default --set imu=mpu6000 --set seed=5");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("name: mpu6000"), std::string::npos);
  EXPECT_NE(r.out.find("seed: 5"), std::string::npos);
  const Result bad = runCli("config show default --set imu.update_rate=fast");
  EXPECT_EQ(bad.code, 1);
  EXPECT_EQ(bad.out,
            "clbench: error: --set imu.update_rate=fast: field 'imu.update_rate': "
            "expected a number, got 'fast'\n");
}

TEST(Cli, ConfigShowSavesAFileThatLoadsBack) {
  const fs::path dir = fs::temp_directory_path() / "clbench_cli_save";
  fs::remove_all(dir);
  const fs::path out = dir / "experiments" / "resolved.yaml";
  ASSERT_EQ(runCli("config show default --out " + out.string()).code, 0);
  const Result again = runCli("config show " + out.string());
  EXPECT_EQ(again.code, 0) << again.out;
  const Result check = runCli("config check " + out.string());
  EXPECT_EQ(check.code, 0) << check.out;
  // a failed show writes nothing
  const fs::path none = dir / "none.yaml";
  EXPECT_EQ(runCli("config show default --set speed=-1 --out " + none.string()).code, 1);
  EXPECT_FALSE(fs::exists(none));
  fs::remove_all(dir);
}

TEST(Cli, SchemaDocumentsFields) {
  const Result r = runCli("config schema");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("`imu.gyroscope_noise_density`"), std::string::npos);
  const Result k = runCli("config schema --kinds");
  EXPECT_NE(k.out.find("trajectories"), std::string::npos);
}

// ---- issue 28: values that must be finite, inputs that must be whole, attribution

/// A scratch folder `<tmp>/clbench_cli_issue28/<kind>` for config files of one kind.
fs::path scratchKind(const std::string& kind) {
  const fs::path dir = fs::temp_directory_path() / "clbench_cli_issue28" / kind;
  fs::create_directories(dir);
  return dir;
}

TEST(Cli, HugeOrInfinitePhysicsValuesFailAtLoadNotInsideOde) {
  const fs::path out = fs::temp_directory_path() / "clbench_cli_issue28_run";
  fs::remove_all(out);
  // each of these aborted the process (exit 134) inside ODE or Embree, or ran on nonsense
  for (const char* set :
       {"robot.gravity=1e300", "robot.chassis_mass=1e300", "robot.wheel_radius=1e300",
        "robot.back_caster_x=-1e300", "controller.reference.c_lambda=1e5", "camera.baseline=1e300",
        "robot.gravity=inf", "robot.chassis_mass=.inf", "robot.contact_kp=inf",
        "trajectory.waypoints=[[0,0,0],[1e300,0,0]]", "trajectory.waypoints=[[0,0,0],[inf,0,0]]",
        "latency.transport_ms=inf", "latency.transport_ms=1e300"}) {
    const Result r = runCli("run default --set estimator=synthetic --set '" + std::string(set) +
                            "' --out " + out.string());
    EXPECT_EQ(r.code, 1) << set << ": " << r.out;
    EXPECT_EQ(lineCount(r.out), 1) << set << ": " << r.out;
    const std::string field = std::string(set).substr(0, std::string(set).find('='));
    EXPECT_NE(r.out.find("field '" + field + "'"), std::string::npos) << set << ": " << r.out;
    EXPECT_FALSE(fs::exists(out)) << set;
  }
}

TEST(Cli, RenderRefusesAPoseOutsideTheWorld) {
  const fs::path out = fs::temp_directory_path() / "clbench_cli_issue28_render";
  fs::remove_all(out);
  for (const char* pose : {"-1e308,0,0", "0,1e300,0", "40,0,0"}) {
    const Result r = runCli("render --pose=" + std::string(pose) + " --out " + out.string());
    EXPECT_EQ(r.code, 2) << pose << ": " << r.out;
    EXPECT_EQ(lineCount(r.out), 1) << pose << ": " << r.out;
    EXPECT_NE(r.out.find("--pose " + std::string(pose) + ": the position is"), std::string::npos)
        << r.out;
    EXPECT_NE(r.out.find("failure.world_radius_m = 30 m"), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(out)) << pose;
  }
}

TEST(Cli, SetErrorsBlameTheCommandLine) {
  const Result r = runCli("config show default --set 'trajectory.waypoints=[[0,0,0]]'");
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.out,
            "clbench: error: --set trajectory.waypoints=[[0,0,0]]: field 'trajectory.waypoints': "
            "needs at least 2 waypoints\n");
  const Result nested = runCli("config show default --set controller.path.samples_per_metre=abc");
  EXPECT_EQ(nested.code, 1);
  EXPECT_EQ(nested.out.rfind("clbench: error: --set controller.path.samples_per_metre=abc: ", 0),
            0u)
      << nested.out;
}

TEST(Cli, ConfigCheckCatchesWhatItCanWithoutRunning) {
  const fs::path estimators = scratchKind("estimators");
  std::ofstream(estimators / "typo.yaml") << "# misspelt id\nid: sliding_windw\n";
  const Result id = runCli("config check " + (estimators / "typo.yaml").string());
  EXPECT_EQ(id.code, 1) << id.out;
  EXPECT_EQ(lineCount(id.out), 1) << id.out;
  EXPECT_NE(id.out.find((estimators / "typo.yaml").string() +
                        ":2: field 'id': unknown estimator 'sliding_windw'; known: "),
            std::string::npos)
      << id.out;

  const fs::path trajectories = scratchKind("trajectories");
  std::ofstream(trajectories / "stutter.yaml") << "name: stutter\nwaypoints:\n  - [0, 0, 0]\n  - "
                                                  "[4, 0, 0]\n  - [4, 0, 90]\n  - [4, 3, 90]\n";
  const Result same = runCli("config check " + (trajectories / "stutter.yaml").string());
  EXPECT_EQ(same.code, 1) << same.out;
  EXPECT_NE(
      same.out.find("stutter.yaml:3: field 'waypoints': rows 1 and 2 are at the same position"),
      std::string::npos)
      << same.out;

  const fs::path imus = scratchKind("imus");
  std::ofstream(imus / "twice.yaml")
      << "update_rate: 200\ngyroscope_noise_density: 1e-4\nupdate_rate: 100\n";
  const Result dup = runCli("config check " + (imus / "twice.yaml").string());
  EXPECT_EQ(dup.code, 1) << dup.out;
  EXPECT_NE(
      dup.out.find("twice.yaml:3: field 'update_rate': duplicate key (first given on line 1)"),
      std::string::npos)
      << dup.out;

  std::ofstream(imus / "two_docs.yaml") << "update_rate: 200\n---\nupdate_rate: 100\n";
  const Result docs = runCli("config check " + (imus / "two_docs.yaml").string());
  EXPECT_EQ(docs.code, 1) << docs.out;
  EXPECT_NE(docs.out.find("two_docs.yaml:2: a second YAML document"), std::string::npos)
      << docs.out;

  std::ofstream(imus / "inf.yaml") << "update_rate: 200\naccelerometer_noise_density: .inf\n";
  const Result inf = runCli("config check " + (imus / "inf.yaml").string());
  EXPECT_EQ(inf.code, 1) << inf.out;
  EXPECT_NE(
      inf.out.find(
          "inf.yaml:2: field 'accelerometer_noise_density': value .inf must be a finite number"),
      std::string::npos)
      << inf.out;
  fs::remove_all(imus.parent_path());
}

}  // namespace
