#include "clbench/world/world_spec.hpp"

#include <algorithm>
#include <cctype>

#include "clbench/core/error.hpp"

namespace clb::world {

SurfaceKind parseSurfaceKind(const std::string& name) {
  std::string lower = name;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (lower == "bricks") return SurfaceKind::kBricks;
  if (lower == "door") return SurfaceKind::kDoor;
  if (lower == "pillar") return SurfaceKind::kPillar;
  if (lower == "wallone" || lower == "office") return SurfaceKind::kOffice;
  if (lower == "labwall" || lower == "lab" || lower == "lab2") return SurfaceKind::kLab;
  if (lower == "hall") return SurfaceKind::kHall;
  if (lower == "elevator") return SurfaceKind::kElevator;
  if (lower == "table") return SurfaceKind::kTable;
  throw InvalidArgument(
      "unknown surface '" + name +
      "' (one of: Bricks, Door, Pillar, WallOne, Office, LabWall, lab, Lab2, Hall, "
      "Elevator, Table)");
}

namespace {
config::Rule surfaceRule() {
  return config::oneOf({"Bricks", "Door", "Pillar", "WallOne", "Office", "LabWall", "lab", "Lab2",
                        "Hall", "Elevator", "Table"});
}
}  // namespace

void WallSpec::visit(config::Visitor& v) {
  v.field("name", name, {.doc = "unique wall name; seeds its texture", .required = true});
  v.field("center", center, {.unit = "m", .doc = "centre (x, y) in the world", .required = true});
  v.field("yaw_deg", yaw_deg, {.unit = "deg", .doc = "direction of the length axis from +x"});
  v.field("length", length, {.unit = "m", .doc = "length of the box", .rule = config::positive()});
  v.field("surface", surface, {.doc = "texture family", .rule = surfaceRule()});
}

void PropSpec::visit(config::Visitor& v) {
  v.choice("kind", kind, {{"stop_sign", Kind::kStopSign}, {"cone", Kind::kCone}},
           {.doc = "prop model"});
  v.field("position", position, {.unit = "m", .doc = "footprint centre (x, y)", .required = true});
  v.field("yaw_deg", yaw_deg, {.unit = "deg", .doc = "a stop sign faces along this heading"});
}

void LightingSpec::visit(config::Visitor& v) {
  v.field("ambient", ambient,
          {.doc = "ambient term (fraction of full scale)", .rule = config::inRange(0, 1)});
  v.field("sun_direction", sun_direction, {.doc = "direction the sunlight travels (world frame)"});
  v.field("sun_intensity", sun_intensity,
          {.doc = "Lambertian sun term at normal incidence", .rule = config::atLeast(0)});
  v.field("background", background,
          {.doc = "intensity of rays that hit nothing", .rule = config::inRange(0, 1)});
  v.require(sun_direction.norm() > 1e-9, "sun_direction", "must not be zero");
}

void MeshSpec::visit(config::Visitor& v) {
  v.field("obj", obj, {.doc = "Wavefront OBJ file (relative: from configs/worlds/); empty: none"});
  v.field("translation", translation, {.unit = "m", .doc = "offset added after scale and yaw"});
  v.field("yaw_deg", yaw_deg, {.unit = "deg", .doc = "rotation about +z"});
  v.field("scale", scale, {.doc = "scale of the OBJ's coordinates", .rule = config::positive()});
  v.field("y_up", y_up, {.doc = "true: the OBJ's +y is up"});
}

void WorldSpec::visit(config::Visitor& v) {
  v.field("name", name, {.doc = "world name"});
  v.field("description", description, {.doc = "free text"});
  v.field("wall_thickness", wall_thickness,
          {.unit = "m", .doc = "thickness of every wall box", .rule = config::positive()});
  v.field("wall_height", wall_height,
          {.unit = "m", .doc = "height of every wall box", .rule = config::positive()});
  v.field(
      "wall_bottom", wall_bottom,
      {.unit = "m", .doc = "bottom of the wall boxes above the floor", .rule = config::atLeast(0)});
  v.field("floor_size", floor_size,
          {.unit = "m", .doc = "side of the square floor; 0: none", .rule = config::atLeast(0)});
  v.field("wall_texels_per_m", wall_texels_per_m,
          {.unit = "1/m", .doc = "wall texture resolution", .rule = config::inRange(4, 1024)});
  v.field("floor_texels_per_m", floor_texels_per_m,
          {.unit = "1/m", .doc = "floor texture resolution", .rule = config::inRange(4, 1024)});
  v.field("floor_texture_size", floor_texture_size,
          {.unit = "m", .doc = "period of the floor texture", .rule = config::positive()});
  v.field(
      "texture_contrast", texture_contrast,
      {.doc = "scales generated albedos about their surface mean", .rule = config::inRange(0, 2)});
  v.field("floor_tile_size", floor_tile_size,
          {.unit = "m", .doc = "side of a floor tile", .rule = config::positive()});
  v.field("walls", walls, {.doc = "wall boxes"});
  v.field("props", props, {.doc = "props on the floor"});
  v.field("lighting", lighting, {.doc = "sun and ambient light"});
  v.field("mesh", mesh, {.doc = "optional user mesh (OBJ + MTL + textures)"});
  bool unique = true;
  for (std::size_t i = 0; i < walls.size(); ++i) {
    for (std::size_t j = i + 1; j < walls.size(); ++j)
      unique = unique && walls[i].name != walls[j].name;
  }
  v.require(unique, "walls", "wall names must be unique");
  v.require(floor_texture_size * floor_texels_per_m <= 16384, "floor_texture_size",
            "floor texture would exceed 16384 texels a side; lower floor_texels_per_m");
}

}  // namespace clb::world
