#include "clbench/sweep/sweep.hpp"

#include <algorithm>
#include <cstdio>
#include <map>

#include <yaml-cpp/yaml.h>

#include "clbench/config/config.hpp"
#include "clbench/core/random.hpp"

namespace clb::sweep {
namespace fs = std::filesystem;
namespace {

/// Splits "key=value" at the first '='; false when there is none or the key is empty.
bool splitAssignment(const std::string& text, std::string& key, std::string& value) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) return false;
  key = text.substr(0, eq);
  value = text.substr(eq + 1);
  return true;
}

std::string hex16(std::uint64_t h) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

/// Empty when `rule` names axis values of `spec`, else what is wrong with it.
std::string checkExclusion(const SweepSpec& spec, const Exclusion& rule) {
  if (rule.match.empty()) return "an exclusion needs at least one key=value";
  for (const std::string& m : rule.match) {
    std::string key, value;
    if (!splitAssignment(m, key, value)) return "'" + m + "' is not key=value";
    if (key == "repeat") continue;
    const auto axis = std::find_if(spec.axes.begin(), spec.axes.end(),
                                   [&](const Axis& a) { return a.key == key; });
    if (axis == spec.axes.end()) return "'" + m + "': '" + key + "' is not an axis";
    if (std::find(axis->values.begin(), axis->values.end(), value) == axis->values.end()) {
      return "'" + m + "': '" + value + "' is not a value of axis '" + key + "'";
    }
  }
  return {};
}

bool excluded(const SweepSpec& spec,
              const std::vector<std::pair<std::string, std::string>>& values) {
  return std::any_of(spec.exclude.begin(), spec.exclude.end(), [&](const Exclusion& rule) {
    return std::all_of(rule.match.begin(), rule.match.end(), [&](const std::string& m) {
      return std::find_if(values.begin(), values.end(), [&](const auto& kv) {
               return kv.first + "=" + kv.second == m;
             }) != values.end();
    });
  });
}

/// The axis whose value `e` is about: the axis given as the override `e` names
/// ("--set KEY=VALUE"), else the one whose key is the erring field or a part of it
/// (`trajectory` for `trajectory.waypoints`), the longest key first. -1 when none is.
int blamedAxis(const SweepSpec& spec, const Error& e) {
  std::string field;
  if (const auto* c = dynamic_cast<const ConfigError*>(&e)) {
    field = c->field();
    const std::string& origin = c->file();
    if (origin.starts_with("--set ")) {
      const std::string assignment = origin.substr(6);
      field = assignment.substr(0, assignment.find('='));
    }
  }
  int best = -1;
  for (std::size_t a = 0; a < spec.axes.size(); ++a) {
    const std::string& key = spec.axes[a].key;
    const bool covers = field == key || field.starts_with(key + ".");
    if (covers && (best < 0 || key.size() > spec.axes[static_cast<std::size_t>(best)].key.size()))
      best = static_cast<int>(a);
  }
  return best;
}

/// The 1-based line of value `j` of axis `a` in the sweep file; 0 when not found.
int valueLine(const fs::path& file, std::size_t a, std::size_t j) {
  try {
    const YAML::Node value = YAML::LoadFile(file.string())["axes"][a]["values"][j];
    return value.IsDefined() && value.Mark().line >= 0 ? value.Mark().line + 1 : 0;
  } catch (const YAML::Exception&) {
    return 0;
  }
}

/// The error of a task whose experiment does not load: it names the sweep file, the axis
/// and its value when one is to blame, the task, and the loader's message.
ConfigError taskError(const Sweep& sweep, const Task& task, const Error& e, const fs::path& root) {
  const std::string where = "task " + std::to_string(task.index) + " (" + task.label() + ")";
  int a = blamedAxis(sweep.spec, e);
  // the error names no axis (a rule across fields): the axis whose value alone, with the
  // set overrides, already fails (the base with the set overrides loads)
  for (std::size_t i = 0; a < 0 && i < sweep.spec.axes.size(); ++i) {
    const std::string& key = sweep.spec.axes[i].key;
    const auto value = std::find_if(task.axis_values.begin(), task.axis_values.end(),
                                    [&](const auto& kv) { return kv.first == key; });
    std::vector<std::string> alone{key + "=" + value->second};
    alone.insert(alone.end(), sweep.spec.set.begin(), sweep.spec.set.end());
    try {
      sim::loadExperiment(sweep.experiment_file.string(), alone, root);
    } catch (const Error&) {
      a = static_cast<int>(i);
    }
  }
  if (a < 0) {
    return ConfigError(sweep.file.string(), 0, "axes",
                       where + ": this combination of axis values does not load: " + e.what());
  }
  const Axis& axis = sweep.spec.axes[static_cast<std::size_t>(a)];
  const auto value = std::find_if(task.axis_values.begin(), task.axis_values.end(),
                                  [&](const auto& kv) { return kv.first == axis.key; });
  const auto j =
      std::find(axis.values.begin(), axis.values.end(), value->second) - axis.values.begin();
  return ConfigError(
      sweep.file.string(),
      valueLine(sweep.file, static_cast<std::size_t>(a), static_cast<std::size_t>(j)),
      "axes[" + std::to_string(a) + "].values[" + std::to_string(j) + "]",
      "axis '" + axis.key + "' value '" + value->second + "' is bad (" + where + "): " + e.what());
}

}  // namespace

void Axis::visit(config::Visitor& v) {
  v.field(
      "key", key,
      {.doc = "override key, e.g. trajectory, speed, estimator, imu, latency", .required = true});
  v.field("values", values, {.doc = "the values the key takes (YAML scalars)", .required = true});
  v.require(!key.empty() && key.find('=') == std::string::npos, "key",
            "must be a non-empty key without '='");
  v.require(!values.empty(), "values", "must list at least one value");
  std::vector<std::string> sorted = values;
  std::sort(sorted.begin(), sorted.end());
  v.require(std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end(), "values",
            "must not repeat a value");
}

void Exclusion::visit(config::Visitor& v) {
  v.field("match", match,
          {.doc = "key=value pairs (axis keys or repeat); a task matching all is left out",
           .required = true});
}

void SweepSpec::visit(config::Visitor& v) {
  v.field("name", name, {.doc = "sweep label"});
  v.field("experiment", experiment,
          {.doc = "base experiment: name in configs/experiments or path relative to this file"});
  v.field("set", set, {.doc = "a.b=value overrides applied to every task after its axis values"});
  v.field("axes", axes,
          {.doc = "the override keys to expand and their values; the first varies slowest"});
  v.field("repeats", repeats,
          {.doc = "repeats per combination, seeds seed, seed+1, ...",
           .rule = config::inRange(1, 1000)});
  v.field("exclude", exclude, {.doc = "combinations to leave out"});
  for (std::size_t i = 0; i < axes.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j)
      v.require(axes[i].key != axes[j].key, "axes", "axis '" + axes[i].key + "' appears twice");
    v.require(axes[i].key != "repeat", "axes", "'repeat' is reserved; use repeats");
    v.require(!(axes[i].key == "seed" && repeats > 1), "repeats", "must be 1 when seed is an axis");
  }
  for (const Exclusion& rule : exclude) {
    const std::string problem = checkExclusion(*this, rule);
    v.require(problem.empty(), "exclude", problem);
  }
}

std::string Task::label() const {
  std::string out;
  for (const auto& [key, value] : axis_values) out += (out.empty() ? "" : " ") + key + "=" + value;
  return out;
}

Sweep loadSweep(const std::string& source, const fs::path& config_root) {
  const fs::path root = config_root.empty() ? config::defaultConfigRoot() : config_root;
  Sweep sweep;
  sweep.file = fs::absolute(config::resolveConfigFile(source, "sweeps", root, fs::current_path()));
  config::loadFile(sweep.file, sweep.spec, {.config_root = root, .overrides = {}});
  const SweepSpec& spec = sweep.spec;
  sweep.experiment_file = fs::absolute(
      config::resolveConfigFile(spec.experiment, "experiments", root, sweep.file.parent_path()));
  std::uint64_t base_seed = 0;
  try {
    base_seed = sim::loadExperiment(sweep.experiment_file.string(), spec.set, root).seed;
  } catch (const Error& e) {
    throw ConfigError(sweep.file.string(), 0, spec.set.empty() ? "experiment" : "set",
                      "the base experiment " + sweep.experiment_file.string() +
                          (spec.set.empty() ? "" : " with the set overrides") +
                          " does not load: " + e.what());
  }

  // odometer over the axes (first slowest), then the repeat
  std::vector<std::size_t> digit(spec.axes.size(), 0);
  std::map<std::string, int> index_of_id;
  bool done = false;
  while (!done) {
    for (int r = 0; r < spec.repeats; ++r) {
      Task task;
      for (std::size_t a = 0; a < spec.axes.size(); ++a) {
        const Axis& axis = spec.axes[a];
        task.axis_values.emplace_back(axis.key, axis.values[digit[a]]);
        task.overrides.push_back(axis.key + "=" + axis.values[digit[a]]);
      }
      task.overrides.insert(task.overrides.end(), spec.set.begin(), spec.set.end());
      task.axis_values.emplace_back("repeat", std::to_string(r));
      if (spec.repeats > 1)
        task.overrides.push_back("seed=" +
                                 std::to_string(base_seed + static_cast<std::uint64_t>(r)));
      if (excluded(spec, task.axis_values)) continue;
      task.index = static_cast<int>(sweep.tasks.size());
      try {
        task.experiment = sim::loadExperiment(sweep.experiment_file.string(), task.overrides, root);
      } catch (const Error& e) {
        throw taskError(sweep, task, e, root);
      }
      if (!task.experiment.study.delays_ms.empty()) {
        throw ConfigError(sweep.file.string(), 0, "experiment",
                          "the base experiment has a latency study; a sweep task is one episode "
                          "(set study.delays_ms=[])");
      }
      task.id = hex16(stableHash(config::toYaml(task.experiment)));
      if (const auto [it, fresh] = index_of_id.emplace(task.id, task.index); !fresh) {
        throw ConfigError(sweep.file.string(), 0, "axes",
                          "tasks " + std::to_string(it->second) + " and " +
                              std::to_string(task.index) + " resolve to the same experiment (" +
                              task.label() + ")");
      }
      sweep.tasks.push_back(std::move(task));
    }
    // advance the odometer: the last axis fastest
    done = true;
    for (std::size_t a = spec.axes.size(); a-- > 0;) {
      if (++digit[a] < spec.axes[a].values.size()) {
        done = false;
        break;
      }
      digit[a] = 0;
    }
  }
  if (sweep.tasks.empty())
    throw ConfigError(sweep.file.string(), 0, "exclude", "every task is excluded");
  return sweep;
}

std::vector<int> shardIndices(const std::string& shard, int task_count) {
  int i = -1, n = 0;
  char rest = 0;
  if (std::sscanf(shard.c_str(), "%d/%d%c", &i, &n, &rest) != 2 || n < 1 || i < 0 || i >= n) {
    throw InvalidArgument("shard '" + shard + "' must be I/N with 0 <= I < N");
  }
  std::vector<int> out;
  for (int t = i; t < task_count; t += n) out.push_back(t);
  return out;
}

}  // namespace clb::sweep
