#include "clbench/sim/experiment.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace clb::sim {
namespace {
namespace fs = std::filesystem;

const fs::path kConfigs = fs::path(CLBENCH_SOURCE_DIR) / "configs";

TEST(Experiment, EveryShippedConfigFileIsValid) {
  int checked = 0;
  for (const auto& entry : fs::recursive_directory_iterator(kConfigs)) {
    if (entry.path().extension() != ".yaml") continue;
    // sweep files have their own schema, checked by the sweep module's tests
    if (entry.path().parent_path().filename() == "sweeps") continue;
    EXPECT_NO_THROW(checkConfigFile(entry.path(), {}, kConfigs)) << entry.path();
    try {
      checkConfigFile(entry.path(), {}, kConfigs);
    } catch (const ConfigError& e) {
      ADD_FAILURE() << e.what();
    }
    ++checked;
  }
  EXPECT_GE(checked, 9);
}

TEST(Experiment, DefaultComposesItsParts) {
  const Experiment e = loadExperiment("default", {}, kConfigs);
  EXPECT_EQ(e.imu.name, "adis16448");
  EXPECT_DOUBLE_EQ(e.imu.update_rate, 200.0);
  EXPECT_EQ(e.trajectory.name, "s1");
  EXPECT_EQ(e.trajectory.waypoints.size(), 8u);
  EXPECT_EQ(e.mode, LoopMode::kClosed);
}

TEST(Experiment, OverridesSwapPartsAndFields) {
  const Experiment e = loadExperiment("default", {"imu=mpu6000", "trajectory=l2", "speed=1.5"}, kConfigs);
  EXPECT_EQ(e.imu.name, "mpu6000");
  EXPECT_DOUBLE_EQ(e.imu.update_rate, 100.0);
  EXPECT_EQ(e.trajectory.name, "l2");
  EXPECT_DOUBLE_EQ(e.speed, 1.5);
  EXPECT_THROW(loadExperiment("default", {"speed=fast"}, kConfigs), ConfigError);
  EXPECT_THROW(loadExperiment("no_such_experiment", {}, kConfigs), ConfigError);
}

TEST(Experiment, ResolvedConfigReloadsIdentically) {
  const Experiment e = loadExperiment("default", {"seed=99"}, kConfigs);
  const std::string yaml = config::toYaml(e);
  Experiment back;
  config::loadText(yaml, "resolved.yaml", back, {.config_root = kConfigs, .overrides = {}});
  EXPECT_EQ(config::toYaml(back), yaml);
  EXPECT_EQ(back.seed, 99u);
}

TEST(Experiment, KindsIncludeEveryPart) {
  const auto kinds = configKinds();
  EXPECT_EQ(kinds.front(), "experiments");
  EXPECT_NE(std::find(kinds.begin(), kinds.end(), "imus"), kinds.end());
  EXPECT_NE(std::find(kinds.begin(), kinds.end(), "trajectories"), kinds.end());
}

TEST(Experiment, KalibrImuYamlDropsIn) {
  const fs::path dir = fs::temp_directory_path() / "clbench_kalibr";
  fs::create_directories(dir);
  const fs::path file = dir / "imu.yaml";
  {
    std::ofstream out(file);
    out << "#Accelerometers\naccelerometer_noise_density: 1.86e-03\naccelerometer_random_walk: 4.33e-04\n"
           "#Gyroscopes\ngyroscope_noise_density: 1.87e-04\ngyroscope_random_walk: 2.66e-05\n"
           "rostopic: /imu0\nupdate_rate: 200.0\n";
  }
  EXPECT_NO_THROW(checkConfigFile(file, "imus", kConfigs));
  const Experiment e = loadExperiment("default", {"imu=" + file.string()}, kConfigs);
  EXPECT_DOUBLE_EQ(e.imu.gyroscope_random_walk, 2.66e-05);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace clb::sim
