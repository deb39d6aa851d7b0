#pragma once
/// \file Version and source revision of the build.
#include <string_view>

namespace clb {
/// Semantic version of the library, e.g. "0.1.0".
std::string_view versionString();
/// `git describe --always --dirty` of the source tree at build time, or "unknown".
std::string_view gitRevision();
}  // namespace clb
