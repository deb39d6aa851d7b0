// Keeps the generated parts of docs/ true to the code.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>

#include "clbench/core/files.hpp"
#include "common/cli_runner.hpp"

namespace {

TEST(Docs, ConfigurationReferenceMatchesTheSchema) {
  const std::string doc =
      clb::readFile(std::filesystem::path(CLBENCH_SOURCE_DIR) / "docs" / "configuration.md");
  const std::string begin = "<!-- schema:begin -->\n", end = "<!-- schema:end -->";
  const auto a = doc.find(begin), b = doc.find(end);
  ASSERT_NE(a, std::string::npos);
  ASSERT_NE(b, std::string::npos);
  const std::string documented = doc.substr(a + begin.size(), b - a - begin.size());
  EXPECT_EQ(documented, clb::testing::runCli("config schema", clb::testing::Stderr::kSeparate).out)
      << "docs/configuration.md is stale: run scripts/update-docs.sh";
}

TEST(Docs, ReadmeGivesTheTwoCommands) {
  const std::string readme = clb::readFile(std::filesystem::path(CLBENCH_SOURCE_DIR) / "README.md");
  EXPECT_NE(readme.find("scripts/demo.sh"), std::string::npos);
  EXPECT_NE(readme.find("scripts/test.sh"), std::string::npos);
}

}  // namespace
