#include "clbench/sim/latency.hpp"

#include <cmath>
#include <fstream>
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
  v.field("replay_file", replay_file, {.doc = "replay: latency.csv of an earlier run"});
  v.choice("frame_policy", frame_policy,
           {{"latest", FramePolicy::kLatest}, {"queue", FramePolicy::kQueue}},
           {.doc = "frames arriving while busy: keep the newest, or a bounded FIFO"});
  v.field("queue_size", queue_size,
          {.doc = "queue: most frames waiting", .rule = config::inRange(1, 1000)});
  v.require(model != LatencyKind::kReplay || !replay_file.empty(), "replay_file",
            "model 'replay' needs a replay_file");
}

namespace {

std::map<TimeNs, ComputeSpans> readReplay(const std::string& path) {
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
  auto column = [&](const std::string& name) {
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (names[i] == name) return i;
    }
    throw FileError(path, "latency trace has no column '" + name + "'");
  };
  const std::size_t c_capture = column("capture_ns"), c_ready = column("compute_ready_ns"),
                    c_busy = column("compute_busy_ns"), c_dropped = column("dropped");
  std::map<TimeNs, ComputeSpans> out;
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
      out[std::stoll(cells[c_capture])] =
          ComputeSpans{std::stoll(cells[c_ready]), std::stoll(cells[c_busy])};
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
  if (params_.model == LatencyKind::kReplay) replay_ = readReplay(params_.replay_file);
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
