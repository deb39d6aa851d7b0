// YAML loading, saving and describing of parameter structs (yaml-cpp stays private here).
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include <dlfcn.h>
#include <yaml-cpp/yaml.h>

#include "clbench/config/config.hpp"

#ifndef CLBENCH_SOURCE_CONFIG_DIR
#define CLBENCH_SOURCE_CONFIG_DIR ""
#endif
#ifndef CLBENCH_SOURCE_ASSET_DIR
#define CLBENCH_SOURCE_ASSET_DIR ""
#endif

namespace clb::config {
namespace fs = std::filesystem;

namespace {
/// `<prefix>/share/clbench/<name>` of an installed library (beside `<prefix>/lib`), or empty.
fs::path installedDataDir(const char* name) {
  std::error_code ec;
  Dl_info info{};
  if (::dladdr(reinterpret_cast<void*>(&installedDataDir), &info) != 0 && info.dli_fname) {
    const fs::path lib = fs::weakly_canonical(fs::path(info.dli_fname), ec);
    for (const fs::path& prefix :
         {lib.parent_path().parent_path(), lib.parent_path().parent_path().parent_path()}) {
      const fs::path installed = prefix / "share" / "clbench" / name;
      if (fs::is_directory(installed, ec)) return installed;
    }
  }
  return {};
}
}  // namespace

fs::path defaultConfigRoot() {
  if (const char* env = std::getenv("CLBENCH_CONFIG_DIR"); env != nullptr && *env != '\0') {
    return fs::path(env);
  }
  if (fs::path installed = installedDataDir("configs"); !installed.empty()) return installed;
  return fs::path(CLBENCH_SOURCE_CONFIG_DIR);
}

fs::path defaultAssetRoot() {
  if (fs::path installed = installedDataDir("assets"); !installed.empty()) return installed;
  return fs::path(CLBENCH_SOURCE_ASSET_DIR);
}

bool isConfigPath(const std::string& name_or_path) {
  return name_or_path.find('/') != std::string::npos || name_or_path.ends_with(".yaml") ||
         name_or_path.ends_with(".yml");
}

fs::path resolveConfigFile(const std::string& name_or_path, std::string_view kind_dir,
                           const fs::path& config_root, const fs::path& base_dir) {
  if (isConfigPath(name_or_path)) {
    fs::path p(name_or_path);
    if (p.is_relative() && !base_dir.empty()) p = base_dir / p;
    if (!fs::is_regular_file(p))
      throw ConfigError(name_or_path, 0, "", "no config file '" + p.string() + "'");
    return p;
  }
  const fs::path dir = config_root / kind_dir;
  const fs::path p = dir / (name_or_path + ".yaml");
  if (fs::is_regular_file(p)) return p;
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (entry.path().extension() == ".yaml") names.push_back(entry.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  std::string available;
  for (const auto& n : names) available += (available.empty() ? "" : ", ") + n;
  throw ConfigError(name_or_path, 0, "",
                    "no " + std::string(kind_dir) + " config named '" + name_or_path +
                        "' (looked for " + p.string() +
                        "); available: " + (available.empty() ? "none" : available));
}

namespace {

std::string joinPath(const std::string& parent, std::string_view key) {
  if (parent.empty()) return std::string(key);
  return parent + "." + std::string(key);
}

int lineOf(const YAML::Node& node) {
  if (!node.IsDefined()) return 0;
  const YAML::Mark mark = node.Mark();
  return mark.line >= 0 ? mark.line + 1 : 0;
}

std::string kindOfNode(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null:
      return "nothing (null)";
    case YAML::NodeType::Scalar:
      return "'" + node.Scalar() + "'";
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a map";
    default:
      return "nothing";
  }
}

std::string formatDouble(double x) {
  if (std::isnan(x)) return ".nan";
  if (std::isinf(x)) return x > 0 ? ".inf" : "-.inf";
  char buf[64];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, end);
}

/// Parses a YAML number. The YAML forms of infinity and NaN (`.inf`, `-.Inf`, `.nan`,
/// ...) and from_chars' `inf` / `nan` parse as what they are, so the reader can refuse
/// them as non-finite by name.
bool parseDouble(const std::string& s, double& out) {
  for (const char* inf : {".inf", ".Inf", ".INF", "+.inf", "+.Inf", "+.INF"}) {
    if (s == inf) {
      out = std::numeric_limits<double>::infinity();
      return true;
    }
  }
  for (const char* inf : {"-.inf", "-.Inf", "-.INF"}) {
    if (s == inf) {
      out = -std::numeric_limits<double>::infinity();
      return true;
    }
  }
  for (const char* nan : {".nan", ".NaN", ".NAN"}) {
    if (s == nan) {
      out = std::numeric_limits<double>::quiet_NaN();
      return true;
    }
  }
  const char* begin = s.data();
  if (!s.empty() && s[0] == '+') ++begin;
  auto [end, ec] = std::from_chars(begin, s.data() + s.size(), out);
  return ec == std::errc() && end == s.data() + s.size() && begin != end;
}

// yaml-cpp nodes are references: `a = b` writes through `a` into the node it refers to.
// Nodes here are only ever copy-constructed (which rebinds), never assigned.
YAML::Node orEmptyMap(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return YAML::Node(YAML::NodeType::Map);
  return node;
}

/// Throws when a map anywhere under `node` gives one key twice (yaml-cpp keeps both and
/// finds the first, so the second would be ignored in silence).
void checkDuplicateKeys(const YAML::Node& node, const std::string& path, const std::string& origin,
                        bool from_command_line) {
  if (node.IsMap()) {
    std::map<std::string, int> first_line;
    for (auto it = node.begin(); it != node.end(); ++it) {
      if (!it->first.IsScalar()) continue;
      const std::string key = it->first.Scalar();
      const int line = lineOf(it->first);
      if (auto [seen, inserted] = first_line.emplace(key, line); !inserted) {
        throw ConfigError(origin, from_command_line ? 0 : line, joinPath(path, key),
                          from_command_line ? std::string("duplicate key")
                                            : "duplicate key (first given on line " +
                                                  std::to_string(seen->second) + ")");
      }
      checkDuplicateKeys(it->second, joinPath(path, key), origin, from_command_line);
    }
  } else if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i) {
      checkDuplicateKeys(node[i], path + "[" + std::to_string(i) + "]", origin, from_command_line);
    }
  }
}

/// The 1-based line of the `---` that starts the document at 0-based line `doc_line`
/// (the document's own line when no marker precedes it).
int documentStartLine(const std::string& text, int doc_line) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  for (int i = std::min(doc_line, static_cast<int>(lines.size()) - 1); i >= 0; --i) {
    if (lines[static_cast<std::size_t>(i)].starts_with("---")) return i + 1;
  }
  return doc_line + 1;
}

/// Parses one YAML document. `origin` names it in messages (a file, or "--set k=v" for
/// an override, whose lines are not shown); `path` is the dotted field path of its root.
/// Rejects syntax errors, a second document and duplicate keys.
YAML::Node parseYaml(const std::string& text, const std::string& origin,
                     const std::string& path = "") {
  const bool from_command_line = origin.starts_with("--set ");
  std::vector<YAML::Node> docs;
  try {
    docs = YAML::LoadAll(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(origin, !from_command_line && e.mark.line >= 0 ? e.mark.line + 1 : 0, "",
                      "YAML syntax error: " + e.msg);
  }
  if (docs.size() > 1) {
    const int line = docs[1].Mark().line >= 0 ? documentStartLine(text, docs[1].Mark().line) : 0;
    throw ConfigError(origin, from_command_line ? 0 : line, "",
                      "a second YAML document ('---') starts here; a config holds exactly one");
  }
  if (docs.empty()) return YAML::Node();
  checkDuplicateKeys(docs.front(), path, origin, from_command_line);
  return docs.front();
}

std::string readFile(const fs::path& file, const std::string& origin_for_errors, int line,
                     const std::string& field) {
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    throw ConfigError(origin_for_errors, line, field, "cannot read file '" + file.string() + "'");
  }
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

// ------------------------------------------------------------------ Loader
class Loader final : public Visitor {
 public:
  Loader(const YAML::Node& parsed, std::string file, fs::path dir, fs::path config_root,
         std::map<std::string, std::string>* overrides, std::string root_path = "")
      : config_root_(std::move(config_root)), overrides_(overrides) {
    const YAML::Node root = orEmptyMap(parsed);
    if (!root.IsMap()) {
      throw ConfigError(file, lineOf(root), root_path,
                        "expected a map of settings, got " + kindOfNode(root));
    }
    frames_.push_back(Frame{root, std::move(root_path), std::move(file), std::move(dir), {}});
  }

  VisitMode mode() const override { return VisitMode::kLoad; }

  /// Checks the root map for unknown keys; call once after the root visit.
  void finish() {
    CLB_CHECK(frames_.size() == 1, "unbalanced config visit");
    checkUnknownKeys(frames_.back());
  }

  void require(bool ok, std::string_view key, std::string_view message) override {
    if (ok) return;
    const Frame& f = frames_.back();
    const std::string path = joinPath(f.path, key);
    // blame where the value came from: its file and line, or the --set that gave it
    if (auto it = seen_.find(path); it != seen_.end() && it->second.present)
      fail(it->second, std::string(message));
    throw ConfigError(f.file, lineOf(f.node), path, std::string(message));
  }

  void scalar(std::string_view key, bool& v, const FieldInfo& info) override {
    Located at = lookup(key, info);
    if (!at.present) return;
    bool parsed = false;
    if (!at.node.IsScalar() || !YAML::convert<bool>::decode(at.node, parsed)) {
      fail(at, "expected true or false, got " + kindOfNode(at.node));
    }
    v = parsed;
  }

  void scalar(std::string_view key, std::int64_t& v, const FieldInfo& info) override {
    Located at = lookup(key, info);
    if (!at.present) return;
    std::int64_t parsed = 0;
    bool ok = at.node.IsScalar();
    if (ok) {
      const std::string& s = at.node.Scalar();
      const char* begin = s.data() + (!s.empty() && s[0] == '+' ? 1 : 0);
      auto [end, ec] = std::from_chars(begin, s.data() + s.size(), parsed);
      ok = ec == std::errc() && end == s.data() + s.size() && begin != end;
    }
    if (!ok) fail(at, "expected an integer, got " + kindOfNode(at.node));
    checkRule(at, info.rule.checkNumber(static_cast<double>(parsed)), std::to_string(parsed));
    v = parsed;
  }

  void scalar(std::string_view key, double& v, const FieldInfo& info) override {
    Located at = lookup(key, info);
    if (!at.present) return;
    double parsed = 0.0;
    if (!at.node.IsScalar() || !parseDouble(at.node.Scalar(), parsed)) {
      fail(at, "expected a number, got " + kindOfNode(at.node));
    }
    checkRule(at, checkFinite(parsed), at.node.Scalar());
    checkRule(at, info.rule.checkNumber(parsed), at.node.Scalar());
    v = parsed;
  }

  void scalar(std::string_view key, std::string& v, const FieldInfo& info) override {
    Located at = lookup(key, info);
    if (!at.present) return;
    if (!at.node.IsScalar()) fail(at, "expected a string, got " + kindOfNode(at.node));
    checkRule(at, info.rule.checkString(at.node.Scalar()), "'" + at.node.Scalar() + "'");
    v = at.node.Scalar();
  }

  void numbers(std::string_view key, std::vector<double>& v, int size,
               const FieldInfo& info) override {
    Located at = lookup(key, info);
    if (!at.present) return;
    const std::string expected = size >= 0 ? "a list of " + std::to_string(size) + " numbers"
                                           : std::string("a list of numbers");
    if (!at.node.IsSequence()) fail(at, "expected " + expected + ", got " + kindOfNode(at.node));
    if (size >= 0 && at.node.size() != static_cast<std::size_t>(size)) {
      fail(at, "expected " + expected + ", got " + std::to_string(at.node.size()));
    }
    std::vector<double> parsed;
    for (std::size_t i = 0; i < at.node.size(); ++i) {
      const YAML::Node item = at.node[i];
      double x = 0.0;
      if (!item.IsScalar() || !parseDouble(item.Scalar(), x)) {
        fail(at, "item " + std::to_string(i) + ": expected a number, got " + kindOfNode(item));
      }
      checkRule(at, checkFinite(x), "item " + std::to_string(i) + " = " + item.Scalar());
      checkRule(at, info.rule.checkNumber(x), "item " + std::to_string(i) + " = " + item.Scalar());
      parsed.push_back(x);
    }
    v = std::move(parsed);
  }

  void strings(std::string_view key, std::vector<std::string>& v, const FieldInfo& info) override {
    Located at = lookup(key, info);
    if (!at.present) return;
    if (!at.node.IsSequence()) fail(at, "expected a list of strings, got " + kindOfNode(at.node));
    std::vector<std::string> parsed;
    for (std::size_t i = 0; i < at.node.size(); ++i) {
      const YAML::Node item = at.node[i];
      if (!item.IsScalar()) {
        fail(at, "item " + std::to_string(i) + ": expected a string, got " + kindOfNode(item));
      }
      checkRule(at, info.rule.checkString(item.Scalar()), "'" + item.Scalar() + "'");
      parsed.push_back(item.Scalar());
    }
    v = std::move(parsed);
  }

  void numberRows(std::string_view key, std::vector<std::vector<double>>& rows, int row_size,
                  const FieldInfo& info) override {
    Located at = lookup(key, info);
    if (!at.present) return;
    const std::string expected = "a list of [" + std::to_string(row_size) + " numbers] rows";
    if (!at.node.IsSequence()) fail(at, "expected " + expected + ", got " + kindOfNode(at.node));
    std::vector<std::vector<double>> parsed;
    for (std::size_t i = 0; i < at.node.size(); ++i) {
      const YAML::Node row = at.node[i];
      const std::string where = "row " + std::to_string(i);
      if (!row.IsSequence() || row.size() != static_cast<std::size_t>(row_size)) {
        failAt(at, lineOf(row),
               where + ": expected " + std::to_string(row_size) + " numbers, got " +
                   (row.IsSequence() ? std::to_string(row.size()) : kindOfNode(row)));
      }
      std::vector<double> values;
      for (std::size_t j = 0; j < row.size(); ++j) {
        double x = 0.0;
        if (!row[j].IsScalar() || !parseDouble(row[j].Scalar(), x)) {
          failAt(at, lineOf(row), where + ": expected a number, got " + kindOfNode(row[j]));
        }
        for (const std::string& problem : {checkFinite(x), info.rule.checkNumber(x)}) {
          if (!problem.empty()) {
            failAt(at, lineOf(row),
                   where + ": item " + std::to_string(j) + " = " + row[j].Scalar() + " " + problem);
          }
        }
        values.push_back(x);
      }
      parsed.push_back(std::move(values));
    }
    rows = std::move(parsed);
  }

  bool beginGroup(std::string_view key, const FieldInfo& info) override {
    Located at = lookup(key, info);
    YAML::Node node = at.present ? at.node : YAML::Node(YAML::NodeType::Map);
    if (!node.IsMap()) fail(at, "expected a map, got " + kindOfNode(node));
    frames_.push_back(Frame{node, at.path, at.file, at.dir, {}});
    return true;
  }

  void endGroup() override { popFrame(); }

  bool beginList(std::string_view key, std::size_t& size, const FieldInfo& info) override {
    Located at = lookup(key, info);
    if (!at.present) return false;
    if (!at.node.IsSequence()) fail(at, "expected a list, got " + kindOfNode(at.node));
    size = at.node.size();
    lists_.push_back(at);
    return true;
  }

  void beginElement(std::size_t index) override {
    const Located& list = lists_.back();
    const YAML::Node item = list.node[index];
    const std::string path = list.path + "[" + std::to_string(index) + "]";
    if (!item.IsMap()) {
      throw ConfigError(list.file, lineOf(item), path, "expected a map, got " + kindOfNode(item));
    }
    frames_.push_back(Frame{item, path, list.file, list.dir, {}});
  }

  void endElement() override { popFrame(); }
  void endList() override { lists_.pop_back(); }

  Visitor* beginPart(std::string_view key, std::string_view kind_dir,
                     const FieldInfo& info) override {
    Located at = lookup(key, info);
    if (!at.present) {
      frames_.push_back(Frame{YAML::Node(YAML::NodeType::Map), at.path, at.file, at.dir, {}});
      return this;
    }
    if (at.node.IsMap()) {
      frames_.push_back(Frame{at.node, at.path, at.file, at.dir, {}});
      return this;
    }
    if (!at.node.IsScalar() || at.node.Scalar().empty()) {
      fail(at, "expected a map or the name of a config in " + std::string(kind_dir) + "/, got " +
                   kindOfNode(at.node));
    }
    const fs::path file = resolvePart(at, kind_dir);
    const std::string text = readFile(file, at.file, at.line(), at.path);
    const std::string origin = file.lexically_normal().string();
    const YAML::Node root = orEmptyMap(parseYaml(text, origin, at.path));
    if (!root.IsMap()) {
      throw ConfigError(origin, lineOf(root), at.path,
                        "expected a map of settings, got " + kindOfNode(root));
    }
    frames_.push_back(Frame{root, at.path, origin, file.parent_path(), {}});
    return this;
  }

  void endPart() override { popFrame(); }

 private:
  struct Frame {
    YAML::Node node;
    std::string path;
    std::string file;
    fs::path dir;  // folder for relative part paths
    std::vector<std::string> declared;
  };
  struct Located {
    YAML::Node node;  // set once, at construction
    std::string path;
    std::string file;
    fs::path dir;
    bool present = false;
    int line() const { return lineOf(node); }
  };

  Located lookup(std::string_view key, const FieldInfo& info) {
    Frame& f = frames_.back();
    f.declared.emplace_back(key);
    const std::string path = joinPath(f.path, key);
    if (overrides_ != nullptr) {
      if (auto it = overrides_->find(path); it != overrides_->end()) {
        const std::string origin = "--set " + path + "=" + it->second;
        const YAML::Node value = parseYaml(it->second, origin, path);
        overrides_->erase(it);
        return remember(Located{value, path, origin, fs::current_path(), value.IsDefined()});
      }
    }
    const YAML::Node& map = f.node;
    const YAML::Node value = map[std::string(key)];
    if (!value.IsDefined() && info.required) {
      throw ConfigError(f.file, lineOf(f.node), path, "missing required field");
    }
    return remember(Located{value, path, f.file, f.dir, value.IsDefined()});
  }

  const Located& remember(Located at) {
    return seen_.insert_or_assign(at.path, std::move(at)).first->second;
  }

  static std::string checkFinite(double x) {
    return std::isfinite(x) ? std::string() : std::string("must be a finite number");
  }

  [[noreturn]] void fail(const Located& at, const std::string& problem) const {
    failAt(at, at.line(), problem);
  }
  /// Throws at `line` of the value's file; a value given by --set has no line.
  [[noreturn]] static void failAt(const Located& at, int line, const std::string& problem) {
    throw ConfigError(at.file, at.file.starts_with("--set ") ? 0 : line, at.path, problem);
  }

  void checkRule(const Located& at, const std::string& problem, const std::string& value) const {
    if (!problem.empty()) fail(at, "value " + value + " " + problem);
  }

  fs::path resolvePart(const Located& at, std::string_view kind_dir) const {
    try {
      return resolveConfigFile(at.node.Scalar(), kind_dir, config_root_, at.dir);
    } catch (const ConfigError& e) {
      fail(at, e.problem());
    }
  }

  void checkUnknownKeys(const Frame& f) const {
    for (auto it = f.node.begin(); it != f.node.end(); ++it) {
      const std::string key = it->first.Scalar();
      if (std::find(f.declared.begin(), f.declared.end(), key) != f.declared.end()) continue;
      std::string expected;
      for (const auto& d : f.declared) expected += (expected.empty() ? "" : ", ") + d;
      throw ConfigError(
          f.file, lineOf(it->first), joinPath(f.path, key),
          "unknown key; expected one of: " + (expected.empty() ? "(none)" : expected));
    }
  }

  void popFrame() {
    checkUnknownKeys(frames_.back());
    frames_.pop_back();
  }

  fs::path config_root_;
  std::map<std::string, std::string>* overrides_;
  std::vector<Frame> frames_;
  std::vector<Located> lists_;
  std::map<std::string, Located> seen_;  // every field looked up, by dotted path (for require)
};

std::map<std::string, std::string> parseOverrides(const std::vector<std::string>& overrides) {
  std::map<std::string, std::string> out;
  for (const auto& o : overrides) {
    const auto eq = o.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw ConfigError("--set " + o, 0, "", "expected KEY=VALUE, e.g. imu.update_rate=100");
    }
    out[o.substr(0, eq)] = o.substr(eq + 1);
  }
  return out;
}

void checkOverridesUsed(const std::map<std::string, std::string>& left) {
  if (left.empty()) return;
  const auto& [key, value] = *left.begin();
  throw ConfigError("--set " + key + "=" + value, 0, key, "no such field in this config");
}

fs::path rootOrDefault(const LoadOptions& options) {
  return options.config_root.empty() ? defaultConfigRoot() : options.config_root;
}

// ------------------------------------------------------------------ Saver
class Saver final : public Visitor {
 public:
  Saver() { stack_.push_back(YAML::Node(YAML::NodeType::Map)); }
  VisitMode mode() const override { return VisitMode::kSave; }
  YAML::Node root() const { return stack_.front(); }

  void require(bool, std::string_view, std::string_view) override {}
  void scalar(std::string_view key, bool& v, const FieldInfo&) override {
    set(key, YAML::Node(v ? "true" : "false"));
  }
  void scalar(std::string_view key, std::int64_t& v, const FieldInfo&) override {
    set(key, YAML::Node(std::to_string(v)));
  }
  void scalar(std::string_view key, double& v, const FieldInfo&) override {
    set(key, YAML::Node(formatDouble(v)));
  }
  void scalar(std::string_view key, std::string& v, const FieldInfo&) override {
    set(key, YAML::Node(v));
  }
  void numbers(std::string_view key, std::vector<double>& v, int, const FieldInfo&) override {
    YAML::Node seq(YAML::NodeType::Sequence);
    for (double x : v) seq.push_back(YAML::Node(formatDouble(x)));
    seq.SetStyle(YAML::EmitterStyle::Flow);
    set(key, seq);
  }
  void strings(std::string_view key, std::vector<std::string>& v, const FieldInfo&) override {
    YAML::Node seq(YAML::NodeType::Sequence);
    for (const auto& s : v) seq.push_back(YAML::Node(s));
    seq.SetStyle(YAML::EmitterStyle::Flow);
    set(key, seq);
  }
  void numberRows(std::string_view key, std::vector<std::vector<double>>& rows, int,
                  const FieldInfo&) override {
    YAML::Node seq(YAML::NodeType::Sequence);
    for (const auto& r : rows) {
      YAML::Node row(YAML::NodeType::Sequence);
      for (double x : r) row.push_back(YAML::Node(formatDouble(x)));
      row.SetStyle(YAML::EmitterStyle::Flow);
      seq.push_back(row);
    }
    set(key, seq);
  }
  bool beginGroup(std::string_view key, const FieldInfo&) override {
    keys_.emplace_back(key);
    stack_.push_back(YAML::Node(YAML::NodeType::Map));
    return true;
  }
  void endGroup() override { popInto(); }
  bool beginList(std::string_view key, std::size_t&, const FieldInfo&) override {
    keys_.emplace_back(key);
    stack_.push_back(YAML::Node(YAML::NodeType::Sequence));
    return true;
  }
  void beginElement(std::size_t) override { stack_.push_back(YAML::Node(YAML::NodeType::Map)); }
  void endElement() override {
    YAML::Node item = stack_.back();
    stack_.pop_back();
    if (item.size() <= 4) item.SetStyle(YAML::EmitterStyle::Flow);
    stack_.back().push_back(item);
  }
  void endList() override { popInto(); }
  Visitor* beginPart(std::string_view key, std::string_view, const FieldInfo& info) override {
    beginGroup(key, info);
    return this;
  }
  void endPart() override { popInto(); }

 private:
  void set(std::string_view key, const YAML::Node& value) {
    stack_.back()[std::string(key)] = value;
  }
  void popInto() {
    YAML::Node node = stack_.back();
    stack_.pop_back();
    stack_.back()[keys_.back()] = node;
    keys_.pop_back();
  }
  std::vector<YAML::Node> stack_;
  std::vector<std::string> keys_;
};

// ------------------------------------------------------------------ Describer
class Describer final : public Visitor {
 public:
  VisitMode mode() const override { return VisitMode::kDescribe; }
  void require(bool, std::string_view, std::string_view) override {}
  void scalar(std::string_view key, bool& v, const FieldInfo& info) override {
    row(key, "bool", v ? "true" : "false", info);
  }
  void scalar(std::string_view key, std::int64_t& v, const FieldInfo& info) override {
    row(key, "integer", std::to_string(v), info);
  }
  void scalar(std::string_view key, double& v, const FieldInfo& info) override {
    row(key, "number", formatDouble(v), info);
  }
  void scalar(std::string_view key, std::string& v, const FieldInfo& info) override {
    row(key, "string", v.empty() ? "\"\"" : v, info);
  }
  void numbers(std::string_view key, std::vector<double>& v, int size,
               const FieldInfo& info) override {
    std::string def = "[";
    for (std::size_t i = 0; i < v.size(); ++i) def += (i ? ", " : "") + formatDouble(v[i]);
    row(key, size >= 0 ? std::to_string(size) + " numbers" : "list of numbers", def + "]", info);
  }
  void strings(std::string_view key, std::vector<std::string>& v, const FieldInfo& info) override {
    std::string def = "[";
    for (std::size_t i = 0; i < v.size(); ++i) def += (i ? ", " : "") + v[i];
    row(key, "list of strings", def + "]", info);
  }
  void numberRows(std::string_view key, std::vector<std::vector<double>>& rows, int row_size,
                  const FieldInfo& info) override {
    row(key, "rows of " + std::to_string(row_size) + " numbers",
        std::to_string(rows.size()) + " rows", info);
  }
  bool beginGroup(std::string_view key, const FieldInfo& info) override {
    row(key, "map", "", info);
    prefix_.push_back(joinPath(prefix(), key));
    return true;
  }
  void endGroup() override { prefix_.pop_back(); }
  bool beginList(std::string_view key, std::size_t&, const FieldInfo& info) override {
    row(key, "list of maps", "", info);
    prefix_.push_back(joinPath(prefix(), key) + "[]");
    return true;
  }
  void beginElement(std::size_t) override {}
  void endElement() override {}
  void endList() override { prefix_.pop_back(); }
  Visitor* beginPart(std::string_view key, std::string_view kind_dir,
                     const FieldInfo& info) override {
    row(key, "part: map or name in " + std::string(kind_dir) + "/", "", info);
    prefix_.push_back(joinPath(prefix(), key));
    return this;
  }
  void endPart() override { prefix_.pop_back(); }
  bool beginCase(std::string_view selector, std::string_view value,
                 const FieldInfo& info) override {
    const std::string when = "`" + joinPath(prefix(), selector) + ": " + std::string(value) + "`";
    rows_.push_back("| when " + when + " | | | | | " + std::string(info.doc) + " |");
    cases_.push_back(" (" + std::string(value) + ")");
    return true;
  }
  void endCase() override { cases_.pop_back(); }

  std::string markdown() const {
    std::string out =
        "| key | type | default | unit | rule | meaning |\n|---|---|---|---|---|---|\n";
    for (const auto& r : rows_) out += r + "\n";
    return out;
  }

 private:
  std::string prefix() const { return prefix_.empty() ? std::string() : prefix_.back(); }
  void row(std::string_view key, const std::string& type, const std::string& def,
           const FieldInfo& info) {
    std::string rule = info.rule.describe();
    if (info.required) rule = rule.empty() ? "required" : "required, " + rule;
    const std::string when = cases_.empty() ? std::string() : cases_.back();
    rows_.push_back("| `" + joinPath(prefix(), key) + "`" + when + " | " + type + " | " +
                    (def.empty() ? "" : "`" + def + "`") + " | " + std::string(info.unit) + " | " +
                    rule + " | " + std::string(info.doc) + " |");
  }
  std::vector<std::string> prefix_;
  std::vector<std::string> cases_;  ///< " (value)" of each case entered
  std::vector<std::string> rows_;
};

// ------------------------------------------------------------------ part finder
/// Walks the schema only; at the first part of `kind_dir_` hands out `inner_`.
class PartFinder final : public Visitor {
 public:
  PartFinder(std::string kind_dir, std::function<Visitor*()> make_inner,
             std::function<void()> finish_inner)
      : kind_dir_(std::move(kind_dir)),
        make_inner_(std::move(make_inner)),
        finish_inner_(std::move(finish_inner)) {}
  VisitMode mode() const override { return VisitMode::kDescribe; }
  bool found() const { return found_; }
  const std::vector<std::string>& kinds() const { return kinds_; }

  void require(bool, std::string_view, std::string_view) override {}
  void scalar(std::string_view, bool&, const FieldInfo&) override {}
  void scalar(std::string_view, std::int64_t&, const FieldInfo&) override {}
  void scalar(std::string_view, double&, const FieldInfo&) override {}
  void scalar(std::string_view, std::string&, const FieldInfo&) override {}
  void numbers(std::string_view, std::vector<double>&, int, const FieldInfo&) override {}
  void strings(std::string_view, std::vector<std::string>&, const FieldInfo&) override {}
  void numberRows(std::string_view, std::vector<std::vector<double>>&, int,
                  const FieldInfo&) override {}
  bool beginGroup(std::string_view, const FieldInfo&) override { return true; }
  void endGroup() override {}
  bool beginList(std::string_view, std::size_t&, const FieldInfo&) override { return false; }
  void beginElement(std::size_t) override {}
  void endElement() override {}
  void endList() override {}
  Visitor* beginPart(std::string_view, std::string_view kind_dir, const FieldInfo&) override {
    const std::string kind(kind_dir);
    if (std::find(kinds_.begin(), kinds_.end(), kind) == kinds_.end()) kinds_.push_back(kind);
    if (!found_ && make_inner_ && kind == kind_dir_) {
      found_ = true;
      inner_stack_.push_back(true);
      return make_inner_();
    }
    inner_stack_.push_back(false);
    return this;
  }
  void endPart() override {
    if (inner_stack_.back()) finish_inner_();
    inner_stack_.pop_back();
  }

 private:
  std::string kind_dir_;
  std::function<Visitor*()> make_inner_;
  std::function<void()> finish_inner_;
  bool found_ = false;
  std::vector<bool> inner_stack_;
  std::vector<std::string> kinds_;
};

}  // namespace

void loadText(const std::string& text, const std::string& origin, const RootVisit& visit,
              const LoadOptions& options) {
  auto overrides = parseOverrides(options.overrides);
  const fs::path origin_path(origin);
  const fs::path dir =
      origin_path.has_parent_path() ? origin_path.parent_path() : fs::current_path();
  Loader loader(parseYaml(text, origin), origin, dir, rootOrDefault(options), &overrides);
  visit(loader);
  loader.finish();
  checkOverridesUsed(overrides);
}

void loadFile(const fs::path& file, const RootVisit& visit, const LoadOptions& options) {
  loadText(readFile(file, file.string(), 0, ""), file.string(), visit, options);
}

void loadPartFile(const fs::path& file, std::string_view kind_dir, const RootVisit& visit,
                  const LoadOptions& options) {
  const std::string origin = file.string();
  const std::string text = readFile(file, origin, 0, "");
  auto overrides = parseOverrides(options.overrides);
  std::unique_ptr<Loader> inner;
  PartFinder finder(
      std::string(kind_dir),
      [&]() -> Visitor* {
        inner = std::make_unique<Loader>(parseYaml(text, origin), origin, file.parent_path(),
                                         rootOrDefault(options), &overrides);
        return inner.get();
      },
      [&]() { inner->finish(); });
  visit(finder);
  if (!finder.found()) {
    std::string kinds;
    for (const auto& k : finder.kinds()) kinds += (kinds.empty() ? "" : ", ") + k;
    throw ConfigError(origin, 0, "",
                      "unknown config kind '" + std::string(kind_dir) + "'; known kinds: " + kinds);
  }
  checkOverridesUsed(overrides);
}

std::vector<std::string> partKinds(const RootVisit& visit) {
  PartFinder finder("", nullptr, nullptr);
  visit(finder);
  return finder.kinds();
}

std::string toYaml(const RootVisit& visit) {
  Saver saver;
  visit(saver);
  YAML::Emitter out;
  out << saver.root();
  return std::string(out.c_str()) + "\n";
}

std::string describeMarkdown(const RootVisit& visit) {
  Describer describer;
  visit(describer);
  return describer.markdown();
}

}  // namespace clb::config
