#include "clbench/world/world.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "clbench/core/error.hpp"
#include "clbench/core/random.hpp"

namespace clb::world {
namespace {
namespace fs = std::filesystem;

WorldSpec twoWalls() {
  WorldSpec spec;
  spec.name = "two";
  spec.floor_size = 4.0;
  spec.walls = {{"A", Vec2(0, 0), 0.0, 2.0, "Bricks"}, {"B", Vec2(0, 2), 90.0, 1.0, "Office"}};
  spec.props = {{PropSpec::Kind::kCone, Vec2(1, 1), 0.0},
                {PropSpec::Kind::kStopSign, Vec2(-1, 1), 45.0}};
  return spec;
}

TEST(World, WallsAreBoxesWithTheirOwnTexture) {
  WorldSpec spec = twoWalls();
  spec.props.clear();
  const World w = buildWorld(spec);
  EXPECT_EQ(w.mesh.triangles.size(), 2u + 2u * 12u);  // floor + 2 boxes
  EXPECT_EQ(w.textures.size(), 3u);
  // wall A spans x in [-1, 1], y in [-0.075, 0.075], z in [0.45, 2.95]
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(1e9f), hi = -lo;
  for (std::size_t t = 0; t < w.mesh.triangles.size(); ++t) {
    if (w.materials[static_cast<std::size_t>(w.mesh.material[t])].name != "A") continue;
    for (int k = 0; k < 3; ++k) {
      lo = lo.cwiseMin(w.mesh.vertices[static_cast<std::size_t>(w.mesh.triangles[t][k])]);
      hi = hi.cwiseMax(w.mesh.vertices[static_cast<std::size_t>(w.mesh.triangles[t][k])]);
    }
  }
  EXPECT_NEAR(lo.x(), -1.0f, 1e-5f);
  EXPECT_NEAR(hi.x(), 1.0f, 1e-5f);
  EXPECT_NEAR(lo.y(), -0.075f, 1e-5f);
  EXPECT_NEAR(hi.y(), 0.075f, 1e-5f);
  EXPECT_NEAR(lo.z(), 0.45f, 1e-5f);
  EXPECT_NEAR(hi.z(), 2.95f, 1e-5f);
  for (const auto& uv : w.mesh.uvs) {
    EXPECT_GE(uv.x(), -1e-5f);
    EXPECT_LE(uv.x(), 1.0f + 1e-5f);
  }
}

TEST(World, BuildIsDeterministic) {
  const World a = buildWorld(twoWalls()), b = buildWorld(twoWalls());
  ASSERT_EQ(a.textures.size(), b.textures.size());
  for (std::size_t i = 0; i < a.textures.size(); ++i)
    EXPECT_EQ(a.textures[i].levels[0].texels, b.textures[i].levels[0].texels);
  EXPECT_EQ(a.mesh.vertices, b.mesh.vertices);
  EXPECT_GT(a.mesh.triangles.size(), 26u);  // props add triangles
}

TEST(World, EmptyWorldIsAnError) {
  WorldSpec spec;
  spec.floor_size = 0;
  EXPECT_THROW(buildWorld(spec), ConfigError);
}

TEST(World, LoadsAnObjWithMaterialsAndTextures) {
  const fs::path dir = fs::temp_directory_path() / ("clbench_obj_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  cv::Mat tex(4, 8, CV_8UC1, cv::Scalar(0));
  tex(cv::Rect(4, 0, 4, 4)).setTo(255);  // right half white
  cv::imwrite((dir / "half.png").string(), tex);
  std::ofstream(dir / "quad.mtl")
      << "newmtl textured\nKd 1 1 1\nmap_Kd half.png\nnewmtl plain\nKd 0.2 0.2 0.2\n";
  std::ofstream(dir / "quad.obj") << "mtllib quad.mtl\n"
                                     "v 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\nv 0 1 0\nv 1 1 0\n"
                                     "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
                                     "usemtl textured\nf 1/1 2/2 3/3 4/4\n"
                                     "usemtl plain\nf 1 2 6 5\n";
  WorldSpec spec;
  spec.floor_size = 0;
  spec.mesh.obj = "quad.obj";
  spec.mesh.translation = Vec3(2, 0, 0);
  const World w = buildWorld(spec, dir);
  ASSERT_EQ(w.mesh.triangles.size(), 4u);  // two quads, triangulated
  ASSERT_EQ(w.textures.size(), 1u);
  EXPECT_EQ(w.textures[0].levels[0].width, 8);
  EXPECT_TRUE(w.textures[0].repeat);
  EXPECT_EQ(w.materials[static_cast<std::size_t>(w.mesh.material[0])].texture, 0);
  EXPECT_NEAR(w.materials[static_cast<std::size_t>(w.mesh.material[2])].albedo, 0.2f, 1e-5f);
  EXPECT_NEAR(w.mesh.vertices[1].x(), 3.0f, 1e-6f);
  for (std::size_t i = 0; i < 6; ++i) {  // the textured quad: s = x - 2, t = z
    EXPECT_FLOAT_EQ(w.mesh.uvs[i].x(), w.mesh.vertices[i].x() - 2.0f);
    EXPECT_FLOAT_EQ(w.mesh.uvs[i].y(), w.mesh.vertices[i].z());
  }
  spec.mesh.obj = "missing.obj";
  EXPECT_THROW(buildWorld(spec, dir), FileError);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace clb::world
