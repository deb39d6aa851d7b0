#pragma once
/// \file The latency study of an experiment's `study` section: the experiment repeated
/// with constant latencies and seeds, with and without the fusion filter's delay
/// compensation, averaged per delay.
#include <filesystem>
#include <string>
#include <vector>

#include "clbench/sim/experiment.hpp"

namespace clb::sim {

struct StudyRow {
  bool delay_compensation = true;
  double delay_ms = 0.0;
  int runs = 0;
  int failed = 0;
  double tracking_rmse_m = 0.0;    ///< mean over the runs
  double estimation_rmse_m = 0.0;  ///< mean over the runs
  double latency_mean_ms = 0.0;    ///< mean over the runs
};

/// Runs every episode of the study, writing each run directory under `out_dir`
/// (`<compensation>/delay_<ms>ms_seed<seed>`). Precondition: `!e.study.delays_ms.empty()`.
std::vector<StudyRow> runStudy(const Experiment& e, const std::filesystem::path& out_dir, bool progress);

/// The rows as Markdown tables, one per compensation setting.
std::string formatStudy(const std::vector<StudyRow>& rows);

}  // namespace clb::sim
