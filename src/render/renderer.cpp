#include "clbench/render/renderer.hpp"

#include <embree3/rtcore.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <string>
#if defined(__x86_64__)
#include <immintrin.h>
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
    const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,  -2.759285104469687e+02,
                        1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
    const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                        6.680131188771972e+01, -1.328068155288572e+01};
    const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                        -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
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
    for (std::size_t i = 0; i < t.size(); ++i)
      t[i] = static_cast<float>(inverse((static_cast<double>(i) + 0.5) / n));
    return t;
  }();
  return table;
}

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
      const std::size_t offset = quads.size();
      if (bx >= 32768 || by >= 32768 ||
          offset + 16u * static_cast<std::size_t>(bx) * static_cast<std::size_t>(by) >=
              (std::size_t{1} << 31)) {
        throw InvalidArgument("renderer: a texture of " + std::to_string(lv.width) + " x " +
                              std::to_string(lv.height) +
                              " texels is too large (at most 131000 a side, 2^31 in all)");
      }
      levels.push_back({static_cast<float>(lv.width), static_cast<float>(lv.height), bx,
                        static_cast<int>(offset)});
      quads.resize(offset + 16u * static_cast<std::size_t>(bx) * static_cast<std::size_t>(by), 0u);
      // texel column (row) of entry column (row) i - 1, after wrap or clamp; i runs to w + 1
      const auto edge = [&](int i, int n) {
        return t.repeat ? (i + n) % n : std::clamp(i, 0, n - 1);
      };
      std::vector<int> col(static_cast<std::size_t>(ew) + 1);
      for (int i = 0; i <= ew; ++i) col[static_cast<std::size_t>(i)] = edge(i - 1, lv.width);
      for (int j = 0; j < eh; ++j) {
        const std::uint8_t* r0 = &lv.texels[static_cast<std::size_t>(edge(j - 1, lv.height)) *
                                            static_cast<std::size_t>(lv.width)];
        const std::uint8_t* r1 = &lv.texels[static_cast<std::size_t>(edge(j, lv.height)) *
                                            static_cast<std::size_t>(lv.width)];
        std::uint32_t* block_row =
            &quads[offset + static_cast<std::size_t>(j >> 2) * static_cast<std::size_t>(bx) * 16u +
                   static_cast<std::size_t>((j & 3) << 2)];
        for (int i = 0; i < ew; ++i) {
          const auto x0 = static_cast<std::size_t>(col[static_cast<std::size_t>(i)]);
          const auto x1 = static_cast<std::size_t>(col[static_cast<std::size_t>(i) + 1]);
          block_row[static_cast<std::size_t>(i >> 2) * 16u + static_cast<std::size_t>(i & 3)] =
              std::uint32_t{r0[x0]} | std::uint32_t{r0[x1]} << 8 | std::uint32_t{r1[x0]} << 16 |
              std::uint32_t{r1[x1]} << 24;
        }
      }
    }
    return first;
  }
};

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
  int repeat;  // -1: coordinates wrap, 0: they clamp
};

void embreeError(void* user, RTCError code, const char* message) {
  auto* counter = static_cast<std::atomic<std::uint64_t>*>(user);
  counter->fetch_add(1);
  log::warning("embree error ", static_cast<int>(code), ": ", message ? message : "");
}

/// What the tile kernels read: the scene and the per-camera rays.
struct SceneData {
  RTCScene scene = nullptr;
  QuadPool pool;                     // the world's textures
  std::vector<TriangleShade> shade;  // per triangle, then the entry for misses
  std::vector<TileRays> tile_rays;   // per tile, row-major tiles
  int tiles_x = 0;
  int tiles_y = 0;
};

// The tile kernels, compiled once per instruction set from the same source: baseline
// x86-64 (SSE2, 4 lanes), AVX2 (8 lanes) and AVX-512 (16 lanes), the widest the CPU has
// chosen at run time. Every floating-point operation is the same IEEE operation in all
// of them, so the bytes are the same: hence fp-contract=off (GCC's C++ default fuses
// a * b + c into FMA where the target has it, as AVX-512 does).
#pragma GCC push_options
#pragma GCC optimize("fp-contract=off")
namespace baseline {
#define CLB_RENDER_LANES 4
#include "shade_tiles.inc"
#undef CLB_RENDER_LANES
}  // namespace baseline
#if defined(__x86_64__)
#pragma GCC push_options
#pragma GCC target("avx2")
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"  // 32-byte vectors between inlined helpers
namespace avx2 {
#define CLB_RENDER_LANES 8
#include "shade_tiles.inc"
#undef CLB_RENDER_LANES
}  // namespace avx2
#pragma GCC pop_options
#pragma GCC push_options
#pragma GCC target("avx512f,avx512dq,avx512bw")
namespace avx512 {
#define CLB_RENDER_LANES 16
#include "shade_tiles.inc"
#undef CLB_RENDER_LANES
}  // namespace avx512
#pragma GCC diagnostic pop
#pragma GCC pop_options
#endif
#pragma GCC pop_options

}  // namespace

struct Renderer::Impl {
  RTCDevice device = nullptr;
  std::atomic<std::uint64_t> errors{0};
  SceneData data;
  decltype(&baseline::renderTiles) render_tiles = baseline::renderTiles;
  decltype(&baseline::traceTiles) trace_tiles = baseline::traceTiles;
};

Renderer::Renderer(const world::World& world, const sensors::CameraParams& camera, Isa isa)
    : impl_(std::make_unique<Impl>()), camera_(camera) {
  if (camera.width < 1 || camera.height < 1 || camera.fx() <= 0 || camera.fy() <= 0 ||
      !(camera.clip_far > camera.clip_near) || camera.clip_near <= 0) {
    throw InvalidArgument("camera '" + camera.name +
                          "': needs a positive size, focal lengths and clip range");
  }
  Impl& m = *impl_;
#if defined(__x86_64__)
  const bool avx512_ok = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
                         __builtin_cpu_supports("avx512bw");
  if ((isa == Isa::kBest || isa == Isa::kAvx512) && avx512_ok) {
    m.render_tiles = avx512::renderTiles;
    m.trace_tiles = avx512::traceTiles;
  } else if (isa != Isa::kBaseline && __builtin_cpu_supports("avx2")) {
    m.render_tiles = avx2::renderTiles;
    m.trace_tiles = avx2::traceTiles;
  }
#else
  (void)isa;  // only the baseline kernel is built
#endif
  SceneData& d = m.data;
  m.device = rtcNewDevice("threads=1");
  CLB_CHECK(m.device != nullptr,
            "rtcNewDevice failed: ", static_cast<int>(rtcGetDeviceError(nullptr)));
  rtcSetDeviceErrorFunction(m.device, embreeError, &m.errors);

  const auto& mesh = world.mesh;
  CLB_CHECK(
      mesh.vertices.size() == mesh.uvs.size() && mesh.triangles.size() == mesh.material.size(),
      "inconsistent world mesh");
  RTCGeometry geom = rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), mesh.vertices.size()));
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    vb[3 * i] = mesh.vertices[i].x();
    vb[3 * i + 1] = mesh.vertices[i].y();
    vb[3 * i + 2] = mesh.vertices[i].z();
  }
  auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0,
                                                            RTC_FORMAT_UINT3, 3 * sizeof(unsigned),
                                                            mesh.triangles.size()));
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    for (int k = 0; k < 3; ++k)
      ib[3 * i + static_cast<std::size_t>(k)] = static_cast<unsigned>(mesh.triangles[i][k]);
  }
  rtcCommitGeometry(geom);
  d.scene = rtcNewScene(m.device);
  rtcSetSceneFlags(d.scene, RTC_SCENE_FLAG_NONE);
  rtcSetSceneBuildQuality(d.scene, RTC_BUILD_QUALITY_MEDIUM);
  rtcAttachGeometry(d.scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(d.scene);

  std::size_t entries = 16;  // and the blank texture's
  for (const auto& t : world.textures) {
    for (const auto& l : t.levels) {
      entries += 16u * static_cast<std::size_t>((l.width + 4) / 4) *
                 static_cast<std::size_t>((l.height + 4) / 4);
    }
  }
  d.pool.quads.reserve(entries);
  std::vector<int> texture_level0;
  for (const auto& t : world.textures) texture_level0.push_back(d.pool.add(t));
  // untextured triangles and misses read a 1 x 1 texture with weight 0
  const int blank_level0 = d.pool.add(world::Texture::fromLevel0(1, 1, {0}, false));

  const auto& L = world.lighting;
  const float background = static_cast<float>(L.background);
  const Vec3 to_sun = -L.sun_direction.normalized();
  d.shade.resize(mesh.triangles.size() + 1);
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
    TriangleShade& s = d.shade[i];
    s.s0 = q0.x(), s.t0 = q0.y();
    s.ds1 = q1.x() - q0.x(), s.dt1 = q1.y() - q0.y();
    s.ds2 = q2.x() - q0.x(), s.dt2 = q2.y() - q0.y();
    s.nx = static_cast<float>(n.x()), s.ny = static_cast<float>(n.y()),
    s.nz = static_cast<float>(n.z());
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
      const double uv_area =
          0.5 * std::abs(static_cast<double>(s.ds1) * s.dt2 - static_cast<double>(s.dt1) * s.ds2) *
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
  TriangleShade& miss = d.shade.back();
  miss = TriangleShade{};
  miss.nz = 1.0f;
  miss.light_front = miss.light_back = 1.0f;
  miss.albedo = background;
  miss.level0 = blank_level0;

  const std::vector<Eigen::Vector2f> rays = sensors::pixelRays(camera);
  d.tiles_x = (camera.width + kTile - 1) / kTile;
  d.tiles_y = (camera.height + kTile - 1) / kTile;
  d.tile_rays.resize(static_cast<std::size_t>(d.tiles_x) * static_cast<std::size_t>(d.tiles_y));
  for (int ty = 0; ty < d.tiles_y; ++ty) {
    for (int tx = 0; tx < d.tiles_x; ++tx) {
      TileRays& t = d.tile_rays[static_cast<std::size_t>(ty) * static_cast<std::size_t>(d.tiles_x) +
                                static_cast<std::size_t>(tx)];
      for (int k = 0; k < 16; ++k) {
        const int u = tx * kTile + (k & 3), v = ty * kTile + (k >> 2);
        const bool inside = u < camera.width && v < camera.height;
        const Eigen::Vector2f xy =
            inside ? rays[static_cast<std::size_t>(v) * static_cast<std::size_t>(camera.width) +
                          static_cast<std::size_t>(u)]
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
  if (impl_->data.scene) rtcReleaseScene(impl_->data.scene);
  if (impl_->device) rtcReleaseDevice(impl_->device);
}

RenderStats Renderer::stats() const { return {impl_->errors.load()}; }

void Renderer::render(const SE3& T_w_c, std::uint64_t noise_seed, sensors::Image8& image,
                      sensors::DepthImage* depth, int threads) const {
  if (threads < 1) throw InvalidArgument("render: threads must be >= 1");
  const sensors::CameraParams& cam = camera_;
  image.width = cam.width;
  image.height = cam.height;
  image.pixels.resize(static_cast<std::size_t>(cam.width) * static_cast<std::size_t>(cam.height));
  if (depth) {
    depth->width = cam.width;
    depth->height = cam.height;
    depth->z.resize(image.pixels.size());
  }
  const int workers = std::min(threads, impl_->data.tiles_y);
  if (workers == 1) {
    impl_->render_tiles(impl_->data, cam, T_w_c, noise_seed, image, depth, 0, 1);
    return;
  }
  // rows of tiles are dealt round-robin; each tile's result depends only on the tile
  std::vector<std::thread> pool;
  for (int w = 1; w < workers; ++w) {
    pool.emplace_back([&, w] {
      impl_->render_tiles(impl_->data, cam, T_w_c, noise_seed, image, depth, w, workers);
    });
  }
  impl_->render_tiles(impl_->data, cam, T_w_c, noise_seed, image, depth, 0, workers);
  for (auto& t : pool) t.join();
}

SE3 Renderer::rightCameraPose(const SE3& T_w_cl) const {
  SE3 T_cl_cr = SE3::Identity();
  T_cl_cr.translation() = Vec3(camera_.baseline, 0.0, 0.0);
  return T_w_cl * T_cl_cr;
}

sensors::StereoImages Renderer::renderStereo(const SE3& T_w_cl, Rng& noise_rng, bool with_depth,
                                             int threads) const {
  sensors::StereoImages out;
  const std::uint64_t seed_left = noise_rng(), seed_right = noise_rng();
  render(T_w_cl, seed_left, out.left, with_depth ? &out.depth : nullptr, threads);
  render(rightCameraPose(T_w_cl), seed_right, out.right, nullptr, threads);
  return out;
}

sensors::StereoCapture renderStereoOnDemand(std::shared_ptr<const Renderer> renderer,
                                            const SE3& T_w_cl, Rng& noise_rng, int threads) {
  CLB_CHECK(renderer != nullptr, "renderStereoOnDemand without a renderer");
  const std::uint64_t seed_left = noise_rng(), seed_right = noise_rng();  // as renderStereo
  sensors::Image8 left;
  renderer->render(T_w_cl, seed_left, left, nullptr, threads);
  const SE3 T_w_cr = renderer->rightCameraPose(T_w_cl);
  return sensors::StereoCapture(std::move(left),
                                [renderer = std::move(renderer), T_w_cr, seed_right, threads] {
                                  sensors::Image8 right;
                                  renderer->render(T_w_cr, seed_right, right, nullptr, threads);
                                  return right;
                                });
}

std::uint64_t Renderer::traceOnly(const SE3& T_w_c) const {
  return impl_->trace_tiles(impl_->data, camera_, T_w_c);
}

}  // namespace clb::render
