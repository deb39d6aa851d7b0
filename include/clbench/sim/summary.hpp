#pragma once
/// \file The scores of one episode: what `summary.json` holds, as a struct.
///
/// `Summary` is what sim::summarize() and sim::summarizeDataset() return and what
/// `summary.json` serializes (docs/run-directory.md documents every field). Read it by
/// member; toJson() gives the JSON object whose `dump(2)` plus a newline is the file
/// (toText()), and fromJson() reads back any summary.json that clbench wrote.
///
/// A `std::optional` member written as `null` is marked "(null when ...)"; one that is
/// left out of the JSON when empty is marked "(absent when ...)".
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "clbench/core/error.hpp"

namespace clb::sim {

/// Position and orientation error of one trajectory against a reference, paired by time
/// stamp (JSON: `tracking`, and the first fields of `estimation`).
struct ErrorSummary {
  std::optional<double> rmse_m;                ///< m, position RMSE (null without pairs)
  std::optional<double> max_m;                 ///< m, largest position error (null without pairs)
  std::optional<double> median_m;              ///< m, median position error (absent without pairs)
  std::optional<double> orientation_rmse_deg;  ///< deg, orientation RMSE (null without pairs)
  std::int64_t pairs = 0;                      ///< paired poses
  std::optional<std::int64_t> unpaired;        ///< estimate poses in no pair (absent without pairs)
  std::optional<std::string> note;  ///< why the fields are null (dataset runs; absent otherwise)

  bool operator==(const ErrorSummary&) const = default;
};

/// The relative motion error of all segments of one length (JSON: `estimation.relative[]`).
struct RelativeErrorSummary {
  double segment_m = 0.0;           ///< m, segment length travelled on the reference
  std::int64_t count = 0;           ///< segments evaluated (0: the path is shorter; errors 0)
  double trans_rmse_m = 0.0;        ///< m, RMS of the translation error
  double trans_mean_percent = 0.0;  ///< %, mean translation error per segment length
  double rot_mean_deg = 0.0;        ///< deg, mean rotation error

  bool operator==(const RelativeErrorSummary&) const = default;
};

/// The estimate against the true pose (JSON: `estimation`): unaligned, aligned and relative.
struct EstimationSummary : ErrorSummary {
  /// `scoring.alignment` (none, se3, posyaw, sim3). Absent only in the summaries of the
  /// first clbench builds (12 Dec 2026, before ec1d16d), which had neither it nor
  /// aligned_rmse_m nor relative: the three are written exactly when it is set.
  std::optional<std::string> alignment;
  std::optional<double> aligned_rmse_m;  ///< m, RMSE after the alignment (null when it failed)
  std::optional<std::string>
      alignment_error;  ///< why the alignment failed (absent when it did not)
  std::vector<RelativeErrorSummary>
      relative;  ///< one per `scoring.segments_m` (empty without pairs)

  bool operator==(const EstimationSummary&) const = default;
};

/// Statistics of a duration over the processed frames (JSON: `latency_ms` and its parts);
/// all null when no frame was processed.
struct DurationStats {
  std::optional<double> mean_ms;  ///< ms, mean (JSON `mean`)
  std::optional<double> p50_ms;   ///< ms, median (JSON `p50`)
  std::optional<double> p95_ms;   ///< ms, 95th percentile (JSON `p95`)
  std::optional<double> max_ms;   ///< ms, largest (JSON `max`)

  bool operator==(const DurationStats&) const = default;
};

/// Camera frames of the episode (JSON: `frames`).
struct FrameCounts {
  std::int64_t captured = 0;   ///< frames the camera produced
  std::int64_t processed = 0;  ///< frames whose estimate was delivered
  std::int64_t dropped = 0;    ///< frames the estimator skipped (busy)

  bool operator==(const FrameCounts&) const = default;
};

/// The estimator's losses (JSON: `loss`): spans of control ticks without a valid estimate,
/// from the first such tick to the next valid one or the last tick (sim::LossRecord).
struct LossSummary {
  std::int64_t count = 0;        ///< losses
  double lost_s = 0.0;           ///< s, their total time
  double longest_s = 0.0;        ///< s, the longest
  double dead_reckoned_s = 0.0;  ///< s, time the controller steered on the estimate while lost

  bool operator==(const LossSummary&) const = default;
};

/// Where the robot ended (JSON: `goal`): its last true pose against the desired path's end.
struct GoalSummary {
  double final_error_m = 0.0;  ///< m, horizontal distance of the last true pose from the path's end
  bool reached = false;        ///< final_error_m <= the experiment's failure.goal_radius_m

  bool operator==(const GoalSummary&) const = default;
};

/// Messages from the simulation libraries (JSON: `warnings`; 0 expected).
struct WarningCounts {
  std::int64_t ode_messages = 0;    ///< ODE messages during the episode
  std::uint64_t embree_errors = 0;  ///< Embree errors during the episode

  bool operator==(const WarningCounts&) const = default;
};

/// How long the episode took (JSON: `timing`); wall_s and real_time_factor depend on the
/// machine.
struct Timing {
  double sim_s = 0.0;             ///< s, simulated time (a dataset run: from its first stamp)
  double wall_s = 0.0;            ///< s, wall time of the episode
  double real_time_factor = 0.0;  ///< sim_s / wall_s (0 when wall_s is 0)

  bool operator==(const Timing&) const = default;
};

/// The build that wrote the summary (JSON: `version`).
struct BuildVersion {
  std::string clbench;  ///< clbench's version
  std::string git;      ///< git revision of the build

  bool operator==(const BuildVersion&) const = default;
};

/// The summary of an episode: what was run, its status, tracking, estimation and latency
/// statistics, frame counts, track loss, warnings, timing and build (JSON: summary.json).
struct Summary {
  // what was run
  std::string experiment;           ///< experiment name
  std::string trajectory;           ///< trajectory name ("recorded" in a dataset run)
  std::optional<double> speed_mps;  ///< m/s, commanded speed (null in a dataset run)
  std::string estimator;            ///< estimator id
  std::string imu;                  ///< IMU name (a dataset run: the sequence's IMU comment)
  std::string mode;                 ///< "closed", "open" or "dataset"
  std::string latency_model;        ///< "measured", "constant", "distribution" or "replay"
  std::uint64_t seed = 0;           ///< master seed
  std::string start_motion;         ///< how the start phase moved ("static", "circle", "recorded")
  bool rendered = false;            ///< images were rendered
  std::optional<std::string> dataset;  ///< the sequence's mav0 folder (absent unless a dataset run)
  std::optional<bool>
      ground_truth;  ///< the sequence had ground truth (absent unless a dataset run)

  // outcome
  std::string status;                  ///< "ok" or "failed"
  std::optional<std::string> failure;  ///< the failure's reason (null when ok)
  ErrorSummary tracking;               ///< actual against desired, trajectory phase only
  EstimationSummary estimation;        ///< estimate against actual, trajectory phase only
  DurationStats latency_ms;            ///< capture-to-delivery latency of processed frames
  DurationStats queue_wait_ms;         ///< its part from capture to the start of processing
  DurationStats compute_ms;            ///< its part from the start of processing to the ready mark
  FrameCounts frames;                  ///< camera frames
  double track_loss_ratio = 0.0;       ///< 1 - valid-estimate time / planned trajectory duration
  /// the losses (absent only in the summaries of builds before issue 31's dead reckoning)
  std::optional<LossSummary> loss;
  /// where the robot ended (absent in dataset runs and in summaries of builds before the flag)
  std::optional<GoalSummary> goal;
  WarningCounts warnings;  ///< ODE and Embree messages

  // the machine and the build (absent after withoutTiming)
  std::optional<Timing> timing;         ///< simulated and wall time
  std::optional<BuildVersion> version;  ///< the build that wrote it

  /// status == "ok".
  bool ok() const { return status == "ok"; }

  /// The JSON object of summary.json (keys in std::map order, as nlohmann::json keeps them).
  nlohmann::json toJson() const;
  /// The text of summary.json: toJson().dump(2) and a newline.
  std::string toText() const;
  /// Reads a summary.json object: every field that every clbench build wrote must be
  /// present and of its type (a plain double member also reads null, as NaN: that is how
  /// nlohmann::json writes a non-finite number), and an unknown key is refused, so
  /// toJson() gives the object back. Throws InvalidArgument naming the field and what is wrong
  /// ("tracking.rmse_m: expected a number or null, got string").
  static Summary fromJson(const nlohmann::json& j);

  bool operator==(const Summary&) const = default;
};

/// A summary.json that cannot be read back; the message starts with the file's path.
class SummaryError : public Error {
 public:
  using Error::Error;
};

/// Reads and checks `file` (a summary.json). Throws FileError when it cannot be read, and
/// SummaryError naming the file and the problem: "PATH is empty", "PATH is not valid JSON
/// (...)", "PATH is not a clbench summary (tracking.rmse_m: expected a number or null, got
/// string)".
Summary readSummary(const std::filesystem::path& file);

/// For nlohmann::json's conversions (`nlohmann::json j = summary;`, `j.get<Summary>()`).
void to_json(nlohmann::json& j, const Summary& s);
void from_json(const nlohmann::json& j, Summary& s);

}  // namespace clb::sim
