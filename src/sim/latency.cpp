#include "clbench/sim/latency.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>

#include "clbench/core/error.hpp"

namespace clb::sim {

void LatencyParams::visit(config::Visitor& v) {
  using config::atLeast;
  v.choice("model", model,
           {{"measured", LatencyKind::kMeasured},
            {"constant", LatencyKind::kConstant},
            {"distribution", LatencyKind::kDistribution},
            {"replay", LatencyKind::kReplay}},
           {.doc = "how the compute time of a frame is decided"});
  v.field("cpu_scale", cpu_scale,
          {.doc = "measured: factor on the thread CPU time (2 = a computer half as fast)",
           .rule = config::positive()});
  // delays up to 1000 s: beyond any episode, and within the clock's range
  v.field("transport_ms", transport_ms,
          {.unit = "ms",
           .doc = "fixed delay added to every delivery",
           .rule = config::inRange(0, 1e6)});
  v.field(
      "constant_ms", constant_ms,
      {.unit = "ms", .doc = "constant: compute time per frame", .rule = config::inRange(0, 1e6)});
  v.field("mean_ms", mean_ms,
          {.unit = "ms",
           .doc = "distribution: mean compute time (log-normal)",
           .rule = config::positive()});
  v.field("stddev_ms", stddev_ms,
          {.unit = "ms", .doc = "distribution: standard deviation", .rule = atLeast(0)});
  v.field("mapping_ms", mapping_ms,
          {.unit = "ms",
           .doc = "constant, distribution: the mapping span of each job an estimator hands to "
                  "its mapping resource (orb, gf: a keyframe's local mapping and loop closing)",
           .rule = config::inRange(0, 1e6)});
  v.field("replay_file", replay_file, {.doc = "replay: latency.csv of an earlier run"});
  v.choice("frame_policy", frame_policy,
           {{"latest", FramePolicy::kLatest}, {"queue", FramePolicy::kQueue}},
           {.doc = "frames arriving while busy: keep the newest, or a bounded FIFO"});
  v.field("queue_size", queue_size,
          {.doc = "queue: most frames waiting", .rule = config::inRange(1, 1000)});
  v.field("designs", designs,
          {.doc = "distribution: per-design mean_ms and stddev_ms, taken for the experiment's "
                  "estimator when it loads (saved resolved, empty)"});
  v.require(model != LatencyKind::kReplay || !replay_file.empty(), "replay_file",
            "model 'replay' needs a replay_file");
  v.require(designs.empty() || model == LatencyKind::kDistribution, "designs",
            "a per-design profile needs model 'distribution'");
}

void DesignLatency::visit(config::Visitor& v) {
  v.field("estimator", estimator, {.doc = "estimator id", .required = true});
  v.field("mean_ms", mean_ms,
          {.unit = "ms", .doc = "mean compute time", .rule = config::positive(), .required = true});
  v.field(
      "stddev_ms", stddev_ms,
      {.unit = "ms", .doc = "standard deviation", .rule = config::atLeast(0), .required = true});
}

bool LatencyParams::resolveDesign(const std::string& estimator_id) {
  const auto it = std::find_if(designs.begin(), designs.end(),
                               [&](const DesignLatency& d) { return d.estimator == estimator_id; });
  if (it == designs.end()) return false;
  mean_ms = it->mean_ms;
  stddev_ms = it->stddev_ms;
  designs.clear();
  return true;
}

namespace {

struct ReplayTrace {
  std::map<TimeNs, ComputeSpans> spans;  // by capture time
  std::map<TimeNs, TimeNs> mapping;      // by capture time, frames that handed a job
};

ReplayTrace readReplay(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw FileError(path, "cannot read latency trace");
  std::string line;
  std::getline(in, line);
  // columns by name, so a trace with extra columns still replays
  std::vector<std::string> names;
  {
    std::stringstream header(line);
    std::string name;
    while (std::getline(header, name, ',')) names.push_back(name);
  }
  auto find_column = [&](const std::string& name) -> std::optional<std::size_t> {
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (names[i] == name) return i;
    }
    return std::nullopt;
  };
  auto column = [&](const std::string& name) {
    if (const auto i = find_column(name)) return *i;
    throw FileError(path, "latency trace has no column '" + name + "'");
  };
  // a trace of an estimator without mapping jobs may lack the mapping columns
  const std::optional<std::size_t> c_mapping_start = find_column("mapping_start_ns"),
                                   c_mapping = find_column("compute_mapping_ns");
  const std::size_t c_capture = column("capture_ns"), c_ready = column("compute_ready_ns"),
                    c_busy = column("compute_busy_ns"), c_dropped = column("dropped");
  ReplayTrace out;
  int row = 1;
  while (std::getline(in, line)) {
    ++row;
    if (line.empty()) continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    if (cells.size() < names.size()) {
      throw FileError(path, "row " + std::to_string(row) + ": expected " +
                                std::to_string(names.size()) + " columns");
    }
    try {
      if (cells[c_dropped] == "1") continue;
      const TimeNs capture = std::stoll(cells[c_capture]);
      out.spans[capture] = ComputeSpans{std::stoll(cells[c_ready]), std::stoll(cells[c_busy])};
      if (c_mapping_start && c_mapping && std::stoll(cells[*c_mapping_start]) >= 0)
        out.mapping[capture] = std::stoll(cells[*c_mapping]);
    } catch (const std::exception&) {
      throw FileError(path, "row " + std::to_string(row) + ": not a number");
    }
  }
  return out;
}

}  // namespace

LatencyModel::LatencyModel(const LatencyParams& params, const RandomStreams& streams)
    : params_(params),
      rng_(streams.stream("latency")),
      transport_ns_(fromMilliseconds(params.transport_ms)) {
  if (params_.model == LatencyKind::kReplay) {
    ReplayTrace trace = readReplay(params_.replay_file);
    replay_ = std::move(trace.spans);
    replay_mapping_ = std::move(trace.mapping);
  }
}

TimeNs LatencyModel::mappingSpan(TimeNs capture_ns, TimeNs measured_ns) const {
  switch (params_.model) {
    case LatencyKind::kMeasured:
      return static_cast<TimeNs>(
          std::llround(static_cast<double>(measured_ns) * params_.cpu_scale));
    case LatencyKind::kConstant:
    case LatencyKind::kDistribution:
      return fromMilliseconds(params_.mapping_ms);
    case LatencyKind::kReplay: {
      const auto it = replay_mapping_.find(capture_ns);
      if (it == replay_mapping_.end()) {
        throw FileError(params_.replay_file,
                        "no mapping job of the frame captured at " + std::to_string(capture_ns) +
                            " ns in the trace; replay needs the same estimator and settings");
      }
      return it->second;
    }
  }
  CLB_CHECK(false, "unknown latency model");
}

ComputeSpans LatencyModel::spans(TimeNs capture_ns, TimeNs measured_ready_ns,
                                 TimeNs measured_total_ns) {
  switch (params_.model) {
    case LatencyKind::kMeasured: {
      const auto scale = [&](TimeNs t) {
        return static_cast<TimeNs>(std::llround(static_cast<double>(t) * params_.cpu_scale));
      };
      const TimeNs ready = scale(measured_ready_ns);
      return ComputeSpans{ready, std::max(ready, scale(measured_total_ns))};
    }
    case LatencyKind::kConstant: {
      const TimeNs d = fromMilliseconds(params_.constant_ms);
      return ComputeSpans{d, d};
    }
    case LatencyKind::kDistribution: {
      // log-normal with the requested mean and standard deviation
      const double m = params_.mean_ms, s = params_.stddev_ms;
      const double sigma2 = std::log1p((s * s) / (m * m));
      const double mu = std::log(m) - 0.5 * sigma2;
      const TimeNs d = fromMilliseconds(std::exp(mu + std::sqrt(sigma2) * rng_.gaussian()));
      return ComputeSpans{d, d};
    }
    case LatencyKind::kReplay: {
      const auto it = replay_.find(capture_ns);
      if (it == replay_.end()) {
        throw FileError(
            params_.replay_file,
            "no processed frame captured at " + std::to_string(capture_ns) +
                " ns in the trace; replay needs the same camera times and frame policy");
      }
      return it->second;
    }
  }
  CLB_CHECK(false, "unknown latency model");
}

}  // namespace clb::sim
