// The tile kernels of the renderer (renderer.cpp includes this file once per instruction
// set, each time inside its own namespace). Not a header: no include guard on purpose.

/// 64 random bits for counter `n` of the frame with seed `seed` (splitmix64 finalizer of
/// seed + golden-ratio multiple of n): independent of the order in which tiles are drawn.
inline std::uint64_t noiseBits(std::uint64_t seed, std::uint64_t n) {
  std::uint64_t z = seed + (n + 1) * 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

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

/// Renders rows of tiles first_row, first_row + row_step, ... of the camera at T_w_c.
void renderTiles(const SceneData& d, const CameraParams& cam, const SE3& T_w_c, std::uint64_t seed, Image8& image,
                 DepthImage* depth, int first_row, int row_step) {
  const RTCScene scene = d.scene;
  const QuadPool& pool = d.pool;
  const std::vector<TriangleShade>& shade = d.shade;
  const int tiles_x = d.tiles_x, tiles_y = d.tiles_y;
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
      const TileRays& tile = d.tile_rays[static_cast<std::size_t>(ty) * static_cast<std::size_t>(tiles_x) + static_cast<std::size_t>(tx)];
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

/// Casts all primary rays of the camera at T_w_c without shading; returns the hits.
std::uint64_t traceTiles(const SceneData& d, const CameraParams& cam, const SE3& T_w_c) {
  const Eigen::Matrix3f R = T_w_c.linear().cast<float>();
  const Eigen::Vector3f o = T_w_c.translation().cast<float>();
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  alignas(64) RTCRayHit16 rh;
  std::uint64_t hits = 0;
  for (const TileRays& tile : d.tile_rays) {
    setupPacket(cam, tile, R, o, rh);
    rtcIntersect16(tile.valid, d.scene, &context, &rh);
    for (int k = 0; k < 16; ++k) hits += (tile.valid[k] && rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID);
  }
  return hits;
}
