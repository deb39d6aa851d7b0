#include "clbench/sim/study.hpp"

#include <cstdio>

#include "clbench/config/config.hpp"
#include "clbench/core/error.hpp"
#include "clbench/sim/episode.hpp"
#include "clbench/sim/run_directory.hpp"

namespace clb::sim {

namespace {

/// `estimator` with the fusion filter's delay compensation on or off, set as
/// `--set estimator.fusion.delay_compensation=...` sets it: the field of the estimator's own
/// parameters, for any estimator that has a fusion filter.
estimation::EstimatorParams withDelayCompensation(const estimation::EstimatorParams& estimator,
                                                  bool on) {
  estimation::EstimatorParams out = estimator;
  const std::string set = std::string("fusion.delay_compensation=") + (on ? "true" : "false");
  try {
    config::loadText(config::toYaml(out), "estimator", out, {.overrides = {set}});
  } catch (const ConfigError& e) {
    throw ConfigError("experiment", 0, "estimator.fusion.delay_compensation",
                      "the latency study switches the fusion filter's delay compensation, and "
                      "estimator '" +
                          estimator.id + "' has none: " + e.problem());
  }
  return out;
}

}  // namespace

bool isStudyDirectory(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  bool any = false;
  for (const auto& setting : fs::directory_iterator(dir, ec)) {
    const std::string name = setting.path().filename().string();
    if ((name != "compensated" && name != "uncompensated") || !setting.is_directory(ec))
      return false;
    for (const auto& run : fs::directory_iterator(setting.path(), ec)) {
      if (!run.is_directory(ec) || !isRunDirectory(run.path())) return false;
    }
    any = true;
  }
  return any && !ec;
}

std::vector<StudyRow> runStudy(const Experiment& base, const std::filesystem::path& out_dir,
                               const EpisodeOptions& options, bool force) {
  CLB_CHECK(!base.study.delays_ms.empty(), "runStudy without delays");
  std::vector<bool> settings{true};
  if (base.study.compare_without_compensation) settings.push_back(false);
  std::vector<estimation::EstimatorParams> estimators;  // of each setting, before any output
  for (const bool compensation : settings)
    estimators.push_back(withDelayCompensation(base.estimator, compensation));
  OutputDirectory out(out_dir, "study folder", isStudyDirectory, force);
  std::vector<StudyRow> rows;
  for (std::size_t setting = 0; setting < settings.size(); ++setting) {
    const bool compensation = settings[setting];
    for (const double delay : base.study.delays_ms) {
      StudyRow row{.delay_compensation = compensation, .delay_ms = delay};
      for (int i = 0; i < base.study.seeds; ++i) {
        Experiment e = base;
        e.study = {};
        e.seed = base.seed + static_cast<std::uint64_t>(i);
        e.latency.model = LatencyKind::kConstant;
        e.latency.constant_ms = delay;
        e.estimator = estimators[setting];
        char name[64];
        std::snprintf(name, sizeof name, "delay_%gms_seed%llu", delay,
                      static_cast<unsigned long long>(e.seed));
        e.name = base.name + "/" + (compensation ? "compensated/" : "uncompensated/") + name;
        const EpisodeRecord record = runEpisode(e, options);
        const Summary summary = summarize(e, record);
        writeRunFiles(out.staging() / (compensation ? "compensated" : "uncompensated") / name, e,
                      record, summary);
        ++row.runs;
        if (!summary.ok()) ++row.failed;
        row.tracking_rmse_m += summary.tracking.rmse_m.value_or(0.0);
        row.estimation_rmse_m += summary.estimation.rmse_m.value_or(0.0);
        row.latency_mean_ms += summary.latency_ms.mean_ms.value_or(0.0);
      }
      row.tracking_rmse_m /= row.runs;
      row.estimation_rmse_m /= row.runs;
      row.latency_mean_ms /= row.runs;
      rows.push_back(row);
    }
  }
  out.commit();
  return rows;
}

std::string formatStudy(const std::vector<StudyRow>& rows) {
  std::string out;
  char buf[200];
  for (const bool compensation : {true, false}) {
    bool header = false;
    for (const StudyRow& r : rows) {
      if (r.delay_compensation != compensation) continue;
      if (!header) {
        out += compensation ? "\nDelay compensated (pose applied at its capture stamp):\n\n"
                            : "\nNot compensated (a late pose applied as if current):\n\n";
        out +=
            "| delay (ms) | runs | failed | tracking RMSE (m) | estimation RMSE (m) | mean latency "
            "(ms) |\n";
        out += "|---|---|---|---|---|---|\n";
        header = true;
      }
      std::snprintf(buf, sizeof buf, "| %g | %d | %d | %.4f | %.4f | %.1f |\n", r.delay_ms, r.runs,
                    r.failed, r.tracking_rmse_m, r.estimation_rmse_m, r.latency_mean_ms);
      out += buf;
    }
  }
  return out;
}

}  // namespace clb::sim
