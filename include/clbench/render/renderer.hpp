#pragma once
/// \file The Embree stereo renderer: 8-bit grayscale images and optional depth.
///
/// Rays are cast in packets of 16 (rtcIntersect16, coherent context) over 4 x 4 pixel
/// tiles of a static scene (medium build quality). Shading: texture albedo, trilinear
/// mip-mapped by the pixel footprint; intensity = albedo * (ambient + sun * max(0, n.l));
/// background for rays that hit nothing within the clip range; plus Gaussian pixel
/// noise. Noise bits are a counter-based hash of (frame seed, tile index), so the image
/// does not depend on the number of threads or the order of tiles.
#include <cstdint>
#include <memory>
#include <vector>

#include "clbench/core/geometry.hpp"
#include "clbench/core/random.hpp"
#include "clbench/sensors/camera.hpp"
#include "clbench/sensors/image.hpp"
#include "clbench/world/world.hpp"

namespace clb::render {

/// Counters of one renderer's Embree device (errors are also logged as warnings).
struct RenderStats {
  std::uint64_t embree_errors = 0;
};

/// Which compiled shading kernel a renderer runs (the same source compiled for baseline
/// x86-64 and for wider vector units). All give the same bytes: each pixel goes through
/// the same IEEE operations, without FMA. Choices other than kBest exist for the test
/// that checks this; a kernel the CPU lacks falls back to the next narrower one.
enum class Isa {
  kBest,      ///< the widest the CPU has
  kBaseline,  ///< baseline x86-64 (SSE2), 4 lanes
  kAvx2,      ///< AVX2, 8 lanes
  kAvx512,    ///< AVX-512 F + DQ + BW, 16 lanes
};

class Renderer;

/// The stereo capture at T_w_cl with the right image rendered on demand: the left image
/// now, the right one when an estimator first asks for it (sensors::StereoCapture). Draws
/// the two seeds now, as renderStereo does, so the images are renderStereo's bytes. The
/// capture keeps `renderer` alive until the right image is made. `threads` as in render().
sensors::StereoCapture renderStereoOnDemand(std::shared_ptr<const Renderer> renderer,
                                            const SE3& T_w_cl, Rng& noise_rng, int threads = 1);

class Renderer {
 public:
  /// Builds the Embree scene of `world` for `camera`. The world's textures are copied.
  /// Throws InvalidArgument when the camera is unusable or a texture is too large
  /// (more than 131000 texels a side, or 2^31 texels in all).
  Renderer(const world::World& world, const sensors::CameraParams& camera, Isa isa = Isa::kBest);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  const sensors::CameraParams& camera() const { return camera_; }

  /// Renders the camera whose optical frame is at T_w_c (maps camera to world). The
  /// noise pattern is a function of `noise_seed` only. `threads` >= 1 worker threads;
  /// the result does not depend on it. `depth` may be null.
  void render(const SE3& T_w_c, std::uint64_t noise_seed, sensors::Image8& image,
              sensors::DepthImage* depth, int threads = 1) const;

  /// Renders the left camera at T_w_cl and the right camera `baseline` to its +x. Draws
  /// two seeds from `noise_rng` (left, then right).
  sensors::StereoImages renderStereo(const SE3& T_w_cl, Rng& noise_rng, bool with_depth,
                                     int threads = 1) const;

  /// The right camera's pose for the left camera at T_w_cl: `baseline` along its +x.
  SE3 rightCameraPose(const SE3& T_w_cl) const;

  /// Casts the primary rays of one camera at T_w_c without shading (benchmark of bare
  /// traversal); returns the number of rays that hit.
  std::uint64_t traceOnly(const SE3& T_w_c) const;

  RenderStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  sensors::CameraParams camera_;
};

}  // namespace clb::render
