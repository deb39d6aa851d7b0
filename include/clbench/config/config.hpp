#pragma once
/// \file Loading, composing, saving and documenting parameter structs as YAML.
///
/// Loading is strict: an unknown key, a wrong type, a missing required field, a number
/// that is not finite (`.inf`, `.nan`), a key given twice in one map, a second YAML
/// document in a file, or a value that breaks its rule throws `ConfigError` naming the
/// file, the line and the field (for a value given by an override, the `--set` instead).
/// Parts (see `Visitor::part`) are looked up by name under a config root
/// (`<root>/<kind_dir>/<name>.yaml`) or by path. Overrides `a.b=value` replace any field,
/// list or part after composition and are type-checked like the file's own values.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "clbench/config/visitor.hpp"
#include "clbench/core/error.hpp"

namespace clb::config {

/// The folder where named parts are looked up: $CLBENCH_CONFIG_DIR when set, else the
/// installed `share/clbench/configs` beside the running program, else the source tree's
/// `configs/`.
std::filesystem::path defaultConfigRoot();
/// The folder of the data assets (e.g. `paper/published_tables.yaml`): the installed
/// `share/clbench/assets` beside the running program, else the source tree's `assets/`.
std::filesystem::path defaultAssetRoot();

/// True when `name_or_path` is a path (has a '/' or ends in .yaml/.yml), not a name.
bool isConfigPath(const std::string& name_or_path);
/// The file a part name or path refers to: a path is taken relative to `base_dir` (when
/// relative and `base_dir` is not empty); a name is `<root>/<kind_dir>/<name>.yaml`.
/// Throws ConfigError (origin `name_or_path`) when the file does not exist, listing the
/// names available in `<root>/<kind_dir>`.
std::filesystem::path resolveConfigFile(const std::string& name_or_path, std::string_view kind_dir,
                                        const std::filesystem::path& config_root,
                                        const std::filesystem::path& base_dir = {});

struct LoadOptions {
  std::filesystem::path config_root;   ///< empty: defaultConfigRoot()
  std::vector<std::string> overrides;  ///< each "dotted.key=yaml value"
};

/// Visits the root struct of a document.
using RootVisit = std::function<void(Visitor&)>;

/// Loads YAML `text` (named `origin` in messages, e.g. a file path) into the struct
/// visited by `visit`. Throws ConfigError; the struct is left unspecified on error.
void loadText(const std::string& text, const std::string& origin, const RootVisit& visit,
              const LoadOptions& options = {});
/// Loads the YAML file `file`. Throws ConfigError (also for a missing or unreadable file).
void loadFile(const std::filesystem::path& file, const RootVisit& visit,
              const LoadOptions& options = {});

/// Loads `file` as one part of kind `kind_dir` (e.g. "imus") of the root struct: finds
/// the part declared with that kind in `visit` and fills it from the file. Throws
/// ConfigError when the root has no such part or the file is bad.
void loadPartFile(const std::filesystem::path& file, std::string_view kind_dir,
                  const RootVisit& visit, const LoadOptions& options = {});

/// The kinds (`kind_dir`s) of every part declared under the root struct, in order.
std::vector<std::string> partKinds(const RootVisit& visit);

/// The struct as YAML, fully resolved (parts inline), with numbers in their shortest
/// round-trip form. Loading the output gives back the same values.
std::string toYaml(const RootVisit& visit);

/// A Markdown table of every field: key, type, default, unit, rule and meaning.
std::string describeMarkdown(const RootVisit& visit);

/// Convenience wrappers for a Visitable struct.
template <Visitable T>
RootVisit rootOf(T& params) {
  return [&params](Visitor& v) { params.visit(v); };
}
template <Visitable T>
void loadFile(const std::filesystem::path& file, T& params, const LoadOptions& options = {}) {
  loadFile(file, rootOf(params), options);
}
template <Visitable T>
void loadText(const std::string& text, const std::string& origin, T& params,
              const LoadOptions& options = {}) {
  loadText(text, origin, rootOf(params), options);
}
template <Visitable T>
std::string toYaml(const T& params) {
  T copy = params;
  return toYaml(rootOf(copy));
}

}  // namespace clb::config
