#include "clbench/sim/experiment.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace clb::sim {
namespace {
namespace fs = std::filesystem;

const fs::path kConfigs = fs::path(CLBENCH_SOURCE_DIR) / "configs";

TEST(Experiment, EveryShippedConfigFileIsValid) {
  int checked = 0;
  for (const auto& entry : fs::recursive_directory_iterator(kConfigs)) {
    if (entry.path().extension() != ".yaml") continue;
    // sweep files (configs/sweeps and its folders) have their own schema, checked by the
    // sweep module's tests
    const fs::path relative = fs::relative(entry.path(), kConfigs);
    if (*relative.begin() == "sweeps") continue;
    EXPECT_NO_THROW(checkConfigFile(entry.path(), {}, kConfigs)) << entry.path();
    try {
      checkConfigFile(entry.path(), {}, kConfigs);
    } catch (const ConfigError& e) {
      ADD_FAILURE() << e.what();
    }
    ++checked;
  }
  EXPECT_GE(checked, 9);
}

TEST(Experiment, DefaultComposesItsParts) {
  const Experiment e = loadExperiment("default", {}, kConfigs);
  EXPECT_EQ(e.imu.name, "adis16448");
  EXPECT_DOUBLE_EQ(e.imu.update_rate, 200.0);
  EXPECT_EQ(e.trajectory.name, "s1");
  EXPECT_EQ(e.trajectory.waypoints.size(), 8u);
  EXPECT_EQ(e.mode, LoopMode::kClosed);
}

TEST(Experiment, OverridesSwapPartsAndFields) {
  const Experiment e =
      loadExperiment("default", {"imu=mpu6000", "trajectory=l2", "speed=1.5"}, kConfigs);
  EXPECT_EQ(e.imu.name, "mpu6000");
  EXPECT_DOUBLE_EQ(e.imu.update_rate, 100.0);
  EXPECT_EQ(e.trajectory.name, "l2");
  EXPECT_DOUBLE_EQ(e.speed, 1.5);
  EXPECT_THROW(loadExperiment("default", {"speed=fast"}, kConfigs), ConfigError);
  EXPECT_THROW(loadExperiment("no_such_experiment", {}, kConfigs), ConfigError);
}

TEST(Experiment, ResolvedConfigReloadsIdentically) {
  const Experiment e = loadExperiment("default", {"seed=99"}, kConfigs);
  const std::string yaml = config::toYaml(e);
  Experiment back;
  config::loadText(yaml, "resolved.yaml", back, {.config_root = kConfigs, .overrides = {}});
  EXPECT_EQ(config::toYaml(back), yaml);
  EXPECT_EQ(back.seed, 99u);
}

// gf is orb plus its own fields: the resolved shipped gf holds, under `orb`, exactly the
// resolved shipped orb (the shared base), and besides it only its good-feature budget and
// selection and lazy stereo
TEST(Experiment, TheShippedGfIsTheShippedOrbPlusOnlyItsOwnFields) {
  const auto lines = [](const std::string& text) {
    std::vector<std::string> out;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) out.push_back(line);
    return out;
  };
  const std::vector<std::string> orb =
      lines(config::toYaml(loadExperiment("default", {"estimator=orb"}, kConfigs).estimator));
  const std::vector<std::string> gf =
      lines(config::toYaml(loadExperiment("default", {"estimator=gf"}, kConfigs).estimator));
  const auto common = [](const std::string& line) {
    return line.starts_with("id:") || line.starts_with("start_motion:") ||
           line.starts_with("start_duration_s:");
  };
  std::vector<std::string> orb_fields;
  for (const std::string& line : orb)
    if (!common(line)) orb_fields.push_back(line);
  std::vector<std::string> gf_orb;  // the `orb` block of gf, one indent less
  std::vector<std::string> gf_own;  // gf's other top-level keys
  bool in_orb = false;
  for (const std::string& line : gf) {
    if (!line.starts_with(" ")) in_orb = line == "orb:";
    if (in_orb && line.starts_with("  ")) {
      gf_orb.push_back(line.substr(2));
    } else if (!line.starts_with(" ") && line != "orb:" && !common(line)) {
      gf_own.push_back(line.substr(0, line.find(':')));
    }
  }
  EXPECT_GT(orb_fields.size(), 50u);
  EXPECT_EQ(gf_orb, orb_fields);
  EXPECT_EQ(gf_own, (std::vector<std::string>{"good_features", "lazy_stereo"}));
  EXPECT_TRUE(std::find(gf.begin(), gf.end(), "  selection: stochastic_greedy") != gf.end());
}

// latency=paper: a per-design profile that the experiment resolves by its estimator, and
// saves resolved, so the run's config.yaml reloads to the same figures
TEST(Experiment, APerDesignLatencyProfileResolvesByTheEstimator) {
  const Experiment gf = loadExperiment("default", {"estimator=gf", "latency=paper"}, kConfigs);
  EXPECT_EQ(gf.latency.model, LatencyKind::kDistribution);
  EXPECT_DOUBLE_EQ(gf.latency.mean_ms, 31.57);
  EXPECT_DOUBLE_EQ(gf.latency.stddev_ms, 7.89);
  EXPECT_TRUE(gf.latency.designs.empty());
  const Experiment orb = loadExperiment("default", {"estimator=orb", "latency=paper"}, kConfigs);
  EXPECT_DOUBLE_EQ(orb.latency.mean_ms, 52.28);
  const std::string yaml = config::toYaml(gf);
  Experiment back;
  config::loadText(yaml, "resolved.yaml", back, {.config_root = kConfigs, .overrides = {}});
  EXPECT_EQ(config::toYaml(back), yaml);
  EXPECT_DOUBLE_EQ(back.latency.mean_ms, 31.57);
  // an estimator the profile does not name, and a profile on another model
  try {
    loadExperiment("default", {"estimator=truth", "latency=paper"}, kConfigs);
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("latency.designs"), std::string::npos) << what;
    EXPECT_NE(what.find("no entry for estimator 'truth'"), std::string::npos) << what;
  }
  try {
    loadExperiment("default", {"estimator=gf", "latency=paper", "latency.model=constant"},
                   kConfigs);
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("needs model 'distribution'"), std::string::npos)
        << e.what();
  }
}

TEST(Experiment, KindsIncludeEveryPart) {
  const auto kinds = configKinds();
  EXPECT_EQ(kinds.front(), "experiments");
  EXPECT_NE(std::find(kinds.begin(), kinds.end(), "imus"), kinds.end());
  EXPECT_NE(std::find(kinds.begin(), kinds.end(), "trajectories"), kinds.end());
}

TEST(Experiment, KalibrImuYamlDropsIn) {
  const fs::path dir = fs::temp_directory_path() / "clbench_kalibr";
  fs::create_directories(dir);
  const fs::path file = dir / "imu.yaml";
  {
    std::ofstream out(file);
    out << "#Accelerometers\naccelerometer_noise_density: 1.86e-03\naccelerometer_random_walk: "
           "4.33e-04\n"
           "#Gyroscopes\ngyroscope_noise_density: 1.87e-04\ngyroscope_random_walk: 2.66e-05\n"
           "rostopic: /imu0\nupdate_rate: 200.0\n";
  }
  EXPECT_NO_THROW(checkConfigFile(file, "imus", kConfigs));
  const Experiment e = loadExperiment("default", {"imu=" + file.string()}, kConfigs);
  EXPECT_DOUBLE_EQ(e.imu.gyroscope_random_walk, 2.66e-05);
  fs::remove_all(dir);
}

/// The message of the ConfigError that loading `default` with `overrides` throws, or "".
std::string loadError(const std::vector<std::string>& overrides) {
  try {
    loadExperiment("default", overrides, kConfigs);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Experiment, TheLossPolicyAndItsBoundAreCheckedNamingTheField) {
  EXPECT_EQ(loadExperiment("default", {}, kConfigs).on_loss, LossPolicy::kDeadReckon);
  EXPECT_EQ(loadExperiment("default", {"on_loss=stop"}, kConfigs).on_loss, LossPolicy::kStop);
  EXPECT_DOUBLE_EQ(loadExperiment("default", {}, kConfigs).failure.max_dead_reckon_s, 20.0);
  const std::string policy = loadError({"on_loss=coast"});
  EXPECT_NE(policy.find("on_loss"), std::string::npos) << policy;
  EXPECT_NE(policy.find("dead_reckon, stop"), std::string::npos) << policy;
  EXPECT_EQ(loadError({"failure.max_dead_reckon_s=0"}),
            "--set failure.max_dead_reckon_s=0: field 'failure.max_dead_reckon_s': value 0 must be "
            "(0, 86400]");
  EXPECT_EQ(
      loadError({"failure.max_dead_reckon_s=1e300"})
          .rfind("--set failure.max_dead_reckon_s=1e300: field 'failure.max_dead_reckon_s': value ",
                 0),
      0u);
}

// Issue 28: .inf and -.inf used to pass every "> 0" / ">= 0" rule and abort inside ODE.
TEST(Experiment, NonFiniteValuesAreRefusedNamingTheField) {
  for (const std::string field : {"robot.gravity", "robot.chassis_mass", "robot.contact_kp",
                                  "latency.transport_ms", "speed", "imu.update_rate"}) {
    for (const std::string value : {"inf", "-inf", ".inf", "nan"}) {
      const std::string set = field + "=" + value;
      EXPECT_EQ(loadError({set}), "--set " + set + ": field '" + field + "': value " + value +
                                      " must be a finite number");
    }
  }
}

// Issue 28: huge but finite values passed the "> 0" rules and aborted the process
// inside ODE or Embree (gravity, wheel size, caster, c_lambda, camera baseline) or failed
// naming no field ("time 1e+297 s is not representable in ns").
TEST(Experiment, HugeValuesAreRefusedByTheirFieldsRule) {
  for (const std::string set :
       {"robot.gravity=1e300", "robot.chassis_mass=1e300", "robot.wheel_radius=1e300",
        "robot.wheel_separation=1e300", "robot.wheel_mass=1e300", "robot.caster_radius=1e300",
        "robot.front_caster_x=1e300", "robot.back_caster_x=-1e300",
        "robot.chassis_inertia=[1, 1, 1e300]", "robot.chassis_com=[0, 0, 1e300]",
        "robot.command_timeout=1e300", "camera.baseline=1e300", "latency.transport_ms=1e300",
        "latency.constant_ms=1e300", "estimator.fusion.history_s=1e300",
        "controller.reference.settle_time_limit=1e300", "study.delays_ms=[1e300]",
        // tiny masses and sizes fail ODE's mass check or overflow its solver the same way
        "robot.chassis_mass=1e-300", "robot.chassis_inertia=[1e-300, 1e-300, 1e-300]"}) {
    const std::string field = set.substr(0, set.find('='));
    const std::string e = loadError({set});
    EXPECT_EQ(e.rfind("--set " + set + ": field '" + field + "': value ", 0), 0u) << e;
  }
  EXPECT_EQ(loadError({"robot.base_link_height=0", "robot.wheel_radius=1e-300"}),
            "--set robot.wheel_radius=1e-300: field 'robot.wheel_radius': value 1e-300 must be "
            "[0.001, 1]");
  EXPECT_EQ(loadError({"controller.reference.c_lambda=1e5"}),
            "--set controller.reference.c_lambda=1e5: field 'controller.reference.c_lambda': must "
            "not exceed "
            "output_rate_hz x substeps (one RK4 step must resolve the decay of lambda)");
  EXPECT_EQ(loadError({"robot.gravity=100", "robot.chassis_mass=1000",
                       "controller.reference.c_lambda=1000"}),
            "");
}

TEST(Experiment, WaypointsMustLieInTheWorld) {
  const std::string inf = loadError({"trajectory.waypoints=[[0, 0, 0], [inf, 0, 0]]"});
  EXPECT_NE(inf.find("field 'trajectory.waypoints': row 1: item 0 = inf must be a finite number"),
            std::string::npos)
      << inf;
  // s1 starts at (9, -5) facing -x: a row at x = 1e300 in its start frame is far outside
  for (const std::string row : {"[1e300, 0, 0]", "[0, -1e300, 0]", "[40, 0, 0]"}) {
    const std::string set = "trajectory.waypoints=[[0, 0, 0], " + row + "]";
    const std::string e = loadError({set});
    EXPECT_EQ(e.rfind("--set " + set + ": field 'trajectory.waypoints': row 1 lies at (", 0), 0u)
        << e;
    EXPECT_NE(e.find("beyond failure.world_radius_m = 30 m"), std::string::npos) << e;
  }
  // the same waypoints from a file are blamed on the file's line
  const std::string file_rows = loadError({"trajectory.start_pose_world=[29, 0, 0]"});
  EXPECT_NE(file_rows.find("s1.yaml:7: field 'trajectory.waypoints': row 1 lies at (34, 0) m"),
            std::string::npos)
      << file_rows;
  EXPECT_EQ(loadError({"trajectory.start_pose_world=[1e300, 0, 0]"}),
            "--set trajectory.start_pose_world=[1e300, 0, 0]: field 'trajectory.start_pose_world': "
            "lies 1e+300 m "
            "from the world origin, beyond failure.world_radius_m = 30 m");
  EXPECT_EQ(
      loadError({"trajectory.waypoints=[[0, 0, 0], [40, 0, 0]]", "failure.world_radius_m=100"}),
      "");
  EXPECT_EQ(loadError({"failure.world_radius_m=1e300"}),
            "--set failure.world_radius_m=1e300: field 'failure.world_radius_m': value 1e300 must "
            "be (0, 10000]");
}

TEST(Experiment, ConsecutiveWaypointsMustDiffer) {
  const std::string set = "trajectory.waypoints=[[0, 0, 0], [1, 0, 0], [1, 0, 90], [2, 0, 0]]";
  EXPECT_EQ(loadError({set}),
            "--set " + set +
                ": field 'trajectory.waypoints': rows 1 and 2 are at the "
                "same position; consecutive waypoints must be at least 1e-6 m apart in x, y");
  EXPECT_EQ(loadError({"trajectory.waypoints=[[0, 0, 0], [1, 0, 0], [0, 0, 0]]"}),
            "");  // a loop is fine
}

TEST(Experiment, UnknownEstimatorIdFailsAtLoad) {
  const std::string e = loadError({"estimator.id=nope"});
  EXPECT_EQ(
      e.rfind("--set estimator.id=nope: field 'estimator.id': unknown estimator 'nope'; known: ",
              0),
      0u)
      << e;
  EXPECT_NE(e.find("synthetic"), std::string::npos) << e;
}

// Issue 29: the robot's right camera mount and the camera part's baseline are one rig.
TEST(Experiment, StereoBaselinesMustAgree) {
  EXPECT_EQ(
      loadError({"camera.baseline=0.12"}),
      "--set camera.baseline=0.12: field 'camera.baseline': is 0.12 m but robot.stereo_baseline is "
      "0.11 m; the two must be equal");
  EXPECT_EQ(loadError({"camera.baseline=0.12", "robot.stereo_baseline=0.12"}), "");
}

// Issue 28: a cross-field rule broken by --set was blamed on the file (s1.yaml:7).
TEST(Experiment, OverrideErrorsBlameTheCommandLine) {
  EXPECT_EQ(loadError({"trajectory.waypoints=[[0, 0, 0]]"}),
            "--set trajectory.waypoints=[[0, 0, 0]]: field 'trajectory.waypoints': needs at least "
            "2 waypoints");
  EXPECT_EQ(loadError({"trajectory.speed=abc"}),
            "--set trajectory.speed=abc: field 'trajectory.speed': no such field in this config");
  EXPECT_EQ(loadError({"speed=abc"}),
            "--set speed=abc: field 'speed': expected a number, got 'abc'");
}

TEST(Experiment, CheckingAPartFileAppliesItsLoadRules) {
  const fs::path dir = fs::temp_directory_path() / "clbench_experiment_part_rules";
  fs::remove_all(dir);
  fs::create_directories(dir / "trajectories");
  fs::create_directories(dir / "estimators");
  const fs::path trajectory = dir / "trajectories" / "twice.yaml";
  std::ofstream(trajectory)
      << "name: twice\nwaypoints:\n  - [0, 0, 0]\n  - [3, 0, 0]\n  - [3, 0, 45]\n";
  const fs::path estimator = dir / "estimators" / "typo.yaml";
  std::ofstream(estimator) << "# an estimator that does not exist\nid: synthetik\n";
  try {
    checkConfigFile(trajectory, {}, kConfigs);
    ADD_FAILURE() << "coincident waypoints passed";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), trajectory.string());
    EXPECT_EQ(e.line(), 3);
    EXPECT_EQ(e.field(), "waypoints");
  }
  try {
    checkConfigFile(estimator, {}, kConfigs);
    ADD_FAILURE() << "an unknown estimator id passed";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.line(), 2);
    EXPECT_EQ(e.field(), "id");
    EXPECT_NE(e.problem().find("unknown estimator 'synthetik'"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace clb::sim
