#include "clbench/estimation/sliding_window/window.hpp"

#include <deque>
#include <map>
#include <optional>
#include <set>

#include <Eigen/SVD>

#include "clbench/core/error.hpp"
#include "estimation/sliding_window/factors.hpp"

namespace clb::estimation::sliding_window {

using internal::ImuResidual;
using internal::MarginalFactor;
using internal::PriorCost;
using internal::ReprojectionCost;
using internal::StereoResidual;

void WindowParams::visit(config::Visitor& v) {
  using config::atLeast;
  using config::positive;
  v.field("window_size", window_size,
          {.doc = "keyframes kept besides the newest frame", .rule = config::inRange(2, 30)});
  v.field(
      "max_iterations", max_iterations,
      {.doc = "Ceres iterations per frame (caps the latency)", .rule = config::inRange(1, 100)});
  v.field("linear_solver", linear_solver,
          {.doc = "Ceres linear solver: dense_schur or sparse_schur",
           .rule = config::oneOf({"dense_schur", "sparse_schur"})});
  v.field("pixel_sigma_px", pixel_sigma_px,
          {.unit = "px", .doc = "reprojection noise", .rule = positive()});
  v.field("huber_sigmas", huber_sigmas,
          {.doc = "Huber kernel width in reprojection sigmas", .rule = positive()});
  v.field("min_parallax_px", min_parallax_px,
          {.unit = "px",
           .doc = "mean parallax that makes the second-newest frame a keyframe",
           .rule = atLeast(0)});
  v.field("min_tracked", min_tracked,
          {.doc = "fewer tracks common to the last two frames also make a keyframe",
           .rule = atLeast(0)});
  v.field("max_keyframe_interval_s", max_keyframe_interval_s,
          {.unit = "s", .doc = "a keyframe at least this often", .rule = positive()});
  v.field("min_depth_m", min_depth_m,
          {.unit = "m", .doc = "nearer triangulations are rejected", .rule = positive()});
  v.field("max_depth_m", max_depth_m,
          {.unit = "m", .doc = "farther triangulations are rejected", .rule = positive()});
  v.field("outlier_px", outlier_px,
          {.unit = "px",
           .doc = "tracks with a larger reprojection error after the solve are dropped",
           .rule = positive()});
  v.field("bias_repropagate_ba", bias_repropagate_ba,
          {.unit = "m/s^2",
           .doc = "accelerometer bias change that re-integrates a preintegration",
           .rule = positive()});
  v.field("bias_repropagate_bg", bias_repropagate_bg,
          {.unit = "rad/s",
           .doc = "gyro bias change that re-integrates a preintegration",
           .rule = positive()});
  v.field("initial_sigma_p", initial_sigma_p,
          {.unit = "m", .doc = "prior on the first frame's position", .rule = positive()});
  v.field("initial_sigma_q", initial_sigma_q,
          {.unit = "rad", .doc = "prior on the first frame's orientation", .rule = positive()});
  v.field("initial_sigma_v", initial_sigma_v,
          {.unit = "m/s", .doc = "prior on the first frame's velocity", .rule = positive()});
  v.field("initial_sigma_ba", initial_sigma_ba,
          {.unit = "m/s^2",
           .doc = "prior on the first frame's accelerometer bias",
           .rule = positive()});
  v.field("initial_sigma_bg", initial_sigma_bg,
          {.unit = "rad/s", .doc = "prior on the first frame's gyro bias", .rule = positive()});
  v.require(min_depth_m < max_depth_m, "max_depth_m", "must exceed min_depth_m");
}

namespace {

struct Frame {
  std::int64_t id = 0;
  TimeNs t_ns = 0;
  double pose[kPoseSize] = {0, 0, 0, 0, 0, 0, 1};
  double sb[kSpeedBiasSize] = {};
  std::unique_ptr<Preintegration> preint;  // from the previous frame; null for the first

  NavState state() const {
    NavState s;
    s.t_ns = t_ns;
    s.p_w = Eigen::Map<const Vec3>(pose);
    s.q_w_i = Eigen::Map<const Quat>(pose + 3);
    s.v_w = Eigen::Map<const Vec3>(sb);
    s.b_a = Eigen::Map<const Vec3>(sb + 3);
    s.b_g = Eigen::Map<const Vec3>(sb + 6);
    return s;
  }
  void set(const NavState& s) {
    Eigen::Map<Vec3>{pose} = s.p_w;
    Eigen::Map<Quat>{pose + 3} = s.q_w_i.normalized();
    Eigen::Map<Vec3>{sb} = s.v_w;
    Eigen::Map<Vec3>{sb + 3} = s.b_a;
    Eigen::Map<Vec3>{sb + 6} = s.b_g;
  }
  SE3 T_w_i() const {
    return makeSE3(Quat(Eigen::Map<const Quat>(pose + 3)), Vec3(Eigen::Map<const Vec3>(pose)));
  }
};

struct Observation {
  std::int64_t frame = 0;
  Vec2 left, right;
  bool has_right = false;
};

/// A feature track: its observations in the window (the first is the anchor) and its
/// inverse depth in the anchor's left camera.
struct Track {
  std::vector<Observation> obs;
  double rho = 0.0;
  bool valid = false;
};

struct ImuReading {
  TimeNs t_ns;
  Vec3 gyro, accel;
};

/// Linear triangulation of a point seen at normalized `a` in camera A and `b` in camera
/// B (x_B = R x_A + t); returns the point in A.
Vec3 triangulate(const Vec2& a, const Vec2& b, const Mat3& R, const Vec3& t) {
  Eigen::Matrix<double, 3, 4> P1 = Eigen::Matrix<double, 3, 4>::Zero();
  P1.leftCols<3>().setIdentity();
  Eigen::Matrix<double, 3, 4> P2;
  P2.leftCols<3>() = R;
  P2.col(3) = t;
  Eigen::Matrix4d A;
  A.row(0) = a.x() * P1.row(2) - P1.row(0);
  A.row(1) = a.y() * P1.row(2) - P1.row(1);
  A.row(2) = b.x() * P2.row(2) - P2.row(0);
  A.row(3) = b.y() * P2.row(2) - P2.row(1);
  const Eigen::JacobiSVD<Eigen::Matrix4d> svd(A, Eigen::ComputeFullV);
  const Eigen::Vector4d X = svd.matrixV().col(3);
  if (std::abs(X(3)) < 1e-12) return Vec3(0, 0, -1);
  return X.head<3>() / X(3);
}

}  // namespace

/// The factors of one problem (or one marginalization), owned together.
struct FactorSet {
  std::vector<std::unique_ptr<ceres::CostFunction>> costs;
  std::vector<std::unique_ptr<ceres::LossFunction>> losses;
  std::vector<MarginalFactor> factors;
  void add(ceres::CostFunction* cost, ceres::LossFunction* loss, std::vector<double*> blocks,
           std::vector<bool> pose) {
    costs.emplace_back(cost);
    if (loss != nullptr) losses.emplace_back(loss);
    factors.push_back({cost, loss, std::move(blocks), std::move(pose)});
  }
};

struct SlidingWindow::Impl {
  WindowParams params;
  ImuNoise noise;
  double gravity;
  double focal_px;
  SE3 T_i_cl, T_i_cr, T_cr_cl;
  internal::PoseManifold manifold;

  bool started = false;
  NavState start_state;
  std::deque<std::unique_ptr<Frame>> frames;
  std::int64_t next_frame_id = 0;
  std::map<std::uint64_t, Track> tracks;
  std::set<std::uint64_t> rejected;
  std::unique_ptr<PriorCost> prior;
  std::deque<ImuReading> imu;
  std::optional<ImuReading> last_used;  // the latest reading consumed
  TimeNs last_frame_ns = 0;
  bool keyframe = true;
  WindowStats stats;

  Impl(const WindowParams& p, const ImuNoise& n, double g, double f, const SE3& cl, const SE3& cr)
      : params(p),
        noise(n),
        gravity(g),
        focal_px(f),
        T_i_cl(cl),
        T_i_cr(cr),
        T_cr_cl(cr.inverse() * cl) {}

  double sqrtInfo() const { return focal_px / params.pixel_sigma_px; }

  Frame* frameById(std::int64_t id) const {
    for (const auto& f : frames) {
      if (f->id == id) return f.get();
    }
    return nullptr;
  }

  // ---------------------------------------------------------------- IMU
  std::unique_ptr<Preintegration> integrate(TimeNs t0, TimeNs t1, const NavState& base) {
    auto p = std::make_unique<Preintegration>(noise, base.b_a, base.b_g);
    TimeNs cur = t0;
    for (const ImuReading& m : imu) {
      if (cur >= t1) break;
      if (m.t_ns <= cur) continue;
      const TimeNs end = std::min(m.t_ns, t1);
      p->integrate(toSeconds(end - cur), m.gyro, m.accel);
      cur = end;
    }
    if (cur < t1) {
      // the reading covering the rest has not arrived: hold the latest one
      const std::optional<ImuReading> latest =
          !imu.empty() ? std::optional<ImuReading>(imu.back()) : last_used;
      if (latest) {
        p->integrate(toSeconds(t1 - cur), latest->gyro, latest->accel);
      } else {
        p->integrate(toSeconds(t1 - cur), base.b_g,
                     base.q_w_i.conjugate() * Vec3(0, 0, gravity) + base.b_a);
      }
    }
    while (!imu.empty() && imu.front().t_ns <= t1) {
      last_used = imu.front();
      imu.pop_front();
    }
    return p;
  }

  // ---------------------------------------------------------------- factors
  void addImuFactor(Frame& a, Frame& b, FactorSet& set) const {
    if (!b.preint || b.preint->dt() <= 0.0) return;
    auto* cost = new ceres::AutoDiffCostFunction<ImuResidual, 15, 7, 9, 7, 9>(
        new ImuResidual(b.preint.get(), gravity));
    set.add(cost, nullptr, {a.pose, a.sb, b.pose, b.sb}, {true, false, true, false});
  }

  /// True when the track takes part: a valid depth and observations in two frames.
  bool usable(const Track& t) const { return t.valid && t.obs.size() >= 2; }

  void addTrackFactors(Track& t, FactorSet& set) const {
    const Observation& a = t.obs.front();
    Frame* fa = frameById(a.frame);
    if (fa == nullptr) return;
    const double s = sqrtInfo();
    if (a.has_right) {
      auto* cost = new ceres::AutoDiffCostFunction<StereoResidual, 2, 1>(
          new StereoResidual{a.left, a.right, T_cr_cl, s});
      set.add(cost, new ceres::HuberLoss(params.huber_sigmas), {&t.rho}, {false});
    }
    for (std::size_t k = 1; k < t.obs.size(); ++k) {
      const Observation& o = t.obs[k];
      Frame* fb = frameById(o.frame);
      auto* left = new ReprojectionCost(Reprojection{a.left, o.left, T_i_cl, T_i_cl, s});
      set.add(left, new ceres::HuberLoss(params.huber_sigmas), {fa->pose, fb->pose, &t.rho},
              {true, true, false});
      if (o.has_right) {
        auto* right = new ReprojectionCost(Reprojection{a.left, o.right, T_i_cl, T_i_cr, s});
        set.add(right, new ceres::HuberLoss(params.huber_sigmas), {fa->pose, fb->pose, &t.rho},
                {true, true, false});
      }
    }
  }

  /// Largest reprojection error (px) of a track at the current estimate.
  double maxErrorPx(Track& t) const {
    FactorSet set;
    addTrackFactors(t, set);
    double worst = 0.0;
    for (const MarginalFactor& f : set.factors) {
      double r[2];
      f.cost->Evaluate(f.blocks.data(), r, nullptr);
      worst = std::max(worst, std::hypot(r[0], r[1]) * params.pixel_sigma_px);
    }
    return worst;
  }

  // ---------------------------------------------------------------- landmarks
  void triangulateTracks() {
    for (auto& [id, t] : tracks) {
      if (t.valid) continue;
      const Observation& a = t.obs.front();
      Vec3 p = Vec3(0, 0, -1);
      if (a.has_right) {
        p = triangulate(a.left, a.right, T_cr_cl.linear(), T_cr_cl.translation());
      } else if (t.obs.size() >= 2) {
        const Frame* fa = frameById(a.frame);
        const Frame* fb = frameById(t.obs.back().frame);
        const SE3 T_cb_ca = (fb->T_w_i() * T_i_cl).inverse() * (fa->T_w_i() * T_i_cl);
        p = triangulate(a.left, t.obs.back().left, T_cb_ca.linear(), T_cb_ca.translation());
        // a mono triangulation needs a baseline; without one its depth is unreliable
        if ((T_cb_ca.translation().norm()) < 0.05 * std::max(p.z(), 0.0)) p = Vec3(0, 0, -1);
      }
      if (p.z() >= params.min_depth_m && p.z() <= params.max_depth_m) {
        t.rho = 1.0 / p.z();
        t.valid = true;
      }
    }
  }

  /// Removes frame `f`'s observations; tracks anchored there move to their next frame.
  void removeObservations(const Frame& f) {
    for (auto it = tracks.begin(); it != tracks.end();) {
      Track& t = it->second;
      const auto o = std::find_if(t.obs.begin(), t.obs.end(),
                                  [&](const Observation& x) { return x.frame == f.id; });
      if (o == t.obs.end()) {
        ++it;
        continue;
      }
      if (o == t.obs.begin() && t.obs.size() >= 2 && t.valid) {
        const Frame* next = frameById(t.obs[1].frame);
        const Vec3 p_w = f.T_w_i() * T_i_cl * (Vec3(o->left.x(), o->left.y(), 1.0) / t.rho);
        const Vec3 p_c = (next->T_w_i() * T_i_cl).inverse() * p_w;
        t.valid = p_c.z() >= params.min_depth_m && p_c.z() <= params.max_depth_m;
        if (t.valid) t.rho = 1.0 / p_c.z();
      } else if (o == t.obs.begin()) {
        t.valid = false;
      }
      t.obs.erase(o);
      it = t.obs.empty() ? tracks.erase(it) : std::next(it);
    }
  }

  // ---------------------------------------------------------------- keyframes
  void decideKeyframe() {
    const std::size_t n = frames.size();
    keyframe = true;
    if (n < 3) return;
    const Frame& a = *frames[n - 3];
    const Frame& b = *frames[n - 2];
    int common = 0;
    double parallax = 0.0;
    for (const auto& [id, t] : tracks) {
      const Observation* oa = nullptr;
      const Observation* ob = nullptr;
      for (const Observation& o : t.obs) {
        if (o.frame == a.id) oa = &o;
        if (o.frame == b.id) ob = &o;
      }
      if (oa == nullptr || ob == nullptr) continue;
      ++common;
      parallax += (ob->left - oa->left).norm() * focal_px;
    }
    if (common > 0) parallax /= common;
    keyframe = common < params.min_tracked || parallax >= params.min_parallax_px ||
               toSeconds(b.t_ns - a.t_ns) >= params.max_keyframe_interval_s;
  }

  // ---------------------------------------------------------------- marginalization
  void setPrior(internal::MarginalResult r) {
    if (r.kept.empty() || r.prior.r0.size() == 0) {
      prior.reset();
      return;
    }
    prior = std::make_unique<PriorCost>(std::move(r.kept), std::move(r.prior));
  }

  void addPrior(FactorSet& set) const {
    if (!prior) return;
    std::vector<double*> blocks;
    std::vector<bool> pose;
    for (const PriorBlock& b : prior->blocks()) {
      blocks.push_back(b.address);
      pose.push_back(b.pose);
    }
    set.add(new PriorCost(prior->blocks(), prior->prior()), nullptr, blocks, pose);
  }

  bool priorUses(const double* block) const {
    if (!prior) return false;
    for (const PriorBlock& b : prior->blocks()) {
      if (b.address == block) return true;
    }
    return false;
  }

  void marginalizeOldest() {
    Frame& f0 = *frames[0];
    Frame& f1 = *frames[1];
    FactorSet set;
    addPrior(set);
    addImuFactor(f0, f1, set);
    std::vector<double*> drop{f0.pose, f0.sb};
    for (auto& [id, t] : tracks) {
      if (!usable(t) || t.obs.front().frame != f0.id) continue;
      addTrackFactors(t, set);
      drop.push_back(&t.rho);
    }
    setPrior(internal::marginalizeFactors(set.factors, drop));
    removeObservations(f0);
    frames.pop_front();
  }

  void dropSecondNewest() {
    const std::size_t n = frames.size();
    Frame& fs = *frames[n - 2];
    Frame& fn = *frames[n - 1];
    std::vector<double*> drop;
    if (priorUses(fs.pose)) drop.push_back(fs.pose);
    if (priorUses(fs.sb)) drop.push_back(fs.sb);
    if (!drop.empty()) {
      FactorSet set;
      addPrior(set);
      setPrior(internal::marginalizeFactors(set.factors, drop));
    }
    if (fs.preint && fn.preint) {
      fs.preint->append(*fn.preint);
      fn.preint = std::move(fs.preint);
    }
    removeObservations(fs);
    frames.erase(frames.begin() + static_cast<std::ptrdiff_t>(n - 2));
  }
};

SlidingWindow::SlidingWindow(const WindowParams& params, const ImuNoise& noise, double gravity,
                             double focal_px, const SE3& T_i_cl, const SE3& T_i_cr)
    : impl_(std::make_unique<Impl>(params, noise, gravity, focal_px, T_i_cl, T_i_cr)) {}

SlidingWindow::~SlidingWindow() = default;

void SlidingWindow::start(const NavState& s) {
  Impl& m = *impl_;
  m.started = true;
  m.start_state = s;
  m.last_frame_ns = s.t_ns;
  m.frames.clear();
  m.tracks.clear();
  m.prior.reset();
  while (!m.imu.empty() && m.imu.front().t_ns <= s.t_ns) {
    m.last_used = m.imu.front();
    m.imu.pop_front();
  }
}

bool SlidingWindow::started() const { return impl_->started; }

void SlidingWindow::addImu(TimeNs t_ns, const Vec3& gyro, const Vec3& accel) {
  Impl& m = *impl_;
  CLB_CHECK(m.imu.empty() || t_ns > m.imu.back().t_ns, "IMU stamps must increase");
  m.imu.push_back({t_ns, gyro, accel});
}

Mat3 SlidingWindow::beginFrame(TimeNs t_ns) {
  Impl& m = *impl_;
  CLB_CHECK(m.started, "beginFrame before start");
  CLB_CHECK(m.frames.empty() ? t_ns >= m.last_frame_ns : t_ns > m.last_frame_ns,
            "frame times must increase");
  const NavState base = m.frames.empty() ? m.start_state : m.frames.back()->state();
  auto frame = std::make_unique<Frame>();
  frame->id = m.next_frame_id++;
  frame->t_ns = t_ns;
  Mat3 dR = Mat3::Identity();
  NavState s = base;
  if (t_ns > m.last_frame_ns) {
    std::unique_ptr<Preintegration> p = m.integrate(m.last_frame_ns, t_ns, base);
    s = predict(base, *p, m.gravity);
    dR = p->gamma().toRotationMatrix();
    if (!m.frames.empty()) frame->preint = std::move(p);
  }
  s.t_ns = t_ns;
  frame->set(s);
  if (m.frames.empty()) {
    // the start prior: the given state with the configured sigmas
    const WindowParams& q = m.params;
    Eigen::VectorXd sig(15);
    sig << Vec3::Constant(q.initial_sigma_p), Vec3::Constant(q.initial_sigma_q),
        Vec3::Constant(q.initial_sigma_v), Vec3::Constant(q.initial_sigma_ba),
        Vec3::Constant(q.initial_sigma_bg);
    LinearPrior lp{Eigen::MatrixXd(sig.cwiseInverse().asDiagonal()), Eigen::VectorXd::Zero(15)};
    std::vector<PriorBlock> blocks{
        {frame->pose, true, std::vector<double>(frame->pose, frame->pose + kPoseSize)},
        {frame->sb, false, std::vector<double>(frame->sb, frame->sb + kSpeedBiasSize)}};
    m.prior = std::make_unique<PriorCost>(std::move(blocks), std::move(lp));
  }
  m.frames.push_back(std::move(frame));
  m.last_frame_ns = t_ns;
  return dR;
}

NavState SlidingWindow::optimize(const std::vector<WindowObservation>& observations) {
  Impl& m = *impl_;
  CLB_CHECK(!m.frames.empty(), "optimize before beginFrame");
  Frame& newest = *m.frames.back();
  for (const WindowObservation& o : observations) {
    if (m.rejected.count(o.id) > 0) continue;
    Track& t = m.tracks[o.id];
    t.obs.push_back({newest.id, o.left, o.right, o.has_right});
  }
  m.decideKeyframe();
  // bias linearization points that moved too far: integrate again
  for (std::size_t k = 1; k < m.frames.size(); ++k) {
    Frame& f = *m.frames[k];
    if (!f.preint) continue;
    const NavState s = m.frames[k - 1]->state();
    if ((s.b_a - f.preint->linearizationBa()).norm() > m.params.bias_repropagate_ba ||
        (s.b_g - f.preint->linearizationBg()).norm() > m.params.bias_repropagate_bg) {
      f.preint->repropagate(s.b_a, s.b_g);
    }
  }
  m.triangulateTracks();

  FactorSet set;
  m.addPrior(set);
  for (std::size_t k = 1; k < m.frames.size(); ++k)
    m.addImuFactor(*m.frames[k - 1], *m.frames[k], set);
  int landmarks = 0;
  for (auto& [id, t] : m.tracks) {
    if (!m.usable(t)) continue;
    m.addTrackFactors(t, set);
    ++landmarks;
  }
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  for (const auto& f : m.frames) {
    problem.AddParameterBlock(f->pose, kPoseSize, &m.manifold);
    problem.AddParameterBlock(f->sb, kSpeedBiasSize);
  }
  for (const MarginalFactor& f : set.factors) problem.AddResidualBlock(f.cost, f.loss, f.blocks);
  ceres::Solver::Options so;
  so.linear_solver_type =
      m.params.linear_solver == "sparse_schur" ? ceres::SPARSE_SCHUR : ceres::DENSE_SCHUR;
  so.trust_region_strategy_type = ceres::DOGLEG;
  so.max_num_iterations = m.params.max_iterations;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);

  m.stats = {};
  m.stats.frames = static_cast<int>(m.frames.size());
  m.stats.landmarks = landmarks;
  m.stats.iterations = static_cast<int>(summary.iterations.size());
  // outliers: implausible depths or large reprojection errors
  for (auto it = m.tracks.begin(); it != m.tracks.end();) {
    Track& t = it->second;
    if (m.usable(t) && (t.rho < 1.0 / m.params.max_depth_m || t.rho > 1.0 / m.params.min_depth_m ||
                        m.maxErrorPx(t) > m.params.outlier_px)) {
      m.rejected.insert(it->first);
      it = m.tracks.erase(it);
      ++m.stats.outliers;
    } else {
      ++it;
    }
  }
  m.stats.keyframe = m.keyframe;
  return newest.state();
}

void SlidingWindow::slide() {
  Impl& m = *impl_;
  if (m.frames.size() < static_cast<std::size_t>(m.params.window_size) + 1) return;
  if (m.keyframe) {
    m.marginalizeOldest();
  } else {
    m.dropSecondNewest();
  }
}

const WindowStats& SlidingWindow::stats() const { return impl_->stats; }

std::vector<NavState> SlidingWindow::states() const {
  std::vector<NavState> out;
  for (const auto& f : impl_->frames) out.push_back(f->state());
  return out;
}

}  // namespace clb::estimation::sliding_window
