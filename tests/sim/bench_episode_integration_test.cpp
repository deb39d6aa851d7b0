// `clbench bench episode` prints one JSON line: the real-time factor and where the CPU time
// went, by stage of the event loop.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "common/cli_runner.hpp"

namespace {

nlohmann::json benchEpisode(const std::string& extra) {
  const clb::testing::CommandResult r = clb::testing::runCli(
      "bench episode --estimator delayed_truth --set estimator.start_duration_s=1 "
      "--set 'trajectory.waypoints=[[0,0,0],[2,0,0]]' " +
          extra,
      clb::testing::Stderr::kSeparate);
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out.find('\n'), r.out.size() - 1) << "one line expected: " << r.out;
  return nlohmann::json::parse(r.out);
}

TEST(BenchEpisode, AccountsForEveryStageOfTheCpuTime) {
  const nlohmann::json rendered = benchEpisode("--images");
  const nlohmann::json bare = benchEpisode("");
  for (const nlohmann::json* j : {&rendered, &bare}) {
    EXPECT_EQ(j->at("bench"), "episode");
    EXPECT_EQ(j->at("estimator"), "delayed_truth");
    EXPECT_EQ(j->at("status"), "ok");
    double sum = 0.0;
    for (const char* stage : {"dynamics", "imu", "frames", "estimator_frame", "estimator_fast",
                              "ticks", "loop_other", "setup_and_scoring"}) {
      const double x = j->at("cpu_s_per_sim_s").at(stage).get<double>();
      EXPECT_GE(x, 0.0) << stage;
      sum += x;
    }
    // the stages add up to the command's CPU time
    EXPECT_NEAR(sum * j->at("sim_s").get<double>(), j->at("cpu_s").get<double>(), 1e-6);
  }
  EXPECT_TRUE(rendered.at("rendered").get<bool>());
  EXPECT_FALSE(bare.at("rendered").get<bool>());
  // rendering two 752 x 480 images 30 times a second lands in "frames", nowhere else
  EXPECT_GT(rendered.at("cpu_s_per_sim_s").at("frames").get<double>(),
            10 * bare.at("cpu_s_per_sim_s").at("frames").get<double>() + 0.01);
}

TEST(BenchEpisode, RenderThreadsAreAnOptionOfBenchAndRun) {
  const nlohmann::json j = benchEpisode("--images --render-threads 2");
  EXPECT_EQ(j.at("status"), "ok");
  EXPECT_TRUE(j.at("rendered").get<bool>());
  for (const char* command : {"bench episode --render-threads 0", "run --render-threads 0 --out x"})
    EXPECT_EQ(clb::testing::runCli(command, clb::testing::Stderr::kSeparate).code, 2) << command;
}

}  // namespace
