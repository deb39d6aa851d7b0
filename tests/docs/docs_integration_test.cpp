// Keeps the generated parts of docs/ true to the code.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include <unistd.h>

#include "clbench/core/files.hpp"
#include "clbench/sim/summary.hpp"
#include "clbench/sweep/report.hpp"
#include "clbench/sweep/results_db.hpp"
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

/// The committed results database of docs/results.md.
std::filesystem::path resultsDatabase() {
  return std::filesystem::path(CLBENCH_SOURCE_DIR) / "docs" / "results" / "status.db";
}

TEST(Docs, ResultsPageMatchesItsDatabase) {
  const clb::sweep::ResultsDb db(resultsDatabase(), clb::sweep::ResultsDb::Access::kRead);
  const std::string page =
      clb::readFile(std::filesystem::path(CLBENCH_SOURCE_DIR) / "docs" / "results.md");
  EXPECT_EQ(page, clb::sweep::formatPage(db.rows(), db.runs()))
      << "docs/results.md differs from what docs/results/status.db gives: run "
         "scripts/update-docs.sh (clbench report docs/results/status.db --format page --out "
         "docs/results.md)";
}

TEST(Docs, ResultsDatabaseMatchesTheSummarySchema) {
  // the summary of an episode of this build (truth: no images, about a second)
  const std::filesystem::path out = std::filesystem::temp_directory_path() /
                                    ("clbench_docs_schema_" + std::to_string(::getpid()));
  const auto run = clb::testing::runCli("run default --set estimator=truth --out " + out.string());
  ASSERT_EQ(run.code, 0) << run.out;
  const clb::sim::Summary current = clb::sim::readSummary(out / "summary.json");
  std::filesystem::remove_all(out);
  const clb::sweep::ResultsDb db(resultsDatabase(), clb::sweep::ResultsDb::Access::kRead);
  EXPECT_EQ(clb::sweep::schemaMismatch(db.rows(), current), "")
      << "docs/results/status.db is older than the summary schema it reads: re-run the status "
         "sweep on a tagged commit (the commands are in docs/results.md, \"Reproduce\") and "
         "scripts/update-docs.sh";
}

// the README's first result is the main job's table, as `sweep report --compare paper
// --rows-run-only` prints it from the committed database of one run of scripts/demo.sh
TEST(Docs, ReadmeFirstResultMatchesItsDatabase) {
  const std::string readme = clb::readFile(std::filesystem::path(CLBENCH_SOURCE_DIR) / "README.md");
  const std::string begin = "<!-- demo:begin -->\n", end = "<!-- demo:end -->";
  const auto a = readme.find(begin), b = readme.find(end);
  ASSERT_NE(a, std::string::npos);
  ASSERT_NE(b, std::string::npos);
  const std::string db =
      (std::filesystem::path(CLBENCH_SOURCE_DIR) / "docs" / "results" / "demo.db").string();
  const auto report = clb::testing::runCli(
      "sweep report " + db + " --compare paper --rows-run-only", clb::testing::Stderr::kSeparate);
  ASSERT_EQ(report.code, 0) << report.out;
  EXPECT_EQ(readme.substr(a + begin.size(), b - a - begin.size()), report.out)
      << "README.md's first result differs from docs/results/demo.db: run scripts/update-docs.sh";
}

// an experiment's committed database docs/results/NAME.db and its tables NAME.md (the
// report's markdown) agree
TEST(Docs, ExperimentTablesMatchTheirDatabases) {
  int pages = 0;
  for (const auto& entry : std::filesystem::directory_iterator(
           std::filesystem::path(CLBENCH_SOURCE_DIR) / "docs" / "results")) {
    if (entry.path().extension() != ".db") continue;
    std::filesystem::path md = entry.path();
    md.replace_extension(".md");
    if (!std::filesystem::exists(md)) continue;
    ++pages;
    const auto report = clb::testing::runCli("sweep report " + entry.path().string(),
                                             clb::testing::Stderr::kSeparate);
    ASSERT_EQ(report.code, 0) << report.out;
    EXPECT_EQ(clb::readFile(md), report.out)
        << md << " differs from its database: run scripts/update-docs.sh";
  }
  EXPECT_GE(pages, 1);
}

TEST(Docs, ReadmeGivesTheTwoCommands) {
  const std::string readme = clb::readFile(std::filesystem::path(CLBENCH_SOURCE_DIR) / "README.md");
  EXPECT_NE(readme.find("scripts/demo.sh"), std::string::npos);
  EXPECT_NE(readme.find("scripts/test.sh"), std::string::npos);
}

/// Whether `path` is a placeholder (`configs/experiments/NAME.yaml`, `src/*.cpp`) rather than
/// a path that must exist.
bool isPlaceholder(const std::string& path) {
  static const std::regex pattern(R"([*<>{}$]|\.\.\.|(^|/)[A-Z_]{2,}(\.[a-z]+)?(/|$))");
  return std::regex_search(path, pattern);
}

TEST(Docs, EveryPathAPageNamesExists) {
  namespace fs = std::filesystem;
  const fs::path root(CLBENCH_SOURCE_DIR);
  std::vector<fs::path> pages{root / "README.md"};
  for (const auto& e : fs::recursive_directory_iterator(root / "docs")) {
    if (e.path().extension() == ".md") pages.push_back(e.path());
  }
  // `include/...`, `src/...` and the other top-level folders in code spans, and relative links
  const std::regex code_path(
      R"(`((?:include|src|apps|assets|configs|tests|docs|scripts|cmake|\.ci)/[^`\s:]*)[^`]*`)");
  const std::regex link(R"(\]\(([^)#\s]+)[^)]*\))");
  int checked = 0;
  for (const fs::path& page : pages) {
    const std::string text = clb::readFile(page);
    const std::string name = fs::relative(page, root).string();
    for (auto it = std::sregex_iterator(text.begin(), text.end(), code_path);
         it != std::sregex_iterator(); ++it) {
      std::string path = (*it)[1].str();
      while (!path.empty() && (path.back() == '.' || path.back() == ',' || path.back() == ')'))
        path.pop_back();
      if (isPlaceholder(path)) continue;
      ++checked;
      EXPECT_TRUE(fs::exists(root / path))
          << name << " names `" << path << "`, which does not exist";
    }
    for (auto it = std::sregex_iterator(text.begin(), text.end(), link);
         it != std::sregex_iterator(); ++it) {
      const std::string target = (*it)[1].str();
      if (target.find("://") != std::string::npos || target.rfind("mailto:", 0) == 0) continue;
      ++checked;
      EXPECT_TRUE(fs::exists(page.parent_path() / target))
          << name << " links to " << target << ", which does not exist";
    }
  }
  EXPECT_GT(checked, 100) << "the pages name few paths: is the pattern still right?";
}

}  // namespace
