// `clbench run` as a user runs it: the run directory, the summary, bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

#include "clbench/core/files.hpp"
#include "clbench/sim/run_directory.hpp"
#include "common/cli_runner.hpp"
#include "common/scratch_dir.hpp"

namespace {
namespace fs = std::filesystem;
using clb::testing::runCli;
using Result = clb::testing::CommandResult;

const std::string kShort =
    " --set estimator.start_duration_s=2 --set 'trajectory.waypoints=[[0,0,0],[4,0,0]]'";

TEST(CliRun, WritesACompleteRunDirectory) {
  const fs::path dir = fs::temp_directory_path() / "clbench_cli_run";
  fs::remove_all(dir);
  const Result r = runCli(
      "run default --set estimator=delayed_truth --set speed=1.5 --set imu=mpu6000 --seed 4" +
      kShort + " --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("| tracking RMSE / max |"), std::string::npos) << r.out;
  for (const char* f : {"config.yaml", "summary.json", "desired.tum", "actual.tum", "estimate.tum",
                        "latency.csv", "events.log", "trajectory.png", "error.png"}) {
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  }
  const std::string text = clb::readFile(dir / "summary.json");
  const clb::sim::Summary s = clb::sim::readSummary(dir / "summary.json");
  EXPECT_EQ(s.toText(), text);  // read back, written again: the same bytes
  EXPECT_EQ(s.status, "ok");
  EXPECT_EQ(s.imu, "mpu6000");
  EXPECT_EQ(s.seed, 4u);
  EXPECT_DOUBLE_EQ(s.speed_mps.value(), 1.5);
  EXPECT_EQ(s.estimation.alignment, "posyaw");
  ASSERT_TRUE(s.estimation.aligned_rmse_m.has_value());
  EXPECT_LE(*s.estimation.aligned_rmse_m, s.estimation.rmse_m.value() + 1e-9);
  EXPECT_EQ(s.estimation.relative.size(), 4u);
  // the saved config runs again as it is
  const Result again =
      runCli("run " + (dir / "config.yaml").string() + " --out " + (dir / "again").string());
  EXPECT_EQ(again.code, 0) << again.out;
  fs::remove_all(dir);
}

TEST(CliRun, BadInputWritesNothing) {
  const fs::path dir = fs::temp_directory_path() / "clbench_cli_run_bad";
  fs::remove_all(dir);
  const Result r = runCli("run default --set speed=fast --out " + dir.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.out,
            "clbench: error: --set speed=fast: field 'speed': expected a number, got 'fast'\n");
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
  const Result r = runCli("run latency_study --set study.seeds=1 --set 'study.delays_ms=[0, 100]'" +
                          kShort + " --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("Delay compensated"), std::string::npos);
  EXPECT_NE(r.out.find("Not compensated"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "uncompensated" / "delay_100ms_seed1" / "summary.json"));
  fs::remove_all(dir);
}

// ---------------------------------------------------------------------------------------
// --out never destroys: what `clbench run` does to the path it is given.

const std::string kCheap = " --set estimator=synthetic" + kShort;

using CliOut = clb::testing::ScratchDirTest;

TEST_F(CliOut, AFolderOfTheUsersIsRefusedBeforeTheEpisodeAndKept) {
  const fs::path v = root_ / "v";
  fs::create_directories(v / "sub");
  clb::writeFileAtomic(v / "sub" / "notes.txt", "keep\n");
  const Result r = runCli("run default" + kCheap + " --out " + v.string());
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find(v.string() + ": is a non-empty directory that is not a run directory"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(r.out.find("tracking RMSE"), std::string::npos) << "refused only after the episode:\n"
                                                            << r.out;
  EXPECT_EQ(clb::readFile(v / "sub" / "notes.txt"), "keep\n");
  EXPECT_EQ(entries(), std::vector<std::string>{"v"});  // no lock, no staging folder left
  // --force replaces it, as a whole
  const Result forced = runCli("run default" + kCheap + " --force --out " + v.string());
  ASSERT_EQ(forced.code, 0) << forced.out;
  EXPECT_FALSE(fs::exists(v / "sub"));
  EXPECT_TRUE(fs::is_regular_file(v / "summary.json"));
  EXPECT_EQ(entries(), std::vector<std::string>{"v"});
}

TEST_F(CliOut, AnEarlierRunDirectoryIsReplacedWhole) {
  const fs::path run = root_ / "run";
  ASSERT_EQ(runCli("run default" + kCheap + " --seed 3 --out " + run.string()).code, 0);
  const Result again = runCli("run default" + kCheap + " --seed 5 --out " + run.string());
  ASSERT_EQ(again.code, 0) << again.out;
  EXPECT_EQ(clb::sim::readSummary(run / "summary.json").seed, 5u);
  EXPECT_EQ(entries(), std::vector<std::string>{"run"});
}

TEST_F(CliOut, NeverANonDirectoryTheWorkingDirectoryOrItsParents) {
  const fs::path file = root_ / "results.txt";
  clb::writeFileAtomic(file, "mine\n");
  for (const std::string& target : {file.string(), std::string("/dev/null")}) {
    for (const char* force : {"", " --force"}) {
      const Result r = runCli("run default" + kCheap + force + " --out " + target);
      EXPECT_EQ(r.code, 1) << target << force << ": " << r.out;
      EXPECT_NE(r.out.find(target + ": exists and is not a directory"), std::string::npos) << r.out;
    }
  }
  EXPECT_EQ(clb::readFile(file), "mine\n");
  EXPECT_TRUE(fs::exists("/dev/null"));
  // `.` and `..` seen from a working directory that holds a file of the user's
  const fs::path work = root_ / "work";
  clb::writeFileAtomic(work / "keep.txt", "keep\n");
  for (const std::string& target : std::vector<std::string>{".", "./", "..", work.string()}) {
    const std::string cmd = "cd " + work.string() + " && " + std::string(CLBENCH_CLI) +
                            " run default" + kCheap + " --force --out " + target + " 2>&1";
    FILE* pipe = ::popen(cmd.c_str(), "r");
    ASSERT_NE(pipe, nullptr);
    std::string out;
    std::array<char, 4096> buf{};
    while (std::fgets(buf.data(), static_cast<int>(buf.size()), pipe) != nullptr) out += buf.data();
    const int status = ::pclose(pipe);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1) << target << ": " << out;
    EXPECT_NE(out.find("is the working directory or one of its parents"), std::string::npos)
        << target << ": " << out;
  }
  EXPECT_EQ(clb::readFile(work / "keep.txt"), "keep\n");
  EXPECT_EQ(entries(), (std::vector<std::string>{"results.txt", "work"}));
}

TEST_F(CliOut, ATrailingSlashNamesTheFolderItself) {
  const Result r = runCli("run default" + kCheap + " --out " + (root_ / "new").string() + "/");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(fs::is_regular_file(root_ / "new" / "summary.json"));
  EXPECT_EQ(entries(), std::vector<std::string>{"new"});
  // and an earlier run named with a slash is replaced, not nested into
  const Result again =
      runCli("run default" + kCheap + " --seed 9 --out " + (root_ / "new").string() + "//");
  ASSERT_EQ(again.code, 0) << again.out;
  EXPECT_EQ(clb::sim::readSummary(root_ / "new" / "summary.json").seed, 9u);
  EXPECT_TRUE(clb::sim::isRunDirectory(root_ / "new"));
  EXPECT_EQ(entries(), std::vector<std::string>{"new"});
}

TEST_F(CliOut, WhatCannotBeWrittenIsRefusedBeforeTheEpisode) {
  // a name that is too long once the staging suffix is added (NAME_MAX is 255)
  const std::string long_name(250, 'x');
  const Result too_long =
      runCli("run default" + kCheap + " --out " + (root_ / "a" / "b" / long_name).string());
  EXPECT_EQ(too_long.code, 1) << too_long.out;
  EXPECT_EQ(too_long.out.find("tracking RMSE"), std::string::npos) << too_long.out;
  EXPECT_TRUE(entries().empty()) << "the missing parents it created stay behind";
  // a folder nobody may write, not even root
  const Result proc = runCli("run default" + kCheap + " --out /proc/clbench_cannot_write_here");
  EXPECT_EQ(proc.code, 1) << proc.out;
  EXPECT_NE(proc.out.find("/proc/clbench_cannot_write_here"), std::string::npos) << proc.out;
  EXPECT_EQ(proc.out.find("tracking RMSE"), std::string::npos) << proc.out;
  // missing parents are made when the run succeeds
  ASSERT_EQ(runCli("run default" + kCheap + " --out " + (root_ / "p" / "q" / "run").string()).code,
            0);
  EXPECT_TRUE(clb::sim::isRunDirectory(root_ / "p" / "q" / "run"));
}

TEST_F(CliOut, AFullDiskLeavesNothingBehind) {
  // a 64 KiB file system of its own, in a mount namespace of its own (needs root)
  const fs::path disk = root_ / "disk";
  fs::create_directories(disk);
  if (std::system(
          ("unshare -m sh -c 'mount -t tmpfs -o size=64k tmpfs " + disk.string() + "' 2>/dev/null")
              .c_str()) != 0) {
    GTEST_SKIP() << "cannot mount a small tmpfs here (unshare -m and mount need root)";
  }
  const std::string script = "mount -t tmpfs -o size=64k tmpfs " + disk.string() + " && " +
                             std::string(CLBENCH_CLI) + " run default" + kCheap + " --out " +
                             (disk / "run").string() + "; echo exit=\\$?; ls -A " + disk.string();
  FILE* pipe = ::popen(("unshare -m sh -c \"" + script + "\" 2>&1").c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string out;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), static_cast<int>(buf.size()), pipe) != nullptr) out += buf.data();
  ::pclose(pipe);
  EXPECT_NE(out.find("No space left on device"), std::string::npos) << out;
  // the listing of the disk after the failed run is empty: the exit line is the last one
  ASSERT_NE(out.find("exit=1\n"), std::string::npos) << out;
  EXPECT_EQ(out.substr(out.find("exit=1\n")), "exit=1\n") << "left on the disk:\n" << out;
}

TEST_F(CliOut, ASecondWriterFailsAtOnce) {
  const fs::path run = root_ / "run";
  {
    clb::OutputDirectory held = clb::sim::openRunDirectory(run);  // a first writer, mid-episode
    const Result r = runCli("run default" + kCheap + " --out " + run.string());
    EXPECT_EQ(r.code, 1) << r.out;
    EXPECT_NE(r.out.find(run.string() + ": is being written by another clbench process (pid " +
                         std::to_string(::getpid()) + ")"),
              std::string::npos)
        << r.out;
    clb::writeFileAtomic(held.staging() / "config.yaml", "first writer\n");
    held.commit();
  }
  EXPECT_EQ(clb::readFile(run / "config.yaml"), "first writer\n");
  EXPECT_EQ(entries(), std::vector<std::string>{"run"});
}

TEST_F(CliOut, OtherCommandsRefuseTheSameWay) {
  const fs::path v = root_ / "v";
  clb::writeFileAtomic(v / "notes.txt", "keep\n");
  const Result study = runCli("run latency_study --set study.seeds=1 --set 'study.delays_ms=[0]'" +
                              kShort + " --out " + v.string());
  EXPECT_EQ(study.code, 1) << study.out;
  EXPECT_NE(study.out.find("not a study folder"), std::string::npos) << study.out;
  const Result exported =
      runCli("dataset export default" + kCheap + " --duration 0.5 --out " + v.string());
  EXPECT_EQ(exported.code, 1) << exported.out;
  EXPECT_NE(exported.out.find("not a sequence folder"), std::string::npos) << exported.out;
  EXPECT_EQ(clb::readFile(v / "notes.txt"), "keep\n");
  // config show --out names a file: a trailing slash creates nothing
  const Result show = runCli("config show default --out " + (root_ / "new").string() + "/");
  EXPECT_EQ(show.code, 1) << show.out;
  EXPECT_EQ(entries(), std::vector<std::string>{"v"});
}

TEST(CliRun, ANegativeSeedIsAUsageError) {
  const Result r = runCli("run default --seed -1 --out " +
                          (fs::temp_directory_path() / "clbench_neg_seed").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--seed"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("18446744073709551615"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(fs::temp_directory_path() / "clbench_neg_seed"));
}

}  // namespace
