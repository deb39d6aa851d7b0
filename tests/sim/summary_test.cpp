// sim::Summary: summary.json read back and written again byte for byte, and a clear
// error for a malformed one.
#include "clbench/sim/summary.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include "clbench/core/error.hpp"
#include "clbench/core/files.hpp"
#include "clbench/sim/experiment.hpp"
#include "clbench/sim/run_directory.hpp"

namespace clb::sim {
namespace {
namespace fs = std::filesystem;

const fs::path kGolden = fs::path(CLBENCH_SOURCE_DIR) / "tests" / "sim" / "golden";

std::string golden(const char* name) { return readFile(kGolden / name); }

/// Every optional member set, so that each branch of toJson and fromJson is taken.
Summary everything() {
  Summary s;
  s.experiment = "x";
  s.trajectory = "recorded";
  s.estimator = "direct";
  s.imu = "VI-Sensor IMU";
  s.mode = "dataset";
  s.latency_model = "replay";
  s.seed = 18446744073709551615ull;
  s.start_motion = "recorded";
  s.rendered = true;
  s.dataset = "seq/mav0";
  s.ground_truth = true;
  s.status = "failed";
  s.failure = "diverged";
  s.tracking = {.pairs = 0, .note = "nothing is controlled in a dataset run"};
  s.estimation.rmse_m = 0.5;
  s.estimation.max_m = 1.5;
  s.estimation.median_m = 0.25;
  s.estimation.orientation_rmse_deg = 2.0;
  s.estimation.pairs = 7;
  s.estimation.unpaired = 2;
  s.estimation.alignment = "sim3";
  s.estimation.alignment_error = "too few pairs";
  s.estimation.relative = {{.segment_m = 1.0, .count = 0},
                           {.segment_m = 2.0, .count = 4, .trans_rmse_m = 0.1}};
  s.latency_ms = {.mean_ms = 1.0, .p50_ms = 2.0, .p95_ms = 3.0, .max_ms = 4.0};
  s.frames = {.captured = 10, .processed = 8, .dropped = 2};
  s.track_loss_ratio = 0.125;
  s.loss = LossSummary{.count = 2, .lost_s = 1.5, .longest_s = 1.25, .dead_reckoned_s = 0.75};
  s.goal = GoalSummary{.final_error_m = 2.5, .reached = false};
  s.warnings = {.ode_messages = 3, .embree_errors = 1};
  s.timing = Timing{.sim_s = 2.0, .wall_s = 0.5, .real_time_factor = 4.0};
  s.version = BuildVersion{.clbench = "0.1.0", .git = "abc"};
  return s;
}

TEST(Summary, GoldenFilesReadBackAndWriteTheSameBytes) {
  for (const char* name :
       {"closed_loop_summary.json", "dataset_summary.json", "first_builds_summary.json"}) {
    SCOPED_TRACE(name);
    const std::string text = golden(name);
    const Summary s = Summary::fromJson(nlohmann::json::parse(text));
    EXPECT_EQ(s.toText(), text);
    EXPECT_EQ(Summary::fromJson(s.toJson()), s);
  }
  const Summary closed =
      Summary::fromJson(nlohmann::json::parse(golden("closed_loop_summary.json")));
  EXPECT_TRUE(closed.ok());
  EXPECT_EQ(closed.tracking.pairs, 6479);
  EXPECT_DOUBLE_EQ(closed.tracking.rmse_m.value(), 0.0012421890068344086);
  EXPECT_EQ(closed.estimation.relative.size(), 4u);
  EXPECT_FALSE(closed.dataset.has_value());
  const Summary dataset = Summary::fromJson(nlohmann::json::parse(golden("dataset_summary.json")));
  EXPECT_EQ(dataset.ground_truth, false);
  EXPECT_FALSE(dataset.speed_mps.has_value());
  EXPECT_EQ(dataset.estimation.note, "no ground truth");
  // the first builds wrote no alignment, aligned RMSE or relative errors, and still do not
  const Summary first =
      Summary::fromJson(nlohmann::json::parse(golden("first_builds_summary.json")));
  EXPECT_FALSE(first.estimation.alignment.has_value());
  EXPECT_FALSE(first.toJson()["estimation"].contains("relative"));
  // nor the losses, which the builds before dead reckoning did not count
  EXPECT_FALSE(first.loss.has_value());
  EXPECT_FALSE(first.toJson().contains("loss"));
  // nor where the robot ended
  EXPECT_FALSE(first.goal.has_value());
  EXPECT_FALSE(dataset.goal.has_value());
  ASSERT_TRUE(closed.goal.has_value());
  EXPECT_TRUE(closed.goal->reached);
}

/// A closed-loop record whose desired path ends at (10, 0) and whose robot ends at `end`.
EpisodeRecord endingAt(const Vec3& end) {
  EpisodeRecord r;
  for (int i = 0; i <= 10; ++i) {
    SE3 T = SE3::Identity();
    T.translation() = Vec3(i, 0.0, 0.0);
    r.desired.push_back({fromSeconds(i), T});
    T.translation() = i == 10 ? end : Vec3(i, 0.0, 0.0);
    r.actual.push_back({fromSeconds(i), T});
  }
  r.planned_end_ns = r.end_ns = r.valid_estimate_ns = fromSeconds(10);  // never lost
  return r;
}

TEST(Summary, TheGoalIsReachedWithinTheGoalRadiusOfThePathsEnd) {
  const Experiment e = loadExperiment("default", {});
  ASSERT_EQ(e.failure.goal_radius_m, 1.0);
  // the height does not count: the distance is the horizontal one
  const Summary near = summarize(e, endingAt(Vec3(10.6, 0.8, 5.0)));
  ASSERT_TRUE(near.goal.has_value());
  EXPECT_NEAR(near.goal->final_error_m, 1.0, 1e-12);
  EXPECT_TRUE(near.goal->reached);
  const Summary far = summarize(e, endingAt(Vec3(7.0, -4.0, 0.0)));
  EXPECT_NEAR(far.goal->final_error_m, 5.0, 1e-12);
  EXPECT_FALSE(far.goal->reached);
  EXPECT_TRUE(far.ok());  // a flag, not a failure: the tracking RMSE is under 10 m
  const Summary wider = summarize(loadExperiment("default", {"failure.goal_radius_m=6"}),
                                  endingAt(Vec3(7.0, -4.0, 0.0)));
  EXPECT_TRUE(wider.goal->reached);
  EXPECT_FALSE(summarize(e, EpisodeRecord{}).goal.has_value());  // nothing driven
}

// the failures the scheduler reports stopped the episode; those judged on the finished
// episode (track loss, the tracking RMSE bound) did not
TEST(Summary, StoppedEarlyTellsTheSchedulersFailuresFromTheFinishedEpisodes) {
  const Experiment e = loadExperiment("default", {});
  EpisodeRecord lost = endingAt(Vec3(10.0, 0.0, 0.0));
  lost.valid_estimate_ns = fromSeconds(1);  // a valid estimate for 1 s of 10
  const Summary track_loss = summarize(e, lost);
  ASSERT_TRUE(track_loss.failure.has_value());
  EXPECT_TRUE(track_loss.failure->starts_with("track loss ")) << *track_loss.failure;
  EXPECT_FALSE(stoppedEarly(*track_loss.failure));
  EpisodeRecord off = endingAt(Vec3(10.0, 0.0, 0.0));
  for (auto& p : off.actual) p.T_w_b.translation().y() += 20.0;  // 20 m beside the path
  const Summary far = summarize(e, off);
  ASSERT_TRUE(far.failure.has_value());
  EXPECT_TRUE(far.failure->starts_with("navigation failure: tracking RMSE above")) << *far.failure;
  EXPECT_FALSE(stoppedEarly(*far.failure));
  EpisodeRecord left = endingAt(Vec3(10.0, 0.0, 0.0));
  left.failure = "left the world: more than 30.000000 m from the origin";
  const Summary stopped = summarize(e, left);
  EXPECT_EQ(stopped.failure, left.failure);
  EXPECT_TRUE(stoppedEarly(*stopped.failure));
  EXPECT_TRUE(stoppedEarly("diverged: non-finite estimate"));
  EXPECT_TRUE(
      stoppedEarly("navigation failure: dead reckoning for more than 20.000 s (lost since "
                   "31.000 s)"));
  EXPECT_FALSE(stoppedEarly(""));
}

TEST(Summary, EveryMemberRoundTrips) {
  const Summary s = everything();
  const nlohmann::json j = s.toJson();
  EXPECT_EQ(Summary::fromJson(j), s);
  EXPECT_EQ(j["seed"].get<std::uint64_t>(), 18446744073709551615ull);
  EXPECT_EQ(j["estimation"]["alignment_error"], "too few pairs");
  EXPECT_EQ(j["latency_ms"]["p95"], 3.0);
  EXPECT_EQ(j["tracking"]["note"], "nothing is controlled in a dataset run");
  EXPECT_TRUE(j["tracking"]["rmse_m"].is_null());
  EXPECT_FALSE(j["tracking"].contains("median_m"));
  EXPECT_EQ(j["loss"]["count"], 2);
  EXPECT_EQ(j["loss"]["dead_reckoned_s"], 0.75);
  EXPECT_EQ(j["goal"]["final_error_m"], 2.5);
  EXPECT_EQ(j["goal"]["reached"], false);
  // nlohmann::json's own conversions go through the same pair
  const nlohmann::json converted = s;
  EXPECT_EQ(converted, j);
  EXPECT_EQ(converted.get<Summary>(), s);
  // a member that differs makes the summaries differ
  Summary other = s;
  other.estimation.relative[1].count = 5;
  EXPECT_NE(other, s);
  EXPECT_NE(Summary::fromJson(other.toJson()), s);
}

TEST(Summary, WithoutTimingDropsTimingAndVersionOnly) {
  Summary s = everything();
  const nlohmann::json stripped = withoutTiming(s.toJson());
  s.timing.reset();
  s.version.reset();
  EXPECT_EQ(stripped, s.toJson());
  EXPECT_EQ(Summary::fromJson(stripped), s);  // a stripped summary reads back too
}

std::string problem(const nlohmann::json& j) {
  try {
    Summary::fromJson(j);
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "accepted";
}

TEST(Summary, AMalformedSummaryNamesTheField) {
  const nlohmann::json good = everything().toJson();
  auto with = [&](const std::string& pointer, const nlohmann::json& value) {
    nlohmann::json j = good;
    j[nlohmann::json::json_pointer(pointer)] = value;
    return j;
  };
  auto without = [&](const std::string& object, const char* key) {
    nlohmann::json j = good;
    (object.empty() ? j : j[nlohmann::json::json_pointer(object)]).erase(key);
    return j;
  };
  EXPECT_EQ(problem(good), "accepted");
  EXPECT_EQ(problem(nlohmann::json::array()), "summary: expected an object, got array");
  EXPECT_EQ(problem(without("", "status")), "status: missing");
  EXPECT_EQ(problem(with("/status", 3)), "status: expected a string, got number");
  EXPECT_EQ(problem(with("/tracking/rmse_m", "small")),
            "tracking.rmse_m: expected a number or null, got string");
  EXPECT_EQ(problem(with("/tracking/pairs", 1.5)),
            "tracking.pairs: expected an integer, got number");
  EXPECT_EQ(problem(with("/frames", 3)), "frames: expected an object, got number");
  EXPECT_EQ(problem(without("/frames", "dropped")), "frames.dropped: missing");
  EXPECT_EQ(problem(with("/seed", -1)), "seed: expected a non-negative integer, got number");
  EXPECT_EQ(problem(with("/rendered", "yes")), "rendered: expected true or false, got string");
  EXPECT_EQ(problem(with("/estimation/relative/1/count", nullptr)),
            "estimation.relative.1.count: expected an integer, got null");
  EXPECT_EQ(problem(with("/estimation/relative", "none")),
            "estimation.relative: expected an array, got string");
  EXPECT_EQ(problem(without("/estimation", "relative")), "estimation.relative: missing");
  EXPECT_EQ(problem(with("/latency_ms/p99", 1.0)), "latency_ms.p99: unknown field");
  EXPECT_EQ(problem(with("/tracking_rmse", 1.0)), "tracking_rmse: unknown field");
  EXPECT_EQ(problem(with("/timing/sim_s", "1 s")), "timing.sim_s: expected a number, got string");
  EXPECT_EQ(problem(without("/loss", "longest_s")), "loss.longest_s: missing");
  EXPECT_EQ(problem(with("/loss/count", 0.5)), "loss.count: expected an integer, got number");
}

TEST(Summary, AMalformedFileIsNamedWithItsProblem) {
  const fs::path dir =
      fs::temp_directory_path() / ("clbench_summary_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path file = dir / "summary.json";
  auto problemOf = [&](const std::string& text) {
    writeFileAtomic(file, text);
    try {
      readSummary(file);
    } catch (const SummaryError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(problemOf(everything().toText()), "accepted");
  EXPECT_EQ(readSummary(file), everything());
  EXPECT_EQ(problemOf(" \n"), file.string() + " is empty");
  EXPECT_EQ(problemOf("{\"status\": ").rfind(file.string() + " is not valid JSON (", 0), 0u);
  EXPECT_EQ(problemOf("{\"status\": \"ok\"}"),
            file.string() + " is not a clbench summary (tracking: missing)");
  EXPECT_THROW(readSummary(dir / "none.json"), FileError);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace clb::sim
