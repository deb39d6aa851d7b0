#include "clbench/io/tum.hpp"

#include <gtest/gtest.h>

#include "clbench/core/error.hpp"
#include "clbench/core/log.hpp"

namespace clb::io {
namespace {

TEST(Tum, StampsAreExactBothWays) {
  EXPECT_EQ(formatSecondsExact(12'000'000'500), "12.000000500");
  EXPECT_EQ(formatSecondsExact(-1'500'000'000), "-1.500000000");
  TimeNs t = 0;
  ASSERT_TRUE(parseSecondsExact("1403715273.262142976", t));
  EXPECT_EQ(t, 1403715273262142976);  // beyond double precision
  ASSERT_TRUE(parseSecondsExact("0.5", t));
  EXPECT_EQ(t, 500'000'000);
  ASSERT_TRUE(parseSecondsExact("2.0000000005", t));
  EXPECT_EQ(t, 2'000'000'001);
  ASSERT_TRUE(parseSecondsExact("1e-3", t));
  EXPECT_EQ(t, 1'000'000);
  EXPECT_FALSE(parseSecondsExact("abc", t));
}

TEST(Tum, RoundTrip) {
  Trajectory traj;
  for (int i = 0; i < 5; ++i) {
    traj.push_back({i * 33'333'333LL, makeSE3(rotationFromYaw(0.3 * i), Vec3(i, -i * 0.5, 0.1))});
  }
  const Trajectory back = parseTum("# t x y z qx qy qz qw\n" + toTum(traj), "mem");
  ASSERT_EQ(back.size(), traj.size());
  for (std::size_t i = 0; i < traj.size(); ++i) {
    EXPECT_EQ(back[i].t_ns, traj[i].t_ns);
    EXPECT_TRUE(back[i].T_w_b.isApprox(traj[i].T_w_b, 1e-8));
  }
}

TEST(Tum, MalformedLinesAreNamed) {
  try {
    parseTum("0 0 0 0 0 0 0 1\n1 2 3\n", "est.tum");
    FAIL();
  } catch (const FileError& e) {
    EXPECT_STREQ(e.what(), "est.tum: line 2: expected 8 numbers 't x y z qx qy qz qw'");
  }
  EXPECT_THROW(parseTum("0 0 0 0 0 0 0 2\n", "q"), FileError);
  EXPECT_THROW(parseTum("1 0 0 0 0 0 0 1\n0 0 0 0 0 0 0 1\n", "order"), FileError);
}

// An estimate shaped like a SLAM system's TUM output (6-decimal stamps, 7-decimal values;
// made-up numbers) with two groups of repeated stamps: all poses kept, one warning.
TEST(Tum, RepeatedStampsAreKeptWithOneWarningPerFile) {
  const std::string text =
      "1500000000.000000 0.0000000 0.0000000 0.0000000 0.0000000 0.0000000 0.0000000 1.0000000\n"
      "1500000000.050000 0.0100000 0.0000000 0.0000000 0.0000000 0.0000000 0.0000000 1.0000000\n"
      "1500000000.050000 0.0110000 0.0000000 0.0000000 0.0000000 0.0000000 0.0000000 1.0000000\n"
      "1500000000.100000 0.0200000 0.0000000 0.0000000 0.0000000 0.0000000 0.0000000 1.0000000\n"
      "1500000000.100000 0.0210000 0.0000000 0.0000000 0.0000000 0.0000000 0.0000000 1.0000000\n";
  std::vector<std::string> warnings;
  const log::Sink previous = log::setSink([&](log::Level level, std::string_view line) {
    if (level == log::Level::kWarning) warnings.emplace_back(line);
  });
  const Trajectory t = parseTum(text, "CameraTrajectory.txt");
  log::setSink(previous);
  ASSERT_EQ(t.size(), 5u);
  EXPECT_EQ(t[2].t_ns, 1'500'000'000'050'000'000);
  EXPECT_NEAR(t[2].T_w_b.translation().x(), 0.011, 1e-12);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0],
            "CameraTrajectory.txt: 2 poses repeat the time stamp of the pose before (first at "
            "line 3, t = 1500000000.050000000 s); kept, as evo keeps them");
}

}  // namespace
}  // namespace clb::io
