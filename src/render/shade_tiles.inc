// The tile kernels of the renderer. renderer.cpp includes this file once per
// instruction set, each time inside its own namespace and with CLB_RENDER_LANES (4 or 8)
// lanes per vector: a tile is shaded 4 or 8 pixels (one or two tile rows) at a time.
// Every pixel goes through the same IEEE operations whatever the width. Not a header:
// no include guard on purpose.

constexpr int kLanes = CLB_RENDER_LANES;
using VF = float __attribute__((vector_size(4 * kLanes)));
using VI = int __attribute__((vector_size(4 * kLanes)));

/// 64 random bits for counter `n` of the frame with seed `seed` (splitmix64 finalizer of
/// seed + golden-ratio multiple of n): independent of the order in which tiles are drawn.
inline std::uint64_t noiseBits(std::uint64_t seed, std::uint64_t n) {
  std::uint64_t z = seed + (n + 1) * 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/// log2 for positive x, accurate to about 0.01 (enough to pick mip levels).
inline VF fastLog2(VF x) {
  const VI bits = (VI)x;  // the same bits
  const VF e = __builtin_convertvector(((bits >> 23) & 255) - 127, VF);
  const VI mbits = (bits & 0x007fffff) | 0x3f800000;
  const VF m = (VF)mbits;
  return e + (-0.34484843f * m + 2.02466578f) * m - 1.67487759f;
}

/// floor() for |x| < 2^31.
inline VF floorV(VF x) {
  const VF f = __builtin_convertvector(__builtin_convertvector(x, VI), VF);
  return x < f ? f - 1.0f : f;
}

inline VF loadVF(const float* p) {
  VF v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

/// Bit k set when lane k of the comparison result `mask` is true (-1).
inline int laneBits(VI mask) {
#if CLB_RENDER_LANES == 16
  return _mm512_movepi32_mask((__m512i)mask);
#elif CLB_RENDER_LANES == 8
  return _mm256_movemask_ps((__m256)mask);
#elif defined(__SSE2__)
  return _mm_movemask_ps((__m128)mask);
#else
  int bits = 0;
  for (int k = 0; k < kLanes; ++k) bits |= (mask[k] != 0) << k;
  return bits;
#endif
}
constexpr int kAllLanes = (1 << kLanes) - 1;

/// Lane k = the 32-bit word `table[index[k]]` (one gather instruction where there is one).
template <class V>
inline V gather32(const void* table, VI index) {
#if CLB_RENDER_LANES == 16
  // the masked forms, from zero: GCC 12 warns of the plain ones' undefined start value
  return (V)_mm512_mask_i32gather_epi32(_mm512_setzero_si512(), 0xFFFF, (__m512i)index, table, 4);
#elif CLB_RENDER_LANES == 8
  return (V)_mm256_mask_i32gather_epi32(_mm256_setzero_si256(), static_cast<const int*>(table),
                                        (__m256i)index, _mm256_set1_epi32(-1), 4);
#else
  V v;
  const auto* words = static_cast<const std::uint32_t*>(table);
  for (int k = 0; k < kLanes; ++k)
    std::memcpy(&v[k], &words[index[k]], 4);  // the same bits, as the gather
  return v;
#endif
}

/// Lane k = field `m` of `items[index[k]]`, for T made of 32-bit fields; `index` the
/// items' indices times their size in words (TriV, LevelV).
template <class V, class T, class M>
inline V lanes(const T* items, VI word_index, M T::*m) {
  static_assert(sizeof(T) % 4 == 0 && sizeof(items->*m) == 4);
  return gather32<V>(&(items->*m), word_index);
}
template <class T>
constexpr int kWords = static_cast<int>(sizeof(T) / 4);

/// Sets the fields of a packet that are the same for every tile of a frame (Embree
/// writes only tfar and the hit of a packet).
void initPacket(const sensors::CameraParams& cam, const Eigen::Vector3f& o, RTCRayHit16& rh) {
  const float near = static_cast<float>(cam.clip_near);
  for (int k = 0; k < 16; ++k) {
    rh.ray.org_x[k] = o.x();
    rh.ray.org_y[k] = o.y();
    rh.ray.org_z[k] = o.z();
    rh.ray.tnear[k] = near;
    rh.ray.time[k] = 0.0f;
    rh.ray.mask[k] = 0xFFFFFFFFu;
    rh.ray.id[k] = static_cast<unsigned>(k);
    rh.ray.flags[k] = 0;
  }
}

/// Sets the rays of a tile seen from the camera with rotation R (of T_w_c) in a packet
/// prepared by initPacket.
void setupPacket(const sensors::CameraParams& cam, const TileRays& t, const Eigen::Matrix3f& R,
                 RTCRayHit16& rh) {
  const float far = static_cast<float>(cam.clip_far);
  for (int k = 0; k < 16; ++k) {
    // the ray direction has unit optical z, so t is the depth z
    rh.ray.dir_x[k] = R(0, 0) * t.x[k] + R(0, 1) * t.y[k] + R(0, 2);
    rh.ray.dir_y[k] = R(1, 0) * t.x[k] + R(1, 1) * t.y[k] + R(1, 2);
    rh.ray.dir_z[k] = R(2, 0) * t.x[k] + R(2, 1) * t.y[k] + R(2, 2);
    rh.ray.tfar[k] = far;
    rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID[k] = RTC_INVALID_GEOMETRY_ID;
    // Embree writes u, v only on a hit: misses (shaded through the same code) must not
    // read what an earlier tile or the stack left there (a NaN became a texel index)
    rh.hit.u[k] = 0.0f;
    rh.hit.v[k] = 0.0f;
  }
}

/// The triangle constants of the lanes, one vector per field.
struct TriV {
  VF s0, t0, ds1, dt1, ds2, dt2, nx, ny, nz, light_front, light_back, rho, tex_scale, albedo;
  VI level0, last_level, repeat;

  /// The same triangle in all lanes.
  static TriV splat(const TriangleShade& s) {
    const VF f{};
    const VI i{};
    return {f + s.s0,         f + s.t0,    f + s.ds1,       f + s.dt1,    f + s.ds2,
            f + s.dt2,        f + s.nx,    f + s.ny,        f + s.nz,     f + s.light_front,
            f + s.light_back, f + s.rho,   f + s.tex_scale, f + s.albedo, i + s.level0,
            i + s.last_level, i + s.repeat};
  }
  /// Lane k from triangle `prim[k]`.
  static TriV gather(const TriangleShade* t, const unsigned* prim) {
    using S = TriangleShade;
    VI index;
    std::memcpy(&index, prim, sizeof index);
    index *= kWords<S>;
    return {lanes<VF>(t, index, &S::s0),         lanes<VF>(t, index, &S::t0),
            lanes<VF>(t, index, &S::ds1),        lanes<VF>(t, index, &S::dt1),
            lanes<VF>(t, index, &S::ds2),        lanes<VF>(t, index, &S::dt2),
            lanes<VF>(t, index, &S::nx),         lanes<VF>(t, index, &S::ny),
            lanes<VF>(t, index, &S::nz),         lanes<VF>(t, index, &S::light_front),
            lanes<VF>(t, index, &S::light_back), lanes<VF>(t, index, &S::rho),
            lanes<VF>(t, index, &S::tex_scale),  lanes<VF>(t, index, &S::albedo),
            lanes<VI>(t, index, &S::level0),     lanes<VI>(t, index, &S::last_level),
            lanes<VI>(t, index, &S::repeat)};
  }
};

/// The level parameters of the lanes.
struct LevelV {
  VF width, height;
  VI blocks_x, offset;

  /// Lane k from level `index[k]`; one splat when all lanes read the same level.
  static LevelV gather(const QuadPool::Level* levels, VI index) {
    if (laneBits(index == index[0]) == kAllLanes) {
      const QuadPool::Level& l = levels[index[0]];
      return {VF{} + l.width, VF{} + l.height, VI{} + l.blocks_x, VI{} + l.offset};
    }
    using L = QuadPool::Level;
    const VI u = index * kWords<L>;
    return {lanes<VF>(levels, u, &L::width), lanes<VF>(levels, u, &L::height),
            lanes<VI>(levels, u, &L::blocks_x), lanes<VI>(levels, u, &L::offset)};
  }
};

/// a * b for 0 <= a, b < 2^15 (one pmaddwd).
inline VI mulSmall(VI a, VI b) {
#if CLB_RENDER_LANES == 16
  return (VI)_mm512_madd_epi16((__m512i)a, (__m512i)b);
#elif CLB_RENDER_LANES == 8
  return (VI)_mm256_madd_epi16((__m256i)a, (__m256i)b);
#elif defined(__SSE2__)
  return (VI)_mm_madd_epi16((__m128i)a, (__m128i)b);
#else
  return a * b;
#endif
}

/// Bilinear samples (0..255) at normalized (s, t) in [0, 1] of the levels `lv`: texel
/// coordinates are fixed point with 8 fractional bits; one quad load per lane.
inline VF bilinear(const std::uint32_t* quads, const LevelV& lv, VF s, VF t) {
  // + 256 texels keeps the coordinate positive, so truncation is floor; the entry index
  // is the top-left texel + 1, in [0, w] x [0, h]
  const VI fx = __builtin_convertvector((s * lv.width + 255.5f) * 256.0f, VI);
  const VI fy = __builtin_convertvector((t * lv.height + 255.5f) * 256.0f, VI);
  const VI ex = (fx >> 8) - 255, ey = (fy >> 8) - 255;
  const VI entry =
      lv.offset + ((mulSmall(ey >> 2, lv.blocks_x) + (ex >> 2)) << 4) + ((ey & 3) << 2) + (ex & 3);
  const VI quad = gather32<VI>(quads, entry);
  const VF tl = __builtin_convertvector(quad & 255, VF);
  const VF tr = __builtin_convertvector((quad >> 8) & 255, VF);
  const VF bl = __builtin_convertvector((quad >> 16) & 255, VF);
  const VF br = __builtin_convertvector((quad >> 24) & 255, VF);
  const VF wx = __builtin_convertvector(fx & 255, VF) * (1.0f / 256.0f);
  const VF wy = __builtin_convertvector(fy & 255, VF) * (1.0f / 256.0f);
  const VF top = tl + wx * (tr - tl);
  const VF bottom = bl + wx * (br - bl);
  return top + wy * (bottom - top);
}

/// Renders rows of tiles first_row, first_row + row_step, ... of the camera at T_w_c.
void renderTiles(const SceneData& d, const sensors::CameraParams& cam, const SE3& T_w_c,
                 std::uint64_t seed, sensors::Image8& image, sensors::DepthImage* depth,
                 int first_row, int row_step) {
  const QuadPool& pool = d.pool;
  const std::vector<TriangleShade>& shade = d.shade;
  const int tiles_x = d.tiles_x;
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
  initPacket(cam, o, rh);
  for (int ty = first_row; ty < d.tiles_y; ty += row_step) {
    for (int tx = 0; tx < tiles_x; ++tx) {
      const TileRays& tile =
          d.tile_rays[static_cast<std::size_t>(ty) * static_cast<std::size_t>(tiles_x) +
                      static_cast<std::size_t>(tx)];
      setupPacket(cam, tile, R, rh);
      rtcIntersect16(tile.valid, d.scene, &context, &rh);
      // lanes outside the image are not traced and keep the invalid id: they read the miss entry
      unsigned prim[16];
      bool uniform = true;
      for (int k = 0; k < 16; ++k) {
        prim[k] = rh.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID ? miss : rh.hit.primID[k];
        uniform = uniform && prim[k] == prim[0];
      }
      TriV tri = TriV::splat(shade[prim[0]]);
      const std::uint64_t tile_index =
          static_cast<std::uint64_t>(ty) * static_cast<std::uint64_t>(tiles_x) +
          static_cast<std::uint64_t>(tx);
      for (int k0 = 0; k0 < 16; k0 += kLanes) {  // kLanes / 4 rows of the tile at a time
        if (!uniform) tri = TriV::gather(shade.data(), prim + k0);
        const VF z = loadVF(rh.ray.tfar + k0);
        const VF dx = loadVF(rh.ray.dir_x + k0), dy = loadVF(rh.ray.dir_y + k0),
                 dz = loadVF(rh.ray.dir_z + k0);
        const VF ndotd = tri.nx * dx + tri.ny * dy + tri.nz * dz;
        const VF light = ndotd < 0.0f ? tri.light_front : tri.light_back;
        const VF b1 = loadVF(rh.hit.u + k0), b2 = loadVF(rh.hit.v + k0);
        VF ts = tri.s0 + b1 * tri.ds1 + b2 * tri.ds2;
        VF tt = tri.t0 + b1 * tri.dt1 + b2 * tri.dt2;
        const VF ts_wrapped = ts - floorV(ts), tt_wrapped = tt - floorV(tt);
        ts = ts < 0.0f ? 0.0f : (ts > 1.0f ? 1.0f : ts);
        tt = tt < 0.0f ? 0.0f : (tt > 1.0f ? 1.0f : tt);
        ts = tri.repeat ? ts_wrapped : ts;
        tt = tri.repeat ? tt_wrapped : tt;
        // footprint of the pixel on the surface, in level-0 texels: z / f across the ray,
        // stretched by 1 / cos along the slant (the longer axis, as GPU trilinear
        // filtering does); lod = log2(footprint) = log2(footprint^2) / 2, no roots
        // (cos^2 = ndotd^2 / |d|^2, at least 1e-4)
        const VF len2 = dx * dx + dy * dy + dz * dz;
        const VF across = z * inv_f * tri.rho;
        const VF n2 = ndotd * ndotd, n2_min = 1e-4f * len2;
        const VF footprint2 = across * across * len2 / (n2 > n2_min ? n2 : n2_min);
        const VF lod = footprint2 > 1.0f ? 0.5f * fastLog2(footprint2) : 0.0f;
        VI l0 = __builtin_convertvector(lod, VI);
        l0 = l0 < tri.last_level ? l0 : tri.last_level;
        const VF frac = l0 < tri.last_level ? lod - __builtin_convertvector(l0, VF) : 0.0f;
        // the next level (lanes with frac 0 give exactly level l0's value whatever it reads)
        const VI l1 = l0 < tri.last_level ? l0 + 1 : l0;
        const VF va = bilinear(pool.quads.data(),
                               LevelV::gather(pool.levels.data(), tri.level0 + l0), ts, tt);
        // lanes with frac 0 take va exactly, so magnified pixels read one level
        const bool blend = laneBits(frac > 0.0f) != 0;
        const VF vb = blend ? bilinear(pool.quads.data(),
                                       LevelV::gather(pool.levels.data(), tri.level0 + l1), ts, tt)
                            : va;
        const VF albedo = (va + frac * (vb - va)) * tri.tex_scale + tri.albedo;
        // noise: counter-based, 64 bits per tile row of 4 pixels (12 of each 16 used)
        // (lane k + i of row k / 4 takes bits 16 i .. 16 i + 11 of the row's word)
        std::uint64_t bits[kLanes / 4];
        for (int k = 0; k < kLanes; k += 4)
          bits[k / 4] = noiseBits(seed, 4 * tile_index + static_cast<std::uint64_t>((k0 + k) / 4));
        std::uint16_t words[kLanes];
        for (int k = 0; k < kLanes; ++k)
          words[k] = static_cast<std::uint16_t>(bits[k / 4] >> (16 * (k % 4)));
        VI noise_index;
        for (int k = 0; k < kLanes; ++k) noise_index[k] = words[k];
        const VF noise = gather32<VF>(gauss.data(), noise_index & ((1 << kGaussBits) - 1));
        VF value = albedo * light + noise * noise_scale;
        value = value < 0.0f ? 0.0f : (value > 1.0f ? 1.0f : value);
        const VI q = __builtin_convertvector(value * 255.0f + 0.5f, VI);
        const int u0 = tx * kTile;
        const int n = std::min(4, cam.width - u0);  // pixels of a tile row inside the image
        for (int k = 0; k < kLanes; k += 4) {
          const int v = ty * kTile + (k0 + k) / 4;
          if (v >= cam.height) break;
          const std::size_t index0 =
              static_cast<std::size_t>(v) * static_cast<std::size_t>(cam.width) +
              static_cast<std::size_t>(u0);
          if (n == 4) {
            const std::uint8_t row[4] = {
                static_cast<std::uint8_t>(q[k]), static_cast<std::uint8_t>(q[k + 1]),
                static_cast<std::uint8_t>(q[k + 2]), static_cast<std::uint8_t>(q[k + 3])};
            std::memcpy(&image.pixels[index0], row, 4);
          } else {
            for (int i = 0; i < n; ++i)
              image.pixels[index0 + static_cast<std::size_t>(i)] =
                  static_cast<std::uint8_t>(q[k + i]);
          }
          if (depth) {
            for (int i = 0; i < n; ++i)
              depth->z[index0 + static_cast<std::size_t>(i)] =
                  prim[k0 + k + i] == miss ? 0.0f : z[k + i];
          }
        }
      }
    }
  }
}

/// Casts all primary rays of the camera at T_w_c without shading; returns the hits.
std::uint64_t traceTiles(const SceneData& d, const sensors::CameraParams& cam, const SE3& T_w_c) {
  const Eigen::Matrix3f R = T_w_c.linear().cast<float>();
  const Eigen::Vector3f o = T_w_c.translation().cast<float>();
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  alignas(64) RTCRayHit16 rh;
  initPacket(cam, o, rh);
  std::uint64_t hits = 0;
  for (const TileRays& tile : d.tile_rays) {
    setupPacket(cam, tile, R, rh);
    rtcIntersect16(tile.valid, d.scene, &context, &rh);
    for (int k = 0; k < 16; ++k)
      hits += (tile.valid[k] && rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID);
  }
  return hits;
}
