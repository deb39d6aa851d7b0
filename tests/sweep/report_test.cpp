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
#include "clbench/sweep/estimate.hpp"
#include "clbench/sweep/results_db.hpp"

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

// closed loop, a repeat stopped before its path's end has no tracking RMSE: a dash, though
// its RMSE up to the stop is under 10 m; a track-loss failure ran to the end and counts
TEST(Report, AClosedLoopRepeatStoppedEarlyIsANavigationFailure) {
  nlohmann::json left = result("s1", 1.0, "orb", "failed", 4.1);
  left["failure"] = "left the world: more than 30.000000 m from the origin";
  nlohmann::json lost = result("s2", 1.0, "orb", "failed", 0.4);
  lost["failure"] = "track loss 0.500000 >= 0.400000";
  const auto tables = buildTables({left, lost, result("s1", 1.0, "gf", "ok", 0.2)});
  ASSERT_EQ(tables.size(), 1u);
  const ReportTable& t = tables[0];
  ASSERT_EQ(t.estimators, (std::vector<std::string>{"orb", "gf"}));
  EXPECT_TRUE(t.cells[0][0].dash);
  EXPECT_EQ(t.cells[0][0].repeats, 1);
  EXPECT_EQ(t.cells[0][0].values, 0);
  EXPECT_FALSE(t.cells[1][0].dash);
  EXPECT_DOUBLE_EQ(t.cells[1][0].mean, 0.4);
  // open loop, a failed repeat is a dash whatever its failure (the paper omits track losses)
  nlohmann::json open = left;
  open["mode"] = "open";
  EXPECT_TRUE(buildTables({open})[0].cells[0][0].dash);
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
  EXPECT_DOUBLE_EQ(t.cells[0][0].min, 0.10);
  EXPECT_DOUBLE_EQ(t.cells[0][0].max, 0.20);
  // the spread and the latency of a cell over its repeats with a value
  EXPECT_DOUBLE_EQ(t.cells[1][1].min, 11.0);
  EXPECT_DOUBLE_EQ(t.cells[1][1].max, 12.0);
  EXPECT_EQ(t.cells[1][1].latencies, 2);
  EXPECT_DOUBLE_EQ(t.cells[1][1].latency_ms, 20.0);
  EXPECT_DOUBLE_EQ(t.cells[0][1].min, 0.30);  // the crashed repeat has no value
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

TEST(Report, ASweepsOtherAxesMakeColumnsSoNoCellMixesSettings) {
  // the latency experiment's axes: the tracking prior and the latency model's cpu_scale
  std::vector<nlohmann::json> study;
  for (const char* prior : {"motion_model", "imu"}) {
    for (int scale : {1, 4}) {
      nlohmann::json r =
          result("s1", 1.0, "orb", "ok", scale * (prior[0] == 'i' ? 0.1 : 0.2), 10.0 * scale);
      r["axis.estimator"] = "orb";
      r["axis.trajectory"] = "s1";
      r["axis.repeat"] = 0;
      r["axis.estimator.tracking_prior"] = prior;
      r["axis.latency.cpu_scale"] = scale;
      study.push_back(r);
    }
  }
  const auto tables = buildTables(study);
  ASSERT_EQ(tables.size(), 1u);
  EXPECT_EQ(
      tables[0].estimators,
      (std::vector<std::string>{"orb estimator.tracking_prior=motion_model latency.cpu_scale=1",
                                "orb estimator.tracking_prior=motion_model latency.cpu_scale=4",
                                "orb estimator.tracking_prior=imu latency.cpu_scale=1",
                                "orb estimator.tracking_prior=imu latency.cpu_scale=4"}));
  EXPECT_NEAR(tables[0].cells[0][3].mean, 0.4, 1e-12);  // imu at cpu_scale 4, alone
  // the latency plot draws one line per column without its latency axes: two, each
  // through both latencies
  const cv::Mat image = cv::imdecode(renderLatencyPlotPng(study, tables[0]), cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty());
  EXPECT_GT(pixelsNear(image, estimatorColor(0)), 300);
  EXPECT_GT(pixelsNear(image, estimatorColor(1)), 300);
  EXPECT_LT(pixelsNear(image, estimatorColor(2)), 50);  // no third line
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

TEST(Report, ACellWhoseRobotDidNotArriveIsMarkedAndExplained) {
  std::vector<nlohmann::json> study = rows();
  for (nlohmann::json& r : study) r["goal.reached"] = 1;
  study[1]["goal.reached"] = 0;  // truth on s1, one of two repeats
  study[5]["goal.reached"] = 0;  // a dash already says more
  const auto tables = buildTables(study);
  EXPECT_EQ(tables[0].cells[0][0].goal_missed, 1);
  EXPECT_EQ(tables[0].cells[1][0].goal_missed, 0);
  EXPECT_EQ(tables[0].cells[1][1].goal_missed, 1);
  const std::string md = formatTables(tables, "md");
  EXPECT_NE(md.find("| s1 | 1.0 | 0.150* | - |"), std::string::npos) << md;
  EXPECT_NE(md.find("| s2 | 1.0 | 0.400 | - |"), std::string::npos) << md;
  EXPECT_NE(md.find(std::string(kGoalNote) + "."), std::string::npos) << md;
  EXPECT_NE(formatTables(tables, "latex").find("\\footnotesize"), std::string::npos);
  EXPECT_NE(formatTables(tables, "csv").find(",s1,1.0,truth,2,2,0.150000,1,0.150*\n"),
            std::string::npos);
  // results without the field (builds before it) are not marked, and carry no note
  const std::string old = formatTables(buildTables(rows()), "md");
  EXPECT_EQ(old.find('*'), std::string::npos) << old;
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
  EXPECT_NE(csv.find("closed,adis16448,tracking.rmse_m,s2,1.0,synthetic,2,2,11.500000,0,-\n"),
            std::string::npos)
      << csv;
  EXPECT_THROW(formatTables(tables, "html"), InvalidArgument);
}

/// `rows()` as one sweep of one code version, each finished task with its build and times.
std::vector<nlohmann::json> pageRows(const std::string& git = "results-x-1") {
  std::vector<nlohmann::json> out = rows();
  int i = 0;
  for (nlohmann::json& r : out) {
    r["sweep"] = "status";
    r["task_label"] = "task " + std::to_string(i);
    r["task_started_utc"] = "2026-12-24T06:0" + std::to_string(i) + ":00.000Z";
    r["task_finished_utc"] = "2026-12-24T07:0" + std::to_string(i) + ":00.000Z";
    r["task_wall_s"] = 10.0;
    r["timing.sim_s"] = 360.0;
    r["latency_model"] = "constant";
    if (r["task_status"] == "ok" || r["task_status"] == "failed") {
      r["version.git"] = git;
      r["version.clbench"] = "0.1.0";
    }
    if (r["task_status"] == "failed") r["task_failure"] = "navigation failure";
    ++i;
  }
  return out;
}

nlohmann::json pageRun() {
  return {{"run_id", "h:1:t"},
          {"run_started_utc", "2026-12-24T05:59:00.000Z"},
          {"run_host", "benchhost"},
          {"run_cores", 2},
          {"run_load1", 1.5},
          {"run_jobs", 1},
          {"run_tasks", 8},
          {"run_git", "results-x-1"},
          {"run_commit", "0123456789abcdef0123456789abcdef01234567"},
          {"run_render_ms_per_stereo_pair", 11.25}};
}

TEST(ReportPage, NamesTheCodeVersionTheMachineAndTheCommands) {
  const PageOptions options{
      .db = "docs/results/x.db", .page = "docs/x.md", .cost_sweeps = {"smoke"}};
  const std::string page = formatPage(pageRows(), {pageRun()}, options);
  EXPECT_TRUE(page.starts_with("# Results\n")) << page;
  EXPECT_NE(page.find("| code version | `results-x-1` (`git describe` of the build that ran every "
                      "task; a tag), commit `0123456789abcdef0123456789abcdef01234567`, clbench "
                      "0.1.0 |"),
            std::string::npos)
      << page;
  EXPECT_NE(page.find("| 2026-12-24 05:59 | benchhost | 2 | 1.50 | 1 | 8 | 11.2 |"),
            std::string::npos)
      << page;
  EXPECT_NE(page.find("git checkout 0123456789abcdef0123456789abcdef01234567   # and build"),
            std::string::npos)
      << page;
  EXPECT_NE(page.find("clbench sweep run status --out runs/status --jobs 1\n"
                      "cp runs/status/results.sqlite docs/results/x.db\n"
                      "clbench report docs/results/x.db --format page --out docs/x.md\n"),
            std::string::npos)
      << page;
  EXPECT_NE(page.find("| ran | 2026-12-24 06:00 to 2026-12-24 07:07 UTC |"), std::string::npos)
      << page;
  EXPECT_NE(page.find("| cost | 8 episodes, 0.80 h of simulated time, 80 s of task wall time |"),
            std::string::npos)
      << page;
  EXPECT_NE(page.find("No task measured its latency"), std::string::npos) << page;
  // the tables and one line per episode, the failures with their reasons
  EXPECT_NE(page.find(formatTables(buildTables(rows()), "md")), std::string::npos) << page;
  EXPECT_NE(page.find("| task 2 | ok | 0.300 |"), std::string::npos) << page;
  EXPECT_NE(page.find("- task 5: navigation failure\n"), std::string::npos) << page;
  // the cost of the named sweeps from the database's wall times, on the run's 2 cores
  EXPECT_NE(page.find("`clbench sweep estimate smoke --from docs/results/x.db --jobs 2`:\n\n| "
                      "estimator | tasks |"),
            std::string::npos)
      << page;
  EXPECT_NE(page.find(formatEstimate(estimateSweep(loadSweep("smoke"), pageRows()), 2)),
            std::string::npos)
      << page;
  // a function of its inputs: the same page twice
  EXPECT_EQ(page, formatPage(pageRows(), {pageRun()}, options));
}

// with a plots folder the page shows its figures, linked relative to the page, and names the
// folder in its command; the figures are the report's (reportFigures), the same bytes twice
TEST(ReportPage, ShowsItsFiguresFromThePlotsFolder) {
  const PageOptions options{.db = "docs/results/x.db",
                            .page = "docs/results/x.md",
                            .cost_sweeps = {},
                            .plots = "docs/results/x"};
  const std::string page = formatPage(pageRows(), {pageRun()}, options);
  const std::vector<ReportFigure> figures = reportFigures(pageRows());
  ASSERT_FALSE(figures.empty());
  EXPECT_EQ(figures.front().file, "boxplot_closed_adis16448.png");
  for (const ReportFigure& f : figures) {
    EXPECT_NE(page.find("![" + f.file + "](x/" + f.file + ")\n\n" + f.caption + ".\n"),
              std::string::npos)
        << page;
    EXPECT_FALSE(f.png.empty()) << f.file;
  }
  EXPECT_NE(page.find("--out docs/results/x.md --plots docs/results/x`"), std::string::npos)
      << page;
  EXPECT_EQ(reportFigures(pageRows()).front().png, figures.front().png);
  // without the folder, no figures
  EXPECT_EQ(formatPage(pageRows(), {pageRun()}, {.cost_sweeps = {}}).find("## Figures"),
            std::string::npos);
}

// a page of a study counts the study's tasks the database has finished (by task id), the
// database's tasks of the sweep that another code version expanded differently, and what the
// rest costs at the database's rates, with the command that says so
TEST(ReportPage, ProgressOfAStudySaysWhatIsDoneWhatIsForeignAndWhatIsLeft) {
  const Sweep smoke = loadSweep("smoke");  // s1, s2 x delayed_truth, synthetic
  const auto taskOf = [&](const std::string& estimator) {
    return std::find_if(smoke.tasks.begin(), smoke.tasks.end(),
                        [&](const Task& t) { return t.experiment.estimator.id == estimator; })
        ->id;
  };
  std::vector<nlohmann::json> study = pageRows();
  for (std::size_t i = 0; i < study.size(); ++i) {
    nlohmann::json& r = study[i];
    r["sweep"] = "smoke";
    if (r["estimator"] == "truth") r["estimator"] = "delayed_truth";
    r["task_id"] = "foreign" + std::to_string(i);
  }
  study[0]["task_id"] = taskOf("delayed_truth");  // ok
  study[2]["task_id"] = taskOf("synthetic");      // ok
  const PageOptions options{
      .db = "docs/results/x.db", .page = "docs/x.md", .cost_sweeps = {}, .study = "smoke"};
  const std::string page = formatPage(study, {pageRun()}, options);
  const SweepEstimate rest = estimateSweep(smoke, study, EstimateTasks::kUnfinished);
  ASSERT_TRUE(rest.complete);
  char hours[32];
  std::snprintf(hours, sizeof hours, "%.2f", rest.wall_s / 3600.0 / 2);
  EXPECT_NE(page.find("| progress | 2 of the 4 tasks of `smoke` (by task id); 4 finished tasks of "
                      "`smoke` in the database are not among them (its code version expanded "
                      "the sweep to other experiments); left to run, 2 tasks: about " +
                      std::string(hours) +
                      " h on 2 cores (`clbench sweep estimate smoke --from docs/results/x.db "
                      "--remaining --jobs 2`) |\n"),
            std::string::npos)
      << page;
  // all of them done: no estimate
  for (std::size_t i = 0; i < smoke.tasks.size(); ++i) {
    study[i]["task_id"] = smoke.tasks[i].id;
    study[i]["task_status"] = "ok";
    study[i]["version.git"] = "results-x-1";
    study[i]["version.clbench"] = "0.1.0";
  }
  const std::string done = formatPage(study, {pageRun()}, options);
  EXPECT_NE(done.find("| progress | 4 of the 4 tasks of `smoke` (by task id); 3 finished tasks of "
                      "`smoke` in the database are not among them (its code version expanded "
                      "the sweep to other experiments) |\n"),
            std::string::npos)
      << done;
}

TEST(ReportPage, RefusesTwoCodeVersionsADirtyBuildAndNoFinishedTask) {
  std::vector<nlohmann::json> mixed = pageRows();
  mixed[0]["version.git"] = "results-x-2";
  try {
    formatPage(mixed, {pageRun()}, {.cost_sweeps = {}});
    FAIL() << "two code versions made one page";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("ran on 2 code versions: results-x-1 (5 tasks), "
                                         "results-x-2 (1 tasks)"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(formatPage(pageRows("0123456789ab-dirty"), {}, {.cost_sweeps = {}}),
               InvalidArgument);
  EXPECT_THROW(formatPage({result("s1", 1.0, "truth", "error", nullptr)}, {}, {.cost_sweeps = {}}),
               InvalidArgument);
  // a commit only from a run of the same build; a bare hash is no tag
  const std::string page = formatPage(pageRows("0123456789ab"), {pageRun()}, {.cost_sweeps = {}});
  EXPECT_NE(page.find("| code version | `0123456789ab` (`git describe` of the build that ran "
                      "every task), clbench 0.1.0 |"),
            std::string::npos)
      << page;
}

TEST(ReportPage, SchemaMismatchNamesNewAndDeletedColumns) {
  sim::Summary current;
  current.status = "ok";
  current.estimation.alignment = "posyaw";
  std::vector<nlohmann::json> db_rows{flattenSummary(current)};
  db_rows[0]["task_id"] = "a";
  db_rows[0]["axis.trajectory"] = "s1";
  EXPECT_EQ(schemaMismatch(db_rows, current), "");
  // a column of an optional field that this row lacks but another has is a live field
  db_rows.push_back(db_rows[0]);
  db_rows[1]["estimation.alignment_error"] = "too few pairs";
  EXPECT_EQ(schemaMismatch(db_rows, current), "");
  // a deleted field, and a field the database lacks
  db_rows[1]["tracking.old_rmse_m"] = 1.0;
  for (nlohmann::json& r : db_rows) r.erase("track_loss_ratio");
  const std::string problem = schemaMismatch(db_rows, current);
  EXPECT_NE(problem.find("the summary now writes 'track_loss_ratio', which the database lacks"),
            std::string::npos)
      << problem;
  EXPECT_NE(problem.find("the database's column 'tracking.old_rmse_m' is not a field of the "
                         "summary now"),
            std::string::npos)
      << problem;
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

namespace clb::sweep {
namespace {

/// A row of the synthetic drift-latency sweep, its axes stored as the runner stores them (text).
nlohmann::json driftRow(const std::string& drift, const std::string& latency_ms,
                        const std::string& yaw, const std::string& status, nlohmann::json rmse) {
  nlohmann::json r =
      result("s1", 1.0, "synthetic", status, std::move(rmse), std::stod(latency_ms) + 5.0);
  r["task_label"] = "drift " + drift + " latency " + latency_ms;
  r["axis.estimator.drift_percent"] = drift;
  r["axis.latency.constant_ms"] = latency_ms;
  r["axis.estimator.yaw_drift_deg_per_m"] = yaw;
  r["axis.repeat"] = "0";
  return r;
}

/// Two heading drifts x drifts 2, 0.5, 1 (out of order) x latencies 50, 0, two repeats each:
/// RMSE 0.01 * drift * (1 + latency / 50) * repeat (1 or 2); at heading drift 0.4 the cell
/// (1 %, 50 ms) has a crashed repeat and the cell (2 %, 50 ms) passes 10 m.
std::vector<nlohmann::json> driftRows() {
  std::vector<nlohmann::json> out;
  for (const std::string yaw : {"0", "0.4"}) {
    for (const std::string drift : {"2", "0.5", "1"}) {
      for (const std::string latency : {"50", "0"}) {
        for (int repeat = 1; repeat <= 2; ++repeat) {
          double rmse = 0.01 * std::stod(drift) * (1.0 + std::stod(latency) / 50.0) * repeat;
          nlohmann::json r = driftRow(drift, latency, yaw, "ok", rmse);
          if (yaw == "0.4" && latency == "50" && drift == "1" && repeat == 2)
            r = driftRow(drift, latency, yaw, "error", nullptr);
          if (yaw == "0.4" && latency == "50" && drift == "2")
            r = driftRow(drift, latency, yaw, "failed", 11.0 * repeat);
          r["axis.repeat"] = std::to_string(repeat - 1);
          out.push_back(r);
        }
      }
    }
  }
  out.push_back(driftRow("4", "0", "0", "running", nullptr));  // ignored
  return out;
}

TEST(Report, DriftLatencyMapsAreMeansOverRepeatsPerHeadingDrift) {
  const auto maps = buildDriftLatencyMaps(driftRows());
  ASSERT_EQ(maps.size(), 2u);
  const DriftLatencyMap& m = maps[0];
  EXPECT_EQ(m.series, "synthetic estimator.yaw_drift_deg_per_m=0");
  EXPECT_EQ(maps[1].series, "synthetic estimator.yaw_drift_deg_per_m=0.4");
  EXPECT_EQ(m.mode, "closed");
  EXPECT_EQ(m.imu, "adis16448");
  EXPECT_EQ(m.trajectory, "s1");
  EXPECT_EQ(m.metric, "tracking.rmse_m");
  EXPECT_EQ(m.drift_percent, (std::vector<double>{0.5, 1.0, 2.0}));  // ascending, no running 4
  EXPECT_EQ(m.latency_ms, (std::vector<double>{0.0, 50.0}));
  ASSERT_EQ(m.cells.size(), 3u);
  ASSERT_EQ(m.cells[0].size(), 2u);
  // (2 %, 50 ms): 0.01 * 2 * 2 * (1 + 2) / 2
  EXPECT_NEAR(m.cells[2][1].mean, 0.06, 1e-12);
  EXPECT_EQ(m.cells[2][1].repeats, 2);
  EXPECT_FALSE(m.cells[2][1].dash);
  EXPECT_NEAR(m.cells[0][0].mean, 0.0075, 1e-12);
  // the failures at heading drift 0.4: a crashed repeat, and a mean above 10 m
  const DriftLatencyMap& yaw = maps[1];
  EXPECT_TRUE(yaw.cells[1][1].dash);
  EXPECT_EQ(yaw.cells[1][1].values, 1);
  EXPECT_TRUE(yaw.cells[2][1].dash);
  EXPECT_NEAR(yaw.cells[2][1].mean, 16.5, 1e-12);
  EXPECT_FALSE(yaw.cells[1][0].dash);
  EXPECT_FALSE(buildDriftLatencyMaps(driftRows(), 20.0)[1].cells[2][1].dash);
  EXPECT_EQ(yaw.stem(), "closed_adis16448_s1_1.0_yaw_drift_deg_per_m-0.4");
  // another latency axis is one of the other axes: a map per value
  std::vector<nlohmann::json> policies;
  for (const char* policy : {"latest", "queue"}) {
    for (nlohmann::json r : driftRows()) {
      r["axis.latency.frame_policy"] = policy;
      policies.push_back(r);
    }
  }
  const auto by_policy = buildDriftLatencyMaps(policies);
  ASSERT_EQ(by_policy.size(), 4u);
  EXPECT_EQ(by_policy[3].series,
            "synthetic estimator.yaw_drift_deg_per_m=0.4 latency.frame_policy=queue");
  EXPECT_EQ(by_policy[3].cells[2][1].repeats, 2);
}

TEST(Report, NoDriftLatencyMapWithoutTheDriftAxisOrTheLatencyAxis) {
  EXPECT_TRUE(buildDriftLatencyMaps(rows()).empty());
  std::vector<nlohmann::json> latency_only = driftRows(), drift_only = driftRows();
  for (auto& r : latency_only) r.erase("axis.estimator.drift_percent");
  for (auto& r : drift_only) r.erase("axis.latency.constant_ms");
  EXPECT_TRUE(buildDriftLatencyMaps(latency_only).empty());
  EXPECT_TRUE(buildDriftLatencyMaps(drift_only).empty());
  // an axis value that is not a number names the task and the column
  std::vector<nlohmann::json> bad = driftRows();
  bad[3]["axis.latency.constant_ms"] = "fast";
  try {
    buildDriftLatencyMaps(bad);
    ADD_FAILURE() << "no error";
  } catch (const InvalidArgument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("axis.latency.constant_ms = 'fast'"), std::string::npos) << what;
    EXPECT_NE(what.find("'drift 2 latency 0'"), std::string::npos) << what;
  }
}

TEST(Report, DriftLatencyMapColoursEachCellAndMarksFailures) {
  const auto maps = buildDriftLatencyMaps(driftRows());
  const cv::Mat clean = cv::imdecode(renderDriftLatencyMapPng(maps[0]), cv::IMREAD_COLOR);
  const cv::Mat failing = cv::imdecode(renderDriftLatencyMapPng(maps[1]), cv::IMREAD_COLOR);
  ASSERT_FALSE(clean.empty());
  ASSERT_FALSE(failing.empty());
  // the smallest mean at the dark end of the scale, the largest at the bright end: each a
  // filled cell (at least 60 x 40 px), not only the legend bar's rows
  const std::array<std::uint8_t, 3> dark{68, 1, 84}, bright{253, 231, 37}, failure{190, 190, 190};
  EXPECT_GT(pixelsNear(clean, dark, 6), 1500);
  EXPECT_GT(pixelsNear(clean, bright, 6), 1500);
  EXPECT_LT(pixelsNear(clean, failure, 3), 300);  // antialiased text only
  // two failure cells, grey
  EXPECT_GT(pixelsNear(failing, failure, 3), 2 * 10000);
  // a map without a value cannot be drawn
  DriftLatencyMap empty = maps[1];
  for (auto& cells : empty.cells)
    for (ReportCell& c : cells) c.dash = true;
  EXPECT_THROW(renderDriftLatencyMapPng(empty), InvalidArgument);
}

// a design of another study sits on the map at its drift (relative error over its longest
// segment) and its latency (between the columns' delivered latencies), labelled with its RMSE
TEST(Report, DriftLatencyMapMarksTheDesignsOfAStudy) {
  const auto design = [](const char* traj, const char* est, double rmse, double latency,
                         double long_percent) {
    nlohmann::json r = result(traj, 1.0, est, "ok", rmse, latency);
    r["estimation.relative.0.segment_m"] = 1.0;
    r["estimation.relative.0.trans_mean_percent"] = 5.0;  // a shorter segment: not the drift
    r["estimation.relative.1.segment_m"] = 10.0;
    r["estimation.relative.1.trans_mean_percent"] = long_percent;
    return r;
  };
  std::vector<nlohmann::json> study{
      design("s1", "gf", 0.10, 20.0, 0.5),          design("s1", "gf", 0.20, 40.0, 1.5),
      design("m1", "msckf", 0.3, 10.0, 1.0),         // another trajectory: no mark
      design("s1", "synthetic", 0.3, 10.0, 1.0),     // the surface's own estimator: no mark
      result("s1", 1.0, "orb", "ok", 0.2, 10.0),     // no drift: no mark
      result("s1", 1.0, "direct", "error", nullptr)  // crashed: no mark
  };
  auto maps = buildDriftLatencyMaps(driftRows());
  const std::vector<unsigned char> bare = renderDriftLatencyMapPng(maps[0]);
  markDesigns(maps, study);
  ASSERT_EQ(maps[0].marks.size(), 1u);
  ASSERT_EQ(maps[1].marks.size(), 1u);  // every map of the trajectory, speed and IMU
  const DriftLatencyMap::Mark& gf = maps[0].marks[0];
  EXPECT_EQ(gf.label, "gf");
  EXPECT_DOUBLE_EQ(gf.drift_percent, 1.0);
  EXPECT_DOUBLE_EQ(gf.segment_m, 10.0);
  EXPECT_DOUBLE_EQ(gf.latency_ms, 30.0);
  EXPECT_NEAR(gf.metric, 0.15, 1e-12);
  EXPECT_EQ(gf.tasks, 2);
  // drawn: the columns deliver 5 and 55 ms (driftRow), so 30 ms is halfway between their
  // centres, on the 1 % row's centre: (90 + 360, 100 + 1.5 * 120) px, a black dot
  const cv::Mat marked = cv::imdecode(renderDriftLatencyMapPng(maps[0]), cv::IMREAD_COLOR);
  const cv::Mat plain = cv::imdecode(bare, cv::IMREAD_COLOR);
  ASSERT_FALSE(marked.empty());
  const auto dark = [](const cv::Mat& m, int x, int y) {
    const cv::Vec3b p = m.at<cv::Vec3b>(y, x);
    return p[0] + p[1] + p[2] < 60;
  };
  EXPECT_TRUE(dark(marked, 450, 280));
  EXPECT_FALSE(dark(plain, 450, 280));
  EXPECT_FALSE(dark(marked, 455, 280));  // the white ring around the dot
}

TEST(Report, LatencyPlotHasOnePointPerLatencySetting) {
  // the designs' sweep: a latency.constant_ms axis whose mean latency differs a little
  // between trajectories; one line per design, every setting a point
  std::vector<nlohmann::json> study;
  for (const char* design : {"orb", "msckf"}) {
    for (int latency : {0, 50, 100}) {
      for (const char* traj : {"s1", "m1"}) {
        const double rmse = design[0] == 'o' ? 0.1 + 0.001 * latency : 0.3 + 0.002 * latency;
        nlohmann::json r = result(traj, 1.0, design, "ok", rmse, latency + (traj[0] == 'm'));
        r["axis.latency.constant_ms"] = std::to_string(latency);
        study.push_back(r);
      }
    }
  }
  const auto tables = buildTables(study);
  ASSERT_EQ(tables.size(), 1u);
  EXPECT_EQ(tables[0].estimators.size(), 6u);  // a column per design and latency
  const cv::Mat image = cv::imdecode(renderLatencyPlotPng(study, tables[0]), cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty());
  EXPECT_GT(pixelsNear(image, estimatorColor(0)), 300);
  EXPECT_GT(pixelsNear(image, estimatorColor(1)), 300);
  EXPECT_LT(pixelsNear(image, estimatorColor(2)), 50);
}

}  // namespace
}  // namespace clb::sweep
