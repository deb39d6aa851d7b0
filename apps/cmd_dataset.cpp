// clbench dataset: run an estimator on a recorded EuRoC sequence; export a simulated
// episode as a EuRoC sequence.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "clbench/core/log.hpp"
#include "clbench/io/euroc.hpp"
#include "clbench/sim/dataset_episode.hpp"
#include "clbench/sim/episode.hpp"
#include "clbench/sim/run_directory.hpp"
#include "commands.hpp"

namespace clb::cli {
namespace {

std::string value(std::optional<double> x, const char* fmt) {
  if (!x) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, *x);
  return buf;
}

void addRunCommand(CLI::App& dataset) {
  struct Args {
    std::string dataset, estimator, latency, experiment = "default", out;
    std::vector<std::string> overrides;
    bool json = false;
    bool force = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = dataset.add_subcommand(
      "run", "Run an estimator open loop on a EuRoC sequence into a run directory");
  cmd->add_option("dataset", a->dataset, "EuRoC sequence folder (holding mav0/)")->required();
  cmd->add_option("--estimator", a->estimator, "estimator id (same as --set estimator.id=ID)")
      ->required();
  cmd->add_option("--latency", a->latency,
                  "latency part name (configs/latencies/NAME.yaml) or path");
  cmd->add_option("--experiment", a->experiment, "experiment the other settings come from")
      ->capture_default_str();
  cmd->add_option("--set", a->overrides, "override a field: a.b=value (repeatable)");
  addRunDirectoryOptions(*cmd, a->out, a->force);
  cmd->add_flag("--json", a->json, "print summary.json instead of the table");
  cmd->callback([a] {
    std::vector<std::string> overrides = a->overrides;
    overrides.push_back("estimator.id=" + a->estimator);
    if (!a->latency.empty()) overrides.insert(overrides.begin(), "latency=" + a->latency);
    const sim::Experiment experiment = sim::loadExperiment(a->experiment, overrides);
    const io::EurocSequence sequence = io::readEuroc(a->dataset);
    OutputDirectory out = sim::openRunDirectory(a->out, a->force);  // checked before the episode
    const sim::EpisodeRecord record = sim::runDatasetEpisode(sequence, experiment);
    const sim::Summary summary = sim::summarizeDataset(sequence, experiment, record);
    sim::writeRunFiles(out.staging(), sim::datasetExperiment(sequence, experiment), record,
                       summary);
    out.commit();
    if (a->json) {
      std::cout << summary.toText();
      return;
    }
    const sim::EstimationSummary& est = summary.estimation;
    std::cout << "status:     " << summary.status
              << (summary.failure ? " (" + *summary.failure + ")" : "") << "\n"
              << "dataset:    " << summary.dataset.value_or("") << "\n"
              << "estimator:  " << summary.estimator << ", latency " << summary.latency_model
              << "\n"
              << "frames:     " << summary.frames.captured << " captured, "
              << summary.frames.processed << " processed, " << summary.frames.dropped
              << " dropped; latency mean " << value(summary.latency_ms.mean_ms, "%.1f ms") << "\n"
              << "estimation: "
              << (summary.ground_truth.value_or(false)
                      ? "RMSE " + value(est.rmse_m, "%.4f m") + ", aligned (" +
                            est.alignment.value_or("") + ") " + value(est.aligned_rmse_m, "%.4f m")
                      : std::string("no ground truth"))
              << "\nrun directory: " << a->out << "\n";
  });
}

void addExportCommand(CLI::App& dataset) {
  struct Args {
    std::string experiment, out;
    std::vector<std::string> overrides;
    std::optional<std::uint64_t> seed;
    std::optional<double> duration_s;
    bool force = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = dataset.add_subcommand(
      "export", "Write a simulated episode as a EuRoC sequence (images, IMU, truth)");
  cmd->add_option("experiment", a->experiment,
                  "experiment name (configs/experiments/NAME.yaml) or path")
      ->required();
  cmd->add_option("--set", a->overrides, "override a field: a.b=value (repeatable)");
  cmd->add_option("--seed", a->seed, "master seed (same as --set seed=N)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--duration", a->duration_s, "s, stop the episode after this simulated time")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--out", a->out, "sequence folder to write (mav0/ inside): a new or empty folder")
      ->required();
  cmd->add_flag("--force", a->force, "replace a non-empty --out folder as a whole");
  cmd->callback([a] {
    std::vector<std::string> overrides = a->overrides;
    if (a->seed) overrides.push_back("seed=" + std::to_string(*a->seed));
    const sim::Experiment e = sim::loadExperiment(a->experiment, overrides);
    const sim::EurocExport result = sim::exportEpisodeAsEuroc(
        e, a->out, a->duration_s ? fromSeconds(*a->duration_s) : kTimeNever, true, a->force);
    std::cout << "EuRoC sequence " << a->out << ": " << result.frames << " stereo pairs, "
              << result.imu_samples << " IMU samples, " << result.ground_truth_poses
              << " ground-truth poses, " << toSeconds(result.record.end_ns) << " s simulated\n";
  });
}

}  // namespace

void addDatasetCommands(CLI::App& app) {
  CLI::App* dataset = app.add_subcommand(
      "dataset", "Recorded sequences (EuRoC): run an estimator on one, export one");
  dataset->require_subcommand(1);
  addRunCommand(*dataset);
  addExportCommand(*dataset);
}

}  // namespace clb::cli
