#include "clbench/control/controller_params.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "clbench/config/config.hpp"
#include "clbench/control/desired_trajectory.hpp"
#include "clbench/core/error.hpp"

namespace clb::control {
namespace {

const std::filesystem::path kConfigs = std::filesystem::path(CLBENCH_SOURCE_DIR) / "configs";

TEST(ControllerParams, ShippedFileHoldsTheReferenceFigures) {
  const ControllerParams p = loadControllerParams("near_identity", kConfigs);
  EXPECT_EQ(config::toYaml(p), config::toYaml(ControllerParams{}));  // the file states the defaults
  EXPECT_EQ(p.reference.c_p, 1.0);
  EXPECT_EQ(p.reference.c_d, 5.0);
  EXPECT_EQ(p.reference.c_lambda, 1.0);
  EXPECT_EQ(p.reference.epsilon, 0.01);
  EXPECT_EQ(p.reference.lambda0, 0.1);
  EXPECT_EQ(p.reference.a_max, 0.55);
  EXPECT_EQ(p.reference.w_dot_max, 1.78);
  EXPECT_EQ(p.reference.w_max, 0.5);
  EXPECT_EQ(p.reference.v_max, 1.5);
  EXPECT_EQ(p.tracking.k_x, 1.0);
  EXPECT_EQ(p.tracking.k_y, 1.0);
  EXPECT_EQ(p.tracking.k_theta, 1.0);
}

TEST(ControllerParams, RejectsLambdaNotAboveEpsilon) {
  ControllerParams p;
  EXPECT_THROW(config::loadText("reference: {lambda0: 0.01, epsilon: 0.02}\n", "test.yaml", p),
               ConfigError);
  EXPECT_THROW(config::loadText("tracking: {k_x: -1}\n", "test.yaml", p), ConfigError);
  EXPECT_THROW(config::loadText("reference: {substeps: 0}\n", "test.yaml", p), ConfigError);
}

}  // namespace
}  // namespace clb::control
