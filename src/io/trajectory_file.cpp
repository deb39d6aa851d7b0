#include "clbench/io/trajectory_file.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <vector>

#include "clbench/core/error.hpp"
#include "clbench/core/files.hpp"
#include "clbench/io/tum.hpp"

#include "io/parse_errors.hpp"
#include "io/stamp_order.hpp"

namespace clb::io {
namespace {

/// The fields of one line, split at commas (EuRoC) or whitespace (TUM, KITTI).
std::vector<std::string_view> splitFields(std::string_view line, bool commas) {
  std::vector<std::string_view> out;
  auto is_space = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  std::size_t i = 0;
  while (i < line.size()) {
    if (commas) {
      const std::size_t end = std::min(line.find(',', i), line.size());
      std::string_view f = line.substr(i, end - i);
      while (!f.empty() && is_space(f.front())) f.remove_prefix(1);
      while (!f.empty() && is_space(f.back())) f.remove_suffix(1);
      out.push_back(f);
      i = end + 1;
      if (end == line.size() - 1) out.push_back({});  // a trailing comma: an empty field
    } else {
      while (i < line.size() && is_space(line[i])) ++i;
      if (i == line.size()) break;
      std::size_t end = i;
      while (end < line.size() && !is_space(line[end])) ++end;
      out.push_back(line.substr(i, end - i));
      i = end;
    }
  }
  return out;
}

bool isDataLine(std::string_view line) {
  const auto first = line.find_first_not_of(" \t\r");
  return first != std::string_view::npos && line[first] != '#';
}

/// Reads the data lines of `text`, calling `row(fields, line_number)` for each.
template <class Row>
void forEachDataLine(const std::string& text, bool commas, Row&& row) {
  std::istringstream in{std::string(internal::withoutUtf8Bom(text))};
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (isDataLine(line)) row(splitFields(line, commas), number);
  }
}

using internal::fail;
using internal::inQuotes;

double finiteNumber(std::string_view field, const std::string& origin, int line) {
  double x = 0.0;
  const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), x);
  if (ec != std::errc() || end != field.data() + field.size() || field.empty()) {
    fail(origin, line, inQuotes(field) + " is not a number");
  }
  if (!std::isfinite(x)) fail(origin, line, "non-finite value " + inQuotes(field));
  return x;
}

SE3 poseFromQuaternion(const Quat& q, const Vec3& p, const std::string& origin, int line) {
  if (std::abs(q.norm() - 1.0) > 1e-3) fail(origin, line, "quaternion is not unit length");
  return makeSE3(q.normalized(), p);
}

}  // namespace

TrajectoryFormat parseTrajectoryFormat(std::string_view name) {
  if (name == "tum") return TrajectoryFormat::kTum;
  if (name == "euroc") return TrajectoryFormat::kEuroc;
  if (name == "kitti") return TrajectoryFormat::kKitti;
  throw InvalidArgument("unknown trajectory format '" + std::string(name) +
                        "' (choose tum, euroc or kitti)");
}

std::string_view trajectoryFormatName(TrajectoryFormat format) {
  switch (format) {
    case TrajectoryFormat::kTum:
      return "tum";
    case TrajectoryFormat::kEuroc:
      return "euroc";
    case TrajectoryFormat::kKitti:
      return "kitti";
  }
  return "tum";
}

TrajectoryFormat detectTrajectoryFormat(const std::string& text, const std::string& origin) {
  std::istringstream in{std::string(internal::withoutUtf8Bom(text))};
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (!isDataLine(line)) continue;
    if (line.find(',') != std::string::npos) return TrajectoryFormat::kEuroc;
    const std::size_t n = splitFields(line, false).size();
    if (n == 8) return TrajectoryFormat::kTum;
    if (n == 12) return TrajectoryFormat::kKitti;
    fail(origin, number,
         std::to_string(n) + " fields: not TUM (8), KITTI (12) or comma-separated EuRoC");
  }
  throw FileError(origin, "no trajectory data (only comments or blank lines)");
}

Trajectory parseEurocTrajectory(const std::string& text, const std::string& origin) {
  Trajectory out;
  internal::NonDecreasingStamps order(origin);
  forEachDataLine(text, true, [&](const std::vector<std::string_view>& f, int line) {
    if (f.size() != 8 && f.size() != 17) {
      fail(origin, line,
           std::to_string(f.size()) +
               " columns: expected 8 (timestamp [ns], p xyz, q wxyz) or 17 (with velocity and "
               "biases)");
    }
    StampedPose p;
    const auto [end, ec] = std::from_chars(f[0].data(), f[0].data() + f[0].size(), p.t_ns);
    if (ec != std::errc() || end != f[0].data() + f[0].size() || f[0].empty()) {
      fail(origin, line, inQuotes(f[0]) + " is not an integer time stamp in ns");
    }
    double v[16];
    for (std::size_t i = 1; i < f.size(); ++i) v[i - 1] = finiteNumber(f[i], origin, line);
    p.T_w_b =
        poseFromQuaternion(Quat(v[3], v[4], v[5], v[6]), Vec3(v[0], v[1], v[2]), origin, line);
    order.append(out, p, line);
  });
  order.warnRepeats();
  return out;
}

std::string toEurocTrajectory(const Trajectory& trajectory) {
  std::string out =
      "#timestamp [ns],p_RS_R_x [m],p_RS_R_y [m],p_RS_R_z [m],q_RS_w [],q_RS_x [],q_RS_y [],q_RS_z "
      "[]\n";
  char buf[256];
  for (const StampedPose& p : trajectory) {
    const Vec3 t = p.T_w_b.translation();
    const Quat q(p.T_w_b.linear());
    std::snprintf(buf, sizeof buf, "%lld,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n",
                  static_cast<long long>(p.t_ns), t.x(), t.y(), t.z(), q.w(), q.x(), q.y(), q.z());
    out += buf;
  }
  return out;
}

Trajectory parseKittiTrajectory(const std::string& text, const std::string& origin) {
  Trajectory out;
  forEachDataLine(text, false, [&](const std::vector<std::string_view>& f, int line) {
    if (f.size() != 12)
      fail(origin, line, std::to_string(f.size()) + " fields: expected 12 (3x4 [R|t] row-major)");
    Eigen::Matrix<double, 3, 4> m;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c)
        m(r, c) = finiteNumber(f[static_cast<std::size_t>(4 * r + c)], origin, line);
    }
    const Mat3 R = m.leftCols<3>();
    if ((R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff() > 1e-3 ||
        R.determinant() < 0.0) {
      fail(origin, line, "the 3x3 part is not a rotation matrix");
    }
    // re-orthonormalise the rounded matrix
    StampedPose p{.t_ns = static_cast<TimeNs>(out.size()) * kNsPerSecond,
                  .T_w_b = makeSE3(Quat(R).normalized(), m.col(3))};
    out.push_back(p);
  });
  return out;
}

std::string toKittiTrajectory(const Trajectory& trajectory) {
  std::string out;
  char buf[64];
  for (const StampedPose& p : trajectory) {
    const Eigen::Matrix4d m = p.T_w_b.matrix();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) {
        std::snprintf(buf, sizeof buf, r == 2 && c == 3 ? "%.9g\n" : "%.9g ", m(r, c));
        out += buf;
      }
    }
  }
  return out;
}

Trajectory parseTrajectory(const std::string& text, TrajectoryFormat format,
                           const std::string& origin) {
  switch (format) {
    case TrajectoryFormat::kTum:
      return parseTum(text, origin);
    case TrajectoryFormat::kEuroc:
      return parseEurocTrajectory(text, origin);
    case TrajectoryFormat::kKitti:
      return parseKittiTrajectory(text, origin);
  }
  return {};
}

std::string formatTrajectory(const Trajectory& trajectory, TrajectoryFormat format) {
  switch (format) {
    case TrajectoryFormat::kTum:
      return toTum(trajectory);
    case TrajectoryFormat::kEuroc:
      return toEurocTrajectory(trajectory);
    case TrajectoryFormat::kKitti:
      return toKittiTrajectory(trajectory);
  }
  return {};
}

TrajectoryFile readTrajectory(const std::filesystem::path& path,
                              std::optional<TrajectoryFormat> format) {
  const std::string text = readFile(path);
  TrajectoryFile out;
  out.format = format ? *format : detectTrajectoryFormat(text, path.string());
  out.trajectory = parseTrajectory(text, out.format, path.string());
  return out;
}

void writeTrajectory(const std::filesystem::path& path, const Trajectory& trajectory,
                     TrajectoryFormat format) {
  writeFileAtomic(path, formatTrajectory(trajectory, format));
}

}  // namespace clb::io
