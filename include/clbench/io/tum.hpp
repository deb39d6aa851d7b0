#pragma once
/// \file TUM trajectory files: one pose per line, `t x y z qx qy qz qw` (seconds,
/// metres, Hamilton quaternion with w last); a line starting with `#` is a comment.
#include <filesystem>
#include <string>

#include "clbench/core/trajectory.hpp"

namespace clb::io {

/// Formats a trajectory as TUM text. Stamps are written exactly (nanosecond digits),
/// other values with 9 significant decimals.
std::string toTum(const Trajectory& trajectory);

/// Parses TUM text; `origin` names the source in errors. Fields are separated by spaces
/// or tabs (any number); `#` lines, blank lines and a leading UTF-8 byte-order mark are
/// skipped. Stamps are read exactly from their decimal digits and must not decrease: a
/// repeated stamp (two poses with one stamp) is kept, and the repeats of a text are logged
/// as one warning (count and first line). Values must be finite. Throws FileError naming
/// the line on malformed input or a stamp before the previous one.
Trajectory parseTum(const std::string& text, const std::string& origin);

/// Reads and writes TUM files (writing is atomic).
Trajectory readTum(const std::filesystem::path& path);
void writeTum(const std::filesystem::path& path, const Trajectory& trajectory);

/// Seconds as a decimal string, exact to the nanosecond ("12.000000500").
std::string formatSecondsExact(TimeNs t_ns);
/// Parses a decimal seconds string exactly into ns (at most 9 fraction digits are kept,
/// further digits round); false when it is not a number or
/// not within +-9e9 s.
bool parseSecondsExact(const std::string& text, TimeNs& t_ns);

}  // namespace clb::io
