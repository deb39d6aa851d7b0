#pragma once
/// \file Scoring an episode and writing its run directory.
///
/// A run directory holds `config.yaml` (resolved), `summary.json`, `desired.tum`,
/// `actual.tum`, `estimate.tum`, `latency.csv`, `events.log` and `trajectory.png`
/// (docs/run-directory.md documents every field). It is staged in `DIR.partial.PID`
/// under the lock `DIR.lock` and moved into place whole (clb::OutputDirectory), so a run
/// directory is never half-written and never has two writers.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "clbench/core/files.hpp"
#include "clbench/sim/episode.hpp"
#include "clbench/sim/summary.hpp"

namespace clb::sim {

/// The summary of an episode (sim::Summary, summary.json): identifying fields, status and
/// failure, tracking, estimation and latency statistics, frame counts, track loss, timing.
Summary summarize(const Experiment& experiment, const EpisodeRecord& record);

/// Whether `failure` (a Summary::failure) stopped its episode before the path's end: the
/// estimate diverged, the robot left the world, or dead reckoning passed its bound. The
/// failures judged on a finished episode (a track loss ratio, the tracking RMSE bound)
/// did not; an episode stopped early has no tracking RMSE over its whole path.
bool stoppedEarly(const std::string& failure);

/// The files every complete run directory holds (`error.png` is written only when there
/// are errors to plot, and is not among them).
const std::vector<std::string>& runDirectoryFiles();

/// The files of runDirectoryFiles() that `dir` lacks: empty when it is a complete run.
std::vector<std::string> missingRunFiles(const std::filesystem::path& dir);

/// Whether `dir` is a run directory that clbench wrote, complete or not: it holds files,
/// and only the files a run directory may hold (no folder, no other name). Only such a
/// directory is replaced without `--force`.
bool isRunDirectory(const std::filesystem::path& dir);

/// Checks, before the episode, that `dir` can become a run directory, and takes its lock
/// (see clb::OutputDirectory). Throws FileError.
OutputDirectory openRunDirectory(const std::filesystem::path& dir, bool force = false);

/// Writes the run's files into `folder` (the staging folder of an OutputDirectory).
void writeRunFiles(const std::filesystem::path& folder, const Experiment& experiment,
                   const EpisodeRecord& record, const Summary& summary);

/// openRunDirectory(dir), writeRunFiles into it, commit: a library caller's one step.
void writeRunDirectory(const std::filesystem::path& dir, const Experiment& experiment,
                       const EpisodeRecord& record, const Summary& summary);

/// `summary` (a summary.json object) without the fields that depend on the machine and
/// the build (`timing`, `version`), for comparisons. On a Summary: reset its `timing` and
/// `version`.
nlohmann::json withoutTiming(nlohmann::json summary);

}  // namespace clb::sim
