#pragma once
/// \file Feature alignment: a map point's patch in its reference keyframe, warped by the
/// affine map between the two views, aligned in the current image by a 2-D
/// inverse-compositional Gauss-Newton over the translation and an intensity bias.
#include <array>

#include <Eigen/Core>

#include "clbench/core/geometry.hpp"
#include "clbench/estimation/direct/image_pyramid.hpp"
#include "clbench/sensors/camera.hpp"

namespace clb::estimation::direct {

using Mat2 = Eigen::Matrix2d;

constexpr int kFeaturePatch = 8;                   ///< px, side of the aligned patch
constexpr int kBorderedPatch = kFeaturePatch + 2;  ///< with a 1-px border for gradients
using BorderedPatch = std::array<float, kBorderedPatch * kBorderedPatch>;

/// The affine map A_cur_ref (level-0 pixels) of the neighbourhood of reference pixel
/// `px_ref` whose point lies at `depth_ref` (optical z) in the reference camera.
Mat2 affineWarp(const sensors::CameraParams& camera, const Vec2& px_ref, double depth_ref,
                const SE3& T_cur_ref);

/// The pyramid level whose scale best matches the warp's area change (det A).
int searchLevel(const Mat2& A_cur_ref, int levels);

/// Samples the reference patch, seen through A_cur_ref, on the current image's pixel grid
/// at `level`; false when it leaves the reference image.
bool warpPatch(const cv::Mat& ref0, const Vec2& px_ref, const Mat2& A_cur_ref, int level,
               BorderedPatch& out);

/// Refines `px` (pixel at the level's resolution) so that the patch matches `cur` there,
/// with an intensity bias; false when it does not converge or leaves the image.
bool align2D(const cv::Mat& cur, const BorderedPatch& patch, int iterations, Vec2& px);

}  // namespace clb::estimation::direct
