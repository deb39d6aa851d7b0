#pragma once
/// \file Trajectory files in the three formats evaluation tools share, and recognising
/// them from their content.
///
/// - TUM (`tum.hpp`): `t x y z qx qy qz qw`, seconds, quaternion w last, spaces or tabs.
/// - EuRoC ground truth (`state_groundtruth_estimate0/data.csv`): comma-separated,
///   `#timestamp [ns], p_RS_R_x [m], p_RS_R_y, p_RS_R_z, q_RS_w [], q_RS_x, q_RS_y, q_RS_z`
///   (quaternion w first), optionally followed by velocity and biases (17 columns in all),
///   which are ignored on reading. Writing gives the 8 pose columns.
/// - KITTI odometry: the 3x4 matrix [R | t] row-major, 12 numbers per line, no stamps.
///   A KITTI trajectory read here gets the stamps t_i = i seconds (its row index), so
///   that index pairing and time pairing agree; writing drops the stamps.
/// Every pose is T_w_b (body to world). Parsers skip `#` comment lines, blank lines and a
/// leading UTF-8 byte-order mark, and reject wrong column counts, non-finite numbers,
/// non-unit quaternions (|q| off by more than 1e-3), rotation matrices that are not
/// orthonormal (KITTI, 1e-3), and a stamp before the previous one, with a FileError naming
/// the file and the line. Stamps may repeat (real SLAM outputs and ground truth have two
/// poses with one stamp, and evo reads them): the poses are kept in file order and one
/// warning per text gives the count and the first line (`clb::log`).
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "clbench/core/trajectory.hpp"

namespace clb::io {

enum class TrajectoryFormat { kTum, kEuroc, kKitti };

/// "tum", "euroc" or "kitti"; throws InvalidArgument naming the choices otherwise.
TrajectoryFormat parseTrajectoryFormat(std::string_view name);
std::string_view trajectoryFormatName(TrajectoryFormat format);

/// The format of `text` from its first data line (comments `#` and blank lines skipped):
/// commas -> EuRoC; 8 whitespace-separated fields -> TUM; 12 -> KITTI. Throws FileError
/// naming `origin` and the line when it is none of them or the text has no data line.
TrajectoryFormat detectTrajectoryFormat(const std::string& text, const std::string& origin);

/// EuRoC ground-truth text (see the file comment); `origin` names the source in errors.
Trajectory parseEurocTrajectory(const std::string& text, const std::string& origin);
/// 8 columns with the EuRoC header; stamps in ns.
std::string toEurocTrajectory(const Trajectory& trajectory);

/// KITTI text; the stamps of the result are t_i = i s.
Trajectory parseKittiTrajectory(const std::string& text, const std::string& origin);
/// 12 numbers per pose (%.9g); stamps are not written.
std::string toKittiTrajectory(const Trajectory& trajectory);

/// Parses `text` in `format`.
Trajectory parseTrajectory(const std::string& text, TrajectoryFormat format,
                           const std::string& origin);
/// Formats `trajectory` in `format`.
std::string formatTrajectory(const Trajectory& trajectory, TrajectoryFormat format);

/// A trajectory read from a file, with the format it was read in.
struct TrajectoryFile {
  Trajectory trajectory;
  TrajectoryFormat format = TrajectoryFormat::kTum;
};

/// Reads `path` in `format`, or in the format detected from its content when nullopt.
/// Throws FileError (missing file, malformed content, naming the file and line).
TrajectoryFile readTrajectory(const std::filesystem::path& path,
                              std::optional<TrajectoryFormat> format = {});
/// Writes `trajectory` to `path` atomically.
void writeTrajectory(const std::filesystem::path& path, const Trajectory& trajectory,
                     TrajectoryFormat format);

}  // namespace clb::io
