#include "clbench/sweep/paper_compare.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>

#include "clbench/core/error.hpp"

namespace clb::sweep {
namespace {

nlohmann::json result(const std::string& traj, double speed, const std::string& est,
                      const std::string& status, nlohmann::json rmse, double latency_ms,
                      const std::string& mode = "closed", const std::string& imu = "adis16448") {
  return {{"task_status", status},
          {"mode", mode},
          {"imu", imu},
          {"trajectory", traj},
          {"speed_mps", speed},
          {"estimator", est},
          {"tracking.rmse_m", rmse},
          {"latency_ms.mean", latency_ms},
          {"compute_ms.mean", latency_ms / 2},  // the processing span: half the latency here
          {"estimation.aligned_rmse_m", rmse}};
}

/// Closed loop, high-end IMU: two designs of the paper, a user's estimator `mine`, a row
/// (x1) and a speed (2.0) the paper does not have.
std::vector<nlohmann::json> rows() {
  return {
      result("s1", 0.5, "direct", "ok", 0.10, 10.0),
      result("s1", 0.5, "direct", "ok", 0.20, 20.0),
      result("s2", 0.5, "direct", "ok", 0.30, 30.0),
      result("s1", 0.5, "gf", "ok", 12.0, 40.0),
      result("s1", 0.5, "gf", "failed", 11.0, 40.0),  // mean over 10 m: a navigation failure
      result("s1", 0.5, "mine", "ok", 0.40, 5.0),
      result("s1", 0.5, "mine", "ok", 0.60, 7.0),
      result("x1", 0.5, "mine", "ok", 0.70, 6.0),
      result("s1", 1.0, "direct", "error", nullptr, NAN),  // a crash: a dash
      result("s1", 2.0, "direct", "ok", 0.50, 9.0),
  };
}

std::vector<ComparisonTable> comparison(const std::vector<nlohmann::json>& r = rows()) {
  return compareWithPaper(buildTables(r), loadPaperTables(publishedTablesFile()));
}

std::size_t columnOf(const ComparisonTable& t, const std::string& estimator) {
  for (std::size_t c = 0; c < t.columns.size(); ++c) {
    if (t.columns[c].estimator == estimator) return c;
  }
  throw InvalidArgument("no column " + estimator);
}

std::size_t rowOf(const ComparisonTable& t, const std::string& trajectory, double speed) {
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    if (t.rows[r] == std::make_pair(trajectory, speed)) return r;
  }
  throw InvalidArgument("no row " + trajectory);
}

TEST(PaperCompare, CellsHoldOursWithItsSpreadBesideThePapers) {
  const auto tables = comparison();
  ASSERT_EQ(tables.size(), 1u);
  const ComparisonTable& t = tables[0];
  EXPECT_EQ(t.label, "tab:Nav_RMSE_High");
  EXPECT_EQ(t.imu, "adis16448");
  EXPECT_EQ(t.metric, "tracking.rmse_m");
  // the paper's designs in its order, then the user's estimator
  ASSERT_EQ(t.columns.size(), 6u);
  EXPECT_EQ(t.columns[0].estimator, "direct");
  EXPECT_EQ(t.columns[0].paper_design, "SVO");
  EXPECT_EQ(t.columns[4].estimator, "sliding_window");
  EXPECT_EQ(t.columns[5].estimator, "mine");
  EXPECT_EQ(t.columns[5].paper_design, "");
  // the paper's 18 rows, the results' x1 row in its speed group, the results' 2.0 m/s group
  EXPECT_EQ(t.speeds_mps, (std::vector<double>{0.5, 1.0, 1.5, 2.0}));
  ASSERT_EQ(t.rows.size(), 18u + 1u + 1u);
  EXPECT_EQ(t.rows[6], std::make_pair(std::string("x1"), 0.5));
  EXPECT_EQ(t.rows.back(), std::make_pair(std::string("s1"), 2.0));

  const ComparisonCell& direct = t.cells[rowOf(t, "s1", 0.5)][columnOf(t, "direct")];
  EXPECT_EQ(direct.ours.repeats, 2);
  EXPECT_NEAR(direct.ours.mean, 0.15, 1e-12);
  EXPECT_DOUBLE_EQ(direct.ours.min, 0.10);
  EXPECT_DOUBLE_EQ(direct.ours.max, 0.20);
  EXPECT_EQ(direct.paper.printed, "0.23");
  const ComparisonCell& gf = t.cells[rowOf(t, "s1", 0.5)][columnOf(t, "gf")];
  EXPECT_TRUE(gf.ours.dash);  // the report's rule: mean 11.5 m
  EXPECT_EQ(gf.paper.printed, "0.11");
  EXPECT_TRUE(t.cells[rowOf(t, "s1", 1.0)][columnOf(t, "direct")].ours.dash);  // the crash
  const ComparisonCell& mine = t.cells[rowOf(t, "s1", 0.5)][columnOf(t, "mine")];
  EXPECT_NEAR(mine.ours.mean, 0.5, 1e-12);
  EXPECT_FALSE(mine.paper.present());
  const ComparisonCell& not_run = t.cells[rowOf(t, "m1", 0.5)][columnOf(t, "orb")];
  EXPECT_EQ(not_run.ours.repeats, 0);
  EXPECT_EQ(not_run.paper.printed, "0.31");
  EXPECT_FALSE(t.cells[rowOf(t, "x1", 0.5)][columnOf(t, "mine")].paper.present());
}

TEST(PaperCompare, GroupsHaveAveragesFailuresAndLatencies) {
  const ComparisonTable t = comparison()[0];
  const ComparisonGroup& direct = t.groups[0][columnOf(t, "direct")];
  EXPECT_NEAR(direct.average, (0.15 + 0.30) / 2, 1e-12);
  EXPECT_EQ(direct.paper_average.printed, "0.78");
  EXPECT_EQ(direct.cells_run, 2);
  EXPECT_EQ(direct.failures, 0);
  EXPECT_EQ(direct.paper_cells, 6);
  EXPECT_EQ(direct.paper_failures, 0);
  EXPECT_NEAR(direct.latency_ms, 20.0, 1e-12);  // over the group's three tasks
  EXPECT_EQ(direct.paper_latency_ms.printed, "8.9");
  const ComparisonGroup& gf = t.groups[0][columnOf(t, "gf")];
  EXPECT_TRUE(std::isnan(gf.average));
  EXPECT_EQ(gf.failures, 1);
  EXPECT_EQ(gf.paper_failures, 1);  // l1
  const ComparisonGroup& vins = t.groups[0][columnOf(t, "sliding_window")];
  EXPECT_EQ(vins.cells_run, 0);
  EXPECT_EQ(vins.paper_failures, 6);
  EXPECT_TRUE(vins.paper_average.dash());
  const ComparisonGroup& crashed = t.groups[1][columnOf(t, "direct")];
  EXPECT_EQ(crashed.failures, 1);
  EXPECT_TRUE(std::isnan(crashed.latency_ms));
  EXPECT_EQ(crashed.paper_failures, 1);  // m1
  const ComparisonGroup& mine = t.groups[0][columnOf(t, "mine")];
  EXPECT_NEAR(mine.average, (0.5 + 0.7) / 2, 1e-12);
  EXPECT_NEAR(mine.latency_ms, 6.0, 1e-12);
  EXPECT_EQ(mine.paper_cells, 0);
  EXPECT_FALSE(mine.paper_average.present());
  const ComparisonGroup& faster = t.groups[3][columnOf(t, "direct")];
  EXPECT_NEAR(faster.average, 0.5, 1e-12);
  EXPECT_FALSE(faster.paper_latency_ms.present());
}

TEST(PaperCompare, ACellWhoseRobotDidNotArriveIsMarkedAndExplained) {
  std::vector<nlohmann::json> r = rows();
  r[1]["goal.reached"] = 0;  // direct on s1 at 0.5 m/s, one of two repeats
  const std::string md = formatComparison(comparison(r), "md");
  EXPECT_NE(md.find("| s1 | 0.5 | 0.150* (0.100-0.200) vs 0.23 |"), std::string::npos) << md;
  EXPECT_NE(md.find(std::string(kGoalNote) + "."), std::string::npos) << md;
  EXPECT_EQ(formatComparison(comparison(), "md").find(kGoalNote), std::string::npos);
}

TEST(PaperCompare, FormatsMarkdownLatexAndCsv) {
  const auto tables = comparison();
  const std::string md = formatComparison(tables, "md");
  EXPECT_NE(md.find("### tab:Nav_RMSE_High: Closed-loop Outcomes with High-end IMU ADIS16448 "
                    "(Tracking RMSE in m; Latency in ms); clbench closed loop, IMU adis16448, "
                    "tracking.rmse_m\n"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| trajectory | speed (m/s) | direct (SVO) | msckf (MSC) | gf (GF) | orb "
                    "(ORB) | sliding_window (VINS) | mine |\n|---|---|---|---|---|---|---|---|\n"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| s1 | 0.5 | 0.150 (0.100-0.200) vs 0.23 | n/a vs 0.65 | - vs 0.11 | n/a "
                    "vs 0.24 | n/a vs - | 0.500 (0.400-0.600) vs n/a |\n"),
            std::string::npos)
      << md;
  EXPECT_NE(
      md.find(
          "| x1 | 0.5 | n/a vs n/a | n/a vs n/a | n/a vs n/a | n/a vs n/a | n/a vs "
          "n/a | 0.700 (0.700-0.700) vs n/a |\n| average | 0.5 | 0.225 vs 0.78 | n/a "
          "vs 1.70 | - vs 0.16 | n/a vs 0.30 | n/a vs - | 0.600 vs n/a |\n| failures | "
          "0.5 | 0 of 2 vs 0 of 6 | n/a vs 0 of 6 | 1 of 1 vs 1 of 6 | n/a vs 2 of 6 | "
          "n/a vs 6 of 6 | 0 of 2 vs n/a |\n| latency (ms) | 0.5 | 20.0 vs 8.9 | n/a vs "
          "17.7 | 40.0 vs 32.8 | n/a vs 52.4 | n/a vs 55.0 | 6.0 vs n/a |\n| processing (ms) | 0.5 "
          "| 10.0 vs 8.9 | n/a vs 17.7 | 20.0 vs 32.8 | n/a vs 52.4 | n/a vs 55.0 | 3.0 vs "
          "n/a |\n"),
      std::string::npos)
      << md;
  EXPECT_NE(md.find("| latency (ms) | 1.0 | - vs 8.9 |"), std::string::npos) << md;
  const std::string tex = formatComparison(tables, "latex");
  EXPECT_NE(tex.find("\\begin{tabular}{llllllll}"), std::string::npos) << tex;
  EXPECT_NE(tex.find("Trajectory & Speed & direct (SVO) & msckf (MSC) & gf (GF) & orb (ORB) & "
                     "sliding\\_window (VINS) & mine \\\\"),
            std::string::npos)
      << tex;
  EXPECT_NE(tex.find("    s1 & 0.5 & 0.150 (0.100-0.200) vs 0.23 &"), std::string::npos) << tex;
  EXPECT_NE(tex.find("latency (ms) & 0.5 & 20.0 vs 8.9 & n/a vs 17.7 & 40.0 vs 32.8 & n/a vs "
                     "52.4 & n/a vs 55.0 & 6.0 vs n/a \\\\\n    processing (ms) & 0.5 & 10.0 vs "
                     "8.9 & n/a vs 17.7 & 20.0 vs 32.8 & n/a vs 52.4 & n/a vs 55.0 & 3.0 vs n/a "
                     "\\\\\n    \\hline\n"),
            std::string::npos)
      << tex;
  const std::string csv = formatComparison(tables, "csv");
  EXPECT_TRUE(
      csv.starts_with("table,mode,imu,metric,kind,trajectory,speed_mps,estimator,"
                      "paper_design,repeats,values,mean,min,max,ours,paper,paper_source\n"))
      << csv;
  EXPECT_NE(csv.find("tab:Nav_RMSE_High,closed,adis16448,tracking.rmse_m,cell,s1,0.5,direct,SVO,"
                     "2,2,0.150000,0.100000,0.200000,0.150 (0.100-0.200),0.23,\"tab:Nav_RMSE_High, "
                     "row s1, column 0.5m/s SVO\"\n"),
            std::string::npos)
      << csv;
  EXPECT_NE(csv.find("tab:Nav_RMSE_High,closed,adis16448,tracking.rmse_m,cell,s1,0.5,mine,,2,2,"
                     "0.500000,0.400000,0.600000,0.500 (0.400-0.600),n/a,\n"),
            std::string::npos)
      << csv;
  EXPECT_NE(csv.find(",average,,0.5,direct,SVO,,,0.225000,,,0.225,0.78,\"tab:Nav_RMSE_High, row "
                     "Avg. RMS, column 0.5m/s SVO\"\n"),
            std::string::npos)
      << csv;
  EXPECT_NE(csv.find(",failures,,0.5,gf,GF,1,,1,,,1 of 1,1,\"tab:Nav_RMSE_High, the dashes of the "
                     "column\"\n"),
            std::string::npos)
      << csv;
  EXPECT_NE(csv.find(",latency_ms,,0.5,direct,SVO,,,20.000000,,,20.0,8.9,\"tab:Nav_RMSE_High, row "
                     "Avg. Latency, column 0.5m/s SVO\"\n"),
            std::string::npos)
      << csv;
  EXPECT_NE(csv.find(",processing_ms,,0.5,direct,SVO,,,10.000000,,,10.0,8.9,\"tab:Nav_RMSE_High, "
                     "row Avg. Latency, column 0.5m/s SVO\""),
            std::string::npos)
      << csv;
  EXPECT_THROW(formatComparison(tables, "html"), InvalidArgument);
  // a function of its inputs
  EXPECT_EQ(csv, formatComparison(comparison(), "csv"));
}

TEST(PaperCompare, OpenLoopMatchesTheOpenTableOfAnyImuAndNoMatchIsAnError) {
  const auto open = comparison({result("s1", 1.0, "orb", "ok", 0.2, 40.0, "open", "mpu6000"),
                                result("s1", 1.0, "orb", "failed", 0.3, 40.0, "open", "mpu6000")});
  ASSERT_EQ(open.size(), 1u);
  EXPECT_EQ(open[0].label, "tab:BMSim_OpenLoop");
  EXPECT_EQ(open[0].metric, "estimation.aligned_rmse_m");
  EXPECT_EQ(open[0].rows.size(), 6u);
  EXPECT_TRUE(open[0].cells[0][columnOf(open[0], "orb")].ours.dash);  // a repeat not ok
  EXPECT_EQ(open[0].cells[0][columnOf(open[0], "orb")].paper.printed, "0.14");
  try {
    comparison({result("s1", 1.0, "orb", "ok", 0.2, 40.0, "closed", "adis16448_rotors")});
    FAIL() << "a table without a paper table compared";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("no table of the results (closed loop IMU "
                                         "adis16448_rotors) has a paper table (closed loop IMU "
                                         "adis16448, closed loop IMU mpu6000, open loop (any "
                                         "IMU))"),
              std::string::npos)
        << e.what();
  }
}

/// Pixels within a small distance of `rgb`.
int pixelsNear(const cv::Mat& image, const std::array<std::uint8_t, 3>& rgb) {
  int n = 0;
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      const cv::Vec3b p = image.at<cv::Vec3b>(y, x);
      n += std::abs(p[2] - rgb[0]) + std::abs(p[1] - rgb[1]) + std::abs(p[0] - rgb[2]) < 10;
    }
  }
  return n;
}

TEST(PaperCompare, ThePlotDrawsACircleForEachCellWithBothValues) {
  const ComparisonTable t = comparison()[0];
  const std::vector<unsigned char> png = renderComparisonPng(t);
  const cv::Mat image = cv::imdecode(png, cv::IMREAD_COLOR);
  ASSERT_EQ(image.cols, 700);
  ASSERT_EQ(image.rows, 700);
  // direct has two cells with both values; orb only its legend marker; mine no paper value
  const int direct = pixelsNear(image, estimatorColor(columnOf(t, "direct")));
  const int orb = pixelsNear(image, estimatorColor(columnOf(t, "orb")));
  EXPECT_GT(direct, orb + 100) << direct << " " << orb;
  EXPECT_EQ(png, renderComparisonPng(t));
}

// a sweep with another axis (here the latency regime) gives a design several columns of
// the results: each is a column of that design, beside the paper's value
TEST(PaperCompare, AColumnWithAnotherAxisIsStillItsDesign) {
  auto with_latency = [](nlohmann::json row, const std::string& latency) {
    row["axis.latency"] = latency;
    return row;
  };
  const std::vector<nlohmann::json> r = {
      with_latency(result("s1", 0.5, "gf", "ok", 0.10, 8.0), "measured"),
      with_latency(result("s1", 0.5, "gf", "ok", 0.30, 32.0), "paper"),
      with_latency(result("s1", 0.5, "mine", "ok", 0.20, 5.0), "paper"),
  };
  const std::vector<ComparisonTable> tables = comparison(r);
  const ComparisonTable& t = tables.front();
  ASSERT_EQ(t.columns.size(), 7u);  // direct, msckf, gf twice, orb, sliding_window, mine
  EXPECT_EQ(t.columns[2].label, "gf latency=measured");
  EXPECT_EQ(t.columns[3].label, "gf latency=paper");
  EXPECT_EQ(t.columns[3].estimator, "gf");
  EXPECT_EQ(t.columns[3].paper_design, "GF");
  EXPECT_EQ(t.columns[6].label, "mine latency=paper");
  EXPECT_EQ(t.columns[6].estimator, "mine");
  EXPECT_EQ(t.columns[1].label, "msckf");  // no results: the design alone
  const std::size_t s1 = rowOf(t, "s1", 0.5);
  EXPECT_NEAR(t.cells[s1][2].ours.mean, 0.10, 1e-12);
  EXPECT_NEAR(t.cells[s1][3].ours.mean, 0.30, 1e-12);
  EXPECT_EQ(t.cells[s1][3].paper.printed, t.cells[s1][2].paper.printed);
  EXPECT_TRUE(t.cells[s1][2].paper.present());
  const std::string md = formatComparison({t}, "md");
  EXPECT_NE(md.find("| gf latency=measured (GF) | gf latency=paper (GF) |"), std::string::npos)
      << md;
  // the slice the results ran: one row, one speed group
  const ComparisonTable slice =
      compareWithPaper(buildTables(r), loadPaperTables(publishedTablesFile()), true).front();
  EXPECT_EQ(slice.rows, (std::vector<std::pair<std::string, double>>{{"s1", 0.5}}));
  EXPECT_EQ(slice.speeds_mps, std::vector<double>{0.5});
  EXPECT_EQ(slice.groups.size(), 1u);
  EXPECT_EQ(slice.cells[0][3].paper.printed, t.cells[s1][3].paper.printed);
  // the paper's average of the slice is its cell there, not the printed all-row average
  EXPECT_EQ(slice.groups[0][3].paper_average.printed, slice.cells[0][3].paper.printed);
  EXPECT_NE(t.groups[0][3].paper_average.printed, slice.groups[0][3].paper_average.printed);
}

}  // namespace
}  // namespace clb::sweep
