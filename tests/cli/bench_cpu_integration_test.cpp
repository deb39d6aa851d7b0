// `clbench bench cpu`: the fixed workload that calibrates latency.cpu_scale between computers.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "common/cli_runner.hpp"

namespace {

TEST(BenchCpu, PrintsEachKernelsTimeAndTheWorkloadsTotal) {
  const clb::testing::CommandResult r =
      clb::testing::runCli("bench cpu --frames 4", clb::testing::Stderr::kSeparate);
  ASSERT_EQ(r.code, 0) << r.out;
  ASSERT_EQ(r.out.find('\n'), r.out.size() - 1) << "one line expected: " << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("bench"), "cpu");
  EXPECT_EQ(j.at("frames").get<int>(), 4);
  const double orb = j.at("orb_front_end_ms_per_frame").get<double>(),
               klt = j.at("klt_front_end_ms_per_frame").get<double>();
  EXPECT_GT(orb, 0.0);
  EXPECT_GT(klt, 0.0);
  EXPECT_NEAR(j.at("workload_ms").get<double>(), 4 * (orb + klt), 1e-6);
  // the kernels ran on real images: the shared base finds hundreds of corners
  EXPECT_GT(j.at("orb_keypoints_mean").get<double>(), 100.0);
  EXPECT_GT(j.at("klt_features_mean").get<double>(), 50.0);
  EXPECT_EQ(clb::testing::runCli("bench cpu --frames 1", clb::testing::Stderr::kSeparate).code, 2);
}

}  // namespace
