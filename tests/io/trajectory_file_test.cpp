#include "clbench/io/trajectory_file.hpp"

#include <gtest/gtest.h>

#include "clbench/core/error.hpp"
#include "clbench/core/log.hpp"
#include "clbench/io/tum.hpp"

namespace clb::io {
namespace {

Trajectory wavyPath(int n) {
  Trajectory t;
  for (int i = 0; i < n; ++i) {
    const double s = 0.1 * i;
    t.push_back({1'403'715'273'262'142'976LL + i * 50'000'000LL,
                 makeSE3(expSO3(Vec3(0.1 * std::sin(s), 0.05 * s, 0.7 * s)),
                         Vec3(std::cos(s), std::sin(s), 0.2 * s))});
  }
  return t;
}

void expectSamePoses(const Trajectory& a, const Trajectory& b, bool same_stamps) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (same_stamps) {
      EXPECT_EQ(a[i].t_ns, b[i].t_ns);
    }
    EXPECT_LT((a[i].T_w_b.matrix() - b[i].T_w_b.matrix()).cwiseAbs().maxCoeff(), 1e-8);
  }
}

std::string errorOf(const std::string& text, TrajectoryFormat format) {
  try {
    parseTrajectory(text, format, "file.txt");
  } catch (const FileError& e) {
    return e.what();
  }
  return "no error";
}

TEST(TrajectoryFile, EachFormatRoundTrips) {
  const Trajectory traj = wavyPath(20);
  expectSamePoses(parseEurocTrajectory(toEurocTrajectory(traj), "mem"), traj, true);
  expectSamePoses(parseTum(toTum(traj), "mem"), traj, true);
  const Trajectory kitti = parseKittiTrajectory(toKittiTrajectory(traj), "mem");
  expectSamePoses(kitti, traj, false);
  EXPECT_EQ(kitti[3].t_ns, 3 * kNsPerSecond);  // stamps are the row index in seconds
}

TEST(TrajectoryFile, FormatIsRecognisedFromContent) {
  const Trajectory traj = wavyPath(3);
  EXPECT_EQ(detectTrajectoryFormat(toEurocTrajectory(traj), "a"), TrajectoryFormat::kEuroc);
  EXPECT_EQ(detectTrajectoryFormat("# comment\n\n" + toTum(traj), "b"), TrajectoryFormat::kTum);
  EXPECT_EQ(detectTrajectoryFormat(toKittiTrajectory(traj), "c"), TrajectoryFormat::kKitti);
  EXPECT_THROW(detectTrajectoryFormat("1 2 3\n", "d"), FileError);
  EXPECT_THROW(detectTrajectoryFormat("# only a comment\n", "e"), FileError);
  EXPECT_EQ(parseTrajectoryFormat("kitti"), TrajectoryFormat::kKitti);
  EXPECT_THROW(parseTrajectoryFormat("csv"), InvalidArgument);
}

TEST(TrajectoryFile, EurocGroundTruthWithVelocityAndBiasesIsRead) {
  const std::string text =
      "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], "
      "q_RS_z [], "
      "v_RS_R_x [m s^-1], v_RS_R_y [m s^-1], v_RS_R_z [m s^-1], b_w_RS_S_x [rad s^-1], b_w_RS_S_y "
      "[rad s^-1], "
      "b_w_RS_S_z [rad s^-1], b_a_RS_S_x [m s^-2], b_a_RS_S_y [m s^-2], b_a_RS_S_z [m s^-2]\n"
      "1403715274302142976,0.878612,2.142470,0.947262,0.060514,-0.828459,-0.058956,-0.553641,"
      "0.009474,-0.014009,-0.002145,-0.002229,0.020700,0.076350,-0.012492,0.547666,0.069073\n";
  const Trajectory t = parseEurocTrajectory(text, "gt.csv");
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t[0].t_ns, 1403715274302142976);
  EXPECT_NEAR(t[0].T_w_b.translation().y(), 2.142470, 1e-12);
  const Quat q(t[0].T_w_b.linear());
  EXPECT_NEAR(std::abs(q.w()), 0.060514, 1e-5);  // w is the first quaternion column
}

TEST(TrajectoryFile, MalformedInputNamesFileAndLine) {
  const std::string header = "#timestamp [ns],x,y,z,qw,qx,qy,qz\n";
  const std::string good = "100,0,0,0,1,0,0,0\n";
  EXPECT_EQ(errorOf(header + good + "200,0,0,1,0,0,0\n", TrajectoryFormat::kEuroc),
            "file.txt: line 3: 7 columns: expected 8 (timestamp [ns], p xyz, q wxyz) or 17 (with "
            "velocity and biases)");
  EXPECT_EQ(errorOf(header + good + good + "50,0,0,0,1,0,0,0\n", TrajectoryFormat::kEuroc),
            "file.txt: line 4: time stamps go backwards: 0.000000050 s after 0.000000100 s (line "
            "3)");
  EXPECT_EQ(errorOf(header + "100,nan,0,0,1,0,0,0\n", TrajectoryFormat::kEuroc),
            "file.txt: line 2: non-finite value 'nan'");
  EXPECT_EQ(errorOf(header + "1.5,0,0,0,1,0,0,0\n", TrajectoryFormat::kEuroc),
            "file.txt: line 2: '1.5' is not an integer time stamp in ns");
  EXPECT_EQ(errorOf(header + "100,0,0,0,2,0,0,0\n", TrajectoryFormat::kEuroc),
            "file.txt: line 2: quaternion is not unit length");
  EXPECT_EQ(errorOf("1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 1\n", TrajectoryFormat::kKitti),
            "file.txt: line 2: 11 fields: expected 12 (3x4 [R|t] row-major)");
  EXPECT_EQ(errorOf("2 0 0 0 0 1 0 0 0 0 1 0\n", TrajectoryFormat::kKitti),
            "file.txt: line 1: the 3x3 part is not a rotation matrix");
  EXPECT_EQ(errorOf("2 0 0 0 0 0 0 1\n# c\n1 0 0 0 0 0 0 1\n", TrajectoryFormat::kTum),
            "file.txt: line 3: time stamps go backwards: 1.000000000 s after 2.000000000 s (line "
            "1)");
  EXPECT_EQ(errorOf("1 nan 0 0 0 0 0 1\n", TrajectoryFormat::kTum),
            "file.txt: line 1: expected 8 numbers 't x y z qx qy qz qw'");
}

/// Collects the log messages of one scope.
class CapturedLog {
 public:
  CapturedLog()
      : previous_(log::setSink(
            [this](log::Level, std::string_view text) { lines_.emplace_back(text); })) {}
  ~CapturedLog() { log::setSink(previous_); }
  const std::vector<std::string>& lines() const { return lines_; }

 private:
  std::vector<std::string> lines_;
  log::Sink previous_;
};

// A EuRoC ground truth laid out as the dataset ships it (the header of
// state_groundtruth_estimate0, 17 columns; made-up values), with two poses that repeat the
// stamp before them (lines 4 and 5).
TEST(TrajectoryFile, EurocGroundTruthWithRepeatedStampsIsReadWithOneWarning) {
  const std::string tail =
      ",0.100000,-0.020000,0.003000,-0.001000,0.020000,0.070000,-0.010000,0.500000,0.060000\n";
  const std::string text =
      "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], "
      "q_RS_z [], v_RS_R_x [m s^-1], v_RS_R_y [m s^-1], v_RS_R_z [m s^-1], b_w_RS_S_x [rad "
      "s^-1], b_w_RS_S_y [rad s^-1], b_w_RS_S_z [rad s^-1], b_a_RS_S_x [m s^-2], b_a_RS_S_y [m "
      "s^-2], b_a_RS_S_z [m s^-2]\n"
      "1500000000000000000,1.250000,-0.500000,0.800000,0.600000,0.000000,0.000000,0.800000" +
      tail + "1500000000005000000,1.250500,-0.500200,0.800100,0.600000,0.000000,0.000000,0.800000" +
      tail + "1500000000005000000,1.251000,-0.500400,0.800200,0.600000,0.000000,0.000000,0.800000" +
      tail + "1500000000005000000,1.251500,-0.500600,0.800300,0.600000,0.000000,0.000000,0.800000" +
      tail + "1500000000010000000,1.252000,-0.500800,0.800400,0.600000,0.000000,0.000000,0.800000" +
      tail;
  CapturedLog log;
  const Trajectory t = parseEurocTrajectory(text, "gt.csv");
  ASSERT_EQ(t.size(), 5u);  // every pose is kept, in file order
  EXPECT_EQ(t[2].t_ns, t[1].t_ns);
  EXPECT_NEAR(t[3].T_w_b.translation().x(), 1.251500, 1e-12);
  ASSERT_EQ(log.lines().size(), 1u);
  EXPECT_EQ(log.lines()[0],
            "gt.csv: 2 poses repeat the time stamp of the pose before (first at line 4, t = "
            "1500000000.005000000 s); kept, as evo keeps them");
  // a stamp before the previous one is still an error naming the line
  EXPECT_EQ(errorOf(text + "1500000000009999999,0,0,0,1,0,0,0" + tail, TrajectoryFormat::kEuroc),
            "file.txt: line 7: time stamps go backwards: 1500000000.009999999 s after "
            "1500000000.010000000 s (line 6)");
}

// How evo reads files, and what clbench reads beyond it: evo splits TUM lines at single
// spaces and skips lines that start with '#' and a UTF-8 byte-order mark; clbench also
// takes tabs, runs of spaces, indented comments and CRLF line ends. Made-up values in the
// layouts of a TUM RGB-D ground truth and a KITTI odometry pose file.
TEST(TrajectoryFile, TextLayoutsOfRealFilesAreRead) {
  const std::string bom = "\xEF\xBB\xBF";
  const std::string tum =
      bom +
      "# ground truth trajectory\n# timestamp tx ty tz qx qy qz qw\n"
      "1500000000.1000 0.5000 -1.2500 0.9000 0.0000 0.0000 0.6000 0.8000\r\n"
      "1500000000.1000\t0.5010\t-1.2490\t0.9000\t0.0000\t0.0000\t0.6000\t0.8000\r\n"
      "  # an indented comment\n"
      "1500000000.1100   0.5020  -1.2480 0.9010 0.0000 0.0000 0.6000 0.8000  \n";
  CapturedLog log;
  EXPECT_EQ(detectTrajectoryFormat(tum, "gt.txt"), TrajectoryFormat::kTum);
  const Trajectory t = parseTrajectory(tum, TrajectoryFormat::kTum, "gt.txt");
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t[0].t_ns, 1500000000100000000);
  EXPECT_EQ(t[1].t_ns, t[0].t_ns);
  EXPECT_EQ(t[2].t_ns, 1500000000110000000);
  EXPECT_NEAR(t[2].T_w_b.translation().z(), 0.9010, 1e-12);
  ASSERT_EQ(log.lines().size(), 1u);
  EXPECT_NE(log.lines()[0].find("gt.txt: 1 pose repeats the time stamp of the pose before "
                                "(first at line 4,"),
            std::string::npos)
      << log.lines()[0];
  // a EuRoC file behind a byte-order mark, header and all
  const std::string euroc = bom +
                            "#timestamp [ns],p_RS_R_x [m],p_RS_R_y [m],p_RS_R_z [m],"
                            "q_RS_w [],q_RS_x [],q_RS_y [],q_RS_z []\n100,1,2,3,1,0,0,0\n";
  EXPECT_EQ(detectTrajectoryFormat(euroc, "e.csv"), TrajectoryFormat::kEuroc);
  EXPECT_EQ(parseEurocTrajectory(euroc, "e.csv").size(), 1u);
  // KITTI poses written with %e, 12 per line, no stamps
  const std::string kitti =
      "1.000000e+00 0.000000e+00 0.000000e+00 0.000000e+00 0.000000e+00 1.000000e+00 "
      "0.000000e+00 0.000000e+00 0.000000e+00 0.000000e+00 1.000000e+00 0.000000e+00\n"
      "9.999500e-01 -9.999833e-03 0.000000e+00 1.250000e-01 9.999833e-03 9.999500e-01 "
      "0.000000e+00 -3.000000e-02 0.000000e+00 0.000000e+00 1.000000e+00 8.000000e-01\n";
  const Trajectory k = parseTrajectory(kitti, detectTrajectoryFormat(kitti, "k.txt"), "k.txt");
  ASSERT_EQ(k.size(), 2u);
  EXPECT_EQ(k[1].t_ns, kNsPerSecond);
  EXPECT_NEAR(k[1].T_w_b.translation().z(), 0.8, 1e-12);
  EXPECT_EQ(log.lines().size(), 1u);  // no more warnings
}

TEST(TrajectoryFile, ReadDetectsOrObeysTheForcedFormat) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "clbench_trajectory_file_test";
  std::filesystem::create_directories(dir);
  const Trajectory traj = wavyPath(5);
  writeTrajectory(dir / "gt.csv", traj, TrajectoryFormat::kEuroc);
  const TrajectoryFile read = readTrajectory(dir / "gt.csv");
  EXPECT_EQ(read.format, TrajectoryFormat::kEuroc);
  expectSamePoses(read.trajectory, traj, true);
  EXPECT_THROW(readTrajectory(dir / "gt.csv", TrajectoryFormat::kTum), FileError);
  EXPECT_THROW(readTrajectory(dir / "missing.txt"), FileError);
  std::filesystem::remove_all(dir);
}

/// Randomized corruption: every mutated input either parses or throws FileError.
TEST(TrajectoryFile, CorruptedInputNeverCrashes) {
  const std::string seeds[] = {toEurocTrajectory(wavyPath(6)), toTum(wavyPath(6)),
                               toKittiTrajectory(wavyPath(6))};
  const char alphabet[] = "0123456789.,-+eE \n\t#naif";
  std::uint64_t state = 12345;
  auto next = [&] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return state >> 33;
  };
  int parsed = 0, rejected = 0;
  for (int round = 0; round < 3000; ++round) {
    std::string text = seeds[round % 3];
    const int edits = 1 + static_cast<int>(next() % 4);
    for (int k = 0; k < edits && !text.empty(); ++k) {
      const std::size_t at = next() % text.size();
      switch (next() % 3) {
        case 0:
          text[at] = alphabet[next() % (sizeof alphabet - 1)];
          break;
        case 1:
          text.erase(at, 1 + next() % 8);
          break;
        default:
          text.insert(at, 1, alphabet[next() % (sizeof alphabet - 1)]);
          break;
      }
    }
    try {
      const TrajectoryFormat f = detectTrajectoryFormat(text, "fuzz");
      parseTrajectory(text, f, "fuzz");
      ++parsed;
    } catch (const FileError&) {
      ++rejected;
    }
  }
  EXPECT_GT(rejected, 100);  // the mutations do break files
  EXPECT_GT(parsed, 10);     // and some (comments, digits) leave them valid
}

}  // namespace
}  // namespace clb::io
