#pragma once
/// \file Scoring an episode and writing its run directory.
///
/// A run directory holds `config.yaml` (resolved), `summary.json`, `desired.tum`,
/// `actual.tum`, `estimate.tum`, `latency.csv`, `events.log` and `trajectory.png`
/// (docs/run-directory.md documents every field). It is written into `DIR.partial` and
/// renamed to DIR when complete, so a run directory is never half-written.
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "clbench/sim/episode.hpp"

namespace clb::sim {

/// The summary of an episode: identifying fields, status and failure, tracking,
/// estimation and latency statistics, frame counts, track loss and timing.
nlohmann::json summarize(const Experiment& experiment, const EpisodeRecord& record);

/// Writes the run directory `dir` (replacing an existing one). Throws FileError.
void writeRunDirectory(const std::filesystem::path& dir, const Experiment& experiment,
                       const EpisodeRecord& record, const nlohmann::json& summary);

/// `summary` without the fields that depend on the machine (timing), for comparisons.
nlohmann::json withoutTiming(nlohmann::json summary);

}  // namespace clb::sim
