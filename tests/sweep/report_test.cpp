#include "clbench/sweep/report.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>

#include <unistd.h>

#include <filesystem>

#include "clbench/config/config.hpp"
#include "clbench/core/error.hpp"
#include "clbench/io/tum.hpp"
#include "clbench/sim/experiment.hpp"

namespace clb::sweep {
namespace {

nlohmann::json result(const std::string& traj, double speed, const std::string& est,
                      const std::string& status, nlohmann::json rmse, double latency_ms = 30.0,
                      const std::string& mode = "closed") {
  return {{"task_status", status},
          {"mode", mode},
          {"imu", "adis16448"},
          {"trajectory", traj},
          {"speed_mps", speed},
          {"estimator", est},
          {"tracking.rmse_m", rmse},
          {"latency_ms.mean", latency_ms},
          {"estimation.aligned_rmse_m", rmse}};
}

/// Pixels within `tolerance` (sum of channel differences) of `rgb`; lines are antialiased.
int pixelsNear(const cv::Mat& image, const std::array<std::uint8_t, 3>& rgb, int tolerance = 40) {
  int n = 0;
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      const cv::Vec3b p = image.at<cv::Vec3b>(y, x);
      n += std::abs(p[2] - rgb[0]) + std::abs(p[1] - rgb[1]) + std::abs(p[0] - rgb[2]) < tolerance;
    }
  }
  return n;
}

std::vector<nlohmann::json> rows() {
  return {
      result("s1", 1.0, "truth", "ok", 0.10, 0.0),
      result("s1", 1.0, "truth", "ok", 0.20, 0.0),
      result("s1", 1.0, "synthetic", "ok", 0.30, 30.0),
      result("s1", 1.0, "synthetic", "error", nullptr, 30.0),  // a crash: the cell is a dash
      result("s2", 1.0, "truth", "ok", 0.40, 0.0),
      result("s2", 1.0, "synthetic", "failed", 12.0, 20.0),
      result("s2", 1.0, "synthetic", "failed", 11.0, 20.0),  // mean above 10 m: navigation failure
      result("s1", 1.5, "truth", "running", nullptr),        // ignored
  };
}

TEST(Report, CellsAreMeansOverRepeatsWithFailuresAsDashes) {
  const auto tables = buildTables(rows());
  ASSERT_EQ(tables.size(), 1u);
  const ReportTable& t = tables[0];
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[0].first, "s1");
  EXPECT_EQ(t.estimators, (std::vector<std::string>{"truth", "synthetic"}));
  EXPECT_FALSE(t.cells[0][0].dash);
  EXPECT_NEAR(t.cells[0][0].mean, 0.15, 1e-12);
  EXPECT_EQ(t.cells[0][0].repeats, 2);
  EXPECT_TRUE(t.cells[0][1].dash);
  EXPECT_EQ(t.cells[0][1].values, 1);
  EXPECT_TRUE(t.cells[1][1].dash);
  EXPECT_NEAR(t.cells[1][1].mean, 11.5, 1e-12);
  EXPECT_NEAR(t.average[0], (0.15 + 0.40) / 2, 1e-12);
  EXPECT_TRUE(std::isnan(t.average[1]));
  EXPECT_NEAR(t.latency_ms[1], 25.0, 1e-12);
  // a larger threshold keeps the 11.5 m cell
  EXPECT_FALSE(buildTables(rows(), 20.0)[0].cells[1][1].dash);
}

TEST(Report, OpenLoopOmitsRepeatsThatDidNotEndOk) {
  const auto tables = buildTables({result("s1", 1.0, "synthetic", "ok", 0.3, 30, "open"),
                                   result("s1", 1.0, "synthetic", "failed", 0.5, 30, "open"),
                                   result("s2", 1.0, "synthetic", "ok", 0.5, 30, "open")});
  ASSERT_EQ(tables.size(), 1u);
  EXPECT_EQ(tables[0].metric, "estimation.aligned_rmse_m");
  EXPECT_TRUE(tables[0].cells[0][0].dash);
  EXPECT_FALSE(tables[0].cells[1][0].dash);
}

TEST(Report, FormatsMarkdownLatexAndCsv) {
  const auto tables = buildTables(rows());
  const std::string md = formatTables(tables, "md");
  EXPECT_NE(md.find("| trajectory | speed (m/s) | truth | synthetic |"), std::string::npos) << md;
  EXPECT_NE(md.find("| s1 | 1.0 | 0.150 | - |"), std::string::npos) << md;
  EXPECT_NE(md.find("| average | | 0.275 | - |"), std::string::npos) << md;
  EXPECT_NE(md.find("| latency (ms) | | 0.0 | 25.0 |"), std::string::npos) << md;
  const std::string tex = formatTables(tables, "latex");
  EXPECT_NE(tex.find("s1 & 1.0 & 0.150 & - \\\\"), std::string::npos) << tex;
  EXPECT_NE(tex.find("\\begin{tabular}{llrr}"), std::string::npos) << tex;
  const std::string csv = formatTables(tables, "csv");
  EXPECT_NE(csv.find("closed,adis16448,tracking.rmse_m,s2,1.0,synthetic,2,2,11.500000,-\n"),
            std::string::npos)
      << csv;
  EXPECT_THROW(formatTables(tables, "html"), InvalidArgument);
}

TEST(Report, BoxPlotDrawsABoxPerEstimatorWithValues) {
  const auto all = rows();
  const auto tables = buildTables(all);
  const std::vector<unsigned char> png = renderBoxPlotPng(all, tables[0]);
  const cv::Mat image = cv::imdecode(png, cv::IMREAD_COLOR);
  ASSERT_EQ(image.cols, 900);
  ASSERT_EQ(image.rows, 500);
  // synthetic spans 0.3 to 12 m over three repeats: a tall filled box, beyond its legend swatch
  EXPECT_GT(pixelsNear(image, estimatorColor(1), 1), 5000);
  EXPECT_GT(pixelsNear(image, estimatorColor(0), 1), 100);
  ReportTable empty = tables[0];
  empty.imu = "none";
  EXPECT_THROW(renderBoxPlotPng(all, empty), InvalidArgument);
}

TEST(Report, LatencyPlotOnlyWhenLatenciesVary) {
  std::vector<nlohmann::json> study;
  for (double latency : {0.0, 30.0, 60.0, 100.0}) {
    study.push_back(result("s1", 1.0, "delayed_truth", "ok", 0.001 * latency, latency));
    study.push_back(result("s1", 1.0, "delayed_truth", "ok", 0.002 * latency, latency));
  }
  const auto tables = buildTables(study);
  const std::vector<unsigned char> png = renderLatencyPlotPng(study, tables[0]);
  const cv::Mat image = cv::imdecode(png, cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(image.cols, 1000);
  EXPECT_GT(pixelsNear(image, estimatorColor(0)),
            300);  // the line across the plot, not only its legend
  // one latency everywhere: nothing to plot against
  const auto single = rows();
  std::vector<nlohmann::json> same_latency{single[0], single[1], single[4]};
  EXPECT_TRUE(renderLatencyPlotPng(same_latency, buildTables(same_latency)[0]).empty());
}

TEST(Report, PathOverlayDrawsEveryRepeatInItsEstimatorsColour) {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("clbench_overlay_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string config = config::toYaml(sim::loadExperiment("default"));
  std::vector<nlohmann::json> all;
  for (int i = 0; i < 3; ++i) {
    nlohmann::json r = result("s1", 1.0, i < 2 ? "truth" : "synthetic", "ok", 0.1);
    r["task_run_dir"] = "tasks/t" + std::to_string(i);
    r["task_config"] = config;
    Trajectory path;
    for (int k = 0; k <= 50; ++k) {
      SE3 T = SE3::Identity();
      T.translation() = Eigen::Vector3d(9.0 - 0.2 * k, -5.0 + 0.5 * i, 0.0);
      path.push_back({k * 100'000'000LL, T});
    }
    fs::create_directories(dir / r["task_run_dir"].get<std::string>());
    io::writeTum(dir / r["task_run_dir"].get<std::string>() / "actual.tum", path);
    io::writeTum(dir / r["task_run_dir"].get<std::string>() / "desired.tum", path);
    all.push_back(r);
  }
  const auto tables = buildTables(all);
  const std::string png = renderPathOverlayPng(all, tables[0], 0, dir);
  const cv::Mat image =
      cv::imdecode(std::vector<unsigned char>(png.begin(), png.end()), cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty());
  // 10 m paths are ~500 px long; a legend swatch alone is far fewer pixels
  EXPECT_GT(pixelsNear(image, estimatorColor(0)),
            300);  // two truth paths (one under the desired path)
  EXPECT_GT(pixelsNear(image, estimatorColor(1)), 300);  // the synthetic path
  fs::remove_all(dir / "tasks");
  EXPECT_THROW(renderPathOverlayPng(all, tables[0], 0, dir), InvalidArgument);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace clb::sweep
