#pragma once
/// \file File helpers that never leave a half-written result behind.
#include <filesystem>
#include <string>
#include <string_view>

namespace clb {

/// Writes `content` to `path` atomically: to a temporary file in the same folder, flushed,
/// then renamed over `path`. Creates missing parent folders. Throws FileError.
void writeFileAtomic(const std::filesystem::path& path, std::string_view content);

/// Reads a whole file. Throws FileError when it cannot be read.
std::string readFile(const std::filesystem::path& path);

}  // namespace clb
