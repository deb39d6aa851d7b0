#include "clbench/world/world.hpp"

#include <cmath>

#include "clbench/config/config.hpp"
#include "clbench/core/error.hpp"
#include "clbench/core/random.hpp"

namespace clb::world {
namespace fs = std::filesystem;

std::size_t World::textureBytes() const {
  std::size_t bytes = 0;
  for (const auto& t : textures) {
    for (const auto& l : t.levels) bytes += l.texels.size();
  }
  return bytes;
}

namespace {

Eigen::Vector3f toF(const Vec3& p) { return p.cast<float>(); }

/// Adds a quad p0 p1 p2 p3 (counter-clockwise seen from its front) with per-corner uvs.
void addQuad(TriangleMesh& mesh, const std::array<Vec3, 4>& p,
             const std::array<Eigen::Vector2f, 4>& uv, int material) {
  const int base = static_cast<int>(mesh.vertices.size());
  for (int i = 0; i < 4; ++i) {
    mesh.vertices.push_back(toF(p[static_cast<std::size_t>(i)]));
    mesh.uvs.push_back(uv[static_cast<std::size_t>(i)]);
  }
  mesh.triangles.emplace_back(base, base + 1, base + 2);
  mesh.triangles.emplace_back(base, base + 2, base + 3);
  mesh.material.push_back(material);
  mesh.material.push_back(material);
}

int addMaterial(World& world, std::string name, int texture, float albedo) {
  world.materials.push_back({std::move(name), texture, albedo});
  return static_cast<int>(world.materials.size()) - 1;
}

int addTexture(World& world, const Canvas& canvas, bool repeat, double contrast = 1.0) {
  world.textures.push_back(
      Texture::fromLevel0(canvas.width, canvas.height, quantize(canvas, contrast), repeat));
  return static_cast<int>(world.textures.size()) - 1;
}

int pixels(double metres, double density) {
  return std::max(1, static_cast<int>(std::ceil(metres * density)));
}

/// One wall box with its own texture atlas: front face, end cap, back face, end cap side
/// by side, and a strip above them for the top and bottom faces.
void addWall(const WorldSpec& spec, const WallSpec& wall, World& world) {
  const SurfaceKind kind = parseSurfaceKind(wall.surface);
  const double L = wall.length, T = spec.wall_thickness, H = spec.wall_height,
               d = spec.wall_texels_per_m;
  const int face_w = pixels(L, d), cap_w = pixels(T, d), face_h = pixels(H, d);
  Canvas atlas(2 * face_w + 2 * cap_w, face_h + cap_w, d, 0.6f);
  for (int face = 0; face < 2; ++face) {
    Canvas c(face_w, face_h, d, 0.6f);
    drawSurface(kind, stableHash(wall.name + (face == 0 ? "/front" : "/back")), c);
    soften(c);
    const int x0 = face * (face_w + cap_w);
    for (int y = 0; y < face_h; ++y) {
      for (int x = 0; x < face_w; ++x) atlas.at(x0 + x, y) = c.at(x, y);
    }
  }
  // caps and top/bottom: painted edges with a little noise
  Rng rng(stableHash(wall.name + "/edges"));
  for (int y = 0; y < atlas.height; ++y) {
    for (int x = 0; x < atlas.width; ++x) {
      const bool cap = (x >= face_w && x < face_w + cap_w) || x >= 2 * face_w + cap_w;
      if (cap || y >= face_h) atlas.at(x, y) = 0.55f + static_cast<float>(rng.uniform(-0.03, 0.03));
    }
  }
  const int tex = addTexture(world, atlas, false, spec.texture_contrast);
  const int mat = addMaterial(world, wall.name, tex, 0.6f);

  const double yaw = degToRad(wall.yaw_deg);
  const Vec3 a(std::cos(yaw), std::sin(yaw), 0.0), n(-std::sin(yaw), std::cos(yaw), 0.0);
  const Vec3 c(wall.center.x(), wall.center.y(), 0.0);
  const double z0 = spec.wall_bottom, z1 = spec.wall_bottom + H;
  const auto corner = [&](double sa, double sn, double z) {
    return Vec3(c + sa * L / 2 * a + sn * T / 2 * n + Vec3(0, 0, z));
  };
  const float W = static_cast<float>(atlas.width), Hp = static_cast<float>(atlas.height);
  const auto u = [&](double texel) { return static_cast<float>(texel) / W; };
  const float tv0 = 0.0f, tv1 = static_cast<float>(face_h) / Hp, tv2 = 1.0f;
  const double fw = L * d, cw = T * d;
  // front face (+n), seen from +n its left end is +a
  addQuad(world.mesh, {corner(1, 1, z0), corner(-1, 1, z0), corner(-1, 1, z1), corner(1, 1, z1)},
          {Eigen::Vector2f(u(0), tv0), Eigen::Vector2f(u(fw), tv0), Eigen::Vector2f(u(fw), tv1),
           Eigen::Vector2f(u(0), tv1)},
          mat);
  // cap at -a
  addQuad(world.mesh,
          {corner(-1, 1, z0), corner(-1, -1, z0), corner(-1, -1, z1), corner(-1, 1, z1)},
          {Eigen::Vector2f(u(face_w), tv0), Eigen::Vector2f(u(face_w + cw), tv0),
           Eigen::Vector2f(u(face_w + cw), tv1), Eigen::Vector2f(u(face_w), tv1)},
          mat);
  // back face (-n), seen from -n its left end is -a
  const double bx = face_w + cap_w;
  addQuad(world.mesh,
          {corner(-1, -1, z0), corner(1, -1, z0), corner(1, -1, z1), corner(-1, -1, z1)},
          {Eigen::Vector2f(u(bx), tv0), Eigen::Vector2f(u(bx + fw), tv0),
           Eigen::Vector2f(u(bx + fw), tv1), Eigen::Vector2f(u(bx), tv1)},
          mat);
  // cap at +a
  const double cx2 = 2.0 * face_w + cap_w;
  addQuad(world.mesh, {corner(1, -1, z0), corner(1, 1, z0), corner(1, 1, z1), corner(1, -1, z1)},
          {Eigen::Vector2f(u(cx2), tv0), Eigen::Vector2f(u(cx2 + cw), tv0),
           Eigen::Vector2f(u(cx2 + cw), tv1), Eigen::Vector2f(u(cx2), tv1)},
          mat);
  // bottom and top share the strip above the faces
  const std::array<Eigen::Vector2f, 4> strip{
      Eigen::Vector2f(u(0), tv1), Eigen::Vector2f(u(fw), tv1), Eigen::Vector2f(u(fw), tv2),
      Eigen::Vector2f(u(0), tv2)};
  addQuad(world.mesh, {corner(1, -1, z0), corner(-1, -1, z0), corner(-1, 1, z0), corner(1, 1, z0)},
          strip, mat);
  addQuad(world.mesh, {corner(1, 1, z1), corner(-1, 1, z1), corner(-1, -1, z1), corner(1, -1, z1)},
          strip, mat);
}

void addFloor(const WorldSpec& spec, World& world) {
  // a whole number of tiles per texture period, so the repeat is seamless
  const double period = std::max(1.0, std::round(spec.floor_texture_size / spec.floor_tile_size)) *
                        spec.floor_tile_size;
  const int n = pixels(period, spec.floor_texels_per_m);
  Canvas canvas(n, n, n / period, 0.5f);
  drawFloor(stableHash(spec.name + "/floor"), spec.floor_tile_size, canvas);
  soften(canvas);
  const int mat =
      addMaterial(world, "floor", addTexture(world, canvas, true, spec.texture_contrast), 0.5f);
  const double h = spec.floor_size / 2;
  const auto r = static_cast<float>(spec.floor_size / period);  // texture periods across the floor
  addQuad(
      world.mesh, {Vec3(-h, -h, 0), Vec3(h, -h, 0), Vec3(h, h, 0), Vec3(-h, h, 0)},
      {Eigen::Vector2f(0, 0), Eigen::Vector2f(r, 0), Eigen::Vector2f(r, r), Eigen::Vector2f(0, r)},
      mat);
}

/// A vertical box (constant-albedo material) from z0 to z1 with half sizes hx, hy.
void addBox(TriangleMesh& mesh, const Vec3& c, double hx, double hy, double z0, double z1,
            int mat) {
  const std::array<Eigen::Vector2f, 4> uv{Eigen::Vector2f(0, 0), Eigen::Vector2f(1, 0),
                                          Eigen::Vector2f(1, 1), Eigen::Vector2f(0, 1)};
  const auto p = [&](double sx, double sy, double z) {
    return Vec3(c.x() + sx * hx, c.y() + sy * hy, z);
  };
  addQuad(mesh, {p(-1, -1, z0), p(1, -1, z0), p(1, -1, z1), p(-1, -1, z1)}, uv, mat);
  addQuad(mesh, {p(1, -1, z0), p(1, 1, z0), p(1, 1, z1), p(1, -1, z1)}, uv, mat);
  addQuad(mesh, {p(1, 1, z0), p(-1, 1, z0), p(-1, 1, z1), p(1, 1, z1)}, uv, mat);
  addQuad(mesh, {p(-1, 1, z0), p(-1, -1, z0), p(-1, -1, z1), p(-1, 1, z1)}, uv, mat);
  addQuad(mesh, {p(-1, -1, z1), p(1, -1, z1), p(1, 1, z1), p(-1, 1, z1)}, uv, mat);
}

struct PropMaterials {
  int pole = -1, sign_face = -1, sign_back = -1, cone = -1, cone_base = -1;
};

PropMaterials addPropMaterials(World& world) {
  PropMaterials m;
  m.pole = addMaterial(world, "stop_sign_pole", -1, 0.55f);
  m.sign_back = addMaterial(world, "stop_sign_back", -1, 0.6f);
  m.cone_base = addMaterial(world, "cone_base", -1, 0.35f);
  // stop sign face: red octagon (dark in grayscale), white rim, white block letters
  Canvas face(128, 128, 128 / 0.8, 0.3f);
  {
    for (int y = 0; y < 128; ++y) {
      for (int x = 0; x < 128; ++x) {
        const double dx = std::abs(x - 63.5), dy = std::abs(y - 63.5);
        const double oct = std::max({dx, dy, (dx + dy) / std::sqrt(2.0)});
        face.at(x, y) = oct > 52 ? 0.9f : 0.3f;  // white rim, red field
      }
    }
    // "STOP": four glyph blocks made of bars
    const auto bar = [&](int x0, int y0, int x1, int y1) {
      for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) face.at(x, y) = 0.92f;
    };
    const int y0 = 50, y1 = 78;
    // S
    bar(18, y0, 36, y0 + 4);
    bar(18, y0 + 12, 36, y0 + 16);
    bar(18, y1 - 4, 36, y1);
    bar(32, y0, 36, y0 + 14);
    bar(18, y0 + 14, 22, y1);
    // T
    bar(40, y1 - 4, 60, y1);
    bar(48, y0, 52, y1);
    // O
    bar(64, y0, 84, y0 + 4);
    bar(64, y1 - 4, 84, y1);
    bar(64, y0, 68, y1);
    bar(80, y0, 84, y1);
    // P
    bar(88, y0, 92, y1);
    bar(88, y1 - 4, 108, y1);
    bar(88, y0 + 12, 108, y0 + 16);
    bar(104, y0 + 12, 108, y1);
  }
  m.sign_face = addMaterial(world, "stop_sign_face", addTexture(world, face, false), 0.3f);
  // cone: orange (mid-dark) with two white reflective bands
  Canvas cone(32, 128, 128.0, 0.45f);
  for (int y = 0; y < 128; ++y) {
    const bool band = (y > 50 && y < 66) || (y > 80 && y < 92);
    for (int x = 0; x < 32; ++x) cone.at(x, y) = band ? 0.62f : 0.45f;
  }
  m.cone = addMaterial(world, "cone", addTexture(world, cone, true), 0.45f);
  return m;
}

void addStopSign(const PropSpec& prop, const PropMaterials& m, World& world) {
  const Vec3 c(prop.position.x(), prop.position.y(), 0.0);
  addBox(world.mesh, c, 0.03, 0.03, 0.0, 2.1, m.pole);
  // the octagon plate, front and back, as triangle fans with planar texture coordinates
  const double yaw = degToRad(prop.yaw_deg);
  const Vec3 f(std::cos(yaw), std::sin(yaw), 0.0), r(std::sin(yaw), -std::cos(yaw), 0.0);
  const Vec3 centre = c + 0.04 * f + Vec3(0, 0, 1.9);
  const double radius = 0.4;
  for (int side = 0; side < 2; ++side) {
    const double sf = side == 0 ? 0.01 : -0.01;
    const int mat = side == 0 ? m.sign_face : m.sign_back;
    const int base = static_cast<int>(world.mesh.vertices.size());
    world.mesh.vertices.push_back(toF(centre + sf * f));
    world.mesh.uvs.emplace_back(0.5f, 0.5f);
    for (int i = 0; i < 8; ++i) {
      const double a = kPi / 8 + 2 * kPi * i / 8;
      const double sr = radius * std::cos(a), sz = radius * std::sin(a);
      world.mesh.vertices.push_back(toF(centre + sf * f + sr * r + Vec3(0, 0, sz)));
      world.mesh.uvs.emplace_back(static_cast<float>(0.5 + sr / 0.8),
                                  static_cast<float>(0.5 + sz / 0.8));
    }
    for (int i = 0; i < 8; ++i) {
      const int a = base + 1 + i, b = base + 1 + (i + 1) % 8;
      world.mesh.triangles.emplace_back(base, side == 0 ? a : b, side == 0 ? b : a);
      world.mesh.material.push_back(mat);
    }
  }
}

void addCone(const PropSpec& prop, const PropMaterials& m, World& world) {
  const Vec3 c(prop.position.x(), prop.position.y(), 0.0);
  addBox(world.mesh, c, 0.2, 0.2, 0.0, 0.03, m.cone_base);
  const int segments = 16;
  const double r0 = 0.16, r1 = 0.03, z0 = 0.03, z1 = 0.7;
  for (int i = 0; i < segments; ++i) {
    const double a0 = 2 * kPi * i / segments, a1 = 2 * kPi * (i + 1) / segments;
    const auto p = [&](double a, double rr, double z) {
      return Vec3(c + Vec3(rr * std::cos(a), rr * std::sin(a), z));
    };
    const float s0 = static_cast<float>(i) / segments, s1 = static_cast<float>(i + 1) / segments;
    addQuad(world.mesh, {p(a0, r0, z0), p(a1, r0, z0), p(a1, r1, z1), p(a0, r1, z1)},
            {Eigen::Vector2f(s0, 0), Eigen::Vector2f(s1, 0), Eigen::Vector2f(s1, 1),
             Eigen::Vector2f(s0, 1)},
            m.cone);
  }
}

}  // namespace

World buildWorld(const WorldSpec& spec, const fs::path& mesh_dir) {
  World world;
  world.name = spec.name;
  world.lighting = spec.lighting;
  if (spec.floor_size > 0) addFloor(spec, world);
  for (const auto& wall : spec.walls) addWall(spec, wall, world);
  if (!spec.props.empty()) {
    const PropMaterials m = addPropMaterials(world);
    for (const auto& prop : spec.props) {
      if (prop.kind == PropSpec::Kind::kStopSign) {
        addStopSign(prop, m, world);
      } else {
        addCone(prop, m, world);
      }
    }
  }
  if (!spec.mesh.obj.empty()) {
    fs::path obj(spec.mesh.obj);
    if (obj.is_relative())
      obj = (mesh_dir.empty() ? config::defaultConfigRoot() / "worlds" : mesh_dir) / obj;
    appendObjMesh(spec.mesh, obj, world);
  }
  if (world.mesh.triangles.empty()) {
    throw ConfigError(spec.name, 0, "walls",
                      "the world has no geometry (no floor, walls, props or mesh)");
  }
  return world;
}

}  // namespace clb::world
