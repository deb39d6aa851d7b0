#include "clbench/core/log.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "clbench/core/error.hpp"
#include "clbench/core/files.hpp"

namespace clb {
namespace {

struct CapturedLog {
  std::vector<std::pair<log::Level, std::string>> lines;
  log::Sink previous;
  log::Level previous_level = log::level();
  CapturedLog() {
    previous = log::setSink([this](log::Level l, std::string_view t) { lines.emplace_back(l, t); });
  }
  ~CapturedLog() {
    log::setSink(previous);
    log::setLevel(previous_level);
  }
};

TEST(Log, LevelsFilterMessages) {
  CapturedLog capture;
  log::setLevel(log::Level::kWarning);
  log::info("hidden ", 1);
  log::warning("shown ", 2, " units");
  log::error("also shown");
  ASSERT_EQ(capture.lines.size(), 2u);
  EXPECT_EQ(capture.lines[0].second, "shown 2 units");
  EXPECT_EQ(capture.lines[1].first, log::Level::kError);
}

TEST(Log, ParseLevel) {
  EXPECT_EQ(log::parseLevel("debug"), log::Level::kDebug);
  EXPECT_EQ(log::levelName(log::Level::kWarning), "warning");
  EXPECT_THROW(log::parseLevel("loud"), InvalidArgument);
}

TEST(Progress, LineShowsSimTimeAndStaysQuietWhenDisabled) {
  log::Progress progress("episode", 60.0, /*enabled=*/false);
  progress.update(10.0);  // disabled: draws nothing
  const std::string line = progress.line(12.5);
  EXPECT_NE(line.find("episode"), std::string::npos);
  EXPECT_NE(line.find("12.5/60.0 s"), std::string::npos);
}

TEST(Errors, ConfigErrorNamesFileLineAndField) {
  const ConfigError e("configs/imus/x.yaml", 4, "imu.update_rate", "expected a number");
  EXPECT_STREQ(e.what(), "configs/imus/x.yaml:4: field 'imu.update_rate': expected a number");
  EXPECT_EQ(e.line(), 4);
  EXPECT_EQ(e.field(), "imu.update_rate");
}

TEST(ErrorsDeathTest, CheckAbortsWithFileAndLine) {
  EXPECT_DEATH(CLB_CHECK(1 + 1 == 3, "math is ", "broken"),
               "internal check failed: 1 \\+ 1 == 3 at .*log_test.cpp:[0-9]+: math is broken");
}

TEST(Files, AtomicWriteReplacesWholeFile) {
  const auto dir = std::filesystem::temp_directory_path() / "clbench_files_test";
  std::filesystem::remove_all(dir);
  const auto file = dir / "sub" / "out.txt";
  writeFileAtomic(file, "first");
  writeFileAtomic(file, "second version");
  EXPECT_EQ(readFile(file), "second version");
  int entries = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir / "sub")) ++entries;
  EXPECT_EQ(entries, 1);  // no temporary left behind
  EXPECT_THROW(readFile(dir / "missing.txt"), FileError);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace clb
