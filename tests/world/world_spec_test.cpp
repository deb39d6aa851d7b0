#include "clbench/world/world_spec.hpp"

#include <gtest/gtest.h>

#include "clbench/config/config.hpp"
#include "clbench/core/error.hpp"

namespace clb::world {
namespace {

TEST(WorldSpec, OfficeHasTheReferenceWallsAndProps) {
  WorldSpec spec;
  config::loadFile(std::string(CLBENCH_SOURCE_DIR) + "/configs/worlds/office.yaml", spec);
  EXPECT_EQ(spec.name, "office");
  ASSERT_EQ(spec.walls.size(), 50u);
  EXPECT_DOUBLE_EQ(spec.wall_thickness, 0.15);
  EXPECT_DOUBLE_EQ(spec.wall_height, 2.5);
  EXPECT_DOUBLE_EQ(spec.wall_bottom, 0.45);
  int stops = 0, cones = 0;
  for (const auto& p : spec.props) {
    (p.kind == PropSpec::Kind::kStopSign ? stops : cones)++;
    const double r = std::max(std::abs(p.position.x()), std::abs(p.position.y()));
    EXPECT_GE(r, 13.0);
    EXPECT_LE(r, 16.0);
  }
  EXPECT_EQ(stops, 4);
  EXPECT_EQ(cones, 20);
  EXPECT_DOUBLE_EQ(spec.lighting.ambient, 0.4);
  // a wall from the reference table
  EXPECT_EQ(spec.walls[5].name, "Wall_2");
  EXPECT_DOUBLE_EQ(spec.walls[5].length, 20.5);
  EXPECT_EQ(spec.walls[5].surface, "LabWall");
  for (const auto& w : spec.walls) EXPECT_NO_THROW(parseSurfaceKind(w.surface)) << w.name;
}

TEST(WorldSpec, SurfaceNamesMapToFamilies) {
  EXPECT_EQ(parseSurfaceKind("WallOne"), SurfaceKind::kOffice);
  EXPECT_EQ(parseSurfaceKind("office"), SurfaceKind::kOffice);
  EXPECT_EQ(parseSurfaceKind("Lab2"), SurfaceKind::kLab);
  EXPECT_EQ(parseSurfaceKind("LabWall"), SurfaceKind::kLab);
  EXPECT_EQ(parseSurfaceKind("ELEVATOR"), SurfaceKind::kElevator);
  EXPECT_THROW(parseSurfaceKind("Marble"), InvalidArgument);
}

TEST(WorldSpec, RejectsDuplicateWallNamesAndUnknownSurfaces) {
  WorldSpec spec;
  EXPECT_THROW(
      config::loadText("walls:\n  - {name: a, center: [0, 0]}\n  - {name: a, center: [1, 0]}\n",
                       "dup.yaml", spec),
      ConfigError);
  EXPECT_THROW(config::loadText("walls:\n  - {name: a, center: [0, 0], surface: Marble}\n",
                                "bad.yaml", spec),
               ConfigError);
}

}  // namespace
}  // namespace clb::world
