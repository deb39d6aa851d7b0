#include "clbench/render/renderer.hpp"

#include <embree3/rtcore.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#include <thread>

#include "clbench/core/error.hpp"
#include "clbench/core/log.hpp"

namespace clb::render {

namespace {

constexpr int kTile = 4;  // 4 x 4 pixels = one packet of 16 rays

constexpr int kGaussBits = 12;

/// 2^12 quantiles of N(0, 1): table[i] = Phi^-1((i + 0.5) / 2^12). Indexing it with 12
/// random bits gives a Gaussian sample (tails cut at 3.5 sigma) for the cost of a load
/// from a 16 KB table that stays in the L1 cache.
const std::vector<float>& gaussianTable() {
  static const std::vector<float> table = [] {
    // Acklam's rational approximation of the inverse normal CDF (relative error < 1.2e-9)
    const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                        1.383577518672690e+02, -3.066479806614716e+01, 2.506628277459239e+00};
    const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                        6.680131188771972e+01, -1.328068155288572e+01};
    const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                        -2.549732539343734e+00, 4.374664141464968e+00, 2.938163982698783e+00};
    const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                        3.754408661907416e+00};
    const auto inverse = [&](double p) {
      if (p < 0.02425) {
        const double q = std::sqrt(-2 * std::log(p));
        return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
               ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
      }
      if (p > 1 - 0.02425) {
        const double q = std::sqrt(-2 * std::log(1 - p));
        return -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
               ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
      }
      const double q = p - 0.5, r = q * q;
      return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
             (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
    };
    std::vector<float> t(std::size_t{1} << kGaussBits);
    const double n = static_cast<double>(t.size());
    for (std::size_t i = 0; i < t.size(); ++i) t[i] = static_cast<float>(inverse((static_cast<double>(i) + 0.5) / n));
    return t;
  }();
  return table;
}

/// 64 random bits for counter `n` of the frame with seed `seed` (splitmix64 finalizer of
/// seed + golden-ratio multiple of n): independent of the order in which tiles are drawn.
inline std::uint64_t noiseBits(std::uint64_t seed, std::uint64_t n) {
  std::uint64_t z = seed + (n + 1) * 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

using V4f = float __attribute__((vector_size(16)));
using V4i = int __attribute__((vector_size(16)));

/// All textures' mip levels in one pool of "quads": entry (i, j) of a level of w x h
/// texels holds the 2 x 2 texels (i - 1, i) x (j - 1, j) that bilinear filtering reads for
/// a sample whose top-left texel is i - 1 (8 bits each: top left, top right, bottom left,
/// bottom right), with the texture's wrap or clamp already applied. So a bilinear lookup
/// is one 32-bit load and needs no edge handling. A level has (w + 1) x (h + 1) entries,
/// stored in 4 x 4 entry blocks of 64 bytes (one cache line each).
struct QuadPool {
  /// What the sampler needs of one level.
  struct Level {
    float width, height;  // texels
    int blocks_x;         // 4 x 4 entry blocks per block row
    int offset;           // of the level's first entry in `quads`
  };
  std::vector<std::uint32_t> quads;
  std::vector<Level> levels;  // a texture's levels follow each other

  /// Appends texture `t`; returns the index of its level 0 in `levels`.
  int add(const world::Texture& t) {
    const int first = static_cast<int>(levels.size());
    for (std::size_t l = 0; l < t.levels.size(); ++l) {
      const world::Texture::Level& lv = t.levels[l];
      const int ew = lv.width + 1, eh = lv.height + 1;
      const int bx = (ew + 3) / 4, by = (eh + 3) / 4;
      // block rows and columns are multiplied as 16-bit numbers (see `bilinear`)
      CLB_CHECK(bx < 32768 && by < 32768, "texture level of ", lv.width, " x ", lv.height,
                " texels is too large for the renderer");
      const std::size_t offset = quads.size();
      CLB_CHECK(offset + 16u * static_cast<std::size_t>(bx) * static_cast<std::size_t>(by) < (std::size_t{1} << 31),
                "textures too large for the renderer (2^31 texel quads)");
      levels.push_back({static_cast<float>(lv.width), static_cast<float>(lv.height), bx, static_cast<int>(offset)});
      quads.resize(offset + 16u * static_cast<std::size_t>(bx) * static_cast<std::size_t>(by), 0u);
      const auto texel = [&](int x, int y) -> std::uint32_t {
        if (t.repeat) {
          x = (x + lv.width) % lv.width;
          y = (y + lv.height) % lv.height;
        } else {
          x = std::clamp(x, 0, lv.width - 1);
          y = std::clamp(y, 0, lv.height - 1);
        }
        return lv.texels[static_cast<std::size_t>(y) * static_cast<std::size_t>(lv.width) + static_cast<std::size_t>(x)];
      };
      for (int j = 0; j < eh; ++j) {
        for (int i = 0; i < ew; ++i) {
          const std::size_t e = offset + (static_cast<std::size_t>(j >> 2) * static_cast<std::size_t>(bx) +
                                          static_cast<std::size_t>(i >> 2)) * 16u +
                                static_cast<std::size_t>(((j & 3) << 2) | (i & 3));
          quads[e] = texel(i - 1, j - 1) | texel(i, j - 1) << 8 | texel(i - 1, j) << 16 | texel(i, j) << 24;
        }
      }
    }
    return first;
  }
};

/// log2 for positive x, accurate to about 0.01 (enough to pick mip levels).
inline V4f fastLog2(V4f x) {
  const V4i bits = (V4i)x;  // the same 128 bits
  const V4f e = __builtin_convertvector(((bits >> 23) & 255) - 127, V4f);
  const V4i mbits = (bits & 0x007fffff) | 0x3f800000;
  const V4f m = (V4f)mbits;
  return e + (-0.34484843f * m + 2.02466578f) * m - 1.67487759f;
}

/// floor() for |x| < 2^31.
inline V4f floorV(V4f x) {
  const V4f f = __builtin_convertvector(__builtin_convertvector(x, V4i), V4f);
  return x < f ? f - 1.0f : f;
}

/// The 16 rays of one 4 x 4 tile in the optical frame, (x/z, y/z), structure of arrays so
/// that the rotation into the world vectorizes; lanes outside the image are invalid.
struct alignas(64) TileRays {
  float x[16];
  float y[16];
  int valid[16];
};

/// What the shader needs of a triangle, all constant per scene. Rays that hit nothing
/// use one more entry (the last): background albedo, no light term, no texture.
struct TriangleShade {
  float s0, t0, ds1, dt1, ds2, dt2;  // texture coordinates at vertex 0, and edges to 1 and 2
  float nx, ny, nz;                  // unit geometric normal
  float light_front, light_back;     // ambient + sun term on each side
  float rho;                         // level-0 texels per metre on this triangle
  float tex_scale;                   // 1 / 255 for a textured triangle, else 0
  float albedo;                      // 0 for a textured triangle, else its albedo
  int level0;                        // index of its texture's level 0 in QuadPool::levels
  int last_level;
  int repeat;                        // -1: coordinates wrap, 0: they clamp
};

void embreeError(void* user, RTCError code, const char* message) {
  auto* counter = static_cast<std::atomic<std::uint64_t>*>(user);
  counter->fetch_add(1);
  log::warning("embree error ", static_cast<int>(code), ": ", message ? message : "");
}

}  // namespace

struct Renderer::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::atomic<std::uint64_t> errors{0};
  QuadPool pool;                   // the world's textures
  std::vector<TriangleShade> shade;  // per triangle, then the entry for misses
  std::vector<TileRays> tile_rays;  // per tile, row-major tiles
  float background = 0.75f;
  int tiles_x = 0;
  int tiles_y = 0;

  void renderTiles(const CameraParams& cam, const SE3& T_w_c, std::uint64_t seed, Image8& image,
                   DepthImage* depth, int first_row, int row_step) const;
};

Renderer::Renderer(const world::World& world, const CameraParams& camera)
    : impl_(std::make_unique<Impl>()), camera_(camera) {
  if (camera.width < 1 || camera.height < 1 || camera.fx() <= 0 || camera.fy() <= 0 ||
      !(camera.clip_far > camera.clip_near) || camera.clip_near <= 0) {
    throw InvalidArgument("camera '" + camera.name + "': needs a positive size, focal lengths and clip range");
  }
  Impl& m = *impl_;
  m.device = rtcNewDevice("threads=1");
  CLB_CHECK(m.device != nullptr, "rtcNewDevice failed: ", static_cast<int>(rtcGetDeviceError(nullptr)));
  rtcSetDeviceErrorFunction(m.device, embreeError, &m.errors);

  const auto& mesh = world.mesh;
  CLB_CHECK(mesh.vertices.size() == mesh.uvs.size() && mesh.triangles.size() == mesh.material.size(),
            "inconsistent world mesh");
  RTCGeometry geom = rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                         3 * sizeof(float), mesh.vertices.size()));
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    vb[3 * i] = mesh.vertices[i].x();
    vb[3 * i + 1] = mesh.vertices[i].y();
    vb[3 * i + 2] = mesh.vertices[i].z();
  }
  auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                            3 * sizeof(unsigned), mesh.triangles.size()));
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    for (int k = 0; k < 3; ++k) ib[3 * i + static_cast<std::size_t>(k)] = static_cast<unsigned>(mesh.triangles[i][k]);
  }
  rtcCommitGeometry(geom);
  m.scene = rtcNewScene(m.device);
  rtcSetSceneFlags(m.scene, RTC_SCENE_FLAG_NONE);
  rtcSetSceneBuildQuality(m.scene, RTC_BUILD_QUALITY_MEDIUM);
  rtcAttachGeometry(m.scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(m.scene);

  std::vector<int> texture_level0;
  for (const auto& t : world.textures) texture_level0.push_back(m.pool.add(t));
  // untextured triangles and misses read a 1 x 1 texture with weight 0
  const int blank_level0 = m.pool.add(world::Texture::fromLevel0(1, 1, {0}, false));

  const auto& L = world.lighting;
  const Vec3 to_sun = -L.sun_direction.normalized();
  m.background = static_cast<float>(L.background);
  m.shade.resize(mesh.triangles.size() + 1);
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    const auto& tri = mesh.triangles[i];
    const Vec3 p0 = mesh.vertices[static_cast<std::size_t>(tri[0])].cast<double>();
    const Vec3 p1 = mesh.vertices[static_cast<std::size_t>(tri[1])].cast<double>();
    const Vec3 p2 = mesh.vertices[static_cast<std::size_t>(tri[2])].cast<double>();
    const Eigen::Vector2f& q0 = mesh.uvs[static_cast<std::size_t>(tri[0])];
    const Eigen::Vector2f& q1 = mesh.uvs[static_cast<std::size_t>(tri[1])];
    const Eigen::Vector2f& q2 = mesh.uvs[static_cast<std::size_t>(tri[2])];
    const Vec3 cross = (p1 - p0).cross(p2 - p0);
    const Vec3 n = cross.norm() > 0 ? Vec3(cross.normalized()) : Vec3(0, 0, 1);
    const world::Material& mat = world.materials.at(static_cast<std::size_t>(mesh.material[i]));
    TriangleShade& s = m.shade[i];
    s.s0 = q0.x(), s.t0 = q0.y();
    s.ds1 = q1.x() - q0.x(), s.dt1 = q1.y() - q0.y();
    s.ds2 = q2.x() - q0.x(), s.dt2 = q2.y() - q0.y();
    s.nx = static_cast<float>(n.x()), s.ny = static_cast<float>(n.y()), s.nz = static_cast<float>(n.z());
    s.light_front = static_cast<float>(L.ambient + L.sun_intensity * std::max(0.0, n.dot(to_sun)));
    s.light_back = static_cast<float>(L.ambient + L.sun_intensity * std::max(0.0, -n.dot(to_sun)));
    s.tex_scale = 0.0f;
    s.albedo = mat.albedo;
    s.rho = 0.0f;
    s.level0 = blank_level0;
    s.last_level = 0;
    s.repeat = 0;
    if (mat.texture >= 0) {
      const world::Texture& tex = world.textures.at(static_cast<std::size_t>(mat.texture));
      const auto& l0 = tex.levels[0];
      // texel area over world area of the triangle
      const double uv_area = 0.5 * std::abs(static_cast<double>(s.ds1) * s.dt2 - static_cast<double>(s.dt1) * s.ds2) *
                             l0.width * l0.height;
      const double area = 0.5 * cross.norm();
      s.rho = area > 0 ? static_cast<float>(std::sqrt(uv_area / area)) : 0.0f;
      s.tex_scale = 1.0f / 255.0f;
      s.albedo = 0.0f;
      s.level0 = texture_level0[static_cast<std::size_t>(mat.texture)];
      s.last_level = static_cast<int>(tex.levels.size()) - 1;
      s.repeat = tex.repeat ? -1 : 0;
    }
  }
  TriangleShade& miss = m.shade.back();
  miss = TriangleShade{};
  miss.nz = 1.0f;
  miss.light_front = miss.light_back = 1.0f;
  miss.albedo = m.background;
  miss.level0 = blank_level0;

  const std::vector<Eigen::Vector2f> rays = pixelRays(camera);
  m.tiles_x = (camera.width + kTile - 1) / kTile;
  m.tiles_y = (camera.height + kTile - 1) / kTile;
  m.tile_rays.resize(static_cast<std::size_t>(m.tiles_x) * static_cast<std::size_t>(m.tiles_y));
  for (int ty = 0; ty < m.tiles_y; ++ty) {
    for (int tx = 0; tx < m.tiles_x; ++tx) {
      TileRays& t = m.tile_rays[static_cast<std::size_t>(ty) * static_cast<std::size_t>(m.tiles_x) + static_cast<std::size_t>(tx)];
      for (int k = 0; k < 16; ++k) {
        const int u = tx * kTile + (k & 3), v = ty * kTile + (k >> 2);
        const bool inside = u < camera.width && v < camera.height;
        const Eigen::Vector2f xy =
            inside ? rays[static_cast<std::size_t>(v) * static_cast<std::size_t>(camera.width) + static_cast<std::size_t>(u)]
                   : rays[0];
        t.x[k] = xy.x();
        t.y[k] = xy.y();
        t.valid[k] = inside ? -1 : 0;
      }
    }
  }
  gaussianTable();
}

Renderer::~Renderer() {
  if (impl_->scene) rtcReleaseScene(impl_->scene);
  if (impl_->device) rtcReleaseDevice(impl_->device);
}

RenderStats Renderer::stats() const { return {impl_->errors.load()}; }

namespace {

/// Fills one packet with the rays of a tile seen from the camera at (R, o) = T_w_c.
void setupPacket(const CameraParams& cam, const TileRays& t, const Eigen::Matrix3f& R, const Eigen::Vector3f& o,
                 RTCRayHit16& rh) {
  const float near = static_cast<float>(cam.clip_near), far = static_cast<float>(cam.clip_far);
  for (int k = 0; k < 16; ++k) {
    rh.ray.org_x[k] = o.x();
    rh.ray.org_y[k] = o.y();
    rh.ray.org_z[k] = o.z();
    // the ray direction has unit optical z, so t is the depth z
    rh.ray.dir_x[k] = R(0, 0) * t.x[k] + R(0, 1) * t.y[k] + R(0, 2);
    rh.ray.dir_y[k] = R(1, 0) * t.x[k] + R(1, 1) * t.y[k] + R(1, 2);
    rh.ray.dir_z[k] = R(2, 0) * t.x[k] + R(2, 1) * t.y[k] + R(2, 2);
    rh.ray.tnear[k] = near;
    rh.ray.tfar[k] = far;
    rh.ray.time[k] = 0.0f;
    rh.ray.mask[k] = 0xFFFFFFFFu;
    rh.ray.id[k] = static_cast<unsigned>(k);
    rh.ray.flags[k] = 0;
    rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID[k] = RTC_INVALID_GEOMETRY_ID;
  }
}

}  // namespace

namespace {

/// The triangle constants of 4 lanes (one row of a tile), one vector per field.
struct Tri4 {
  V4f s0, t0, ds1, dt1, ds2, dt2, nx, ny, nz, light_front, light_back, rho, tex_scale, albedo;
  V4i level0, last_level, repeat;

  /// The same triangle in all lanes.
  static Tri4 splat(const TriangleShade& s) {
    const auto f = [](float x) { return V4f{x, x, x, x}; };
    const auto i = [](int x) { return V4i{x, x, x, x}; };
    return {f(s.s0), f(s.t0), f(s.ds1), f(s.dt1), f(s.ds2), f(s.dt2), f(s.nx), f(s.ny), f(s.nz),
            f(s.light_front), f(s.light_back), f(s.rho), f(s.tex_scale), f(s.albedo),
            i(s.level0), i(s.last_level), i(s.repeat)};
  }
  /// Lane k from triangle `index[k]`.
  static Tri4 gather(const TriangleShade* t, const unsigned* index) {
    const TriangleShade &a = t[index[0]], &b = t[index[1]], &c = t[index[2]], &d = t[index[3]];
#define CLB_LANES(field) {a.field, b.field, c.field, d.field}
    return {V4f CLB_LANES(s0), V4f CLB_LANES(t0), V4f CLB_LANES(ds1), V4f CLB_LANES(dt1), V4f CLB_LANES(ds2),
            V4f CLB_LANES(dt2), V4f CLB_LANES(nx), V4f CLB_LANES(ny), V4f CLB_LANES(nz), V4f CLB_LANES(light_front),
            V4f CLB_LANES(light_back), V4f CLB_LANES(rho), V4f CLB_LANES(tex_scale), V4f CLB_LANES(albedo),
            V4i CLB_LANES(level0), V4i CLB_LANES(last_level),
            V4i CLB_LANES(repeat)};
#undef CLB_LANES
  }
};

inline V4f loadV4f(const float* p) {
  V4f v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

/// The level parameters of 4 lanes.
struct Level4 {
  V4f width, height;
  V4i blocks_x, offset;

  static Level4 splat(const QuadPool::Level& l) {
    return {V4f{l.width, l.width, l.width, l.width}, V4f{l.height, l.height, l.height, l.height},
            V4i{l.blocks_x, l.blocks_x, l.blocks_x, l.blocks_x}, V4i{l.offset, l.offset, l.offset, l.offset}};
  }
  /// Lane k from level `index[k]`; one splat when all lanes read the same level.
  static Level4 gather(const QuadPool::Level* levels, V4i index) {
    if (index[0] == index[1] && index[0] == index[2] && index[0] == index[3]) return splat(levels[index[0]]);
    const QuadPool::Level &a = levels[index[0]], &b = levels[index[1]], &c = levels[index[2]], &d = levels[index[3]];
    return {V4f{a.width, b.width, c.width, d.width}, V4f{a.height, b.height, c.height, d.height},
            V4i{a.blocks_x, b.blocks_x, c.blocks_x, d.blocks_x}, V4i{a.offset, b.offset, c.offset, d.offset}};
  }
};

/// a * b for 0 <= a, b < 2^15 (one pmaddwd on SSE2).
inline V4i mulSmall(V4i a, V4i b) {
#if defined(__SSE2__)
  return (V4i)_mm_madd_epi16((__m128i)a, (__m128i)b);
#else
  return a * b;
#endif
}

/// Bilinear samples (0..255) at normalized (s, t) in [0, 1] of the levels `lv`: texel
/// coordinates are fixed point with 8 fractional bits; one quad load per lane.
inline V4f bilinear(const std::uint32_t* quads, const Level4& lv, V4f s, V4f t) {
  // + 256 texels keeps the coordinate positive, so truncation is floor; the entry index
  // is the top-left texel + 1, in [0, w] x [0, h]
  const V4i fx = __builtin_convertvector((s * lv.width + 255.5f) * 256.0f, V4i);
  const V4i fy = __builtin_convertvector((t * lv.height + 255.5f) * 256.0f, V4i);
  const V4i ex = (fx >> 8) - 255, ey = (fy >> 8) - 255;
  const V4i entry = lv.offset + ((mulSmall(ey >> 2, lv.blocks_x) + (ex >> 2)) << 4) + ((ey & 3) << 2) + (ex & 3);
  const V4i quad = {static_cast<int>(quads[entry[0]]), static_cast<int>(quads[entry[1]]),
                    static_cast<int>(quads[entry[2]]), static_cast<int>(quads[entry[3]])};
  const V4f tl = __builtin_convertvector(quad & 255, V4f);
  const V4f tr = __builtin_convertvector((quad >> 8) & 255, V4f);
  const V4f bl = __builtin_convertvector((quad >> 16) & 255, V4f);
  const V4f br = __builtin_convertvector((quad >> 24) & 255, V4f);
  const V4f wx = __builtin_convertvector(fx & 255, V4f) * (1.0f / 256.0f);
  const V4f wy = __builtin_convertvector(fy & 255, V4f) * (1.0f / 256.0f);
  const V4f top = tl + wx * (tr - tl);
  const V4f bottom = bl + wx * (br - bl);
  return top + wy * (bottom - top);
}

}  // namespace

void Renderer::Impl::renderTiles(const CameraParams& cam, const SE3& T_w_c, std::uint64_t seed, Image8& image,
                                 DepthImage* depth, int first_row, int row_step) const {
  const Eigen::Matrix3f R = T_w_c.linear().cast<float>();
  const Eigen::Vector3f o = T_w_c.translation().cast<float>();
  const float inv_f = static_cast<float>(2.0 / (cam.fx() + cam.fy()));
  const float noise_scale = static_cast<float>(cam.noise_sigma);
  const std::vector<float>& gauss = gaussianTable();
  const unsigned miss = static_cast<unsigned>(shade.size() - 1);
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  alignas(64) RTCRayHit16 rh;
  for (int ty = first_row; ty < tiles_y; ty += row_step) {
    for (int tx = 0; tx < tiles_x; ++tx) {
      const TileRays& tile = tile_rays[static_cast<std::size_t>(ty) * static_cast<std::size_t>(tiles_x) + static_cast<std::size_t>(tx)];
      const int* valid = tile.valid;
      setupPacket(cam, tile, R, o, rh);
      rtcIntersect16(valid, scene, &context, &rh);
      // lanes outside the image are not traced and keep the invalid id: they read the miss entry
      unsigned prim[16];
      bool uniform = true;
      for (int k = 0; k < 16; ++k) {
        prim[k] = rh.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID ? miss : rh.hit.primID[k];
        uniform = uniform && prim[k] == prim[0];
      }
      Tri4 tri = Tri4::splat(shade[prim[0]]);
      const std::uint64_t tile_index = static_cast<std::uint64_t>(ty) * static_cast<std::uint64_t>(tiles_x) +
                                       static_cast<std::uint64_t>(tx);
      for (int row = 0; row < 4; ++row) {  // 4 lanes at a time: one row of the tile
        const int k0 = 4 * row;
        if (!uniform) tri = Tri4::gather(shade.data(), prim + k0);
        const V4f z = loadV4f(rh.ray.tfar + k0);
        const V4f dx = loadV4f(rh.ray.dir_x + k0), dy = loadV4f(rh.ray.dir_y + k0), dz = loadV4f(rh.ray.dir_z + k0);
        const V4f ndotd = tri.nx * dx + tri.ny * dy + tri.nz * dz;
        const V4f light = ndotd < 0.0f ? tri.light_front : tri.light_back;
        const V4f b1 = loadV4f(rh.hit.u + k0), b2 = loadV4f(rh.hit.v + k0);
        V4f ts = tri.s0 + b1 * tri.ds1 + b2 * tri.ds2;
        V4f tt = tri.t0 + b1 * tri.dt1 + b2 * tri.dt2;
        const V4f ts_wrapped = ts - floorV(ts), tt_wrapped = tt - floorV(tt);
        ts = ts < 0.0f ? 0.0f : (ts > 1.0f ? 1.0f : ts);
        tt = tt < 0.0f ? 0.0f : (tt > 1.0f ? 1.0f : tt);
        ts = tri.repeat ? ts_wrapped : ts;
        tt = tri.repeat ? tt_wrapped : tt;
        // footprint of the pixel on the surface, in level-0 texels: z / f across the ray,
        // stretched by 1 / cos along the slant (the longer axis, as GPU trilinear
        // filtering does); lod = log2(footprint) = log2(footprint^2) / 2, no roots
        // (cos^2 = ndotd^2 / |d|^2, at least 1e-4)
        const V4f len2 = dx * dx + dy * dy + dz * dz;
        const V4f across = z * inv_f * tri.rho;
        const V4f n2 = ndotd * ndotd, n2_min = 1e-4f * len2;
        const V4f footprint2 = across * across * len2 / (n2 > n2_min ? n2 : n2_min);
        const V4f lod = footprint2 > 1.0f ? 0.5f * fastLog2(footprint2) : 0.0f;
        V4i l0 = __builtin_convertvector(lod, V4i);
        l0 = l0 < tri.last_level ? l0 : tri.last_level;
        const V4f frac = l0 < tri.last_level ? lod - __builtin_convertvector(l0, V4f) : 0.0f;
        // the next level (lanes with frac 0 give exactly level l0's value whatever it reads)
        const V4i l1 = l0 < tri.last_level ? l0 + 1 : l0;
        const V4f va = bilinear(pool.quads.data(), Level4::gather(pool.levels.data(), tri.level0 + l0), ts, tt);
        // lanes with frac 0 take va exactly, so a row of magnified pixels reads one level
        const bool blend = frac[0] > 0.0f || frac[1] > 0.0f || frac[2] > 0.0f || frac[3] > 0.0f;
        const V4f vb =
            blend ? bilinear(pool.quads.data(), Level4::gather(pool.levels.data(), tri.level0 + l1), ts, tt) : va;
        const V4f albedo = (va + frac * (vb - va)) * tri.tex_scale + tri.albedo;
        // noise: counter-based, 64 bits per 4 pixels (12 of each 16 used)
        const std::uint64_t bits = noiseBits(seed, 4 * tile_index + static_cast<std::uint64_t>(row));
        constexpr std::uint64_t kMask = (1u << kGaussBits) - 1u;
        const V4f noise = V4f{gauss[bits & kMask], gauss[(bits >> 16) & kMask], gauss[(bits >> 32) & kMask],
                              gauss[(bits >> 48) & kMask]} * noise_scale;
        V4f value = albedo * light + noise;
        value = value < 0.0f ? 0.0f : (value > 1.0f ? 1.0f : value);
        const V4i q = __builtin_convertvector(value * 255.0f + 0.5f, V4i);
        const int v = ty * kTile + row;
        if (v >= cam.height) break;
        const int u0 = tx * kTile;
        const std::size_t index0 = static_cast<std::size_t>(v) * static_cast<std::size_t>(cam.width) +
                                   static_cast<std::size_t>(u0);
        const int lanes = std::min(4, cam.width - u0);
        if (lanes == 4) {
          using V4u8 = std::uint8_t __attribute__((vector_size(4)));
          const V4u8 bytes = __builtin_convertvector(q, V4u8);
          std::memcpy(&image.pixels[index0], &bytes, 4);
        } else {
          for (int i = 0; i < lanes; ++i) image.pixels[index0 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(q[i]);
        }
        if (depth) {
          for (int i = 0; i < lanes; ++i) depth->z[index0 + static_cast<std::size_t>(i)] = prim[k0 + i] == miss ? 0.0f : z[i];
        }
      }
    }
  }
}

void Renderer::render(const SE3& T_w_c, std::uint64_t noise_seed, Image8& image, DepthImage* depth,
                      int threads) const {
  if (threads < 1) throw InvalidArgument("render: threads must be >= 1");
  const CameraParams& cam = camera_;
  image.width = cam.width;
  image.height = cam.height;
  image.pixels.resize(static_cast<std::size_t>(cam.width) * static_cast<std::size_t>(cam.height));
  if (depth) {
    depth->width = cam.width;
    depth->height = cam.height;
    depth->z.resize(image.pixels.size());
  }
  const int workers = std::min(threads, impl_->tiles_y);
  if (workers == 1) {
    impl_->renderTiles(cam, T_w_c, noise_seed, image, depth, 0, 1);
    return;
  }
  // rows of tiles are dealt round-robin; each tile's result depends only on the tile
  std::vector<std::thread> pool;
  for (int w = 1; w < workers; ++w) {
    pool.emplace_back([&, w] { impl_->renderTiles(cam, T_w_c, noise_seed, image, depth, w, workers); });
  }
  impl_->renderTiles(cam, T_w_c, noise_seed, image, depth, 0, workers);
  for (auto& t : pool) t.join();
}

StereoImages Renderer::renderStereo(const SE3& T_w_cl, Rng& noise_rng, bool with_depth, int threads) const {
  StereoImages out;
  const std::uint64_t seed_left = noise_rng(), seed_right = noise_rng();
  render(T_w_cl, seed_left, out.left, with_depth ? &out.depth : nullptr, threads);
  SE3 T_cl_cr = SE3::Identity();
  T_cl_cr.translation() = Vec3(camera_.baseline, 0.0, 0.0);
  render(T_w_cl * T_cl_cr, seed_right, out.right, nullptr, threads);
  return out;
}

std::uint64_t Renderer::traceOnly(const SE3& T_w_c) const {
  const Eigen::Matrix3f R = T_w_c.linear().cast<float>();
  const Eigen::Vector3f o = T_w_c.translation().cast<float>();
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  alignas(64) RTCRayHit16 rh;
  std::uint64_t hits = 0;
  for (const TileRays& tile : impl_->tile_rays) {
    setupPacket(camera_, tile, R, o, rh);
    rtcIntersect16(tile.valid, impl_->scene, &context, &rh);
    for (int k = 0; k < 16; ++k) hits += (tile.valid[k] && rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID);
  }
  return hits;
}

}  // namespace clb::render
