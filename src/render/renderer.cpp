#include "clbench/render/renderer.hpp"

#include <embree3/rtcore.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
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

/// log2 for positive x, accurate to about 0.01 (enough to pick mip levels).
inline float fastLog2(float x) {
  std::uint32_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  const float e = static_cast<float>(static_cast<int>((bits >> 23) & 255u) - 127);
  bits = (bits & 0x007fffffu) | 0x3f800000u;
  float m;
  std::memcpy(&m, &bits, sizeof m);
  return e + (-0.34484843f * m + 2.02466578f) * m - 1.67487759f;
}

/// One mip level stored in 8 x 8 texel blocks of 64 bytes (one cache line each), so a
/// bilinear footprint and a 4 x 4 pixel tile touch few lines and pages.
struct Level {
  std::vector<std::uint8_t> blocks;
  int width;           // texels
  int height;
  int blocks_x;        // blocks per block row
  float fwidth;
  float fheight;
};

Level blockedLevel(const world::Texture::Level& l) {
  Level out;
  out.width = l.width;
  out.height = l.height;
  out.fwidth = static_cast<float>(l.width);
  out.fheight = static_cast<float>(l.height);
  out.blocks_x = (l.width + 7) / 8;
  const int blocks_y = (l.height + 7) / 8;
  out.blocks.assign(static_cast<std::size_t>(out.blocks_x) * static_cast<std::size_t>(blocks_y) * 64u, 0);
  for (int y = 0; y < l.height; ++y) {
    for (int x = 0; x < l.width; ++x) {
      out.blocks[(static_cast<std::size_t>(y >> 3) * static_cast<std::size_t>(out.blocks_x) +
                  static_cast<std::size_t>(x >> 3)) * 64u + static_cast<std::size_t>(((y & 7) << 3) | (x & 7))] =
          l.texels[static_cast<std::size_t>(y) * static_cast<std::size_t>(l.width) + static_cast<std::size_t>(x)];
    }
  }
  return out;
}

/// The numbers of a level that the sampler needs, packed so that two adjacent levels
/// load as vectors.
struct LevelInfo {
  float fwidth;
  float fheight;
  int width;
  int height;
  int blocks_x;
  int unused = 0;
  const std::uint8_t* blocks;
};

struct TextureView {
  std::vector<Level> levels;
  std::vector<LevelInfo> info;  // one per level, pointing into `levels`
  bool repeat = false;
};

/// floor() for |x| < 2^31 without a library call.
inline int floorToInt(float x) {
  const int i = static_cast<int>(x);
  return i - (x < static_cast<float>(i));
}

using V4f = float __attribute__((vector_size(16)));
using V4i = int __attribute__((vector_size(16)));

/// A trilinear texture lookup split in two, so that the texel loads of all 16 lanes of
/// a tile are in flight together: `prepareTrilinear` computes the texel offsets and
/// weights, `finishTrilinear` loads and blends.
struct TexelFetch {
  const std::uint8_t* a;  // level floor(lod)
  const std::uint8_t* b;  // the next level (or the same)
  V4i left;               // offsets (a top, a bottom, b top, b bottom) of the left texels
  V4i right;              // and of the right texels
  V4f weights;            // (x on a, y on a, x on b, y on b), in [0, 1)
  float frac;             // blend of b over a
};

/// Bilinear on levels `a` and `b` at normalized (s, t). The two levels' x and y run side
/// by side in 4-wide vectors (SSE2 on x86-64): lanes (x on a, y on a, x on b, y on b).
/// Texel coordinates are fixed point with 8 fractional bits.
inline void prepareTrilinear(const LevelInfo& a, const LevelInfo& b, float frac, bool repeat, float s, float t,
                             TexelFetch& f) {
  if (repeat) {  // wrap to [0, 1) first
    s -= static_cast<float>(floorToInt(s));
    t -= static_cast<float>(floorToInt(t));
  } else {
    s = std::clamp(s, 0.0f, 1.0f);
    t = std::clamp(t, 0.0f, 1.0f);
  }
  const V4f st = {s, t, s, t};
  const V4f dim = {a.fwidth, a.fheight, b.fwidth, b.fheight};
  // + 256 texels keeps the coordinate positive, so truncation is floor
  const V4i fixed = __builtin_convertvector((st * dim + 255.5f) * 256.0f, V4i);
  V4i p0 = (fixed >> 8) - 256;
  const V4i last = V4i{a.width, a.height, b.width, b.height} - 1;
  V4i p1;
  if (repeat) {
    p0 = p0 < 0 ? last : (p0 > last ? last : p0);
    p1 = p0 == last ? V4i{0, 0, 0, 0} : p0 + 1;
  } else {
    p1 = p0 + 1 > last ? last : p0 + 1;
    p0 = p0 < 0 ? V4i{0, 0, 0, 0} : p0;
  }
  // blocked offsets: x part (x >> 3) * 64 + (x & 7), y part (y >> 3) * blocks_x * 64 + (y & 7) * 8
  const V4i xs = {p0[0], p1[0], p0[2], p1[2]};
  const V4i ys = {p0[1], p1[1], p0[3], p1[3]};
  const V4i bx = {a.blocks_x, a.blocks_x, b.blocks_x, b.blocks_x};
  const V4i xpart = ((xs >> 3) << 6) | (xs & 7);
  const V4i ypart = (ys >> 3) * (bx << 6) + ((ys & 7) << 3);
  f.a = a.blocks;
  f.b = b.blocks;
  f.left = V4i{xpart[0], xpart[0], xpart[2], xpart[2]} + ypart;
  f.right = V4i{xpart[1], xpart[1], xpart[3], xpart[3]} + ypart;
  f.weights = __builtin_convertvector(fixed & 255, V4f) * (1.0f / 256.0f);
  f.frac = frac;
}

inline float finishTrilinear(const TexelFetch& f) {
  const V4f left = {static_cast<float>(f.a[f.left[0]]), static_cast<float>(f.a[f.left[1]]),
                    static_cast<float>(f.b[f.left[2]]), static_cast<float>(f.b[f.left[3]])};
  const V4f right = {static_cast<float>(f.a[f.right[0]]), static_cast<float>(f.a[f.right[1]]),
                     static_cast<float>(f.b[f.right[2]]), static_cast<float>(f.b[f.right[3]])};
  const V4f wx = {f.weights[0], f.weights[0], f.weights[2], f.weights[2]};
  const V4f rows = left + wx * (right - left);  // (top a, bottom a, top b, bottom b)
  const float va = rows[0] + f.weights[1] * (rows[1] - rows[0]);
  const float vb = rows[2] + f.weights[3] * (rows[3] - rows[2]);
  return (va + f.frac * (vb - va)) * (1.0f / 255.0f);
}

/// The 16 rays of one 4 x 4 tile in the optical frame, (x/z, y/z), structure of arrays so
/// that the rotation into the world vectorizes; lanes outside the image are invalid.
struct alignas(64) TileRays {
  float x[16];
  float y[16];
  int valid[16];
};

/// What the shader needs of a triangle.
struct TriangleShade {
  float s0, t0, ds1, dt1, ds2, dt2;  // texture coordinates at vertex 0, and edges to 1 and 2
  float nx, ny, nz;                  // unit geometric normal
  float light_front, light_back;     // ambient + sun term on each side
  float rho;                         // level-0 texels per metre on this triangle
  float albedo;                      // when texture < 0
  int texture;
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
  std::vector<TextureView> views;  // the world's textures, blocked
  std::vector<TriangleShade> shade;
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

  for (const auto& t : world.textures) {
    TextureView view;
    view.repeat = t.repeat;
    for (const auto& l : t.levels) view.levels.push_back(blockedLevel(l));
    for (const Level& l : view.levels) {
      view.info.push_back({l.fwidth, l.fheight, l.width, l.height, l.blocks_x, 0, l.blocks.data()});
    }
    m.views.push_back(std::move(view));
  }

  const auto& L = world.lighting;
  const Vec3 to_sun = -L.sun_direction.normalized();
  m.background = static_cast<float>(L.background);
  m.shade.resize(mesh.triangles.size());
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
    s.texture = mat.texture;
    s.albedo = mat.albedo;
    s.rho = 0.0f;
    if (mat.texture >= 0) {
      const auto& l0 = world.textures.at(static_cast<std::size_t>(mat.texture)).levels[0];
      // texel area over world area of the triangle
      const double uv_area = 0.5 * std::abs(static_cast<double>(s.ds1) * s.dt2 - static_cast<double>(s.dt1) * s.ds2) *
                             l0.width * l0.height;
      const double area = 0.5 * cross.norm();
      s.rho = area > 0 ? static_cast<float>(std::sqrt(uv_area / area)) : 0.0f;
    }
  }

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

void Renderer::Impl::renderTiles(const CameraParams& cam, const SE3& T_w_c, std::uint64_t seed, Image8& image,
                                 DepthImage* depth, int first_row, int row_step) const {
  const Eigen::Matrix3f R = T_w_c.linear().cast<float>();
  const Eigen::Vector3f o = T_w_c.translation().cast<float>();
  const float inv_f = static_cast<float>(2.0 / (cam.fx() + cam.fy()));
  const float noise_scale = static_cast<float>(cam.noise_sigma);
  const std::vector<float>& gauss = gaussianTable();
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
      // noise of this tile: counter-based, 64 bits per 4 pixels (12 of each 16 used)
      const std::uint64_t tile_index = static_cast<std::uint64_t>(ty) * static_cast<std::uint64_t>(tiles_x) +
                                       static_cast<std::uint64_t>(tx);
      std::uint64_t bits = 0;
      alignas(64) TexelFetch fetch[16];
      float albedo[16], light[16], zdepth[16], noise[16];
      bool textured[16];
      // pass 1: everything up to the texel offsets
      for (int k = 0; k < 16; ++k) {
        if ((k & 3) == 0) bits = noiseBits(seed, 4 * tile_index + static_cast<std::uint64_t>(k >> 2));
        noise[k] = noise_scale * gauss[static_cast<std::size_t>(bits & ((1u << kGaussBits) - 1u))];
        bits >>= 16;
        textured[k] = false;
        albedo[k] = background;
        light[k] = 1.0f;
        zdepth[k] = 0.0f;
        if (!valid[k] || rh.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID) continue;
        const TriangleShade& s = shade[rh.hit.primID[k]];
        const float z = rh.ray.tfar[k];
        const float dx = rh.ray.dir_x[k], dy = rh.ray.dir_y[k], dz = rh.ray.dir_z[k];
        const float ndotd = s.nx * dx + s.ny * dy + s.nz * dz;
        zdepth[k] = z;
        light[k] = ndotd < 0.0f ? s.light_front : s.light_back;
        albedo[k] = s.albedo;
        if (s.texture < 0) continue;
        const TextureView& tex = views[static_cast<std::size_t>(s.texture)];
        const float b1 = rh.hit.u[k], b2 = rh.hit.v[k];
        const float ts = s.s0 + b1 * s.ds1 + b2 * s.ds2, tt = s.t0 + b1 * s.dt1 + b2 * s.dt2;
        // footprint of the pixel on the surface, in level-0 texels: z / f across the ray,
        // stretched by 1 / cos along the slant (the longer axis, as GPU trilinear
        // filtering does); lod = log2(footprint) = log2(footprint^2) / 2, no roots
        // (cos^2 = ndotd^2 / |d|^2, at least 1e-4)
        const float len2 = dx * dx + dy * dy + dz * dz;
        const float across = z * inv_f * s.rho;
        const float footprint2 = across * across * len2 / std::max(1e-4f * len2, ndotd * ndotd);
        const float lod = footprint2 > 1.0f ? 0.5f * fastLog2(footprint2) : 0.0f;
        const int last = static_cast<int>(tex.info.size()) - 1;
        const int l0 = std::min(static_cast<int>(lod), last);
        const float frac = l0 < last ? lod - static_cast<float>(l0) : 0.0f;
        // magnified (frac 0): the "next" level is level l0 again, whose texels are cached
        const int l1 = frac > 0.0f ? l0 + 1 : l0;
        prepareTrilinear(tex.info[static_cast<std::size_t>(l0)], tex.info[static_cast<std::size_t>(l1)], frac,
                         tex.repeat, ts, tt, fetch[k]);
        textured[k] = true;
      }
      // pass 2: texel loads of all lanes, blend, light, noise
      for (int k = 0; k < 16; ++k) {
        if (!valid[k]) continue;
        const float a = textured[k] ? finishTrilinear(fetch[k]) : albedo[k];
        const float value = std::clamp(a * light[k] + noise[k], 0.0f, 1.0f);
        const int u = tx * kTile + (k & 3), v = ty * kTile + (k >> 2);
        const std::size_t index = static_cast<std::size_t>(v) * static_cast<std::size_t>(cam.width) +
                                  static_cast<std::size_t>(u);
        image.pixels[index] = static_cast<std::uint8_t>(value * 255.0f + 0.5f);
        if (depth) depth->z[index] = zdepth[k];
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
