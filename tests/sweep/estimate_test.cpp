#include "clbench/sweep/estimate.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "clbench/core/error.hpp"
#include "clbench/sim/episode.hpp"

namespace clb::sweep {
namespace {

const std::filesystem::path kConfigs = std::filesystem::path(CLBENCH_SOURCE_DIR) / "configs";

nlohmann::json row(const std::string& estimator, const std::string& status, double wall_s,
                   double sim_s, double load1) {
  return {{"estimator", estimator},
          {"task_status", status},
          {"task_wall_s", wall_s},
          {"timing.sim_s", sim_s},
          {"task_load1", load1}};
}

TEST(SweepEstimate, PlannedTimeTimesTheMeasuredWallPerSimulatedSecond) {
  const Sweep s = loadSweep("smoke", kConfigs);  // s1, s2 x delayed_truth, synthetic
  double sim_truth = 0.0, sim_all = 0.0;
  for (const Task& t : s.tasks) {
    const double sim = toSeconds(sim::plannedEndNs(t.experiment));
    sim_all += sim;
    if (t.experiment.estimator.id == "delayed_truth") sim_truth += sim;
  }
  const SweepEstimate e = estimateSweep(
      s, {row("delayed_truth", "ok", 10.0, 100.0, 1.0),
          row("delayed_truth", "failed", 20.0, 100.0, 3.0),  // a failed run cost time too
          row("delayed_truth", "error", 500.0, 1.0, 2.0),    // crashed: not a measurement
          row("delayed_truth", "running", 500.0, 1.0, 2.0),
          row("msckf", "ok", 400.0, 100.0, 1.0)});  // not in the sweep
  ASSERT_EQ(e.estimators.size(), 2u);
  const EstimatorCost& truth = e.estimators[0];
  EXPECT_EQ(truth.estimator, "delayed_truth");
  EXPECT_EQ(truth.tasks, 2);
  EXPECT_EQ(truth.measured, 2);
  EXPECT_DOUBLE_EQ(truth.wall_per_sim_s, 0.15);
  EXPECT_DOUBLE_EQ(truth.load1, 2.0);
  EXPECT_NEAR(truth.sim_s, sim_truth, 1e-9);
  EXPECT_NEAR(truth.wall_s, 0.15 * sim_truth, 1e-9);
  EXPECT_EQ(e.estimators[1].measured, 0);  // synthetic: no row
  EXPECT_FALSE(e.complete);
  EXPECT_NEAR(e.sim_s, sim_all, 1e-9);
  EXPECT_NEAR(e.wall_s, truth.wall_s, 1e-9);
  const std::string text = formatEstimate(e, 2);
  EXPECT_NE(text.find("| delayed_truth | 2 | "), std::string::npos) << text;
  EXPECT_NE(text.find("| synthetic | 2 | "), std::string::npos) << text;
  EXPECT_NE(text.find("no measurement"), std::string::npos) << text;
  EXPECT_NE(text.find("without the estimators that have no measurement"), std::string::npos);
  EXPECT_THROW(formatEstimate(e, 0), InvalidArgument);
}

TEST(SweepEstimate, UnfinishedCoversOnlyTheTasksTheDatabaseHasNotFinished) {
  const Sweep s = loadSweep("smoke", kConfigs);  // s1, s2 x delayed_truth, synthetic
  ASSERT_EQ(s.tasks.size(), 4u);
  const auto withId = [](nlohmann::json r, const Task& t) {
    r["task_id"] = t.id;
    return r;
  };
  const Task* truth = nullptr;
  const Task* synthetic = nullptr;
  for (const Task& t : s.tasks) {
    if (t.experiment.estimator.id == "delayed_truth" && !truth) truth = &t;
    if (t.experiment.estimator.id == "synthetic" && !synthetic) synthetic = &t;
  }
  ASSERT_TRUE(truth && synthetic);
  const std::vector<nlohmann::json> rows = {
      withId(row("delayed_truth", "ok", 10.0, 100.0, 1.0), *truth),
      withId(row("synthetic", "failed", 5.0, 100.0, 1.0), *synthetic),
      withId(row("synthetic", "running", 1.0, 1.0, 1.0), s.tasks.back())};  // not finished
  const SweepEstimate all = estimateSweep(s, rows);
  const SweepEstimate rest = estimateSweep(s, rows, EstimateTasks::kUnfinished);
  EXPECT_FALSE(all.unfinished_only);
  EXPECT_TRUE(rest.unfinished_only);
  EXPECT_EQ(rest.sweep_tasks, 4);
  int left = 0;
  for (const EstimatorCost& c : rest.estimators) {
    left += c.tasks;
    EXPECT_EQ(c.tasks, 1) << c.estimator;     // one of each estimator's two tasks is left
    EXPECT_EQ(c.measured, 1) << c.estimator;  // its rate still comes from the finished one
  }
  EXPECT_EQ(left, 2);
  EXPECT_TRUE(rest.complete);
  EXPECT_NEAR(rest.sim_s,
              all.sim_s - toSeconds(sim::plannedEndNs(truth->experiment)) -
                  toSeconds(sim::plannedEndNs(synthetic->experiment)),
              1e-9);
  EXPECT_LT(rest.wall_s, all.wall_s);
  const std::string text = formatEstimate(rest, 1);
  EXPECT_NE(text.find("sweep 'smoke': 2 of its 4 tasks not finished in the database, "),
            std::string::npos)
      << text;
}

}  // namespace
}  // namespace clb::sweep
