// Keeps the generated parts of docs/ true to the code.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>

#include "clbench/core/files.hpp"

namespace {

std::string capture(const std::string& cmd) {
  std::string out;
  FILE* pipe = ::popen(cmd.c_str(), "r");
  std::array<char, 4096> buf{};
  while (pipe != nullptr && std::fgets(buf.data(), buf.size(), pipe) != nullptr) out += buf.data();
  if (pipe != nullptr) ::pclose(pipe);
  return out;
}

TEST(Docs, ConfigurationReferenceMatchesTheSchema) {
  const std::string doc =
      clb::readFile(std::filesystem::path(CLBENCH_SOURCE_DIR) / "docs" / "configuration.md");
  const std::string begin = "<!-- schema:begin -->\n", end = "<!-- schema:end -->";
  const auto a = doc.find(begin), b = doc.find(end);
  ASSERT_NE(a, std::string::npos);
  ASSERT_NE(b, std::string::npos);
  const std::string documented = doc.substr(a + begin.size(), b - a - begin.size());
  EXPECT_EQ(documented, capture(std::string(CLBENCH_CLI) + " config schema"))
      << "docs/configuration.md is stale: run scripts/update-docs.sh";
}

TEST(Docs, ReadmeGivesTheTwoCommands) {
  const std::string readme = clb::readFile(std::filesystem::path(CLBENCH_SOURCE_DIR) / "README.md");
  EXPECT_NE(readme.find("scripts/demo.sh"), std::string::npos);
  EXPECT_NE(readme.find("scripts/test.sh"), std::string::npos);
}

}  // namespace
