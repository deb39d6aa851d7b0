#include "clbench/sweep/paper_tables.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "clbench/config/config.hpp"
#include "clbench/core/error.hpp"
#include "clbench/core/files.hpp"
#include "clbench/sim/latency.hpp"
#include "common/scratch_dir.hpp"

namespace clb::sweep {
namespace {
namespace fs = std::filesystem;

/// The paper's LaTeX source, beside the test data (see ../shared/data).
const fs::path kPaperSource =
    fs::path(CLBENCH_TEST_DATA_DIR).parent_path() / "paper" / "000_8024bb4100e5a6ec.txt";

const PaperTable& table(const std::vector<PaperTable>& tables, const std::string& label) {
  for (const PaperTable& t : tables) {
    if (t.label == label) return t;
  }
  throw InvalidArgument("no table " + label);
}

int dashes(const PaperTable& t) {
  int n = 0;
  for (const auto& row : t.cells) {
    for (const PaperValue& v : row) n += v.dash() ? 1 : 0;
  }
  return n;
}

TEST(PaperTables, TheShippedFileHasEveryCellOfTheThreeTables) {
  const std::vector<PaperTable> tables = loadPaperTables(publishedTablesFile());
  ASSERT_EQ(tables.size(), 3u);
  const std::vector<std::string> trajectories{"s1", "s2", "m1", "m2", "l1", "l2"};
  const std::vector<std::string> estimators{"direct", "msckf", "gf", "orb", "sliding_window"};
  for (const char* label : {"tab:Nav_RMSE_High", "tab:Nav_RMSE_Low", "tab:BMSim_OpenLoop"}) {
    const PaperTable& t = table(tables, label);
    const std::size_t columns = t.mode == "closed" ? 3 * 5 : 5;
    EXPECT_EQ(t.trajectories, trajectories) << label;
    EXPECT_EQ(t.estimators, estimators) << label;
    EXPECT_EQ(t.designs, (std::vector<std::string>{"SVO", "MSC", "GF", "ORB", "VINS"})) << label;
    ASSERT_EQ(t.cells.size(), 6u) << label;
    for (const auto& row : t.cells) EXPECT_EQ(row.size(), columns) << label;
    EXPECT_EQ(t.average.size(), columns) << label;
    EXPECT_EQ(t.latency_ms.size(), columns) << label;
    for (const PaperValue& v : t.latency_ms) EXPECT_FALSE(v.dash()) << v.source;
  }
  EXPECT_EQ(table(tables, "tab:Nav_RMSE_High").imu, "adis16448");
  EXPECT_EQ(table(tables, "tab:Nav_RMSE_Low").imu, "mpu6000");
  EXPECT_EQ(table(tables, "tab:BMSim_OpenLoop").imu, "");
  EXPECT_EQ(table(tables, "tab:BMSim_OpenLoop").speeds_mps, std::vector<double>{1.0});
  EXPECT_EQ(table(tables, "tab:Nav_RMSE_Low").speeds_mps, (std::vector<double>{0.5, 1.0, 1.5}));
  // the dashes, counted by hand in the LaTeX
  EXPECT_EQ(dashes(table(tables, "tab:Nav_RMSE_High")), 25);
  EXPECT_EQ(dashes(table(tables, "tab:Nav_RMSE_Low")), 33);
  EXPECT_EQ(dashes(table(tables, "tab:BMSim_OpenLoop")), 2);
}

TEST(PaperTables, HandCheckedCellsWithTheirSources) {
  const std::vector<PaperTable> tables = loadPaperTables(publishedTablesFile());
  const PaperTable& high = table(tables, "tab:Nav_RMSE_High");
  const PaperTable& low = table(tables, "tab:Nav_RMSE_Low");
  const PaperTable& open = table(tables, "tab:BMSim_OpenLoop");

  const PaperValue* v = high.cell("s1", 0.5, "direct");
  ASSERT_NE(v, nullptr);
  EXPECT_EQ(v->printed, "0.23");
  EXPECT_DOUBLE_EQ(v->value, 0.23);
  EXPECT_EQ(v->source, "tab:Nav_RMSE_High, row s1, column 0.5m/s SVO");
  EXPECT_TRUE(high.cell("m1", 1.0, "direct")->dash());
  EXPECT_TRUE(std::isnan(high.cell("m1", 1.0, "direct")->value));
  EXPECT_TRUE(high.cell("l1", 0.5, "gf")->dash());
  EXPECT_EQ(high.cell("s2", 1.5, "orb")->printed, "3.26");
  EXPECT_EQ(high.cell("l1", 1.0, "msckf")->printed, "6.67");
  EXPECT_EQ(high.cell("s1", 1.0, "sliding_window")->printed, "1.36");
  EXPECT_EQ(low.cell("s2", 0.5, "gf")->printed, "5.00");  // as printed, trailing zeros kept
  EXPECT_EQ(low.cell("m1", 0.5, "sliding_window")->printed, "8.24");
  EXPECT_EQ(low.cell("l1", 1.5, "msckf")->source, "tab:Nav_RMSE_Low, row l1, column 1.5m/s MSC");
  EXPECT_EQ(low.cell("l1", 1.5, "msckf")->printed, "1.87");
  EXPECT_TRUE(low.cell("s1", 1.5, "msckf")->dash());
  EXPECT_TRUE(open.cell("l2", 1.0, "direct")->dash());  // printed "-", not "--"
  EXPECT_TRUE(open.cell("m1", 1.0, "sliding_window")->dash());
  EXPECT_EQ(open.cell("l1", 1.0, "orb")->printed, "0.09");
  EXPECT_EQ(open.cell("l1", 1.0, "orb")->source, "tab:BMSim_OpenLoop, row l1, column ORB");
  EXPECT_EQ(high.cell("s1", 2.0, "direct"), nullptr);
  EXPECT_EQ(high.cell("x9", 0.5, "direct"), nullptr);
  EXPECT_EQ(high.cell("s1", 0.5, "mine"), nullptr);

  // average and latency rows, by column (speed group x design)
  const auto at = [](const std::vector<PaperValue>& row, const PaperTable& t, double speed,
                     const std::string& e) {
    return row[static_cast<std::size_t>(t.column(speed, e))];
  };
  EXPECT_TRUE(at(high.average, high, 0.5, "sliding_window").dash());
  EXPECT_EQ(at(high.average, high, 1.0, "msckf").printed, "2.18");
  EXPECT_EQ(at(high.average, high, 1.0, "msckf").source,
            "tab:Nav_RMSE_High, row Avg. RMS, column 1.0m/s MSC");
  EXPECT_TRUE(at(low.average, low, 1.5, "sliding_window").dash());
  EXPECT_EQ(at(low.average, low, 0.5, "orb").printed, "0.71");
  EXPECT_EQ(at(open.average, open, 1.0, "gf").printed, "0.19");
  EXPECT_EQ(at(high.latency_ms, high, 1.0, "sliding_window").printed, "73.9");
  EXPECT_EQ(at(high.latency_ms, high, 0.5, "sliding_window").printed, "55.0");
  EXPECT_EQ(at(low.latency_ms, low, 0.5, "direct").printed, "10.1");
  EXPECT_EQ(at(low.latency_ms, low, 1.5, "sliding_window").printed, "58.8");
  EXPECT_EQ(at(open.latency_ms, open, 1.0, "sliding_window").printed, "62.0");
  EXPECT_DOUBLE_EQ(at(open.latency_ms, open, 1.0, "direct").value, 9.3);
  EXPECT_EQ(at(open.latency_ms, open, 1.0, "direct").source,
            "tab:BMSim_OpenLoop, row Avg. Latency, column SVO");
}

/// `cell` of a LaTeX tabular without markup: no commands, braces or extra spaces; the
/// paper's dash ("--" or "-") as "-".
std::string plainCell(std::string cell) {
  cell = std::regex_replace(cell, std::regex(R"(\\multicolumn\{\d+\}\{[^}]*\})"), "");
  cell = std::regex_replace(cell, std::regex(R"(\\[A-Za-z]+)"), " ");
  cell = std::regex_replace(cell, std::regex(R"([{}])"), " ");
  cell = std::regex_replace(cell, std::regex(R"(\s+)"), " ");
  cell = std::regex_replace(cell, std::regex(R"(^ | $)"), "");
  return cell == "--" ? std::string("-") : cell;
}

/// The rows of the first tabular after `\label{label}` in `tex`, each a list of plain cells.
std::vector<std::vector<std::string>> latexRows(const std::string& tex, const std::string& label) {
  const std::size_t at = tex.find("\\label{" + label + "}");
  if (at == std::string::npos) return {};
  const std::size_t begin = tex.find('\n', tex.find("\\begin{tabular}", at));
  const std::size_t end = tex.find("\\end{tabular}", begin);
  const std::string body = tex.substr(begin, end - begin);
  std::vector<std::vector<std::string>> rows;
  std::size_t from = 0;
  for (std::size_t to; (to = body.find("\\\\", from)) != std::string::npos; from = to + 2) {
    std::vector<std::string> cells;
    std::stringstream row(body.substr(from, to - from));
    for (std::string cell; std::getline(row, cell, '&');) cells.push_back(plainCell(cell));
    rows.push_back(cells);
  }
  return rows;
}

std::vector<std::string> printed(const std::vector<PaperValue>& values) {
  std::vector<std::string> out;
  for (const PaperValue& v : values) out.push_back(v.printed);
  return out;
}

// every value of the file against the paper's own tabular rows
TEST(PaperTables, EveryValueIsThePapersLatex) {
  if (!fs::exists(kPaperSource)) GTEST_SKIP() << "the paper's LaTeX not found at " << kPaperSource;
  std::ifstream in(kPaperSource);
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string tex = buffer.str();
  for (const PaperTable& t : loadPaperTables(publishedTablesFile())) {
    const auto rows = latexRows(tex, t.label);
    ASSERT_FALSE(rows.empty()) << t.label;
    int checked = 0;
    for (const auto& cells : rows) {
      const std::string& name = cells.front();
      const std::vector<std::string> values(cells.begin() + 1, cells.end());
      const auto r = std::find(t.trajectories.begin(), t.trajectories.end(), name);
      if (r != t.trajectories.end()) {
        EXPECT_EQ(printed(t.cells[static_cast<std::size_t>(r - t.trajectories.begin())]), values)
            << t.label << " row " << name;
      } else if (name == "Avg. Latency") {
        EXPECT_EQ(printed(t.latency_ms), values) << t.label << " row " << name;
        EXPECT_NE(t.latency_ms.front().source.find("row " + name + ","), std::string::npos);
      } else if (name.starts_with("Avg.")) {
        EXPECT_EQ(printed(t.average), values) << t.label << " row " << name;
        EXPECT_NE(t.average.front().source.find("row " + name + ","), std::string::npos);
      } else if (name == "Seq.") {
        std::vector<std::string> designs;
        for (std::size_t g = 0; g < t.speeds_mps.size(); ++g)
          designs.insert(designs.end(), t.designs.begin(), t.designs.end());
        EXPECT_EQ(designs, values) << t.label << " header";
      } else {
        continue;
      }
      ++checked;
    }
    EXPECT_EQ(checked, 6 + 3) << t.label;  // six trajectories, the average, latency, header
  }
}

class PaperTablesFile : public clb::testing::ScratchDirTest {
 protected:
  /// The message of loading the shipped file with `from` replaced by `to`.
  std::string errorOf(const std::string& from, const std::string& to) {
    std::string text = readFile(publishedTablesFile());
    const std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
    writeFileAtomic(file(), text);
    try {
      loadPaperTables(file());
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "no error";
  }
  fs::path file() const { return root_ / "tables.yaml"; }
};

TEST_F(PaperTablesFile, ABadFileNamesTheFileTheLineAndTheField) {
  EXPECT_EQ(errorOf("cells: [0.23, 0.65,", "cells: [0.23, 0.6x,"),
            file().string() +
                ":30: field 'tables[0].rows[0].cells': item 1 '0.6x' is neither a non-negative "
                "number nor \"-\" (the paper's dash)");
  EXPECT_EQ(errorOf("0.49, 0.22, 0.14, 0.23, 0.37]", "0.49, 0.22, 0.14, 0.23]"),
            file().string() +
                ":30: field 'tables[0].rows[0].cells': row 's1' has 14 cells; the table has 15 "
                "columns (3 speeds x 5 designs)");
  EXPECT_EQ(
      errorOf("columns: [SVO, MSC, GF, ORB, VINS]", "columns: [SVO, MSC, GF, ORB, VIN]"),
      file().string() +
          ":27: field 'tables[0].columns': 'VIN' is not the paper name of one of the designs");
  EXPECT_EQ(errorOf("mode: closed", "mode: half"),
            file().string() +
                ":23: field 'tables[0].mode': value 'half' must be one of: closed, "
                "open");
  EXPECT_EQ(errorOf("    mode: closed\n", "    mode: closed\n    mood: calm\n"),
            file().string() +
                ":24: field 'tables[0].mood': unknown key; expected one of: label, caption, mode, "
                "imu, speed_headers, speeds_mps, columns, rows, average, latency_ms");
  EXPECT_NE(errorOf("    average:\n      row: Avg. RMS", "    averages:\n      row: Avg. RMS")
                .find("field 'tables[0].average': missing required field"),
            std::string::npos);
  const std::string missing = (root_ / "none.yaml").string();
  EXPECT_THROW(loadPaperTables(missing), ConfigError);
}

// configs/latencies/paper.yaml is the published latencies: each design's mean is the mean of
// its six closed-loop latency cells (both IMUs, three speeds), and its spread a quarter of it
TEST(PaperTables, ThePaperLatencyProfileIsTheMeanOfThePublishedLatencyRows) {
  sim::LatencyParams profile;
  config::loadFile(fs::path(CLBENCH_SOURCE_DIR) / "configs" / "latencies" / "paper.yaml", profile);
  const std::vector<PaperTable> tables = loadPaperTables(publishedTablesFile());
  ASSERT_EQ(profile.designs.size(), 5u);
  for (const sim::DesignLatency& d : profile.designs) {
    SCOPED_TRACE(d.estimator);
    double sum = 0.0;
    int cells = 0;
    for (const PaperTable& t : tables) {
      if (t.mode != "closed") continue;
      for (std::size_t c = 0; c < t.latency_ms.size(); ++c) {
        if (t.estimators[c % t.estimators.size()] != d.estimator) continue;
        sum += t.latency_ms[c].value;
        ++cells;
      }
    }
    EXPECT_EQ(cells, 6);
    EXPECT_NEAR(d.mean_ms, sum / cells, 0.005);
    EXPECT_NEAR(d.stddev_ms, d.mean_ms / 4, 0.005);
  }
}

}  // namespace
}  // namespace clb::sweep
