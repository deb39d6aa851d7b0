// The office as the estimators see it: ORB features along the six desired trajectories,
// and the render / world map / bench commands.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>

#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>

#include "clbench/config/config.hpp"
#include "clbench/control/trajectory_spec.hpp"
#include "clbench/render/renderer.hpp"
#include "common/cli_runner.hpp"
#include "clbench/world/floor_map.hpp"
#include "clbench/world/world.hpp"

namespace clb::render {
namespace {
namespace fs = std::filesystem;

const std::string kSource = CLBENCH_SOURCE_DIR;

std::string run(const std::string& args) { return clb::testing::runCli(args).out; }

// The texture check. The desired paths are splines built by the trajectory module; here
// poses are taken every 0.5 m along the straight waypoint polylines, mapped to the world
// by start_pose_world, yaw along each segment (world::samplePolyline). Every second pose is
// used to keep the test near half a minute.
TEST(OfficeTexture, OrbFeaturesPerLeftFrameAlongTheSixTrajectories) {
  world::WorldSpec spec;
  config::loadFile(kSource + "/configs/worlds/office.yaml", spec);
  const world::World w = world::buildWorld(spec);
  sensors::CameraParams camera;
  config::loadFile(kSource + "/configs/cameras/stereo_vi.yaml", camera);
  const Renderer renderer(w, camera);
  cv::Ptr<cv::ORB> orb = cv::ORB::create(1000);
  std::vector<int> all;
  for (const std::string name : {"s1", "s2", "m1", "m2", "l1", "l2"}) {
    control::TrajectorySpec traj;
    config::loadFile(kSource + "/configs/trajectories/" + name + ".yaml", traj);
    const auto poses = world::samplePolyline(world::waypointPolylineWorld(traj), 0.5);
    std::vector<int> counts;
    Rng rng(stableHash(name));
    for (std::size_t i = 0; i < poses.size(); i += 2) {
      const SE3 T_w_c = sensors::basePoseOnFloor(poses[i].x, poses[i].y, poses[i].theta) *
                        sensors::defaultLeftCameraMount();
      sensors::Image8 img;
      renderer.render(T_w_c, rng(), img, nullptr);
      const cv::Mat mat(img.height, img.width, CV_8UC1, img.pixels.data());
      std::vector<cv::KeyPoint> keypoints;
      orb->detect(mat, keypoints);
      counts.push_back(static_cast<int>(keypoints.size()));
      EXPECT_GE(counts.back(), 30) << name << " pose " << i << " at " << poses[i].x << ", "
                                   << poses[i].y << ", yaw " << radToDeg(poses[i].theta);
    }
    std::vector<int> sorted = counts;
    std::sort(sorted.begin(), sorted.end());
    const int median = sorted[sorted.size() / 2];
    std::printf("ORB %s: frames %zu min %d p10 %d median %d p90 %d max %d\n", name.c_str(),
                sorted.size(), sorted.front(), sorted[sorted.size() / 10], median,
                sorted[sorted.size() * 9 / 10], sorted.back());
    EXPECT_GE(median, 100) << name;
    EXPECT_LE(median, 300) << name;
    all.insert(all.end(), counts.begin(), counts.end());
  }
  std::sort(all.begin(), all.end());
  std::printf("ORB all: frames %zu min %d p10 %d median %d p90 %d max %d\n", all.size(),
              all.front(), all[all.size() / 10], all[all.size() / 2], all[all.size() * 9 / 10],
              all.back());
  EXPECT_GE(all[all.size() / 2], 100);
  EXPECT_LE(all[all.size() / 2], 300);
  EXPECT_EQ(renderer.stats().embree_errors, 0u);
}

TEST(RenderCli, WritesLeftRightAndDepth) {
  const fs::path out = fs::path(CLBENCH_BINARY_DIR) / "test_render_out";
  fs::remove_all(out);
  const std::string log = run("render --world office --pose 9,-5,180 --out " + out.string());
  const cv::Mat left = cv::imread((out / "left.png").string(), cv::IMREAD_UNCHANGED);
  const cv::Mat right = cv::imread((out / "right.png").string(), cv::IMREAD_UNCHANGED);
  const cv::Mat depth = cv::imread((out / "depth.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(left.empty()) << log;
  EXPECT_EQ(left.cols, 752);
  EXPECT_EQ(left.rows, 480);
  EXPECT_EQ(left.type(), CV_8UC1);
  EXPECT_EQ(right.type(), CV_8UC1);
  EXPECT_EQ(depth.type(), CV_16UC1);
  // the bottom centre pixel sees the floor about 0.45 m ahead: 0.30 m * 360 / 240
  EXPECT_NEAR(depth.at<std::uint16_t>(479, 376), 450, 5);
  EXPECT_NE(cv::norm(left, right, cv::NORM_L1), 0.0);
  // bad pose text is a usage error
  EXPECT_NE(run("render --pose 1,2 --out " + out.string()).find("usage error"), std::string::npos);
}

TEST(WorldCli, DrawsTheFloorPlanWithATrajectory) {
  const fs::path out = fs::path(CLBENCH_BINARY_DIR) / "test_world_map.png";
  fs::remove(out);
  const std::string log = run("world map --world office --trajectory m1 --out " + out.string());
  const cv::Mat map = cv::imread(out.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(map.empty()) << log;
  EXPECT_GT(map.cols, 600);  // about 33 m at 20 px/m
}

TEST(BenchCli, RenderPrintsOneJsonLine) {
  const std::string log = run("bench render --repeats 1");
  for (const char* key :
       {"\"ms_per_stereo_pair\"", "\"mrays_per_s\"", "\"traversal_mrays_per_s\""}) {
    EXPECT_NE(log.find(key), std::string::npos) << log;
  }
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 1) << log;
}

}  // namespace
}  // namespace clb::render
