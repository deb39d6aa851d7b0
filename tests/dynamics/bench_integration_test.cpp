// `clbench bench dynamics` prints one JSON line with the figures the docs quote.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "common/cli_runner.hpp"

namespace {

std::string runCommand(const std::string& args, int& status) {
  const clb::testing::CommandResult r = clb::testing::runCli(args, clb::testing::Stderr::kSeparate);
  status = r.code;
  return r.out;
}

TEST(BenchDynamics, PrintsOneJsonLineWithTheRealTimeFactor) {
  int status = -1;
  const std::string out = runCommand("bench dynamics --duration 2", status);
  ASSERT_EQ(status, 0) << out;
  ASSERT_EQ(out.find('\n'), out.size() - 1) << "one line expected: " << out;
  const nlohmann::json j = nlohmann::json::parse(out);
  EXPECT_EQ(j.at("bench"), "dynamics");
  EXPECT_DOUBLE_EQ(j.at("sim_s").get<double>(), 2.0);
  EXPECT_EQ(j.at("steps").get<long>(), 2000);
  EXPECT_GT(j.at("wall_s").get<double>(), 0.0);
  EXPECT_NEAR(j.at("real_time_factor").get<double>(), 2.0 / j.at("wall_s").get<double>(), 1e-9);
  EXPECT_EQ(j.at("ode_messages").get<long>(), 0);
}

TEST(BenchDynamics, RejectsANonPositiveDuration) {
  int status = -1;
  runCommand("bench dynamics --duration 0", status);
  EXPECT_EQ(status, 2);
}

}  // namespace
