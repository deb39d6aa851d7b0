#pragma once
/// \file Latency models: how long the estimator's visual path takes for one frame.
///
/// The visual path is one compute resource. For frame k the model gives two spans
/// measured from its start s_k: `ready` (until the pose may be used, the paper's lazy
/// stereo marks this before the call returns) and `busy` (until the resource is free,
/// >= ready). Delivery is at f_k = s_k + ready + transport; the next frame may start at
/// s_k + busy. See DESIGN.md, "Latency".
///
/// An estimator with a mapping resource (estimation::MappingJob) has a third span per job:
/// its mapping span, from the job's start to its commit (`mappingSpan`).
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "clbench/config/visitor.hpp"
#include "clbench/core/random.hpp"
#include "clbench/core/time.hpp"

namespace clb::sim {

enum class LatencyKind {
  kMeasured,      ///< thread CPU time of the call x cpu_scale
  kConstant,      ///< a fixed compute time
  kDistribution,  ///< log-normal compute time with a set mean and spread, seeded
  kReplay,        ///< compute times read back from a recorded latency.csv
};

/// What happens to frames that arrive while the visual path is busy.
enum class FramePolicy {
  kLatest,  ///< keep only the newest waiting frame (a ROS queue of 1)
  kQueue,   ///< first in, first out, at most `queue_size` waiting; the oldest is dropped
};

/// One design's figures in a latency profile (LatencyParams::designs).
struct DesignLatency {
  std::string estimator;   ///< estimator id
  double mean_ms = 0.0;    ///< distribution: mean compute time
  double stddev_ms = 0.0;  ///< distribution: standard deviation

  void visit(config::Visitor& v);
};

struct LatencyParams {
  LatencyKind model = LatencyKind::kMeasured;
  double cpu_scale = 1.0;     ///< measured: CPU time factor emulating another computer
  double transport_ms = 0.0;  ///< ms added to every delivery (not to the busy time)
  double constant_ms = 30.0;  ///< constant: compute time of every frame
  double mean_ms = 30.0;      ///< distribution: mean compute time
  double stddev_ms = 5.0;     ///< distribution: standard deviation
  /// constant, distribution: the mapping span of every mapping job (measured: the job's
  /// thread CPU time x cpu_scale; replay: the recorded span)
  double mapping_ms = 0.0;
  std::string replay_file;  ///< replay: a latency.csv recorded by an earlier run
  FramePolicy frame_policy = FramePolicy::kLatest;
  int queue_size = 3;  ///< queue: most frames waiting
  /// distribution: a profile of per-design figures; the experiment resolves it by its
  /// estimator's id into mean_ms and stddev_ms when it loads, and saves it resolved
  /// (empty). configs/latencies/paper.yaml is the published designs' latencies.
  std::vector<DesignLatency> designs;

  void visit(config::Visitor& v);
  /// Takes the figures of `estimator_id` from `designs` and empties it; false (nothing
  /// changed) when the profile has no entry for it.
  bool resolveDesign(const std::string& estimator_id);
};

/// The compute spans of one frame, in ns from its start.
struct ComputeSpans {
  TimeNs ready_ns = 0;  ///< until the result may be used (before transport)
  TimeNs busy_ns = 0;   ///< until the resource is free; >= ready_ns
};

/// Turns the measured CPU spans of a call into the spans the simulation uses.
class LatencyModel {
 public:
  /// `streams` seeds the distribution model (stream "latency"). Reads the replay file
  /// when the model is kReplay (throws FileError/ConfigError when it is bad).
  LatencyModel(const LatencyParams& params, const RandomStreams& streams);

  /// Spans for the frame captured at `capture_ns`, given the CPU time measured for the
  /// call up to its ready mark and in total (both ignored by the modelled kinds).
  ComputeSpans spans(TimeNs capture_ns, TimeNs measured_ready_ns, TimeNs measured_total_ns);
  TimeNs transportNs() const { return transport_ns_; }
  /// The mapping span of the job handed over by the frame captured at `capture_ns`, given
  /// the thread CPU time its run took (ignored by the modelled kinds).
  TimeNs mappingSpan(TimeNs capture_ns, TimeNs measured_ns) const;
  /// True when the result depends on nothing but the config and seed.
  bool deterministic() const { return params_.model != LatencyKind::kMeasured; }

 private:
  LatencyParams params_;
  Rng rng_;
  TimeNs transport_ns_;
  std::map<TimeNs, ComputeSpans> replay_;    // by capture time
  std::map<TimeNs, TimeNs> replay_mapping_;  // mapping spans, by capture time of the frame
};

}  // namespace clb::sim
