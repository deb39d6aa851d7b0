// summary.json of a deterministic short run, byte for byte against a golden file written
// by clbench before the summary was a struct (tests/sim/golden). The machine's wall time
// and the build are set to the golden file's placeholders; everything else is computed.
#include <gtest/gtest.h>
#include <unistd.h>

#include "clbench/core/files.hpp"
#include "clbench/io/euroc.hpp"
#include "clbench/sim/dataset_episode.hpp"
#include "clbench/sim/episode.hpp"
#include "clbench/sim/run_directory.hpp"

namespace clb::sim {
namespace {
namespace fs = std::filesystem;

const fs::path kGolden = fs::path(CLBENCH_SOURCE_DIR) / "tests" / "sim" / "golden";
const fs::path kRealSequence = fs::path(CLBENCH_TEST_DATA_DIR) / "euroc-v1_01-head";

/// wall_s 1 s (so the real-time factor is sim_s) and version VERSION / GIT.
void fixMachineFields(Summary& s) {
  ASSERT_TRUE(s.timing.has_value());
  ASSERT_TRUE(s.version.has_value());
  s.timing->wall_s = 1.0;
  s.timing->real_time_factor = s.timing->sim_s;
  s.version = BuildVersion{.clbench = "VERSION", .git = "GIT"};
}

// `clbench run default`: delayed_truth, constant 30 ms, s1 at 1 m/s, closed loop
TEST(SummaryGolden, ClosedLoopRunWritesTheGoldenBytes) {
  const Experiment e = loadExperiment("default", {});
  Summary s = summarize(e, runEpisode(e, {.progress = false}));
  fixMachineFields(s);
  EXPECT_EQ(s.toText(), readFile(kGolden / "closed_loop_summary.json"));
  EXPECT_EQ(Summary::fromJson(s.toJson()), s);
}

// `clbench dataset run euroc-v1_01-head --estimator direct --latency constant_30ms`
TEST(SummaryGolden, DatasetRunWritesTheGoldenBytes) {
  if (!fs::exists(kRealSequence / "mav0"))
    GTEST_SKIP() << "EuRoC sample not found at " << kRealSequence;
  const io::EurocSequence seq = io::readEuroc(kRealSequence);
  const Experiment e = loadExperiment("default", {"latency=constant_30ms", "estimator.id=direct"});
  Summary s = summarizeDataset(seq, e, runDatasetEpisode(seq, e, {.progress = false}));
  ASSERT_EQ(s.dataset, (kRealSequence / "mav0").string());
  s.dataset = "euroc-v1_01-head/mav0";  // the golden file's, not this machine's, path
  fixMachineFields(s);
  EXPECT_EQ(s.toText(), readFile(kGolden / "dataset_summary.json"));
  EXPECT_EQ(Summary::fromJson(s.toJson()), s);
}

// the file writeRunFiles writes is toText()
TEST(SummaryGolden, TheRunDirectoryHoldsToText) {
  const Experiment e = loadExperiment("default", {"estimator.start_duration_s=1"});
  const EpisodeRecord r = runEpisode(e, {.progress = false});
  const Summary s = summarize(e, r);
  const fs::path dir =
      fs::temp_directory_path() / ("clbench_summary_run_" + std::to_string(::getpid()));
  writeRunDirectory(dir, e, r, s);
  EXPECT_EQ(readFile(dir / "summary.json"), s.toText());
  EXPECT_EQ(readSummary(dir / "summary.json"), s);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace clb::sim
