#include "clbench/world/floor_map.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "clbench/core/error.hpp"
#include "clbench/core/image_codec.hpp"

namespace clb::world {

std::vector<Vec2> waypointPolylineWorld(const control::TrajectorySpec& spec) {
  const Pose2 T_w_s{spec.start_pose_world.x(), spec.start_pose_world.y(),
                    degToRad(spec.start_pose_world.z())};
  std::vector<Vec2> out;
  out.reserve(spec.waypoints.size());
  for (const Vec3& w : spec.waypoints) out.push_back(T_w_s.transform(Vec2(w.x(), w.y())));
  return out;
}

std::vector<Pose2> samplePolyline(const std::vector<Vec2>& polyline, double step_m) {
  if (!(step_m > 0)) throw InvalidArgument("samplePolyline: step must be > 0");
  std::vector<Pose2> poses;
  double carry = 0.0;  // distance along the current segment of the next sample
  for (std::size_t i = 0; i + 1 < polyline.size(); ++i) {
    const Vec2 d = polyline[i + 1] - polyline[i];
    const double len = d.norm();
    if (len < 1e-9) continue;
    const double yaw = std::atan2(d.y(), d.x());
    for (double s = carry; s < len; s += step_m) {
      const Vec2 p = polyline[i] + d * (s / len);
      poses.push_back({p.x(), p.y(), yaw});
    }
    carry = std::fmod(carry - len, step_m);
    if (carry < 0) carry += step_m;
  }
  if (polyline.size() >= 2) {
    const Vec2 d = polyline.back() - polyline[polyline.size() - 2];
    poses.push_back({polyline.back().x(), polyline.back().y(), std::atan2(d.y(), d.x())});
  }
  return poses;
}

std::string floorMapPng(const World& world, const std::vector<Vec2>& path_w, double px_per_m) {
  if (!(px_per_m > 0)) throw InvalidArgument("floorMapPng: px_per_m must be > 0");
  // extent: everything above the floor, plus the path, plus a margin
  Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
  const auto& mesh = world.mesh;
  const auto raised = [&](const Eigen::Vector3i& t) {
    float zmax = 0;
    for (int k = 0; k < 3; ++k)
      zmax = std::max(zmax, mesh.vertices[static_cast<std::size_t>(t[k])].z());
    return zmax > 0.05f;
  };
  for (const auto& t : mesh.triangles) {
    if (!raised(t)) continue;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3f& v = mesh.vertices[static_cast<std::size_t>(t[k])];
      lo = lo.cwiseMin(Eigen::Vector2d(v.x(), v.y()));
      hi = hi.cwiseMax(Eigen::Vector2d(v.x(), v.y()));
    }
  }
  for (const Vec2& p : path_w) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  if (lo.x() > hi.x()) lo = hi = Eigen::Vector2d::Zero();
  lo -= Eigen::Vector2d(1, 1);
  hi += Eigen::Vector2d(1, 1);
  const int w = static_cast<int>(std::ceil((hi.x() - lo.x()) * px_per_m));
  const int h = static_cast<int>(std::ceil((hi.y() - lo.y()) * px_per_m));
  if (w > 20000 || h > 20000)
    throw InvalidArgument("floor map would be larger than 20000 px; lower px_per_m");
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(245, 245, 245));
  const auto px = [&](double x, double y) {
    return cv::Point(static_cast<int>(std::lround((x - lo.x()) * px_per_m)),
                     static_cast<int>(std::lround((hi.y() - y) * px_per_m)));  // north up
  };
  for (double x = std::ceil(lo.x()); x <= hi.x(); x += 1.0)
    cv::line(img, px(x, lo.y()), px(x, hi.y()), {225, 225, 225});
  for (double y = std::ceil(lo.y()); y <= hi.y(); y += 1.0)
    cv::line(img, px(lo.x(), y), px(hi.x(), y), {225, 225, 225});
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    const auto& t = mesh.triangles[i];
    if (!raised(t)) continue;
    const Material& m = world.materials[static_cast<std::size_t>(mesh.material[i])];
    const cv::Scalar colour = m.texture < 0 || m.name.starts_with("stop_sign") || m.name == "cone"
                                  ? cv::Scalar(40, 40, 210)
                                  : cv::Scalar(70, 70, 70);
    std::array<cv::Point, 3> pts;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3f& v = mesh.vertices[static_cast<std::size_t>(t[k])];
      pts[static_cast<std::size_t>(k)] = px(v.x(), v.y());
    }
    cv::fillConvexPoly(img, pts.data(), 3, colour, cv::LINE_AA);
    cv::polylines(img, std::vector<cv::Point>(pts.begin(), pts.end()), true, colour, 1,
                  cv::LINE_AA);
  }
  cv::arrowedLine(img, px(0, 0), px(1, 0), {0, 0, 255}, 2);
  cv::arrowedLine(img, px(0, 0), px(0, 1), {0, 160, 0}, 2);
  for (std::size_t i = 0; i + 1 < path_w.size(); ++i) {
    cv::line(img, px(path_w[i].x(), path_w[i].y()), px(path_w[i + 1].x(), path_w[i + 1].y()),
             {200, 80, 0}, 2, cv::LINE_AA);
  }
  if (!path_w.empty())
    cv::circle(img, px(path_w[0].x(), path_w[0].y()), 5, {0, 170, 0}, -1, cv::LINE_AA);
  return encodePng(PixelView{.data = img.data,
                             .width = img.cols,
                             .height = img.rows,
                             .channels = 3,
                             .stride_bytes = img.step,
                             .bgr = true});
}

}  // namespace clb::world
