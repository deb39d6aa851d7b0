#pragma once
/// \file A world as data: walls, floor, props, lighting, and an optional user mesh.
///
/// World frame: x, y horizontal, z up, floor at z = 0. Lengths in metres, angles in
/// degrees in files. The reference office is `configs/worlds/office.yaml`.
#include <string>
#include <vector>

#include "clbench/config/visitor.hpp"
#include "clbench/core/geometry.hpp"

namespace clb::world {

/// The texture family of a wall surface; each wall gets its own instance of its family.
enum class SurfaceKind {
  kBricks,  ///< running-bond brick wall
  kDoor,    ///< wall with a door leaf, frame and handle
  kPillar,  ///< concrete pillar
  kOffice,  ///< painted office wall with posters, whiteboards, notice boards ("WallOne", "Office")
  kLab,     ///< lab wall with shelves, binders and instrument panels ("LabWall", "lab", "Lab2")
  kHall,    ///< corridor wall: wainscot band, framed pictures, signs
  kElevator,  ///< brushed steel doors, frames, call panels
  kTable,     ///< desks with monitors and chairs in front of a wall
};

/// Parses a surface name of the reference world (e.g. "WallOne", "Lab2"), case-insensitive.
/// Throws InvalidArgument for an unknown name.
SurfaceKind parseSurfaceKind(const std::string& name);

/// One wall: a box of the world's wall thickness and height, standing on its centre line.
struct WallSpec {
  std::string name;                ///< unique; seeds the wall's texture instance
  Vec2 center{0.0, 0.0};           ///< m, centre of the box in the world (x, y)
  double yaw_deg = 0.0;            ///< deg, direction of the wall's length axis from +x
  double length = 1.0;             ///< m, along the length axis
  std::string surface = "Bricks";  ///< texture family, see SurfaceKind

  void visit(config::Visitor& v);
};

/// A prop standing on the floor.
struct PropSpec {
  enum class Kind { kStopSign, kCone };
  Kind kind = Kind::kCone;
  Vec2 position{0.0, 0.0};  ///< m, footprint centre in the world (x, y)
  double yaw_deg = 0.0;     ///< deg, a stop sign faces along +x rotated by yaw

  void visit(config::Visitor& v);
};

/// The lighting: Lambertian sun plus ambient; intensity = albedo * (ambient + sun * cos).
struct LightingSpec {
  double ambient = 0.4;                 ///< ambient term, fraction of full scale
  Vec3 sun_direction{-0.5, 0.1, -0.9};  ///< direction the sunlight travels (world, any norm)
  double sun_intensity = 0.8;           ///< sun term at normal incidence
  double background = 0.75;             ///< intensity of rays that hit nothing (sky), [0, 1]

  void visit(config::Visitor& v);
};

/// A user mesh: Wavefront OBJ with MTL materials and image textures (map_Kd).
struct MeshSpec {
  std::string obj;                  ///< path of the .obj (relative: see buildWorld); empty: none
  Vec3 translation{0.0, 0.0, 0.0};  ///< m, added after scaling and rotating
  double yaw_deg = 0.0;             ///< deg, rotation about +z
  double scale = 1.0;               ///< multiplies the OBJ's coordinates
  bool y_up = false;                ///< true: the OBJ's +y is up (many exporters); rotated to +z

  void visit(config::Visitor& v);
};

/// A whole world.
struct WorldSpec {
  std::string name = "world";
  std::string description;
  double wall_thickness = 0.15;  ///< m
  double wall_height = 2.5;      ///< m, from bottom to top of every wall box
  double wall_bottom = 0.45;     ///< m, height of the wall boxes' bottom above the floor
  double floor_size = 100.0;     ///< m, side of the square floor centred at the origin; 0: no floor
  double floor_texture_size = 20.0;  ///< m, period of the floor texture (it repeats beyond)
  double wall_texels_per_m = 128.0;  ///< texture resolution of walls
  double floor_texels_per_m = 64.0;  ///< texture resolution of the floor
  double floor_tile_size = 0.6;      ///< m, side of a floor tile
  double texture_contrast =
      1.0;  ///< scales every generated albedo about its surface's mean (1: as drawn)
  std::vector<WallSpec> walls;
  std::vector<PropSpec> props;
  LightingSpec lighting;
  MeshSpec mesh;

  void visit(config::Visitor& v);
};

}  // namespace clb::world
