// `clbench run` as a user runs it: the run directory, the summary, bad input.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <sys/wait.h>

#include <nlohmann/json.hpp>

#include "clbench/core/files.hpp"
#include "common/cli_runner.hpp"

namespace {
namespace fs = std::filesystem;
using clb::testing::runCli;
using Result = clb::testing::CommandResult;

const std::string kShort = " --set estimator.start_duration_s=2 --set 'trajectory.waypoints=[[0,0,0],[4,0,0]]'";

TEST(CliRun, WritesACompleteRunDirectory) {
  const fs::path dir = fs::temp_directory_path() / "clbench_cli_run";
  fs::remove_all(dir);
  const Result r = runCli("run default --set estimator=delayed_truth --set speed=1.5 --set imu=mpu6000 --seed 4" + kShort +
                       " --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("| tracking RMSE / max |"), std::string::npos) << r.out;
  for (const char* f : {"config.yaml", "summary.json", "desired.tum", "actual.tum", "estimate.tum", "latency.csv",
                        "events.log", "trajectory.png", "error.png"}) {
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  }
  const auto s = nlohmann::json::parse(clb::readFile(dir / "summary.json"));
  EXPECT_EQ(s["status"], "ok");
  EXPECT_EQ(s["imu"], "mpu6000");
  EXPECT_EQ(s["seed"], 4);
  EXPECT_DOUBLE_EQ(s["speed_mps"].get<double>(), 1.5);
  EXPECT_EQ(s["estimation"]["alignment"], "posyaw");
  EXPECT_TRUE(s["estimation"]["aligned_rmse_m"].is_number());
  EXPECT_LE(s["estimation"]["aligned_rmse_m"].get<double>(), s["estimation"]["rmse_m"].get<double>() + 1e-9);
  EXPECT_EQ(s["estimation"]["relative"].size(), 4u);
  // the saved config runs again as it is
  const Result again = runCli("run " + (dir / "config.yaml").string() + " --out " + (dir / "again").string());
  EXPECT_EQ(again.code, 0) << again.out;
  fs::remove_all(dir);
}

TEST(CliRun, BadInputWritesNothing) {
  const fs::path dir = fs::temp_directory_path() / "clbench_cli_run_bad";
  fs::remove_all(dir);
  const Result r = runCli("run default --set speed=fast --out " + dir.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.out, "clbench: error: --set speed=fast: field 'speed': expected a number, got 'fast'\n");
  EXPECT_FALSE(fs::exists(dir));
  const Result unknown = runCli("run default --set estimator.id=nope --out " + dir.string());
  EXPECT_EQ(unknown.code, 1);
  EXPECT_NE(unknown.out.find("unknown estimator 'nope'"), std::string::npos) << unknown.out;
  EXPECT_FALSE(fs::exists(dir));
  EXPECT_EQ(runCli("run default").code, 2);  // --out is required
}

TEST(CliRun, LatencyStudyPrintsBothTables) {
  const fs::path dir = fs::temp_directory_path() / "clbench_cli_study";
  fs::remove_all(dir);
  const Result r = runCli("run latency_study --set study.seeds=1 --set 'study.delays_ms=[0, 100]'" + kShort + " --out " +
                       dir.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("Delay compensated"), std::string::npos);
  EXPECT_NE(r.out.find("Not compensated"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "uncompensated" / "delay_100ms_seed1" / "summary.json"));
  fs::remove_all(dir);
}

}  // namespace
