#include "clbench/sensors/imu_params.hpp"

#include <gtest/gtest.h>

#include <string>

#include "clbench/config/config.hpp"

namespace clb::sensors {
namespace {

std::string configPath(const std::string& name) {
  return std::string(CLBENCH_SOURCE_DIR) + "/configs/imus/" + name + ".yaml";
}

TEST(ImuParams, PresetsCarryTheReferenceFigures) {
  ImuParams adis;
  config::loadFile(configPath("adis16448"), adis);
  EXPECT_EQ(adis.update_rate, 200.0);
  EXPECT_EQ(adis.gyroscope_noise_density, 4e-4);
  EXPECT_EQ(adis.gyroscope_random_walk, 3e-6);
  EXPECT_EQ(adis.accelerometer_noise_density, 2.2563e-3);
  EXPECT_EQ(adis.accelerometer_random_walk, 8e-5);
  ImuParams mpu;
  config::loadFile(configPath("mpu6000"), mpu);
  EXPECT_EQ(mpu.update_rate, 100.0);
  EXPECT_EQ(mpu.gyroscope_noise_density, 2.76e-3);
  EXPECT_EQ(mpu.gyroscope_random_walk, 3e-4);
  EXPECT_EQ(mpu.accelerometer_noise_density, 3.924e-2);
  EXPECT_EQ(mpu.accelerometer_random_walk, 8e-3);
}

TEST(ImuParams, OptionalTermsAreOffByDefault) {
  ImuParams p;
  config::loadFile(configPath("adis16448"), p);
  EXPECT_EQ(p.gyroscope_turn_on_bias_sigma, 0.0);
  EXPECT_EQ(p.accelerometer_turn_on_bias_sigma, 0.0);
  EXPECT_EQ(p.gyroscope_bias_correlation_time, 0.0);
  EXPECT_EQ(p.accelerometer_bias_correlation_time, 0.0);
  EXPECT_EQ(p.gyroscope_saturation, 0.0);
  EXPECT_EQ(p.accelerometer_saturation, 0.0);
  EXPECT_EQ(p.gyroscope_resolution, 0.0);
  EXPECT_EQ(p.accelerometer_resolution, 0.0);
}

TEST(ImuParams, LoadsAVerbatimKalibrImuYaml) {
  // as written by Kalibr's allan-variance tooling / the Kalibr wiki, comments included
  const std::string kalibr =
      "#Accelerometers\n"
      "accelerometer_noise_density: 1.86e-03   #Noise density (continuous-time)\n"
      "accelerometer_random_walk:   4.33e-04   #Bias random walk\n"
      "\n"
      "#Gyroscopes\n"
      "gyroscope_noise_density:     1.87e-04   #Noise density (continuous-time)\n"
      "gyroscope_random_walk:       2.66e-05   #Bias random walk\n"
      "\n"
      "rostopic:                    /imu0      #the IMU ROS topic\n"
      "update_rate:                 200.0      #Hz (for discretization of the values above)\n";
  ImuParams p;
  config::loadText(kalibr, "imu.yaml", p);
  EXPECT_EQ(p.accelerometer_noise_density, 1.86e-3);
  EXPECT_EQ(p.accelerometer_random_walk, 4.33e-4);
  EXPECT_EQ(p.gyroscope_noise_density, 1.87e-4);
  EXPECT_EQ(p.gyroscope_random_walk, 2.66e-5);
  EXPECT_EQ(p.rostopic, "/imu0");
  EXPECT_EQ(p.update_rate, 200.0);
}

TEST(ImuParams, RotorsPresetSwitchesOnTheOptionalTerms) {
  ImuParams p;
  config::loadFile(configPath("adis16448_rotors"), p);
  EXPECT_EQ(p.gyroscope_bias_correlation_time, 1000.0);
  EXPECT_EQ(p.accelerometer_bias_correlation_time, 300.0);
  EXPECT_EQ(p.gyroscope_turn_on_bias_sigma, 8.73e-3);
  EXPECT_EQ(p.accelerometer_turn_on_bias_sigma, 0.196);
}

TEST(ImuParams, RejectsNegativeDensitiesAndUnknownKeys) {
  ImuParams p;
  EXPECT_THROW(config::loadText("gyroscope_noise_density: -1\n", "imu.yaml", p), ConfigError);
  EXPECT_THROW(config::loadText("gyroscope_bias_correlation_time: -5\n", "imu.yaml", p),
               ConfigError);
  EXPECT_THROW(config::loadText("gyro_noise: 1\n", "imu.yaml", p), ConfigError);
  EXPECT_THROW(config::loadText("update_rate: 200.0001\n", "imu.yaml", p), ConfigError);
}

}  // namespace
}  // namespace clb::sensors
