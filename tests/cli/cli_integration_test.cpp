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

int lineCount(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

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
            std::string::npos) << r.out;
  const Result ok = runCli("config check " + std::string(CLBENCH_SOURCE_DIR) + "/configs/imus/adis16448.yaml");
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
  EXPECT_EQ(bad.out, "clbench: error: --set imu.update_rate=fast: field 'imu.update_rate': "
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

}  // namespace
