#include "clbench/io/euroc.hpp"

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "clbench/core/error.hpp"
#include "clbench/core/files.hpp"
#include "clbench/core/image_codec.hpp"
#include "clbench/io/trajectory_file.hpp"
#include "clbench/render/image_io.hpp"

#include "io/parse_errors.hpp"

namespace clb::io {
namespace fs = std::filesystem;
namespace {

using internal::fail;
using internal::inQuotes;

/// Parses sensor.yaml text; a leading `%YAML:1.0` directive (OpenCV's) is blanked so
/// that yaml-cpp reads the rest and line numbers stay those of the file.
YAML::Node loadSensorYaml(const std::string& text, const std::string& origin) {
  std::string clean = text;
  if (clean.rfind("%YAML:", 0) == 0) clean.replace(0, clean.find('\n'), "");
  try {
    YAML::Node node = YAML::Load(clean);
    if (!node.IsMap()) fail(origin, 0, "expected a map of sensor fields");
    return node;
  } catch (const YAML::Exception& e) {
    fail(origin, e.mark.line + 1, e.msg);
  }
}

template <class T>
T get(const YAML::Node& node, const char* key, const std::string& origin) {
  const YAML::Node v = node[key];
  if (!v) fail(origin, 0, std::string("missing field '") + key + "'");
  try {
    return v.as<T>();
  } catch (const YAML::Exception&) {
    fail(origin, v.Mark().line + 1, std::string("field '") + key + "' has the wrong type");
  }
}

template <int N>
Eigen::Matrix<double, N, 1> getVector(const YAML::Node& node, const char* key,
                                      const std::string& origin) {
  const auto v = get<std::vector<double>>(node, key, origin);
  if (v.size() != N) {
    fail(origin, node[key].Mark().line + 1,
         std::string("field '") + key + "' needs " + std::to_string(N) + " numbers, has " +
             std::to_string(v.size()));
  }
  Eigen::Matrix<double, N, 1> out;
  for (int i = 0; i < N; ++i) out[i] = v[static_cast<std::size_t>(i)];
  return out;
}

SE3 getTransform(const YAML::Node& node, const std::string& origin) {
  const YAML::Node t = node["T_BS"];
  if (!t || !t.IsMap()) fail(origin, 0, "missing field 'T_BS' (rows, cols, data)");
  const int line = t.Mark().line + 1;
  if (get<int>(t, "rows", origin) != 4 || get<int>(t, "cols", origin) != 4)
    fail(origin, line, "T_BS must be 4x4");
  const Eigen::Matrix<double, 16, 1> d = getVector<16>(t, "data", origin);
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) m(r, c) = d[4 * r + c];
  }
  const Mat3 R = m.topLeftCorner<3, 3>();
  if (!m.allFinite() || (R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff() > 1e-4 ||
      R.determinant() < 0 ||
      (m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9) {
    fail(origin, line, "T_BS is not a rigid transform");
  }
  return makeSE3(Quat(R).normalized(), Vec3(m.topRightCorner<3, 1>()));
}

std::string transformYaml(const SE3& T) {
  std::string out = "T_BS:\n  cols: 4\n  rows: 4\n  data: [";
  const Eigen::Matrix4d m = T.matrix();
  char buf[40];
  for (int i = 0; i < 16; ++i) {
    std::snprintf(buf, sizeof buf, "%.17g", m(i / 4, i % 4));
    out += buf;
    out += i == 15 ? "]\n" : (i % 4 == 3 ? ",\n         " : ", ");
  }
  return out;
}

std::string numbers(const double* v, int n) {
  std::string out = "[";
  char buf[40];
  for (int i = 0; i < n; ++i) {
    std::snprintf(buf, sizeof buf, "%.17g", v[i]);
    out += buf;
    out += i + 1 < n ? ", " : "]";
  }
  return out;
}

/// The text of a sequence file. Throws FileError naming it when it is missing, a directory
/// or otherwise not a regular file, or unreadable.
std::string readSequenceFile(const fs::path& file) {
  std::error_code ec;
  const fs::file_status st = fs::status(file, ec);
  if (ec && ec != std::errc::no_such_file_or_directory)
    throw FileError(file.string(), "cannot read the file: " + ec.message());
  if (!fs::exists(st)) throw FileError(file.string(), "missing file");
  if (fs::is_directory(st)) throw FileError(file.string(), "is a directory, not a file");
  if (!fs::is_regular_file(st)) throw FileError(file.string(), "is not a regular file");
  return readFile(file);
}

/// The data rows of a EuRoC csv: comma-separated fields after the `#` header.
template <class Row>
void forEachCsvRow(const fs::path& file, Row&& row) {
  std::istringstream in(readSequenceFile(file));
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos ||
        line[line.find_first_not_of(" \t")] == '#')
      continue;
    std::vector<std::string> fields;
    std::stringstream ss(line);
    std::string f;
    while (std::getline(ss, f, ',')) {
      const auto a = f.find_first_not_of(' '), b = f.find_last_not_of(' ');
      fields.push_back(a == std::string::npos ? std::string() : f.substr(a, b - a + 1));
    }
    row(fields, number);
  }
}

TimeNs stampField(const std::string& f, const std::string& origin, int line) {
  TimeNs t = 0;
  const auto [end, ec] = std::from_chars(f.data(), f.data() + f.size(), t);
  if (f.empty() || ec != std::errc() || end != f.data() + f.size()) {
    fail(origin, line, inQuotes(f) + " is not an integer time stamp in ns");
  }
  return t;
}

double numberField(const std::string& f, const std::string& origin, int line) {
  double x = 0.0;
  const auto [end, ec] = std::from_chars(f.data(), f.data() + f.size(), x);
  if (f.empty() || ec != std::errc() || end != f.data() + f.size() || !std::isfinite(x)) {
    fail(origin, line, inQuotes(f) + " is not a finite number");
  }
  return x;
}

void checkIncreasing(TimeNs prev, TimeNs t, bool first, const std::string& origin, int line) {
  if (!first && t <= prev)
    fail(origin, line, t == prev ? "duplicate time stamp" : "time stamps go backwards");
}

/// A camera's data.csv; every listed image must be a file in the camera's `data/` folder.
std::vector<EurocImage> readImageList(const fs::path& camera_dir) {
  const fs::path csv = camera_dir / "data.csv";
  std::vector<EurocImage> out;
  forEachCsvRow(csv, [&](const std::vector<std::string>& f, int line) {
    if (f.size() != 2) fail(csv.string(), line, "expected 2 columns 'timestamp [ns],filename'");
    const TimeNs t = stampField(f[0], csv.string(), line);
    checkIncreasing(out.empty() ? 0 : out.back().t_ns, t, out.empty(), csv.string(), line);
    const fs::path image = camera_dir / "data" / f[1];
    std::error_code ec;
    if (f[1].empty() || !fs::is_regular_file(image, ec)) {
      throw FileError(image.string(), "no such image file (listed on line " + std::to_string(line) +
                                          " of " + csv.string() + ")");
    }
    out.push_back({t, f[1]});
  });
  if (out.empty()) fail(csv.string(), 0, "no images listed");
  return out;
}

/// b - a, saturated to the TimeNs range (stamps are any 64-bit integers).
TimeNs difference(TimeNs b, TimeNs a) {
  TimeNs d = 0;
  if (__builtin_sub_overflow(b, a, &d)) return b > a ? kTimeNever : -kTimeNever;
  return d;
}

std::string seconds(TimeNs dt_ns) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f s", toSeconds(dt_ns));
  return buf;
}

/// The IMU samples must cover the camera span, first to last frame, with no gap above
/// eurocImuMaxGapNs (the span's ends count as the neighbours of the first / last sample).
/// `lines` are the samples' line numbers in `csv`.
void checkImuCoversFrames(const EurocSequence& s, const std::vector<int>& lines,
                          const fs::path& csv) {
  const std::string origin = csv.string();
  const std::vector<sensors::ImuSample>& imu = s.imu_samples;
  if (imu.empty()) fail(origin, 0, "no IMU samples (the file has no data lines)");
  const TimeNs bound = eurocImuMaxGapNs(s.imu);
  char rate[32];
  std::snprintf(rate, sizeof rate, "%g", s.imu.params.update_rate);
  const std::string rule = "; the bound is " + seconds(bound) + " (" +
                           std::to_string(static_cast<int>(kEurocImuMaxGapPeriods)) +
                           " periods of rate_hz " + rate + " in imu0/sensor.yaml)";
  const TimeNs first_frame = s.cam0_images.front().t_ns, last_frame = s.cam0_images.back().t_ns;
  if (const TimeNs late = difference(imu.front().t_ns, first_frame); late > bound) {
    fail(origin, lines.front(),
         "the IMU data start " + seconds(late) + " after the first camera frame" + rule);
  }
  if (const TimeNs early = difference(last_frame, imu.back().t_ns); early > bound) {
    fail(origin, lines.back(),
         "the IMU data end " + seconds(early) + " before the last camera frame" + rule);
  }
  for (std::size_t i = 0; i + 1 < imu.size(); ++i) {
    const TimeNs a = imu[i].t_ns, b = imu[i + 1].t_ns;
    const TimeNs gap = difference(b, a);
    if (gap > bound && b > first_frame && a < last_frame) {
      fail(origin, 0,
           "gap of " + seconds(gap) + " between lines " + std::to_string(lines[i]) + " and " +
               std::to_string(lines[i + 1]) + rule);
    }
  }
}

fs::path mav0Folder(const fs::path& dir) {
  if (fs::exists(dir / "mav0" / "cam0")) return dir / "mav0";
  if (fs::exists(dir / "cam0")) return dir;
  throw FileError(dir.string(), "not a EuRoC sequence (no mav0/cam0 folder)");
}

}  // namespace

TimeNs eurocImuMaxGapNs(const EurocImu& imu) {
  const double bound_ns = kEurocImuMaxGapPeriods * 1e9 / imu.params.update_rate;
  return bound_ns < 9e18 ? static_cast<TimeNs>(std::llround(bound_ns)) : kTimeNever;
}

EurocCamera parseEurocCameraYaml(const std::string& text, const std::string& origin) {
  const YAML::Node n = loadSensorYaml(text, origin);
  EurocCamera c;
  if (n["sensor_type"] && get<std::string>(n, "sensor_type", origin) != "camera")
    fail(origin, 0, "sensor_type is not 'camera'");
  if (get<std::string>(n, "camera_model", origin) != "pinhole")
    fail(origin, 0, "camera_model must be 'pinhole'");
  if (get<std::string>(n, "distortion_model", origin) != "radial-tangential") {
    fail(origin, 0, "distortion_model must be 'radial-tangential'");
  }
  c.T_b_c = getTransform(n, origin);
  c.rate_hz = get<double>(n, "rate_hz", origin);
  const auto res = getVector<2>(n, "resolution", origin);
  if (!(res[0] >= 1 && res[0] <= 65536 && res[1] >= 1 && res[1] <= 65536)) {
    fail(origin, n["resolution"].Mark().line + 1, "resolution must be two sizes in 1..65536 px");
  }
  c.width = static_cast<int>(res[0]);
  c.height = static_cast<int>(res[1]);
  c.intrinsics = getVector<4>(n, "intrinsics", origin);
  c.distortion = getVector<4>(n, "distortion_coefficients", origin);
  if (n["comment"]) c.comment = get<std::string>(n, "comment", origin);
  if (!(c.rate_hz > 0) || c.width <= 0 || c.height <= 0 || !(c.intrinsics[0] > 0) ||
      !(c.intrinsics[1] > 0)) {
    fail(origin, 0, "rate_hz, resolution and focal lengths must be positive");
  }
  return c;
}

EurocImu parseEurocImuYaml(const std::string& text, const std::string& origin) {
  const YAML::Node n = loadSensorYaml(text, origin);
  EurocImu imu;
  if (n["sensor_type"] && get<std::string>(n, "sensor_type", origin) != "imu")
    fail(origin, 0, "sensor_type is not 'imu'");
  imu.T_b_imu = getTransform(n, origin);
  sensors::ImuParams& p = imu.params;
  p.name = "euroc_imu";
  p.update_rate = get<double>(n, "rate_hz", origin);
  p.gyroscope_noise_density = get<double>(n, "gyroscope_noise_density", origin);
  p.gyroscope_random_walk = get<double>(n, "gyroscope_random_walk", origin);
  p.accelerometer_noise_density = get<double>(n, "accelerometer_noise_density", origin);
  p.accelerometer_random_walk = get<double>(n, "accelerometer_random_walk", origin);
  if (n["comment"]) imu.comment = get<std::string>(n, "comment", origin);
  if (!(p.update_rate > 0)) fail(origin, 0, "rate_hz must be positive");
  return imu;
}

std::string eurocCameraYaml(const EurocCamera& c) {
  std::string out = "%YAML:1.0\nsensor_type: camera\ncomment: " +
                    (c.comment.empty() ? "clbench camera" : c.comment) +
                    "\n\n# Sensor extrinsics wrt. the body-frame.\n" + transformYaml(c.T_b_c);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", c.rate_hz);
  out += std::string("\nrate_hz: ") + buf + "\nresolution: [" + std::to_string(c.width) + ", " +
         std::to_string(c.height) +
         "]\ncamera_model: pinhole\nintrinsics: " + numbers(c.intrinsics.data(), 4) +
         " #fu, fv, cu, cv\ndistortion_model: radial-tangential\ndistortion_coefficients: " +
         numbers(c.distortion.data(), 4) + "\n";
  return out;
}

std::string eurocImuYaml(const EurocImu& imu) {
  const sensors::ImuParams& p = imu.params;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "rate_hz: %.17g\n\n# inertial sensor noise model parameters (static)\n"
                "gyroscope_noise_density: %.17g     # [ rad / s / sqrt(Hz) ]\n"
                "gyroscope_random_walk: %.17g       # [ rad / s^2 / sqrt(Hz) ]\n"
                "accelerometer_noise_density: %.17g  # [ m / s^2 / sqrt(Hz) ]\n"
                "accelerometer_random_walk: %.17g    # [ m / s^3 / sqrt(Hz) ]\n",
                p.update_rate, p.gyroscope_noise_density, p.gyroscope_random_walk,
                p.accelerometer_noise_density, p.accelerometer_random_walk);
  return "%YAML:1.0\nsensor_type: imu\ncomment: " +
         (imu.comment.empty() ? "clbench imu" : imu.comment) +
         "\n\n# Sensor extrinsics wrt. the body-frame.\n" + transformYaml(imu.T_b_imu) + buf;
}

EurocSequence readEuroc(const fs::path& dir) {
  EurocSequence s;
  s.mav0 = mav0Folder(dir);
  const fs::path cam0 = s.mav0 / "cam0", cam1 = s.mav0 / "cam1", imu0 = s.mav0 / "imu0";
  s.cam0 =
      parseEurocCameraYaml(readSequenceFile(cam0 / "sensor.yaml"), (cam0 / "sensor.yaml").string());
  s.cam1 =
      parseEurocCameraYaml(readSequenceFile(cam1 / "sensor.yaml"), (cam1 / "sensor.yaml").string());
  if (s.cam1.width != s.cam0.width || s.cam1.height != s.cam0.height) {
    throw FileError((cam1 / "sensor.yaml").string(),
                    "resolution " + std::to_string(s.cam1.width) + "x" +
                        std::to_string(s.cam1.height) + " differs from cam0's " +
                        std::to_string(s.cam0.width) + "x" + std::to_string(s.cam0.height));
  }
  s.imu =
      parseEurocImuYaml(readSequenceFile(imu0 / "sensor.yaml"), (imu0 / "sensor.yaml").string());
  s.cam0_images = readImageList(cam0);
  s.cam1_images = readImageList(cam1);
  // stereo pairs share their stamps
  if (s.cam0_images.size() != s.cam1_images.size()) {
    throw FileError((cam1 / "data.csv").string(), std::to_string(s.cam1_images.size()) +
                                                      " images, cam0 has " +
                                                      std::to_string(s.cam0_images.size()));
  }
  for (std::size_t i = 0; i < s.cam0_images.size(); ++i) {
    if (s.cam0_images[i].t_ns != s.cam1_images[i].t_ns) {
      throw FileError((cam1 / "data.csv").string(),
                      "image " + std::to_string(i) + " is not stamped as cam0's (no stereo pair)");
    }
  }
  const fs::path imu_csv = imu0 / "data.csv";
  std::vector<int> imu_lines;
  forEachCsvRow(imu_csv, [&](const std::vector<std::string>& f, int line) {
    if (f.size() != 7)
      fail(imu_csv.string(), line, "expected 7 columns 'timestamp [ns], w xyz, a xyz'");
    sensors::ImuSample m;
    m.t_ns = stampField(f[0], imu_csv.string(), line);
    checkIncreasing(s.imu_samples.empty() ? 0 : s.imu_samples.back().t_ns, m.t_ns,
                    s.imu_samples.empty(), imu_csv.string(), line);
    for (int k = 0; k < 3; ++k) {
      m.gyro[k] = numberField(f[static_cast<std::size_t>(1 + k)], imu_csv.string(), line);
      m.accel[k] = numberField(f[static_cast<std::size_t>(4 + k)], imu_csv.string(), line);
    }
    s.imu_samples.push_back(m);
    imu_lines.push_back(line);
  });
  checkImuCoversFrames(s, imu_lines, imu_csv);
  const fs::path gt = s.mav0 / "state_groundtruth_estimate0";
  if (fs::exists(gt / "data.csv")) {
    Trajectory poses =
        parseEurocTrajectory(readSequenceFile(gt / "data.csv"), (gt / "data.csv").string());
    if (fs::exists(gt / "sensor.yaml")) {
      const YAML::Node n =
          loadSensorYaml(readSequenceFile(gt / "sensor.yaml"), (gt / "sensor.yaml").string());
      const SE3 T_b_s = getTransform(n, (gt / "sensor.yaml").string());
      for (StampedPose& p : poses) p.T_w_b = p.T_w_b * T_b_s.inverse();
    }
    s.ground_truth = std::move(poses);
  }
  return s;
}

sensors::Image8 readEurocImage(const EurocSequence& sequence, int camera, std::size_t index) {
  const auto& list = camera == 0 ? sequence.cam0_images : sequence.cam1_images;
  CLB_CHECK(index < list.size(), "image index ", index, " of ", list.size());
  const fs::path file =
      sequence.mav0 / (camera == 0 ? "cam0" : "cam1") / "data" / list[index].filename;
  Gray8 m = readGray8(file);
  const EurocCamera& calibration = camera == 0 ? sequence.cam0 : sequence.cam1;
  if (m.width != calibration.width || m.height != calibration.height) {
    throw FileError(file.string(),
                    "the image is " + std::to_string(m.width) + "x" + std::to_string(m.height) +
                        " px, but the resolution in " +
                        (sequence.mav0 / (camera == 0 ? "cam0" : "cam1") / "sensor.yaml").string() +
                        " is " + std::to_string(calibration.width) + "x" +
                        std::to_string(calibration.height));
  }
  return sensors::Image8{.width = m.width, .height = m.height, .pixels = std::move(m.pixels)};
}

EurocWriter::EurocWriter(const fs::path& dir, const EurocCamera& cam0, const EurocCamera& cam1,
                         const EurocImu& imu)
    : mav0_(dir / "mav0"),
      image_list_("#timestamp [ns],filename\n"),
      imu_csv_(
          "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
          "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n") {
  std::error_code ec;
  for (const char* sub : {"cam0/data", "cam1/data", "imu0"})
    fs::create_directories(mav0_ / sub, ec);
  if (ec) throw FileError(mav0_.string(), "cannot create the sequence folders: " + ec.message());
  writeFileAtomic(mav0_ / "cam0" / "sensor.yaml", eurocCameraYaml(cam0));
  writeFileAtomic(mav0_ / "cam1" / "sensor.yaml", eurocCameraYaml(cam1));
  writeFileAtomic(mav0_ / "imu0" / "sensor.yaml", eurocImuYaml(imu));
  writeFileAtomic(mav0_ / "body.yaml",
                  "%YAML:1.0\ncomment: clbench simulated robot (body = base_link)\n");
}

void EurocWriter::addFrame(TimeNs t_ns, const sensors::StereoCapture& images) {
  CLB_CHECK(!any_frame_ || t_ns > last_frame_ns_, "frame stamps increase");
  const std::string name = std::to_string(t_ns) + ".png";
  image_list_ += std::to_string(t_ns) + "," + name + "\n";
  writeFileAtomic(mav0_ / "cam0" / "data" / name, render::encodePng(images.left()));
  writeFileAtomic(mav0_ / "cam1" / "data" / name, render::encodePng(images.right()));
  last_frame_ns_ = t_ns;
  any_frame_ = true;
}

void EurocWriter::addImu(const sensors::ImuSample& m) {
  CLB_CHECK(!any_imu_ || m.t_ns > last_imu_ns_, "IMU stamps increase");
  char buf[256];
  std::snprintf(buf, sizeof buf, "%lld,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n",
                static_cast<long long>(m.t_ns), m.gyro.x(), m.gyro.y(), m.gyro.z(), m.accel.x(),
                m.accel.y(), m.accel.z());
  imu_csv_ += buf;
  last_imu_ns_ = m.t_ns;
  any_imu_ = true;
}

void EurocWriter::finish(const Trajectory& ground_truth) {
  for (const char* cam : {"cam0", "cam1"}) writeFileAtomic(mav0_ / cam / "data.csv", image_list_);
  writeFileAtomic(mav0_ / "imu0" / "data.csv", imu_csv_);
  if (ground_truth.empty()) return;
  const fs::path gt = mav0_ / "state_groundtruth_estimate0";
  std::error_code ec;
  fs::create_directories(gt, ec);
  if (ec) throw FileError(gt.string(), "cannot create the folder: " + ec.message());
  writeFileAtomic(gt / "data.csv", toEurocTrajectory(ground_truth));
  writeFileAtomic(
      gt / "sensor.yaml",
      "%YAML:1.0\nsensor_type: visual-inertial\ncomment: clbench ground truth of the body frame\n" +
          transformYaml(SE3::Identity()));
}

// ---- stereo rectification

struct StereoRectifier::Maps {
  cv::Mat map_x[2], map_y[2];
};

StereoRectifier::StereoRectifier(const EurocCamera& left, const EurocCamera& right)
    : maps_(std::make_unique<Maps>()) {
  CLB_CHECK(left.width == right.width && left.height == right.height, "stereo cameras of one size");
  auto K = [](const EurocCamera& c) {
    return cv::Matx33d(c.intrinsics[0], 0, c.intrinsics[2], 0, c.intrinsics[1], c.intrinsics[3], 0,
                       0, 1);
  };
  auto D = [](const EurocCamera& c) {
    return cv::Vec4d(c.distortion[0], c.distortion[1], c.distortion[2], c.distortion[3]);
  };
  // OpenCV's R, T map points of the first camera to the second: T_cr_cl
  const SE3 T_cr_cl = right.T_b_c.inverse() * left.T_b_c;
  cv::Matx33d R;
  cv::Vec3d T;
  for (int r = 0; r < 3; ++r) {
    T[r] = T_cr_cl.translation()[r];
    for (int c = 0; c < 3; ++c) R(r, c) = T_cr_cl.linear()(r, c);
  }
  const cv::Size size(left.width, left.height);
  cv::Mat R1, R2, P1, P2, Q;
  cv::stereoRectify(K(left), D(left), K(right), D(right), size, R, T, R1, R2, P1, P2, Q,
                    cv::CALIB_ZERO_DISPARITY, 0.0, size);
  cv::initUndistortRectifyMap(K(left), D(left), R1, P1, size, CV_32FC1, maps_->map_x[0],
                              maps_->map_y[0]);
  cv::initUndistortRectifyMap(K(right), D(right), R2, P2, size, CV_32FC1, maps_->map_x[1],
                              maps_->map_y[1]);

  camera_.name = "rectified";
  camera_.width = left.width;
  camera_.height = left.height;
  camera_.intrinsics = {P1.at<double>(0, 0), P1.at<double>(1, 1), P1.at<double>(0, 2),
                        P1.at<double>(1, 2)};
  camera_.distortion_coeffs.setZero();
  camera_.baseline = -P2.at<double>(0, 3) / P2.at<double>(0, 0);
  camera_.rate_hz = left.rate_hz;
  // R1 rotates the raw left frame into the rectified one: p_rl = R1 p_cl
  Mat3 R1e;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R1e(r, c) = R1.at<double>(r, c);
  }
  T_b_rl_ = left.T_b_c * makeSE3(Mat3(R1e.transpose()), Vec3::Zero());
}

StereoRectifier::~StereoRectifier() = default;
StereoRectifier::StereoRectifier(StereoRectifier&&) noexcept = default;
StereoRectifier& StereoRectifier::operator=(StereoRectifier&&) noexcept = default;

sensors::Image8 StereoRectifier::rectify(const sensors::Image8& raw, int camera) const {
  CLB_CHECK(camera == 0 || camera == 1, "camera 0 or 1");
  CLB_CHECK(raw.width == camera_.width && raw.height == camera_.height,
            "image of the calibrated size");
  const cv::Mat in(raw.height, raw.width, CV_8UC1, const_cast<std::uint8_t*>(raw.pixels.data()));
  cv::Mat out;
  cv::remap(in, out, maps_->map_x[camera], maps_->map_y[camera], cv::INTER_LINEAR,
            cv::BORDER_CONSTANT, 0);
  sensors::Image8 img{.width = out.cols, .height = out.rows, .pixels = {}};
  img.pixels.assign(out.datastart, out.dataend);
  return img;
}

}  // namespace clb::io
