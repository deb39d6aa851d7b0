// clbench run: one closed- or open-loop episode (or the experiment's latency study).
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "clbench/sim/episode.hpp"
#include "clbench/sim/run_directory.hpp"
#include "clbench/sim/study.hpp"
#include "commands.hpp"

namespace clb::cli {
namespace {

std::string cell(std::optional<double> x, const char* fmt) {
  if (!x) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, *x);
  return buf;
}

/// The summary as a small Markdown table.
std::string summaryTable(const sim::Summary& s) {
  std::string out = "| field | value |\n|---|---|\n";
  auto row = [&](const std::string& k, const std::string& v) {
    out += "| " + k + " | " + v + " |\n";
  };
  row("status", s.status + (s.failure ? " (" + *s.failure + ")" : ""));
  row("trajectory / speed", s.trajectory + " / " + cell(s.speed_mps, "%.2f m/s"));
  row("estimator / imu / mode", s.estimator + " / " + s.imu + " / " + s.mode);
  row("latency model", s.latency_model);
  row("tracking RMSE / max",
      cell(s.tracking.rmse_m, "%.4f m") + " / " + cell(s.tracking.max_m, "%.4f m"));
  row("tracking orientation RMSE", cell(s.tracking.orientation_rmse_deg, "%.3f deg"));
  row("estimation RMSE", cell(s.estimation.rmse_m, "%.4f m"));
  row("latency mean / p95 / max", cell(s.latency_ms.mean_ms, "%.1f") + " / " +
                                      cell(s.latency_ms.p95_ms, "%.1f") + " / " +
                                      cell(s.latency_ms.max_ms, "%.1f ms"));
  row("frames captured / processed / dropped", std::to_string(s.frames.captured) + " / " +
                                                   std::to_string(s.frames.processed) + " / " +
                                                   std::to_string(s.frames.dropped));
  row("track loss ratio", cell(s.track_loss_ratio, "%.3f"));
  if (s.loss) {
    row("losses / lost / longest / dead-reckoned",
        std::to_string(s.loss->count) + " / " + cell(s.loss->lost_s, "%.2f") + " / " +
            cell(s.loss->longest_s, "%.2f") + " / " + cell(s.loss->dead_reckoned_s, "%.2f s"));
  }
  if (s.goal) {
    row("goal", std::string(s.goal->reached ? "reached" : "NOT reached") + ": ended " +
                    cell(s.goal->final_error_m, "%.3f m") + " from the path's end");
  }
  const std::optional<sim::Timing>& t = s.timing;
  row("simulated / wall / real-time factor",
      cell(t ? t->sim_s : std::optional<double>(), "%.1f s") + " / " +
          cell(t ? t->wall_s : std::optional<double>(), "%.2f s") + " / " +
          cell(t ? t->real_time_factor : std::optional<double>(), "%.1fx"));
  return out;
}

}  // namespace

void addRunCommands(CLI::App& app) {
  struct Args {
    std::string experiment = "default";
    std::vector<std::string> overrides;
    std::optional<std::uint64_t> seed;
    std::string out;
    bool json = false;
    bool force = false;
    int render_threads = 1;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "run", "Run one episode of an experiment (or its latency study) into a run directory");
  cmd->add_option("experiment", a->experiment,
                  "experiment name (configs/experiments/NAME.yaml) or path")
      ->capture_default_str();
  cmd->add_option("--set", a->overrides, "override a field: a.b=value (repeatable)");
  cmd->add_option("--seed", a->seed, "master seed (same as --set seed=N)")
      ->check(CLI::NonNegativeNumber);
  addRunDirectoryOptions(*cmd, a->out, a->force);
  cmd->add_flag("--json", a->json, "print summary.json instead of the table");
  cmd->add_option("--render-threads", a->render_threads,
                  "threads rendering each image (the same bytes for any count; for one episode "
                  "on idle cores, not for sweeps)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd->callback([a] {
    const sim::EpisodeOptions options{.render_threads = a->render_threads};
    std::vector<std::string> overrides = a->overrides;
    if (a->seed) overrides.push_back("seed=" + std::to_string(*a->seed));
    const sim::Experiment e = sim::loadExperiment(a->experiment, overrides);
    if (!e.study.delays_ms.empty()) {
      const auto rows = sim::runStudy(e, a->out, options, a->force);
      std::cout << "Latency study '" << e.name << "': " << e.estimator.id << " on "
                << e.trajectory.name << " at " << e.speed << " m/s, " << e.imu.name << ", "
                << e.study.seeds << " seeds\n"
                << sim::formatStudy(rows);
      return;
    }
    OutputDirectory out = sim::openRunDirectory(a->out, a->force);  // checked before the episode
    const sim::EpisodeRecord record = sim::runEpisode(e, options);
    const sim::Summary summary = sim::summarize(e, record);
    sim::writeRunFiles(out.staging(), e, record, summary);
    out.commit();
    if (a->json) {
      std::cout << summary.toText();
    } else {
      std::cout << summaryTable(summary) << "\nrun directory: " << a->out << "\n";
    }
  });
}

}  // namespace clb::cli
