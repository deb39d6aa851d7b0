#pragma once
/// \file The latency study of an experiment's `study` section: the experiment repeated
/// with constant latencies and seeds, with and without the fusion filter's delay
/// compensation, averaged per delay.
#include <filesystem>
#include <string>
#include <vector>

#include "clbench/sim/episode.hpp"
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

/// Whether `dir` is a study folder that clbench wrote: only `compensated/` and
/// `uncompensated/`, each holding only run directories.
bool isStudyDirectory(const std::filesystem::path& dir);

/// Runs every episode of the study, writing each run directory under `out_dir`
/// (`<compensation>/delay_<ms>ms_seed<seed>`). The folder is checked and locked before the
/// first episode and moved into place whole after the last (clb::OutputDirectory; an
/// existing folder is replaced only when isStudyDirectory, or with `force`).
/// Each episode runs with `options`. Precondition: `!e.study.delays_ms.empty()`. Throws
/// FileError.
std::vector<StudyRow> runStudy(const Experiment& e, const std::filesystem::path& out_dir,
                               const EpisodeOptions& options, bool force = false);

/// The rows as Markdown tables, one per compensation setting.
std::string formatStudy(const std::vector<StudyRow>& rows);

}  // namespace clb::sim
