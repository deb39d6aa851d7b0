#include "clbench/sim/summary.hpp"

#include <limits>
#include <set>

#include "clbench/core/error.hpp"
#include "clbench/core/files.hpp"

namespace clb::sim {
using nlohmann::json;

namespace {

json orNull(const std::optional<double>& x) { return x ? json(*x) : json(nullptr); }
json orNull(const std::optional<std::string>& x) { return x ? json(*x) : json(nullptr); }

json errorJson(const ErrorSummary& e) {
  json j = {{"rmse_m", orNull(e.rmse_m)},
            {"max_m", orNull(e.max_m)},
            {"orientation_rmse_deg", orNull(e.orientation_rmse_deg)},
            {"pairs", e.pairs}};
  if (e.median_m) j["median_m"] = *e.median_m;
  if (e.unpaired) j["unpaired"] = *e.unpaired;
  if (e.note) j["note"] = *e.note;
  return j;
}

json statsJson(const DurationStats& s) {
  return {{"mean", orNull(s.mean_ms)},
          {"p50", orNull(s.p50_ms)},
          {"p95", orNull(s.p95_ms)},
          {"max", orNull(s.max_ms)}};
}

const char* typeName(const json& j) { return j.is_number() ? "number" : j.type_name(); }

/// One JSON object being read: every key must be taken once, and the ones left over are
/// refused by done(). Errors name the field by its dotted path.
class ObjectReader {
 public:
  ObjectReader(const json& j, std::string path) : j_(j), path_(std::move(path)) {
    if (!j_.is_object())
      fail(path_.empty() ? "summary" : path_,
           std::string("expected an object, got ") + typeName(j_));
  }

  bool has(const char* key) const { return j_.contains(key); }

  const json& at(const char* key) {
    const auto it = j_.find(key);
    if (it == j_.end()) fail(name(key), "missing");
    taken_.insert(key);
    return *it;
  }

  std::string text(const char* key) {
    const json& v = at(key);
    if (!v.is_string()) fail(name(key), std::string("expected a string, got ") + typeName(v));
    return v.get<std::string>();
  }
  bool boolean(const char* key) {
    const json& v = at(key);
    if (!v.is_boolean()) fail(name(key), std::string("expected true or false, got ") + typeName(v));
    return v.get<bool>();
  }
  /// A number; null reads as NaN (what nlohmann::json writes for a non-finite double).
  double number(const char* key) {
    const json& v = at(key);
    if (v.is_null()) return std::numeric_limits<double>::quiet_NaN();
    if (!v.is_number()) fail(name(key), std::string("expected a number, got ") + typeName(v));
    return v.get<double>();
  }
  std::int64_t integer(const char* key) {
    const json& v = at(key);
    if (!v.is_number_integer() ||
        (v.is_number_unsigned() && v.get<std::uint64_t>() > std::uint64_t(INT64_MAX))) {
      fail(name(key), std::string("expected an integer, got ") + typeName(v));
    }
    return v.get<std::int64_t>();
  }
  std::uint64_t unsignedInteger(const char* key) {
    const json& v = at(key);
    if (!v.is_number_unsigned())
      fail(name(key), std::string("expected a non-negative integer, got ") + typeName(v));
    return v.get<std::uint64_t>();
  }
  std::optional<double> numberOrNull(const char* key) {
    const json& v = at(key);
    if (v.is_null()) return std::nullopt;
    if (!v.is_number())
      fail(name(key), std::string("expected a number or null, got ") + typeName(v));
    return v.get<double>();
  }
  std::optional<std::string> textOrNull(const char* key) {
    const json& v = at(key);
    if (v.is_null()) return std::nullopt;
    if (!v.is_string())
      fail(name(key), std::string("expected a string or null, got ") + typeName(v));
    return v.get<std::string>();
  }
  /// Absent: nullopt; present: as `read` (a member function) reads it.
  template <class T>
  std::optional<T> ifPresent(const char* key, T (ObjectReader::*read)(const char*)) {
    if (!has(key)) return std::nullopt;
    return (this->*read)(key);
  }

  std::string name(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

  /// Refuses the keys not taken.
  void done() const {
    for (const auto& [key, value] : j_.items()) {
      if (!taken_.count(key)) fail(name(key), "unknown field");
    }
  }

  [[noreturn]] static void fail(const std::string& field, const std::string& what) {
    throw InvalidArgument(field + ": " + what);
  }

 private:
  const json& j_;
  std::string path_;
  std::set<std::string> taken_;
};

void readError(ObjectReader& r, ErrorSummary& e) {
  e.rmse_m = r.numberOrNull("rmse_m");
  e.max_m = r.numberOrNull("max_m");
  e.median_m = r.ifPresent("median_m", &ObjectReader::number);
  e.orientation_rmse_deg = r.numberOrNull("orientation_rmse_deg");
  e.pairs = r.integer("pairs");
  e.unpaired = r.ifPresent("unpaired", &ObjectReader::integer);
  e.note = r.ifPresent("note", &ObjectReader::text);
}

DurationStats readStats(const json& j, const std::string& path) {
  ObjectReader r(j, path);
  DurationStats s{.mean_ms = r.numberOrNull("mean"),
                  .p50_ms = r.numberOrNull("p50"),
                  .p95_ms = r.numberOrNull("p95"),
                  .max_ms = r.numberOrNull("max")};
  r.done();
  return s;
}

}  // namespace

json Summary::toJson() const {
  json s = json::object();
  s["tracking"] = errorJson(tracking);
  json est = errorJson(estimation);
  if (estimation.alignment) {
    est["alignment"] = *estimation.alignment;
    est["aligned_rmse_m"] = orNull(estimation.aligned_rmse_m);
    json relative = json::array();
    for (const RelativeErrorSummary& r : estimation.relative) {
      relative.push_back({{"segment_m", r.segment_m},
                          {"count", r.count},
                          {"trans_rmse_m", r.trans_rmse_m},
                          {"trans_mean_percent", r.trans_mean_percent},
                          {"rot_mean_deg", r.rot_mean_deg}});
    }
    est["relative"] = relative;
  }
  if (estimation.alignment_error) est["alignment_error"] = *estimation.alignment_error;
  s["estimation"] = est;
  s["latency_ms"] = statsJson(latency_ms);
  s["queue_wait_ms"] = statsJson(queue_wait_ms);
  s["compute_ms"] = statsJson(compute_ms);
  s["frames"] = {
      {"captured", frames.captured}, {"processed", frames.processed}, {"dropped", frames.dropped}};
  s["track_loss_ratio"] = track_loss_ratio;
  if (loss) {
    s["loss"] = {{"count", loss->count},
                 {"lost_s", loss->lost_s},
                 {"longest_s", loss->longest_s},
                 {"dead_reckoned_s", loss->dead_reckoned_s}};
  }
  if (goal) {
    s["goal"] = {{"final_error_m", goal->final_error_m}, {"reached", goal->reached}};
  }
  s["status"] = status;
  s["failure"] = orNull(failure);
  s["experiment"] = experiment;
  s["trajectory"] = trajectory;
  s["speed_mps"] = orNull(speed_mps);
  s["estimator"] = estimator;
  s["imu"] = imu;
  s["mode"] = mode;
  s["latency_model"] = latency_model;
  s["seed"] = seed;
  s["start_motion"] = start_motion;
  s["rendered"] = rendered;
  if (dataset) s["dataset"] = *dataset;
  if (ground_truth) s["ground_truth"] = *ground_truth;
  s["warnings"] = {{"ode_messages", warnings.ode_messages},
                   {"embree_errors", warnings.embree_errors}};
  if (timing) {
    s["timing"] = {{"sim_s", timing->sim_s},
                   {"wall_s", timing->wall_s},
                   {"real_time_factor", timing->real_time_factor}};
  }
  if (version) s["version"] = {{"clbench", version->clbench}, {"git", version->git}};
  return s;
}

std::string Summary::toText() const { return toJson().dump(2) + "\n"; }

Summary Summary::fromJson(const json& j) {
  ObjectReader r(j, "");
  Summary s;
  {
    ObjectReader t(r.at("tracking"), "tracking");
    readError(t, s.tracking);
    t.done();
  }
  {
    ObjectReader e(r.at("estimation"), "estimation");
    readError(e, s.estimation);
    s.estimation.alignment = e.ifPresent("alignment", &ObjectReader::text);
    if (s.estimation.alignment) {
      s.estimation.aligned_rmse_m = e.numberOrNull("aligned_rmse_m");
      const json& relative = e.at("relative");
      if (!relative.is_array())
        ObjectReader::fail("estimation.relative",
                           std::string("expected an array, got ") + typeName(relative));
      for (std::size_t i = 0; i < relative.size(); ++i) {
        ObjectReader x(relative[i], "estimation.relative." + std::to_string(i));
        s.estimation.relative.push_back({.segment_m = x.number("segment_m"),
                                         .count = x.integer("count"),
                                         .trans_rmse_m = x.number("trans_rmse_m"),
                                         .trans_mean_percent = x.number("trans_mean_percent"),
                                         .rot_mean_deg = x.number("rot_mean_deg")});
        x.done();
      }
    }
    s.estimation.alignment_error = e.ifPresent("alignment_error", &ObjectReader::text);
    e.done();
  }
  s.latency_ms = readStats(r.at("latency_ms"), "latency_ms");
  s.queue_wait_ms = readStats(r.at("queue_wait_ms"), "queue_wait_ms");
  s.compute_ms = readStats(r.at("compute_ms"), "compute_ms");
  {
    ObjectReader f(r.at("frames"), "frames");
    s.frames = {.captured = f.integer("captured"),
                .processed = f.integer("processed"),
                .dropped = f.integer("dropped")};
    f.done();
  }
  s.track_loss_ratio = r.number("track_loss_ratio");
  if (r.has("loss")) {
    ObjectReader l(r.at("loss"), "loss");
    s.loss = LossSummary{.count = l.integer("count"),
                         .lost_s = l.number("lost_s"),
                         .longest_s = l.number("longest_s"),
                         .dead_reckoned_s = l.number("dead_reckoned_s")};
    l.done();
  }
  if (r.has("goal")) {
    ObjectReader g(r.at("goal"), "goal");
    s.goal =
        GoalSummary{.final_error_m = g.number("final_error_m"), .reached = g.boolean("reached")};
    g.done();
  }
  s.status = r.text("status");
  s.failure = r.textOrNull("failure");
  s.experiment = r.text("experiment");
  s.trajectory = r.text("trajectory");
  s.speed_mps = r.numberOrNull("speed_mps");
  s.estimator = r.text("estimator");
  s.imu = r.text("imu");
  s.mode = r.text("mode");
  s.latency_model = r.text("latency_model");
  s.seed = r.unsignedInteger("seed");
  s.start_motion = r.text("start_motion");
  s.rendered = r.boolean("rendered");
  s.dataset = r.ifPresent("dataset", &ObjectReader::text);
  s.ground_truth = r.ifPresent("ground_truth", &ObjectReader::boolean);
  {
    ObjectReader w(r.at("warnings"), "warnings");
    s.warnings = {.ode_messages = w.integer("ode_messages"),
                  .embree_errors = w.unsignedInteger("embree_errors")};
    w.done();
  }
  if (r.has("timing")) {
    ObjectReader t(r.at("timing"), "timing");
    s.timing = Timing{.sim_s = t.number("sim_s"),
                      .wall_s = t.number("wall_s"),
                      .real_time_factor = t.number("real_time_factor")};
    t.done();
  }
  if (r.has("version")) {
    ObjectReader v(r.at("version"), "version");
    s.version = BuildVersion{.clbench = v.text("clbench"), .git = v.text("git")};
    v.done();
  }
  r.done();
  return s;
}

Summary readSummary(const std::filesystem::path& file) {
  const std::string text = readFile(file);  // FileError names the file
  if (text.find_first_not_of(" \t\r\n") == std::string::npos)
    throw SummaryError(file.string() + " is empty");
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw SummaryError(file.string() + " is not valid JSON (" + e.what() + ")");
  }
  try {
    return Summary::fromJson(j);
  } catch (const InvalidArgument& e) {
    throw SummaryError(file.string() + " is not a clbench summary (" + e.what() + ")");
  }
}

void to_json(json& j, const Summary& s) { j = s.toJson(); }
void from_json(const json& j, Summary& s) { s = Summary::fromJson(j); }

}  // namespace clb::sim
