#pragma once
/// \file The one place a parameter struct lists its fields.
///
/// Each module's parameters are a plain struct with default member initializers and a
/// `void visit(config::Visitor& v)` that names every field once:
///
/// \code
///   struct ImuNoise {
///     double gyroscope_noise_density = 4e-4;  ///< rad/s/sqrt(Hz)
///     void visit(config::Visitor& v) {
///       v.field("gyroscope_noise_density", gyroscope_noise_density,
///               {.unit = "rad/s/sqrt(Hz)", .doc = "gyro white noise", .rule = atLeast(0)});
///     }
///   };
/// \endcode
///
/// The same `visit` loads (strictly: unknown keys, wrong types, missing required fields,
/// non-finite numbers, duplicate keys, a second YAML document and broken rules are errors
/// with file and line), saves, prints and documents the struct. Cross-field rules go through
/// `Visitor::require`, checked on load only.
#include <algorithm>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace clb::config {

/// A rule a scalar value must satisfy. Numeric rules apply to numbers, `choices` to strings.
struct Rule {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_inclusive = true;
  bool max_inclusive = true;
  std::vector<std::string> choices;  ///< allowed strings; empty = any

  /// Empty when `x` satisfies the numeric rule, else a phrase such as "must be > 0".
  std::string checkNumber(double x) const;
  /// Empty when `s` is allowed, else "must be one of: a, b, c".
  std::string checkString(const std::string& s) const;
  /// Human-readable form, e.g. "> 0", "[0, 1]", "one of: closed, open"; empty for none.
  std::string describe() const;
};

inline Rule positive() {
  Rule r;
  r.min = 0.0;
  r.min_inclusive = false;
  return r;
}
inline Rule atLeast(double lo) {
  Rule r;
  r.min = lo;
  return r;
}
inline Rule inRange(double lo, double hi) {
  Rule r;
  r.min = lo;
  r.max = hi;
  return r;
}
inline Rule oneOf(std::vector<std::string> choices) {
  Rule r;
  r.choices = std::move(choices);
  return r;
}

/// What a field is: unit, meaning, rule and whether the file must give it.
struct FieldInfo {
  std::string_view unit;  ///< e.g. "m", "rad/s", "Hz"; empty for unitless
  std::string_view doc;   ///< one-line meaning
  Rule rule;
  bool required = false;  ///< true: no default, the file must give it
};

/// The operation a visitor performs on a struct.
enum class VisitMode { kLoad, kSave, kDescribe };

class Visitor;

/// A parameter struct: has `void visit(Visitor&)`.
template <class T>
concept Visitable = requires(T& t, Visitor& v) {
  t.visit(v);
};

/// Walks the fields of a parameter struct. Implementations: the YAML loader, the YAML
/// saver, the schema describer (see `config/config.hpp`).
class Visitor {
 public:
  virtual ~Visitor() = default;
  virtual VisitMode mode() const = 0;

  /// Declares one field. Supported types: bool, integers, double, std::string, enums
  /// (through `choice`), Eigen fixed-size vectors, std::vector of scalars or of
  /// Visitable structs, and nested Visitable structs (a YAML map).
  template <class T>
  void field(std::string_view key, T& value, const FieldInfo& info = {});

  /// An enum field stored as one of the strings of `table`.
  template <class E>
  void choice(std::string_view key, E& value,
              std::initializer_list<std::pair<std::string_view, E>> table,
              const FieldInfo& info = {});

  /// A part composed by reference: in a file, either an inline map or the name of a
  /// file `<config root>/<kind_dir>/<name>.yaml` or a path (relative paths are taken
  /// from the referring file's folder). Saved fully resolved, inline.
  template <Visitable T>
  void part(std::string_view key, T& value, std::string_view kind_dir, const FieldInfo& info = {});

  /// Cross-field rule: when loading and `ok` is false, fails naming `key` and `message`.
  /// `key` is a field of the current struct, or a dotted path to a field of a nested
  /// struct or part visited before (e.g. "trajectory.waypoints"). The error points where
  /// that value came from: its file and line, or the `--set` that gave it. A no-op in
  /// other modes.
  virtual void require(bool ok, std::string_view key, std::string_view message) = 0;

  // ---- primitive operations, implemented by each visitor ----
  virtual void scalar(std::string_view key, bool& v, const FieldInfo& info) = 0;
  virtual void scalar(std::string_view key, std::int64_t& v, const FieldInfo& info) = 0;
  virtual void scalar(std::string_view key, double& v, const FieldInfo& info) = 0;
  virtual void scalar(std::string_view key, std::string& v, const FieldInfo& info) = 0;
  /// A fixed-length or free-length list of numbers (`size` < 0: any length).
  virtual void numbers(std::string_view key, std::vector<double>& v, int size,
                       const FieldInfo& info) = 0;
  virtual void strings(std::string_view key, std::vector<std::string>& v,
                       const FieldInfo& info) = 0;
  /// A list of rows, each a list of `row_size` numbers (e.g. waypoints `[[x, y, yaw], ...]`).
  virtual void numberRows(std::string_view key, std::vector<std::vector<double>>& rows,
                          int row_size, const FieldInfo& info) = 0;
  /// Enters a nested map; false: skip it (absent when loading, keep the defaults).
  virtual bool beginGroup(std::string_view key, const FieldInfo& info) = 0;
  virtual void endGroup() = 0;
  /// Enters a list of maps. `size` is the list's length on entry (saving) and is set to
  /// the file's length (loading); false: skip it.
  virtual bool beginList(std::string_view key, std::size_t& size, const FieldInfo& info) = 0;
  virtual void beginElement(std::size_t index) = 0;
  virtual void endElement() = 0;
  virtual void endList() = 0;
  /// Enters a part (see `part`); returns the visitor to fill the part with, or nullptr
  /// to skip it. The returned visitor may be this one.
  virtual Visitor* beginPart(std::string_view key, std::string_view kind_dir,
                             const FieldInfo& info) = 0;
  virtual void endPart() = 0;
  /// Describing only: the fields that follow, up to endCase, exist when field `selector`
  /// of the current struct is `value` (the parameters of one estimator id). Returns false
  /// to skip them. Loading and saving visit only the selected case, without these calls.
  virtual bool beginCase(std::string_view selector, std::string_view value, const FieldInfo& info) {
    (void)selector, (void)value, (void)info;
    return false;
  }
  virtual void endCase() {}
};

// ------------------------------------------------------------------ implementation
namespace internal {
template <class T>
struct IsStdVector : std::false_type {};
template <class T, class A>
struct IsStdVector<std::vector<T, A>> : std::true_type {};
template <class T>
constexpr bool isFixedEigen() {
  if constexpr (std::is_base_of_v<Eigen::MatrixBase<T>, T>) {
    return T::SizeAtCompileTime > 0;
  } else {
    return false;
  }
}
/// True for std::vector of fixed-size Eigen vectors (saved as rows of numbers).
template <class T>
struct IsEigenRowList : std::false_type {};
template <class T, class A>
struct IsEigenRowList<std::vector<T, A>> : std::bool_constant<isFixedEigen<T>()> {};
}  // namespace internal

template <class T>
void Visitor::field(std::string_view key, T& value, const FieldInfo& info) {
  if constexpr (std::is_same_v<T, bool> || std::is_same_v<T, double> ||
                std::is_same_v<T, std::string> || std::is_same_v<T, std::int64_t>) {
    scalar(key, value, info);
  } else if constexpr (std::is_integral_v<T>) {
    std::int64_t wide = static_cast<std::int64_t>(value);
    FieldInfo narrowed = info;
    // the range of T, where it is narrower than the int64 the file is read as
    if constexpr (std::is_unsigned_v<T>) narrowed.rule.min = std::max(narrowed.rule.min, 0.0);
    if constexpr (sizeof(T) < sizeof(std::int64_t)) {
      narrowed.rule.min =
          std::max(narrowed.rule.min, static_cast<double>(std::numeric_limits<T>::min()));
      narrowed.rule.max =
          std::min(narrowed.rule.max, static_cast<double>(std::numeric_limits<T>::max()));
    }
    scalar(key, wide, narrowed);
    value = static_cast<T>(wide);
  } else if constexpr (std::is_same_v<T, float>) {
    double wide = value;
    scalar(key, wide, info);
    value = static_cast<float>(wide);
  } else if constexpr (std::is_base_of_v<Eigen::MatrixBase<T>, T>) {
    static_assert(T::SizeAtCompileTime > 0, "only fixed-size Eigen types");
    std::vector<double> list(value.data(), value.data() + value.size());
    numbers(key, list, static_cast<int>(T::SizeAtCompileTime), info);
    for (int i = 0; i < value.size(); ++i) value.data()[i] = list[static_cast<std::size_t>(i)];
  } else if constexpr (std::is_same_v<T, std::vector<double>>) {
    numbers(key, value, -1, info);
  } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
    strings(key, value, info);
  } else if constexpr (internal::IsEigenRowList<T>::value) {
    using Row = typename T::value_type;
    std::vector<std::vector<double>> rows;
    for (const Row& r : value) rows.emplace_back(r.data(), r.data() + r.size());
    numberRows(key, rows, static_cast<int>(Row::SizeAtCompileTime), info);
    value.resize(rows.size());
    for (std::size_t i = 0; i < rows.size(); ++i) {
      for (int j = 0; j < value[i].size(); ++j)
        value[i].data()[j] = rows[i][static_cast<std::size_t>(j)];
    }
  } else if constexpr (internal::IsStdVector<T>::value) {
    using Element = typename T::value_type;
    static_assert(Visitable<Element>, "list elements must be Visitable structs");
    std::size_t size = value.size();
    if (!beginList(key, size, info)) return;
    if (mode() == VisitMode::kLoad) value.assign(size, Element{});
    if (mode() == VisitMode::kDescribe) {
      Element prototype{};
      beginElement(0);
      prototype.visit(*this);
      endElement();
    } else {
      for (std::size_t i = 0; i < value.size(); ++i) {
        beginElement(i);
        value[i].visit(*this);
        endElement();
      }
    }
    endList();
  } else if constexpr (Visitable<T>) {
    if (!beginGroup(key, info)) return;
    value.visit(*this);
    endGroup();
  } else {
    static_assert(sizeof(T) == 0, "unsupported config field type");
  }
}

template <class E>
void Visitor::choice(std::string_view key, E& value,
                     std::initializer_list<std::pair<std::string_view, E>> table,
                     const FieldInfo& info) {
  FieldInfo with_choices = info;
  with_choices.rule.choices.clear();
  std::string text;
  for (const auto& [name, e] : table) {
    with_choices.rule.choices.emplace_back(name);
    if (e == value) text = std::string(name);
  }
  scalar(key, text, with_choices);
  for (const auto& [name, e] : table) {
    if (name == text) value = e;
  }
}

template <Visitable T>
void Visitor::part(std::string_view key, T& value, std::string_view kind_dir,
                   const FieldInfo& info) {
  if (Visitor* inner = beginPart(key, kind_dir, info)) {
    value.visit(*inner);
    endPart();
  }
}

}  // namespace clb::config
