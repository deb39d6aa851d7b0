// clbench eval on synthetic files: known transforms are recovered, drift is measured,
// bad input gives one line and the documented exit code.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "clbench/io/trajectory_file.hpp"
#include "clbench/io/tum.hpp"
#include "common/cli_runner.hpp"

namespace clb::io {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

Trajectory curvyPath(int n, TimeNs offset_ns = 0) {
  Trajectory t;
  for (int i = 0; i < n; ++i) {
    const double s = 0.02 * i;
    t.push_back({1'000'000'000LL + i * 20'000'000LL + offset_ns,
                 makeSE3(expSO3(Vec3(0.05 * std::sin(3 * s), 0.03 * s, 0.9 * s)),
                         Vec3(3 * std::cos(s), 2 * std::sin(1.3 * s), 0.3 * std::sin(s)))});
  }
  return t;
}

/// est = (s R, t) applied to ref's positions, R applied to its orientations.
Trajectory transformed(const Trajectory& ref, const SE3& T, double scale) {
  Trajectory out = ref;
  for (StampedPose& p : out) {
    const Vec3 pos = scale * (T.linear() * p.T_w_b.translation()) + T.translation();
    p.T_w_b = makeSE3(Mat3(T.linear() * p.T_w_b.linear()), pos);
  }
  return out;
}

class EvalCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("clbench_eval_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string file(const std::string& name, const Trajectory& t, TrajectoryFormat f) {
    writeTrajectory(dir_ / name, t, f);
    return (dir_ / name).string();
  }
  json evalJson(const std::string& args) {
    const auto r = testing::runCli("eval " + args + " --json", testing::Stderr::kSeparate);
    EXPECT_EQ(r.code, 0) << r.err;
    return r.code == 0 ? json::parse(r.out) : json();
  }
  fs::path dir_;
};

TEST_F(EvalCli, EachAlignmentRecoversItsTransform) {
  const Trajectory ref = curvyPath(300);
  const std::string ref_file = file("ref.csv", ref, TrajectoryFormat::kEuroc);
  const SE3 full = makeSE3(expSO3(Vec3(0.2, -0.4, 1.1)), Vec3(1.5, -2.0, 0.7));
  const SE3 yaw_only = makeSE3(expSO3(Vec3(0, 0, -0.8)), Vec3(0.3, 4.0, -1.0));
  struct Case {
    const char* align;
    SE3 T;  // est = T^-1 applied to ref, so T_ref_est = T
    double scale;
  };
  for (const Case& c :
       {Case{"se3", full, 1.0}, Case{"sim3", full, 0.8}, Case{"posyaw", yaw_only, 1.0}}) {
    SCOPED_TRACE(c.align);
    // est in its own world: p_est = (R^T (p_ref - t)) / s
    const SE3 T_inv = c.T.inverse();
    Trajectory est = transformed(ref, T_inv, 1.0);
    for (StampedPose& p : est) p.T_w_b.translation() /= c.scale;
    // estimate stamps 5 ms late: still paired within the default 10 ms (evo's)
    for (StampedPose& p : est) p.t_ns += 5'000'000;
    const std::string est_file =
        file(std::string("est_") + c.align + ".tum", est, TrajectoryFormat::kTum);
    const json r = evalJson("--ref " + ref_file + " --est " + est_file + " --align " + c.align);
    EXPECT_EQ(r["reference"]["format"], "euroc");
    EXPECT_EQ(r["estimate"]["format"], "tum");
    EXPECT_EQ(r["association"]["pairs"], 300);
    EXPECT_EQ(r["association"]["unpaired_estimate_poses"], 0);
    EXPECT_LT(r["ate"]["translation_m"]["max"].get<double>(), 1e-6);  // the files hold 9 digits
    EXPECT_LT(r["ate"]["rotation_deg"]["max"].get<double>(), 1e-5);
    EXPECT_NEAR(r["alignment"]["scale"].get<double>(), c.scale, 1e-7);
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(r["alignment"]["translation_m"][k].get<double>(), c.T.translation()[k], 1e-6);
    const Quat q(c.T.linear());
    const Quat fit(r["alignment"]["rotation_wxyz"][0].get<double>(),
                   r["alignment"]["rotation_wxyz"][1].get<double>(),
                   r["alignment"]["rotation_wxyz"][2].get<double>(),
                   r["alignment"]["rotation_wxyz"][3].get<double>());
    EXPECT_LT(q.angularDistance(fit), 1e-7);
  }
}

TEST_F(EvalCli, SelfComparisonIsZeroAndNoAlignmentSeesTheOffset) {
  const Trajectory ref = curvyPath(200);
  const std::string a = file("a.tum", ref, TrajectoryFormat::kTum);
  const json self = evalJson("--ref " + a + " --est " + a + " --align none");
  EXPECT_EQ(self["ate"]["translation_m"]["rmse"].get<double>(), 0.0);
  EXPECT_EQ(self["ate"]["rotation_deg"]["max"].get<double>(), 0.0);
  for (const json& s : self["relative"]) EXPECT_EQ(s["trans_rmse_m"].get<double>(), 0.0);

  const std::string shifted =
      file("b.tum", transformed(ref, makeSE3(Mat3::Identity(), Vec3(0, 0, 0.5)), 1.0),
           TrajectoryFormat::kTum);
  const json none = evalJson("--ref " + a + " --est " + shifted + " --align none");
  EXPECT_NEAR(none["ate"]["translation_m"]["rmse"].get<double>(), 0.5, 1e-7);
  EXPECT_NEAR(none["ate"]["translation_m"]["std"].get<double>(), 0.0, 1e-7);
  // relative errors do not see a rigid offset
  for (const json& s : none["relative"]) EXPECT_LT(s["trans_rmse_m"].get<double>(), 1e-6);
}

TEST_F(EvalCli, ScaleDriftShowsAsRelativePercentage) {
  // a straight line, the estimate 2 % too long: relative error 2 % of every segment
  Trajectory ref;
  // steps of 1/128 m: segment ends fall exactly on poses (no rounding in the travelled sum)
  for (int i = 0; i < 500; ++i)
    ref.push_back({i * 10'000'000LL, makeSE3(Mat3::Identity(), Vec3(i / 128.0, 0, 0))});
  const std::string a = file("line.tum", ref, TrajectoryFormat::kTum);
  const std::string b =
      file("long.tum", transformed(ref, SE3::Identity(), 1.02), TrajectoryFormat::kTum);
  const json r = evalJson("--ref " + a + " --est " + b + " --align none --delta 1 --delta 2");
  ASSERT_EQ(r["relative"].size(), 2u);
  EXPECT_EQ(r["relative"][0]["segment_m"], 1.0);
  EXPECT_GT(r["relative"][0]["count"].get<int>(), 100);
  EXPECT_NEAR(r["relative"][0]["trans_mean_percent"].get<double>(), 2.0, 1e-5);
  EXPECT_NEAR(r["relative"][1]["trans_mean_percent"].get<double>(), 2.0, 1e-5);
  EXPECT_NEAR(r["relative"][0]["rot_deg_per_100m"].get<double>(), 0.0, 1e-6);
}

TEST_F(EvalCli, KittiFilesArePairedByIndexAndMaxDtLimitsTimePairs) {
  const Trajectory ref = curvyPath(100);
  const std::string k = file("ref.kitti", ref, TrajectoryFormat::kKitti);
  Trajectory shorter(ref.begin(), ref.begin() + 80);
  const std::string e = file("est.txt", shorter, TrajectoryFormat::kKitti);
  const json r = evalJson("--ref " + k + " --est " + e + " --align se3");
  EXPECT_EQ(r["association"]["by"], "index");
  EXPECT_EQ(r["association"]["pairs"], 80);
  EXPECT_LT(r["ate"]["translation_m"]["max"].get<double>(), 1e-6);

  // estimate stamps 5 ms off (poses every 20 ms): paired at --max-dt 0.006, not at 0.004
  const std::string a = file("a.tum", ref, TrajectoryFormat::kTum);
  const std::string late = file("late.tum", curvyPath(100, 5'000'000), TrajectoryFormat::kTum);
  EXPECT_EQ(evalJson("--ref " + a + " --est " + late + " --max-dt 0.006")["association"]["pairs"],
            100);
  const auto none = testing::runCli("eval --ref " + a + " --est " + late + " --max-dt 0.004",
                                    testing::Stderr::kSeparate);
  EXPECT_EQ(none.code, 1);
  EXPECT_NE(none.err.find("no pose pairs"), std::string::npos) << none.err;
}

TEST_F(EvalCli, TableNamesTheAlignmentAndErrors) {
  const std::string a = file("a.tum", curvyPath(100), TrajectoryFormat::kTum);
  const auto r = testing::runCli("eval --ref " + a + " --est " + a);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("alignment: posyaw"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("| translation (m) |"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("100 by time"), std::string::npos) << r.out;
}

TEST_F(EvalCli, BadInputGivesOneLineAndExitCode) {
  const std::string a = file("a.tum", curvyPath(10), TrajectoryFormat::kTum);
  std::ofstream(dir_ / "bad.tum") << "0 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n0.5 0 0 0 0 0 0 1\n";
  const auto bad = testing::runCli("eval --ref " + a + " --est " + (dir_ / "bad.tum").string(),
                                   testing::Stderr::kSeparate);
  EXPECT_EQ(bad.code, 1);
  EXPECT_EQ(bad.err, "clbench: error: " + (dir_ / "bad.tum").string() +
                         ": line 3: time stamps go backwards: 0.500000000 s after 1.000000000 s "
                         "(line 2)\n");
  const auto missing = testing::runCli("eval --ref " + a, testing::Stderr::kSeparate);
  EXPECT_EQ(missing.code, 2);
  EXPECT_EQ(std::count(missing.err.begin(), missing.err.end(), '\n'), 1) << missing.err;
  EXPECT_EQ(testing::runCli("eval --ref " + a + " --est " + a + " --align affine").code, 2);
  EXPECT_EQ(testing::runCli("eval --ref " + a + " --est " + a + " --format csv").code, 2);
  EXPECT_EQ(testing::runCli("eval --ref " + a + " --est " + (dir_ / "nope.tum").string()).code, 1);
}

TEST_F(EvalCli, NumericOptionsMustBeFiniteAndInRange) {
  const std::string a = file("a.tum", curvyPath(10), TrajectoryFormat::kTum);
  for (const char* option : {"--max-dt", "--delta"}) {
    for (const char* value : {"nan", "inf", "-inf", "-1", "1e300", "abc"}) {
      SCOPED_TRACE(std::string(option) + "=" + value);
      const auto r = testing::runCli("eval --ref " + a + " --est " + a + " " + option + "=" + value,
                                     testing::Stderr::kSeparate);
      EXPECT_EQ(r.code, 2);
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
      EXPECT_NE(r.err.find(option), std::string::npos) << r.err;
      EXPECT_NE(r.err.find(value), std::string::npos) << r.err;
    }
  }
  EXPECT_EQ(testing::runCli("eval --ref " + a + " --est " + a + " --delta=0").code, 2);
  EXPECT_EQ(testing::runCli("eval --ref " + a + " --est " + a + " --max-dt=0 --json").code, 0);
}

/// Files laid out as real ones are (made-up values): a EuRoC ground truth (17 columns, the
/// `#timestamp [ns]` header) and a SLAM system's TUM estimate (6-decimal stamps), each with a
/// repeated stamp; scored with evo's association, expected figures derived by hand.
TEST_F(EvalCli, RealShapedFilesWithRepeatedStampsGiveEvosFigure) {
  const std::string tail =
      ",0.100000,-0.020000,0.003000,-0.001000,0.020000,0.070000,-0.010000,0.500000,0.060000\n";
  const fs::path gt = dir_ / "data.csv";
  std::ofstream(gt)
      << "#timestamp [ns],p_RS_R_x [m],p_RS_R_y [m],p_RS_R_z [m],q_RS_w [],q_RS_x [],q_RS_y [],"
         "q_RS_z [],v_RS_R_x [m s^-1],v_RS_R_y [m s^-1],v_RS_R_z [m s^-1],b_w_RS_S_x [rad s^-1],"
         "b_w_RS_S_y [rad s^-1],b_w_RS_S_z [rad s^-1],b_a_RS_S_x [m s^-2],b_a_RS_S_y [m s^-2],"
         "b_a_RS_S_z [m s^-2]\n"
      << "1500000000000000000,0.000000,0.000000,0.000000,0.600000,0.000000,0.000000,0.800000"
      << tail
      << "1500000000010000000,1.000000,0.000000,0.000000,0.600000,0.000000,0.000000,0.800000"
      << tail
      << "1500000000010000000,5.000000,0.000000,0.000000,0.600000,0.000000,0.000000,0.800000"
      << tail
      << "1500000000020000000,2.000000,0.000000,0.000000,0.600000,0.000000,0.000000,0.800000"
      << tail
      << "1500000000030000000,3.000000,0.000000,0.000000,0.600000,0.000000,0.000000,0.800000"
      << tail
      << "1500000000040000000,4.000000,0.000000,0.000000,0.600000,0.000000,0.000000,0.800000"
      << tail;
  const fs::path est = dir_ / "CameraTrajectory.txt";
  std::ofstream(est)
      << "# timestamp tx ty tz qx qy qz qw\n"
      << "1500000000.000000 0.0000000 0.1000000 0.0000000 0.0000000 0.0000000 0.8000000 0.6000000\n"
      << "1500000000.004000 0.3000000 0.0000000 0.0000000 0.0000000 0.0000000 0.8000000 0.6000000\n"
      << "1500000000.010000 1.0000000 0.0000000 0.2000000 0.0000000 0.0000000 0.8000000 0.6000000\n"
      << "1500000000.010000 1.0000000 0.0000000 -0.2000000 0.0000000 0.0000000 0.8000000 "
         "0.6000000\n"
      << "1500000000.027000 3.0000000 0.0000000 0.4000000 0.0000000 0.0000000 0.8000000 0.6000000\n"
      << "1500000000.055500 9.0000000 9.0000000 9.0000000 0.0000000 0.0000000 0.8000000 "
         "0.6000000\n";

  // Six poses each, so (as evo does with equally long files) each estimate pose takes the
  // nearest reference stamp within evo's default 0.01 s:
  //   e0 .000 -> r0 (0,0,0): 0.1      e1 .004 -> r0 again (4 ms against 6 ms to r1): 0.3
  //   e2 .010 -> r1, the first of the two poses at .010 (argmin): 0.2   e3 .010 -> r1: 0.2
  //   e4 .027 -> r4 (3 ms): 0.4       e5 .0555 -> none (15.5 ms from r5)
  // A one-to-one rule (each reference pose used once) would give e1 r1 (0.7) instead.
  const auto r = testing::runCli(
      "eval --ref " + gt.string() + " --est " + est.string() + " --align none --json",
      testing::Stderr::kSeparate);
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["reference"]["format"], "euroc");
  EXPECT_EQ(j["estimate"]["format"], "tum");
  EXPECT_EQ(j["reference"]["poses"], 6);
  EXPECT_EQ(j["reference"]["repeated_stamps"], 1);
  EXPECT_EQ(j["estimate"]["repeated_stamps"], 1);
  EXPECT_EQ(j["association"]["max_dt_s"], 0.01);
  EXPECT_EQ(j["association"]["pairs"], 5);
  EXPECT_EQ(j["association"]["unpaired_estimate_poses"], 1);
  const json& ate = j["ate"]["translation_m"];
  EXPECT_NEAR(ate["rmse"].get<double>(), std::sqrt((0.01 + 0.09 + 0.04 + 0.04 + 0.16) / 5), 1e-9);
  EXPECT_NEAR(ate["mean"].get<double>(), 1.2 / 5, 1e-9);
  EXPECT_NEAR(ate["max"].get<double>(), 0.4, 1e-9);
  EXPECT_NEAR(j["ate"]["rotation_deg"]["max"].get<double>(), 0.0, 1e-6);
  // one warning per file, naming it, the count and the first repeated line
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 2) << r.err;
  EXPECT_NE(r.err.find("warning: " + gt.string() +
                       ": 1 pose repeats the time stamp of the pose before (first at line 4,"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("warning: " + est.string() +
                       ": 1 pose repeats the time stamp of the pose before (first at line 5,"),
            std::string::npos)
      << r.err;

  // a TUM ground truth with fewer poses than the estimate: evo matches each reference pose
  //   g0 .000 -> e0: 0.1   g1 .010 -> e2 (first of the two at .010): 0.2   g2 .030 -> e4: 0.4
  // and leaves e1, e3, e5 unpaired
  const fs::path tum_gt = dir_ / "groundtruth.txt";
  std::ofstream(tum_gt) << "# ground truth trajectory\n# timestamp tx ty tz qx qy qz qw\n"
                        << "1500000000.0000 0.0000 0.0000 0.0000 0.0000 0.0000 0.8000 0.6000\n"
                        << "1500000000.0100 1.0000 0.0000 0.0000 0.0000 0.0000 0.8000 0.6000\n"
                        << "1500000000.0300 3.0000 0.0000 0.0000 0.0000 0.0000 0.8000 0.6000\n";
  const json g = evalJson("--ref " + tum_gt.string() + " --est " + est.string() + " --align none");
  EXPECT_EQ(g["association"]["pairs"], 3);
  EXPECT_EQ(g["association"]["unpaired_estimate_poses"], 3);
  EXPECT_NEAR(g["ate"]["translation_m"]["rmse"].get<double>(), std::sqrt((0.01 + 0.04 + 0.16) / 3),
              1e-9);

  // KITTI poses (%e, no stamps) pair by index over the shorter file
  const fs::path k_ref = dir_ / "00.txt";
  const fs::path k_est = dir_ / "00_est.txt";
  std::ofstream(k_ref)
      << "1.000000e+00 0.000000e+00 0.000000e+00 0.000000e+00 0.000000e+00 1.000000e+00 "
         "0.000000e+00 0.000000e+00 0.000000e+00 0.000000e+00 1.000000e+00 0.000000e+00\n"
      << "1.000000e+00 0.000000e+00 0.000000e+00 1.000000e+00 0.000000e+00 1.000000e+00 "
         "0.000000e+00 0.000000e+00 0.000000e+00 0.000000e+00 1.000000e+00 0.000000e+00\n"
      << "1.000000e+00 0.000000e+00 0.000000e+00 2.000000e+00 0.000000e+00 1.000000e+00 "
         "0.000000e+00 0.000000e+00 0.000000e+00 0.000000e+00 1.000000e+00 0.000000e+00\n";
  std::ofstream(k_est)
      << "1.000000e+00 0.000000e+00 0.000000e+00 0.000000e+00 0.000000e+00 1.000000e+00 "
         "0.000000e+00 0.000000e+00 0.000000e+00 0.000000e+00 1.000000e+00 3.000000e-01\n"
      << "1.000000e+00 0.000000e+00 0.000000e+00 1.000000e+00 0.000000e+00 1.000000e+00 "
         "0.000000e+00 4.000000e-01 0.000000e+00 0.000000e+00 1.000000e+00 0.000000e+00\n";
  const json k = evalJson("--ref " + k_ref.string() + " --est " + k_est.string() + " --align none");
  EXPECT_EQ(k["association"]["by"], "index");
  EXPECT_EQ(k["association"]["pairs"], 2);
  EXPECT_NEAR(k["ate"]["translation_m"]["rmse"].get<double>(), std::sqrt((0.09 + 0.16) / 2), 1e-9);
}

}  // namespace
}  // namespace clb::io
