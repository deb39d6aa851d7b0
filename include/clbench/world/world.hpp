#pragma once
/// \file A world ready to render: one triangle mesh with texture coordinates, materials,
/// textures and lighting, built from a WorldSpec (procedural walls, floor, props and an
/// optional OBJ mesh).
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "clbench/world/texture.hpp"
#include "clbench/world/world_spec.hpp"

namespace clb::world {

/// A surface material: a texture, or a constant albedo when `texture` < 0.
struct Material {
  std::string name;
  int texture = -1;     ///< index into World::textures; -1: constant albedo
  float albedo = 0.5f;  ///< [0, 1], used when there is no texture
};

/// Triangles in the world frame (z up, metres). Texture coordinates are normalized per
/// the triangle's material's texture (see Texture).
struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;   ///< m, world frame
  std::vector<Eigen::Vector2f> uvs;        ///< one per vertex
  std::vector<Eigen::Vector3i> triangles;  ///< vertex indices
  std::vector<int> material;               ///< one per triangle, index into World::materials
};

/// Everything the renderer needs.
struct World {
  std::string name;
  TriangleMesh mesh;
  std::vector<Material> materials;
  std::vector<Texture> textures;
  LightingSpec lighting;

  /// Bytes of texel memory (all levels).
  std::size_t textureBytes() const;
};

/// Builds the world of `spec`: wall boxes (each face its own procedural texture instance
/// seeded by the wall name), the floor, the props and the OBJ mesh if any. A relative
/// `spec.mesh.obj` is taken from `mesh_dir` (default: `<config root>/worlds`).
/// Throws ConfigError for bad specs and FileError for unreadable meshes or textures.
World buildWorld(const WorldSpec& spec, const std::filesystem::path& mesh_dir = {});

/// Loads a Wavefront OBJ (+ MTL, map_Kd image textures read as grayscale) with
/// tinyobjloader, placed by `placement`; appends its materials and textures to `world`.
/// Faces are triangulated. Materials without a texture use the grayscale of Kd.
void appendObjMesh(const MeshSpec& placement, const std::filesystem::path& obj_path, World& world);

}  // namespace clb::world
