// `clbench bench dynamics` prints one JSON line with the figures the docs quote.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

namespace {

std::string runCommand(const std::string& command, int& status) {
  std::string out;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return out;
  std::array<char, 4096> buffer{};
  while (fgets(buffer.data(), static_cast<int>(buffer.size()), pipe) != nullptr)
    out += buffer.data();
  status = pclose(pipe);
  return out;
}

TEST(BenchDynamics, PrintsOneJsonLineWithTheRealTimeFactor) {
  int status = -1;
  const std::string out =
      runCommand(std::string(CLBENCH_CLI) + " bench dynamics --duration 2", status);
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
  runCommand(std::string(CLBENCH_CLI) + " bench dynamics --duration 0 2>/dev/null", status);
  EXPECT_EQ(WEXITSTATUS(status), 2);
}

}  // namespace
