#include "clbench/sweep/sweep.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "clbench/config/config.hpp"
#include "clbench/core/random.hpp"

namespace clb::sweep {
namespace {
namespace fs = std::filesystem;

/// A sweep file in a fresh temporary folder.
fs::path writeSweep(const std::string& name, const std::string& text) {
  const fs::path dir =
      fs::temp_directory_path() / ("clbench_sweep_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path file = dir / (name + ".yaml");
  std::ofstream(file) << text;
  return file;
}

const char* kTwoByTwo = R"(name: t
experiment: default
set: [estimator.start_duration_s=2]
axes:
  - key: trajectory
    values: [s1, s2]
  - key: estimator
    values: [delayed_truth, synthetic]
repeats: 2
exclude:
  - match: [trajectory=s2, estimator=synthetic]
)";

TEST(Sweep, ExpandsAxesInOrderWithRepeatsAndExclusions) {
  const Sweep s = loadSweep(writeSweep("two_by_two", kTwoByTwo).string());
  ASSERT_EQ(s.tasks.size(), 6u);  // 2 x 2 x 2 minus the 2 repeats of (s2, synthetic)
  const std::vector<std::string> labels{"trajectory=s1 estimator=delayed_truth repeat=0",
                                        "trajectory=s1 estimator=delayed_truth repeat=1",
                                        "trajectory=s1 estimator=synthetic repeat=0",
                                        "trajectory=s1 estimator=synthetic repeat=1",
                                        "trajectory=s2 estimator=delayed_truth repeat=0",
                                        "trajectory=s2 estimator=delayed_truth repeat=1"};
  for (std::size_t i = 0; i < s.tasks.size(); ++i) {
    EXPECT_EQ(s.tasks[i].index, static_cast<int>(i));
    EXPECT_EQ(s.tasks[i].label(), labels[i]);
  }
  // the repeat sets the seed; `set` applies after the axis that replaced the estimator part
  EXPECT_EQ(s.tasks[0].experiment.seed, 1u);
  EXPECT_EQ(s.tasks[1].experiment.seed, 2u);
  EXPECT_EQ(s.tasks[2].experiment.estimator.id, "synthetic");
  EXPECT_EQ(s.tasks[2].experiment.estimator.start_duration_s, 2.0);
  EXPECT_EQ(s.tasks[4].experiment.trajectory.name, "s2");
}

TEST(Sweep, TaskIdIsTheHashOfTheResolvedExperimentAndStable) {
  const Sweep a = loadSweep(writeSweep("two_by_two", kTwoByTwo).string());
  const Sweep b = loadSweep(writeSweep("two_by_two", kTwoByTwo).string());
  for (std::size_t i = 0; i < a.tasks.size(); ++i) {
    EXPECT_EQ(a.tasks[i].id, b.tasks[i].id);
    char hex[17];
    std::snprintf(
        hex, sizeof hex, "%016llx",
        static_cast<unsigned long long>(stableHash(config::toYaml(a.tasks[i].experiment))));
    EXPECT_EQ(a.tasks[i].id, hex);
  }
  // a new axis value shifts indices but keeps the ids of the unchanged tasks
  std::string grown = kTwoByTwo;
  grown.replace(grown.find("[s1, s2]"), 8, "[m1, s1, s2]");
  const Sweep c = loadSweep(writeSweep("grown", grown).string());
  ASSERT_EQ(c.tasks.size(), 10u);
  for (std::size_t i = 0; i < a.tasks.size(); ++i) EXPECT_EQ(c.tasks[i + 4].id, a.tasks[i].id) << i;
}

TEST(Sweep, RejectsBadFilesNamingTheProblem) {
  auto expectError = [](const std::string& text, const std::string& needle) {
    try {
      loadSweep(writeSweep("bad", text).string());
      ADD_FAILURE() << "no error for: " << text;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expectError("axes:\n  - key: speed\n    values: [1.0]\nexclude:\n  - match: [trajectory=s1]\n",
              "not an axis");
  expectError("axes:\n  - key: speed\n    values: [1.0]\nexclude:\n  - match: [speed=2.0]\n",
              "not a value");
  expectError("axes:\n  - key: speed\n    values: [1.0, 1.0]\n", "must not repeat");
  expectError("axes:\n  - key: speed\n    values: [9.0]\n", "task 0 (speed=9.0 repeat=0)");
  expectError("axes:\n  - key: no_such_field\n    values: [1]\n", "no_such_field");
  expectError("axes:\n  - key: seed\n    values: [1, 2]\nrepeats: 2\n", "seed is an axis");
  expectError("experiment: latency_study\n", "latency study");
  expectError("axes:\n  - key: speed\n    values: [1.0]\nexclude:\n  - match: [speed=1.0]\n",
              "every task is excluded");
  expectError("bogus: 1\n", "bogus");
}

// a value that loads as a YAML scalar but names no estimator: refused when the sweep is
// expanded (sweep list, sweep run), naming the sweep file, the value's line, the axis and the value
TEST(Sweep, ABadAxisValueFailsAtExpansionNamingTheAxisAndValue) {
  const fs::path file =
      writeSweep("bad_axis",
                 "name: bad_axis\nset: [estimator.start_duration_s=1]\naxes:\n"
                 "  - key: trajectory\n    values: [s1]\n"
                 "  - key: estimator.id\n    values:\n      - synthetic\n      - bogus\n");
  try {
    loadSweep(file.string());
    ADD_FAILURE() << "no error for the estimator id 'bogus'";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_EQ(
        what.rfind(
            file.string() +
                ":9: field 'axes[1].values[1]': axis 'estimator.id' value 'bogus' is bad (task 1 ",
            0),
        0u)
        << what;
    EXPECT_NE(what.find("unknown estimator 'bogus'"), std::string::npos) << what;
  }
  // a value a part file makes bad is blamed on its axis too (the field is inside the part)
  const fs::path far =
      writeSweep("far", "axes:\n  - key: failure.world_radius_m\n    values: [100, 1.0]\n");
  try {
    loadSweep(far.string());
    ADD_FAILURE() << "no error for a world radius inside the path";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(
                  ":3: field 'axes[0].values[1]': axis 'failure.world_radius_m' value '1.0'"),
              std::string::npos)
        << e.what();
  }
}

TEST(Sweep, ShardsPartitionTheTasks) {
  EXPECT_EQ(shardIndices("0/3", 7), (std::vector<int>{0, 3, 6}));
  EXPECT_EQ(shardIndices("2/3", 7), (std::vector<int>{2, 5}));
  EXPECT_TRUE(shardIndices("4/5", 3).empty());
  EXPECT_THROW(shardIndices("3/3", 7), InvalidArgument);
  EXPECT_THROW(shardIndices("1", 7), InvalidArgument);
  EXPECT_THROW(shardIndices("1/2x", 7), InvalidArgument);
}

}  // namespace
}  // namespace clb::sweep
