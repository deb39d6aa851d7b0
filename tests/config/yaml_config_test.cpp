#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "clbench/config/config.hpp"
#include "clbench/core/geometry.hpp"

namespace clb::config {
namespace {
namespace fs = std::filesystem;

enum class Color { kRed, kBlue };

struct Sensor {
  std::string name = "cam";
  double rate_hz = 30.0;
  void visit(Visitor& v) {
    v.field("name", name);
    v.field("rate_hz", rate_hz, {.unit = "Hz", .doc = "sample rate", .rule = positive()});
  }
};

struct Wall {
  double length = 1.0;
  std::string surface = "Bricks";
  void visit(Visitor& v) {
    v.field("length", length, {.unit = "m", .rule = positive()});
    v.field("surface", surface, {.rule = oneOf({"Bricks", "Door"})});
  }
};

struct Params {
  bool enabled = true;
  int count = 3;
  std::uint64_t seed = 1;
  double gain = 0.5;
  std::string label = "x";
  Color color = Color::kRed;
  Vec3 offset{1.0, 2.0, 3.0};
  std::vector<double> weights{0.1, 0.2};
  std::vector<std::string> tags;
  std::vector<Vec3> waypoints;
  std::vector<Wall> walls;
  Sensor nested;
  Sensor part;
  void visit(Visitor& v) {
    v.field("enabled", enabled);
    v.field("count", count, {.rule = inRange(0, 10)});
    v.field("seed", seed);
    v.field("gain", gain, {.unit = "1/s", .doc = "feedback gain", .rule = atLeast(0)});
    v.field("label", label);
    v.choice("color", color, {{"red", Color::kRed}, {"blue", Color::kBlue}});
    v.field("offset", offset, {.unit = "m"});
    v.field("weights", weights);
    v.field("tags", tags);
    v.field("waypoints", waypoints);
    v.field("walls", walls);
    v.field("nested", nested);
    v.part("part", part, "sensors");
    v.require(count >= static_cast<int>(weights.size()) || count == 0, "count",
              "must be 0 or at least the number of weights");
  }
};

/// Writes files under a scratch config root for part look-ups.
class ConfigTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() /
            ("clbench_config_test_" +
             std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(root_);
    fs::create_directories(root_ / "sensors");
    write("sensors/fast.yaml", "name: fast\nrate_hz: 200\n");
  }
  void TearDown() override { fs::remove_all(root_); }
  fs::path write(const std::string& rel, const std::string& text) {
    const fs::path p = root_ / rel;
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
    return p;
  }
  LoadOptions options(std::vector<std::string> overrides = {}) const {
    return LoadOptions{.config_root = root_, .overrides = std::move(overrides)};
  }
  /// Loads text and returns the error message, or "" when it loaded.
  std::string errorOf(const std::string& text, std::vector<std::string> overrides = {}) {
    Params p;
    try {
      loadText(text, "test.yaml", p, options(std::move(overrides)));
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  }
  fs::path root_;
};

TEST_F(ConfigTest, LoadsEveryFieldType) {
  Params p;
  loadText(R"(
enabled: false
count: 7
seed: 18446744073709551
gain: 2.5e-1
label: hello
color: blue
offset: [4, 5, 6]
weights: [1, 2, 3]
tags: [a, b]
waypoints:
  - [0, 0, 0]
  - [5, 0, -90]
walls:
  - {length: 2.0, surface: Door}
  - {length: 3.5}
nested: {name: imu, rate_hz: 100}
part: fast
)",
           "test.yaml", p, options());
  EXPECT_FALSE(p.enabled);
  EXPECT_EQ(p.count, 7);
  EXPECT_EQ(p.seed, 18446744073709551ULL);
  EXPECT_DOUBLE_EQ(p.gain, 0.25);
  EXPECT_EQ(p.label, "hello");
  EXPECT_EQ(p.color, Color::kBlue);
  EXPECT_EQ(p.offset, Vec3(4, 5, 6));
  EXPECT_EQ(p.weights.size(), 3u);
  EXPECT_EQ(p.tags, (std::vector<std::string>{"a", "b"}));
  ASSERT_EQ(p.waypoints.size(), 2u);
  EXPECT_EQ(p.waypoints[1], Vec3(5, 0, -90));
  ASSERT_EQ(p.walls.size(), 2u);
  EXPECT_EQ(p.walls[0].surface, "Door");
  EXPECT_EQ(p.walls[1].surface, "Bricks");  // default inside a list element
  EXPECT_EQ(p.nested.name, "imu");
  EXPECT_EQ(p.part.name, "fast");  // composed by name from <root>/sensors/fast.yaml
  EXPECT_DOUBLE_EQ(p.part.rate_hz, 200.0);
}

TEST_F(ConfigTest, AbsentFieldsKeepDefaults) {
  Params p;
  loadText("gain: 1.0\n", "test.yaml", p, options());
  EXPECT_EQ(p.count, 3);
  EXPECT_EQ(p.nested.name, "cam");
  EXPECT_EQ(p.offset, Vec3(1, 2, 3));
}

TEST_F(ConfigTest, UnknownKeyNamesFileLineAndField) {
  EXPECT_EQ(errorOf("gain: 1\n\nnested:\n  name: x\n  rat_hz: 3\n"),
            "test.yaml:5: field 'nested.rat_hz': unknown key; expected one of: name, rate_hz");
  EXPECT_NE(errorOf("gainn: 1\n").find("test.yaml:1: field 'gainn': unknown key"),
            std::string::npos);
}

TEST_F(ConfigTest, WrongTypesAreNamed) {
  EXPECT_EQ(errorOf("gain: fast\n"), "test.yaml:1: field 'gain': expected a number, got 'fast'");
  EXPECT_EQ(errorOf("count: 2.5\n"), "test.yaml:1: field 'count': expected an integer, got '2.5'");
  EXPECT_EQ(errorOf("enabled: 3\n"),
            "test.yaml:1: field 'enabled': expected true or false, got '3'");
  EXPECT_EQ(errorOf("offset: [1, 2]\n"),
            "test.yaml:1: field 'offset': expected a list of 3 numbers, got 2");
  EXPECT_EQ(errorOf("nested: 5\n"), "test.yaml:1: field 'nested': expected a map, got '5'");
  EXPECT_EQ(errorOf("label: [a]\n"), "test.yaml:1: field 'label': expected a string, got a list");
  EXPECT_EQ(errorOf("waypoints:\n  - [1, 2]\n"),
            "test.yaml:2: field 'waypoints': row 0: expected 3 numbers, got 2");
}

TEST_F(ConfigTest, RulesAreChecked) {
  EXPECT_EQ(errorOf("count: 11\n"), "test.yaml:1: field 'count': value 11 must be [0, 10]");
  EXPECT_EQ(errorOf("gain: -1\n"), "test.yaml:1: field 'gain': value -1 must be >= 0");
  EXPECT_EQ(errorOf("color: green\n"),
            "test.yaml:1: field 'color': value 'green' must be one of: red, blue");
  EXPECT_EQ(errorOf("walls:\n  - {length: 0}\n"),
            "test.yaml:2: field 'walls[0].length': value 0 must be > 0");
  EXPECT_EQ(errorOf("count: 1\nweights: [1, 2]\n"),
            "test.yaml:1: field 'count': must be 0 or at least the number of weights");
}

TEST_F(ConfigTest, SyntaxErrorsAndMissingFiles) {
  EXPECT_NE(errorOf("gain: [1, 2\n").find("test.yaml:"), std::string::npos);
  EXPECT_NE(errorOf("gain: [1, 2\n").find("YAML syntax error"), std::string::npos);
  EXPECT_EQ(errorOf("- 1\n- 2\n"), "test.yaml:1: expected a map of settings, got a list");
  const std::string missing = errorOf("part: slow\n");
  EXPECT_NE(missing.find("test.yaml:1: field 'part': no sensors config named 'slow'"),
            std::string::npos);
  EXPECT_NE(missing.find("available: fast"), std::string::npos);
  Params p;
  EXPECT_THROW(loadFile(root_ / "nope.yaml", p, options()), ConfigError);
}

TEST_F(ConfigTest, PartErrorsNameThePartFile) {
  write("sensors/broken.yaml", "name: b\nrate_hz: -3\n");
  const std::string e = errorOf("part: broken\n");
  EXPECT_NE(e.find("sensors/broken.yaml:2: field 'part.rate_hz': value -3 must be > 0"),
            std::string::npos)
      << e;
}

TEST_F(ConfigTest, PartsByRelativePath) {
  const fs::path exp = write("experiments/e.yaml", "part: ../sensors/fast.yaml\n");
  Params p;
  loadFile(exp, p, options());
  EXPECT_EQ(p.part.name, "fast");
}

TEST_F(ConfigTest, OverridesAreTypeChecked) {
  Params p;
  loadText("gain: 1\npart: fast\n", "test.yaml", p,
           options({"gain=3", "nested.rate_hz=12", "part.rate_hz=50", "walls=[{length: 9}]",
                    "offset=[0, 0, 1]"}));
  EXPECT_DOUBLE_EQ(p.gain, 3.0);
  EXPECT_DOUBLE_EQ(p.nested.rate_hz, 12.0);
  EXPECT_EQ(p.part.name, "fast");
  EXPECT_DOUBLE_EQ(p.part.rate_hz, 50.0);
  ASSERT_EQ(p.walls.size(), 1u);
  EXPECT_DOUBLE_EQ(p.walls[0].length, 9.0);
  EXPECT_EQ(p.offset, Vec3(0, 0, 1));

  Params q;
  loadText("part: {name: inline}\n", "test.yaml", q, options({"part=fast"}));  // swap a part
  EXPECT_EQ(q.part.name, "fast");

  EXPECT_EQ(errorOf("", {"gain=abc"}),
            "--set gain=abc: field 'gain': expected a number, got 'abc'");
  EXPECT_EQ(errorOf("", {"nested.nope=1"}),
            "--set nested.nope=1: field 'nested.nope': no such field in this config");
  EXPECT_EQ(errorOf("", {"gain"}), "--set gain: expected KEY=VALUE, e.g. imu.update_rate=100");
  EXPECT_EQ(errorOf("", {"count=99"}), "--set count=99: field 'count': value 99 must be [0, 10]");
}

TEST_F(ConfigTest, SavedYamlLoadsBackToTheSameValues) {
  Params p;
  loadText(
      "gain: 0.1\nlabel: 'a: b'\ncolor: blue\ntags: [x]\nwaypoints: [[1, 2, 3]]\n"
      "walls: [{length: 2}]\npart: fast\n",
      "test.yaml", p, options());
  p.weights = {1.0 / 3.0, 1e-300, -0.0};
  const std::string yaml = toYaml(p);
  Params back;
  loadText(yaml, "saved.yaml", back, options());
  EXPECT_EQ(toYaml(back), yaml);
  EXPECT_EQ(back.weights[0], 1.0 / 3.0);  // shortest round-trip form keeps every bit
  EXPECT_EQ(back.label, "a: b");
  EXPECT_EQ(back.part.name, "fast");  // parts are saved inline
  EXPECT_NE(yaml.find("gain: 0.1\n"), std::string::npos);
}

TEST_F(ConfigTest, DescribeListsEveryField) {
  Params p;
  const std::string md = describeMarkdown(rootOf(p));
  for (const char* key :
       {"`gain`", "`nested.rate_hz`", "`walls[].surface`", "`part.name`", "`waypoints`"}) {
    EXPECT_NE(md.find(key), std::string::npos) << key;
  }
  EXPECT_NE(md.find("| `gain` | number | `0.5` | 1/s | >= 0 | feedback gain |"), std::string::npos)
      << md;
  EXPECT_NE(md.find("one of: red, blue"), std::string::npos);
}

TEST_F(ConfigTest, PartFilesLoadOnTheirOwn) {
  const fs::path good = write("sensors/ok.yaml", "name: ok\nrate_hz: 10\n");
  const fs::path bad = write("sensors/bad.yaml", "name: ok\nrate: 10\n");
  Params p;
  loadPartFile(good, "sensors", rootOf(p), options());
  EXPECT_EQ(p.part.name, "ok");
  try {
    loadPartFile(bad, "sensors", rootOf(p), options());
    FAIL() << "expected an error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.line(), 2);
    EXPECT_EQ(e.field(), "rate");
  }
  EXPECT_THROW(loadPartFile(good, "robots", rootOf(p), options()), ConfigError);
  EXPECT_EQ(partKinds(rootOf(p)), std::vector<std::string>{"sensors"});
}

// Issue 28: numbers must be finite in every floating field (scalars, lists, rows), from
// a file and from --set alike.
TEST_F(ConfigTest, NonFiniteNumbersAreRejectedInEveryFloatingField) {
  EXPECT_EQ(errorOf("gain: .inf\n"),
            "test.yaml:1: field 'gain': value .inf must be a finite number");
  EXPECT_EQ(errorOf("gain: -.inf\n"),
            "test.yaml:1: field 'gain': value -.inf must be a finite number");
  EXPECT_EQ(errorOf("gain: .nan\n"),
            "test.yaml:1: field 'gain': value .nan must be a finite number");
  EXPECT_EQ(errorOf("nested:\n  rate_hz: inf\n"),
            "test.yaml:2: field 'nested.rate_hz': value inf must be a finite number");
  EXPECT_EQ(errorOf("gain: 1e999\n"), "test.yaml:1: field 'gain': expected a number, got '1e999'");
  EXPECT_EQ(errorOf("offset: [0, -inf, 1]\n"),
            "test.yaml:1: field 'offset': value item 1 = -inf must be a finite number");
  EXPECT_EQ(errorOf("weights: [1, .inf]\n"),
            "test.yaml:1: field 'weights': value item 1 = .inf must be a finite number");
  EXPECT_EQ(errorOf("waypoints:\n  - [0, 0, 0]\n  - [.inf, 0, 0]\n"),
            "test.yaml:3: field 'waypoints': row 1: item 0 = .inf must be a finite number");
  EXPECT_EQ(errorOf("walls:\n  - {length: .inf}\n"),
            "test.yaml:2: field 'walls[0].length': value .inf must be a finite number");
  EXPECT_EQ(errorOf("", {"gain=-inf"}),
            "--set gain=-inf: field 'gain': value -inf must be a finite number");
  EXPECT_EQ(errorOf("", {"waypoints=[[1e300, 0, 0], [nan, 0, 0]]"}),
            "--set waypoints=[[1e300, 0, 0], [nan, 0, 0]]: field 'waypoints': row 1: item 0 = nan "
            "must be a finite number");
  EXPECT_EQ(errorOf("gain: 1e300\n"), "");  // huge but finite: the field's own rule decides
}

TEST_F(ConfigTest, RowsObeyTheFieldsRule) {
  struct Rows {
    std::vector<Vec3> points;
    void visit(Visitor& v) { v.field("points", points, {.rule = inRange(-10, 10)}); }
  };
  Rows r;
  try {
    loadText("points:\n  - [0, 0, 0]\n  - [0, 11, 0]\n", "rows.yaml", r, options());
    FAIL() << "expected an error";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "rows.yaml:3: field 'points': row 1: item 1 = 11 must be [-10, 10]");
  }
}

TEST_F(ConfigTest, DuplicateKeysAreRejectedWithTheirLine) {
  EXPECT_EQ(errorOf("gain: 1\nlabel: a\ngain: 2\n"),
            "test.yaml:3: field 'gain': duplicate key (first given on line 1)");
  EXPECT_EQ(errorOf("nested:\n  name: a\n  rate_hz: 2\n  name: b\n"),
            "test.yaml:4: field 'nested.name': duplicate key (first given on line 2)");
  EXPECT_EQ(errorOf("walls:\n  - {length: 1, length: 2}\n"),
            "test.yaml:2: field 'walls[0].length': duplicate key (first given on line 2)");
  write("sensors/twice.yaml", "name: t\nrate_hz: 1\n\nrate_hz: 2\n");
  const std::string part = errorOf("part: twice\n");
  EXPECT_NE(
      part.find(
          "sensors/twice.yaml:4: field 'part.rate_hz': duplicate key (first given on line 2)"),
      std::string::npos)
      << part;
  EXPECT_EQ(errorOf("", {"nested={name: a, name: b}"}),
            "--set nested={name: a, name: b}: field 'nested.name': duplicate key");
}

TEST_F(ConfigTest, ASecondYamlDocumentIsRejectedWithItsLine) {
  EXPECT_EQ(errorOf("gain: 1\n---\ngain: 2\n"),
            "test.yaml:2: a second YAML document ('---') starts here; a config holds exactly one");
  EXPECT_EQ(errorOf("gain: 1\n--- \n# nothing more\n"),
            "test.yaml:2: a second YAML document ('---') starts here; a config holds exactly one");
  EXPECT_EQ(errorOf("---\ngain: 1\n"), "");  // one document with its start marker is fine
  EXPECT_EQ(errorOf("gain: 1\n...\n"), "");
  write("sensors/two.yaml", "name: t\n---\nname: u\n");
  const std::string part = errorOf("part: two\n");
  EXPECT_NE(part.find("sensors/two.yaml:2: a second YAML document"), std::string::npos) << part;
}

// Issue 28: a cross-field rule broken by a --set value blames the command line, not the
// line of the file whose value the override replaced.
TEST_F(ConfigTest, CrossFieldRulesBlameTheOverride) {
  EXPECT_EQ(errorOf("count: 1\nweights: [1]\n", {"count=0", "weights=[1, 2, 3]", "count=1"}),
            "--set count=1: field 'count': must be 0 or at least the number of weights");
  EXPECT_EQ(errorOf("count: 1\nweights: [1, 2]\n"),
            "test.yaml:1: field 'count': must be 0 or at least the number of weights");
  EXPECT_EQ(errorOf("\ncount: 2\n", {"weights=[1, 2, 3]"}),
            "test.yaml:2: field 'count': must be 0 or at least the number of weights");
}

TEST_F(ConfigTest, RequireMayNameAFieldOfANestedStruct) {
  struct Outer {
    Sensor inner;
    double limit_hz = 100.0;
    void visit(Visitor& v) {
      v.part("inner", inner, "sensors");
      v.field("limit_hz", limit_hz);
      v.require(inner.rate_hz <= limit_hz, "inner.rate_hz", "must not exceed limit_hz");
    }
  };
  write("sensors/quick.yaml", "name: q\n\nrate_hz: 500\n");
  auto error = [&](const std::string& text, std::vector<std::string> overrides) -> std::string {
    Outer o;
    try {
      loadText(text, "outer.yaml", o, options(std::move(overrides)));
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  };
  const std::string from_file = error("inner: quick\n", {});
  EXPECT_NE(from_file.find("sensors/quick.yaml:3: field 'inner.rate_hz': must not exceed limit_hz"),
            std::string::npos)
      << from_file;
  EXPECT_EQ(error("inner: quick\n", {"inner.rate_hz=200"}),
            "--set inner.rate_hz=200: field 'inner.rate_hz': must not exceed limit_hz");
  EXPECT_EQ(error("inner: quick\n", {"inner.rate_hz=20"}), "");
}

}  // namespace
}  // namespace clb::config
