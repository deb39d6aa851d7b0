// The user mesh: Wavefront OBJ + MTL + image textures through tinyobjloader.
#include <tiny_obj_loader.h>

#include <cmath>
#include <map>

#include "clbench/core/error.hpp"
#include "clbench/core/image_codec.hpp"
#include "clbench/core/log.hpp"
#include "clbench/world/world.hpp"

namespace clb::world {
namespace fs = std::filesystem;

namespace {

int loadImageTexture(const fs::path& file, World& world, std::map<std::string, int>& cache) {
  const std::string key = file.lexically_normal().string();
  if (auto it = cache.find(key); it != cache.end()) return it->second;
  const Gray8 image = readGray8(key);
  std::vector<std::uint8_t> texels(image.pixels.size());
  // OBJ texture coordinates have t = 0 at the bottom of the image
  for (int y = 0; y < image.height; ++y) {
    const auto row =
        image.pixels.begin() + static_cast<std::ptrdiff_t>(image.height - 1 - y) * image.width;
    std::copy(row, row + image.width,
              texels.begin() + static_cast<std::ptrdiff_t>(y) * image.width);
  }
  world.textures.push_back(Texture::fromLevel0(image.width, image.height, std::move(texels), true));
  const int index = static_cast<int>(world.textures.size()) - 1;
  cache.emplace(key, index);
  return index;
}

}  // namespace

void appendObjMesh(const MeshSpec& placement, const fs::path& obj_path, World& world) {
  tinyobj::ObjReaderConfig reader_config;
  reader_config.triangulate = true;
  reader_config.mtl_search_path = obj_path.parent_path().string();
  tinyobj::ObjReader reader;
  if (!reader.ParseFromFile(obj_path.string(), reader_config)) {
    throw FileError(obj_path.string(), "cannot load OBJ: " + reader.Error());
  }
  if (!reader.Warning().empty()) log::warning("OBJ ", obj_path.string(), ": ", reader.Warning());
  const tinyobj::attrib_t& attrib = reader.GetAttrib();

  // materials: textured (map_Kd) or the gray of Kd
  const int material_base = static_cast<int>(world.materials.size());
  std::map<std::string, int> texture_cache;
  for (const auto& m : reader.GetMaterials()) {
    Material mat;
    mat.name = m.name;
    mat.albedo =
        static_cast<float>(0.299 * m.diffuse[0] + 0.587 * m.diffuse[1] + 0.114 * m.diffuse[2]);
    if (!m.diffuse_texname.empty()) {
      mat.texture =
          loadImageTexture(obj_path.parent_path() / m.diffuse_texname, world, texture_cache);
    }
    world.materials.push_back(mat);
  }
  const int default_material = static_cast<int>(world.materials.size());
  world.materials.push_back({"obj_default", -1, 0.6f});

  const double yaw = degToRad(placement.yaw_deg);
  const Mat3 R = rotationFromYaw(yaw) *
                 (placement.y_up ? rotationFromRollPitchYaw(kPi / 2, 0.0, 0.0) : Mat3::Identity());
  for (const auto& shape : reader.GetShapes()) {
    const auto& mesh = shape.mesh;
    CLB_CHECK(mesh.indices.size() == 3 * mesh.num_face_vertices.size(),
              "tinyobjloader did not triangulate");
    for (std::size_t f = 0; f < mesh.num_face_vertices.size(); ++f) {
      const int base = static_cast<int>(world.mesh.vertices.size());
      for (std::size_t k = 0; k < 3; ++k) {
        const tinyobj::index_t idx = mesh.indices[3 * f + k];
        if (idx.vertex_index < 0) throw FileError(obj_path.string(), "face without vertex index");
        const auto vi = static_cast<std::size_t>(idx.vertex_index);
        const Vec3 p(attrib.vertices[3 * vi], attrib.vertices[3 * vi + 1],
                     attrib.vertices[3 * vi + 2]);
        world.mesh.vertices.push_back(
            (R * (placement.scale * p) + placement.translation).cast<float>());
        if (idx.texcoord_index >= 0) {
          const auto ti = static_cast<std::size_t>(idx.texcoord_index);
          world.mesh.uvs.emplace_back(attrib.texcoords[2 * ti], attrib.texcoords[2 * ti + 1]);
        } else {
          world.mesh.uvs.emplace_back(0.0f, 0.0f);
        }
      }
      world.mesh.triangles.emplace_back(base, base + 1, base + 2);
      const int mid = mesh.material_ids.empty() ? -1 : mesh.material_ids[f];
      world.mesh.material.push_back(mid >= 0 ? material_base + mid : default_material);
    }
  }
}

}  // namespace clb::world
