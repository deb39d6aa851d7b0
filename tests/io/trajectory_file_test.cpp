#include "clbench/io/trajectory_file.hpp"

#include <gtest/gtest.h>

#include "clbench/core/error.hpp"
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
  EXPECT_EQ(errorOf(header + good + good, TrajectoryFormat::kEuroc),
            "file.txt: line 3: duplicate time stamp");
  EXPECT_EQ(errorOf(header + good + "50,0,0,0,1,0,0,0\n", TrajectoryFormat::kEuroc),
            "file.txt: line 3: time stamps go backwards");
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
  EXPECT_EQ(errorOf("1 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n", TrajectoryFormat::kTum),
            "file.txt: line 2: duplicate time stamp");
  EXPECT_EQ(errorOf("1 nan 0 0 0 0 0 1\n", TrajectoryFormat::kTum),
            "file.txt: line 1: expected 8 numbers 't x y z qx qy qz qw'");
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
