#include "clbench/world/floor_map.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

namespace clb::world {
namespace {

TEST(FloorMap, WaypointsMapThroughTheStartPose) {
  control::TrajectorySpec spec;
  spec.start_pose_world = Vec3(9, -5, 180);
  spec.waypoints = {Vec3(0, 0, 0), Vec3(5, 0, 0), Vec3(5, -1, -90)};
  const auto p = waypointPolylineWorld(spec);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_NEAR(p[0].x(), 9, 1e-12);
  EXPECT_NEAR(p[1].x(), 4, 1e-12);
  EXPECT_NEAR(p[1].y(), -5, 1e-12);
  EXPECT_NEAR(p[2].y(), -4, 1e-12);  // start-frame -y is world +y when facing west
}

TEST(FloorMap, PolylineSamplesAreEvenlySpacedAndFaceAlong) {
  const std::vector<Vec2> line{Vec2(0, 0), Vec2(1.2, 0), Vec2(1.2, 1.0)};
  const auto poses = samplePolyline(line, 0.5);
  ASSERT_EQ(poses.size(), 6u);  // 0, 0.5, 1.0 | 1.5, 2.0 | end
  EXPECT_NEAR(poses[1].x, 0.5, 1e-12);
  EXPECT_NEAR(poses[0].theta, 0.0, 1e-12);
  EXPECT_NEAR(poses[3].x, 1.2, 1e-12);
  EXPECT_NEAR(poses[3].y, 0.3, 1e-12);
  EXPECT_NEAR(poses[3].theta, kPi / 2, 1e-12);
  EXPECT_NEAR(poses.back().y, 1.0, 1e-12);
}

TEST(FloorMap, DrawsAPng) {
  WorldSpec spec;
  spec.floor_size = 4;
  spec.walls = {{"A", Vec2(0, 0), 0.0, 2.0, "Bricks"}};
  const World w = buildWorld(spec);
  const std::string png = floorMapPng(w, {Vec2(-1, -1), Vec2(1, 1)}, 10.0);
  const cv::Mat img =
      cv::imdecode(std::vector<std::uint8_t>(png.begin(), png.end()), cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 40);  // x from -2 to 2 (wall +-1 and path, 1 m margin)
  // the wall at world (0.7, 0) is dark gray
  const cv::Vec3b c = img.at<cv::Vec3b>(20, 27);
  EXPECT_LT(c[0], 100);
}

}  // namespace
}  // namespace clb::world
