#include "sim/scheduler.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <tuple>
#include <vector>

namespace clb::sim::internal {
namespace {

constexpr TimeNs kMs = kNsPerMs;

/// What happened, in order: "t_ms what" (the time is the source's current instant).
struct Trace {
  TimeNs now = 0;
  std::vector<std::string> lines;
  void add(const std::string& what) { lines.push_back(std::to_string(now / kMs) + " " + what); }
  /// The entries at instant `t_ms`, without their time.
  std::vector<std::string> at(TimeNs t_ms) const {
    const std::string prefix = std::to_string(t_ms) + " ";
    std::vector<std::string> out;
    for (const std::string& l : lines)
      if (l.starts_with(prefix)) out.push_back(l.substr(prefix.size()));
    return out;
  }
};

/// Initializing until its first visual result is delivered, then tracking; its estimate is
/// x = the number of results delivered so far (a result changes nothing before delivery).
class CountingEstimator final : public estimation::Estimator {
 public:
  explicit CountingEstimator(Trace& trace) : trace_(trace) {}
  bool usesImages() const override { return false; }
  void initialize(const estimation::InitialState&) override { trace_.add("initialize"); }
  void addImu(const sensors::ImuSample& m) override { imu_.push_back(m); }
  estimation::VisualResult processFrame(const estimation::StereoFrame& f,
                                        estimation::ReadyMark&) override {
    trace_.add("start " + std::to_string(f.index));
    return {.frame = f.index, .capture_ns = f.t_ns};
  }
  void deliver(const estimation::VisualResult& r) override {
    trace_.add("deliver " + std::to_string(r.frame));
    ++delivered_;
  }
  std::optional<estimation::Estimate> estimate(TimeNs t_ns) const override {
    if (delivered_ == 0) return std::nullopt;
    return estimation::Estimate{.t_ns = t_ns,
                                .T_w_b = makeSE3(Mat3::Identity(), Vec3(delivered_, 0, 0))};
  }
  estimation::EstimatorStatus status() const override {
    return delivered_ > 0 ? estimation::EstimatorStatus::kTracking
                          : estimation::EstimatorStatus::kInitializing;
  }
  const std::vector<sensors::ImuSample>& imu() const { return imu_; }

 private:
  Trace& trace_;
  int delivered_ = 0;
  std::vector<sensors::ImuSample> imu_;
};

/// A tiny source: IMU, frames and ticks at fixed periods (the first of each at 0), a truth
/// at x = `truth_x` (none when it is empty), and a tick that fails when told to.
/// The truth at a fixed place, moving along x at 1 m/s from it when `moving`.
struct FixedTruth final : estimation::TruthSource {
  double x = 0.0;
  bool moving = false;
  SE3 poseNow(TimeNs t) const override {
    return makeSE3(Mat3::Identity(), Vec3(x + (moving ? toSeconds(t) : 0.0), 0, 0));
  }
  Vec3 velocityNow(TimeNs) const override { return Vec3(moving ? 1.0 : 0.0, 0, 0); }
};

class FakeSource final : public EventSource {
 public:
  FakeSource(Trace& trace, TimeNs imu_ms, TimeNs frame_ms, TimeNs tick_ms)
      : trace_(trace), imu_ms_(imu_ms), frame_ms_(frame_ms), tick_ms_(tick_ms) {}
  std::optional<double> truth_x = 0.0;
  TimeNs fail_at_ns = kTimeNever;
  int frames = 1000;  ///< frames the source has

  std::optional<TimeNs> imuTime(std::int64_t k) const override { return k * imu_ms_ * kMs; }
  std::optional<TimeNs> frameTime(std::int64_t k) const override {
    if (k >= frames) return std::nullopt;
    return k * frame_ms_ * kMs;
  }
  std::optional<TimeNs> tickTime(std::int64_t k) const override { return k * tick_ms_ * kMs; }
  void advanceTo(TimeNs t) override {
    EXPECT_GE(t, trace_.now);
    trace_.now = t;
  }
  sensors::ImuSample imu(std::int64_t k, TimeNs t) override {
    trace_.add("imu");
    return {.t_ns = t, .gyro = Vec3(static_cast<double>(k), 0, 0)};
  }
  estimation::StereoFrame frame(std::int64_t k, TimeNs t) override {
    trace_.add("camera " + std::to_string(k));
    return {.index = k, .t_ns = t};
  }
  const estimation::TruthSource* truth() const override {
    if (!truth_x) return nullptr;
    fixed_truth_.x = *truth_x;
    return &fixed_truth_;
  }
  std::string tick(TimeNs t, const estimation::Estimate* est, const std::optional<SE3>&) override {
    trace_.add(est ? "tick x=" + std::to_string(static_cast<int>(est->T_w_b.translation().x()))
                   : "tick none");
    return t >= fail_at_ns ? "the source stops here" : "";
  }

 private:
  Trace& trace_;
  TimeNs imu_ms_, frame_ms_, tick_ms_;
  mutable FixedTruth fixed_truth_;

 public:
  bool& truthMoves() { return fixed_truth_.moving; }
};

LatencyParams constantLatency(double compute_ms, double transport_ms = 0.0) {
  LatencyParams p;
  p.model = LatencyKind::kConstant;
  p.constant_ms = compute_ms;
  p.transport_ms = transport_ms;
  return p;
}

SchedulerSettings settingsTo(TimeNs end_ms) {
  return {
      .start_ns = 0, .end_ns = end_ms * kMs, .max_estimate_error_m = 100.0, .start_text = "fake"};
}

TEST(Scheduler, RunsTheEventsOfOneInstantInTheFixedOrder) {
  // frame 0 (captured at 0) takes 10 ms, so at 10 ms: IMU sample, capture of frame 1, start
  // of frame 1, delivery of frame 0, tick; pushed in another order (the delivery at 0, the
  // start last), so the order is the kinds', not the queue's
  Trace trace;
  FakeSource source(trace, 5, 10, 5);
  CountingEstimator estimator(trace);
  EpisodeRecord rec;
  Scheduler(constantLatency(10), RandomStreams(1), settingsTo(20)).run(estimator, {}, source, rec);
  EXPECT_EQ(trace.at(10),
            (std::vector<std::string>{"imu", "camera 1", "start 1", "deliver 0", "tick x=1"}));
  EXPECT_EQ(trace.at(0),
            (std::vector<std::string>{"initialize", "imu", "camera 0", "start 0", "tick none"}));
  EXPECT_EQ(trace.at(5), (std::vector<std::string>{"imu", "tick none"}));
  // the estimator got every IMU sample up to the end, in order
  ASSERT_EQ(estimator.imu().size(), 5u);
  for (std::size_t k = 0; k < 5; ++k)
    EXPECT_EQ(estimator.imu()[k].t_ns, static_cast<TimeNs>(k) * 5 * kMs);
  EXPECT_EQ(rec.events.front(), "0.000000 start fake");
  EXPECT_EQ(rec.events.back(), "0.020000 end estimator status tracking");
  EXPECT_EQ(rec.end_ns, 20 * kMs);
}

TEST(Scheduler, DeliversAVisualResultAtItsDeliveryTimeAndNotBefore) {
  // 7 ms compute + 1 ms transport: frame 0 is delivered at 8 ms, frame 1 (20 ms) at 28 ms
  Trace trace;
  FakeSource source(trace, 5, 20, 1);
  CountingEstimator estimator(trace);
  EpisodeRecord rec;
  Scheduler(constantLatency(7, 1), RandomStreams(1), settingsTo(30))
      .run(estimator, {}, source, rec);
  ASSERT_GE(rec.frames.size(), 2u);
  EXPECT_EQ(rec.frames[0].deliver_ns, 8 * kMs);
  EXPECT_EQ(rec.frames[1].deliver_ns, 28 * kMs);
  for (TimeNs t = 0; t <= 30; ++t) {
    const std::vector<std::string> at = trace.at(t);
    ASSERT_FALSE(at.empty()) << t << " ms";
    const std::string tick = t < 8 ? "tick none" : t < 28 ? "tick x=1" : "tick x=2";
    EXPECT_EQ(at.back(), tick) << t << " ms";
    const bool delivers = std::find(at.begin(), at.end(), "deliver 0") != at.end() ||
                          std::find(at.begin(), at.end(), "deliver 1") != at.end();
    EXPECT_EQ(delivers, t == 8 || t == 28) << t << " ms";
  }
  // the estimate is valid from the first delivery: 8 .. 30 ms
  EXPECT_EQ(rec.valid_estimate_ns, 22 * kMs);
  EXPECT_EQ(rec.estimate.size(), 23u);
  EXPECT_EQ(rec.actual.size(), 31u);  // the truth at every tick
}

TEST(Scheduler, StopsAtADivergenceOrAtTheSourcesFailureAndLogsIt) {
  {
    Trace trace;
    FakeSource source(trace, 5, 10, 5);
    source.truth_x = -0.5;  // the estimate x = 1 is 1.5 m away
    CountingEstimator estimator(trace);
    EpisodeRecord rec;
    SchedulerSettings settings = settingsTo(100);
    settings.max_estimate_error_m = 1.0;
    settings.truth_name = "ground truth";
    Scheduler(constantLatency(10), RandomStreams(1), settings).run(estimator, {}, source, rec);
    EXPECT_EQ(rec.failure, "diverged: estimate more than 1.000000 m from the ground truth");
    EXPECT_EQ(rec.end_ns, 10 * kMs);  // the first valid tick
    ASSERT_EQ(rec.events.size(), 3u);
    EXPECT_EQ(rec.events[1], "0.010000 failure " + rec.failure);
    EXPECT_TRUE(trace.at(15).empty());
  }
  {
    // without truth there is nothing to diverge from; the source's tick may still stop the run
    Trace trace;
    FakeSource source(trace, 5, 10, 5);
    source.truth_x.reset();
    source.fail_at_ns = 40 * kMs;
    CountingEstimator estimator(trace);
    EpisodeRecord rec;
    Scheduler(constantLatency(10), RandomStreams(1), settingsTo(100))
        .run(estimator, {}, source, rec);
    EXPECT_EQ(rec.failure, "the source stops here");
    EXPECT_EQ(rec.end_ns, 40 * kMs);
    EXPECT_TRUE(rec.actual.empty());
    EXPECT_EQ(rec.estimate.size(), 7u);  // 10 .. 40 ms
  }
}

/// A third kind of run: a replay of what another run's observers saw, at its stamps. It is
/// one more EventSource, and the Scheduler runs it without a loop of its own.
class ReplaySource final : public EventSource {
 public:
  ReplaySource(std::vector<sensors::ImuSample> imu, std::vector<estimation::StereoFrame> frames,
               TimeNs tick_ms)
      : imu_(std::move(imu)), frames_(std::move(frames)), tick_ms_(tick_ms) {}
  std::optional<TimeNs> imuTime(std::int64_t k) const override {
    if (k >= static_cast<std::int64_t>(imu_.size())) return std::nullopt;
    return imu_[static_cast<std::size_t>(k)].t_ns;
  }
  std::optional<TimeNs> frameTime(std::int64_t k) const override {
    if (k >= static_cast<std::int64_t>(frames_.size())) return std::nullopt;
    return frames_[static_cast<std::size_t>(k)].t_ns;
  }
  std::optional<TimeNs> tickTime(std::int64_t k) const override { return k * tick_ms_ * kMs; }
  sensors::ImuSample imu(std::int64_t k, TimeNs) override {
    return imu_[static_cast<std::size_t>(k)];
  }
  estimation::StereoFrame frame(std::int64_t k, TimeNs) override {
    return frames_[static_cast<std::size_t>(k)];
  }
  const estimation::TruthSource* truth() const override { return nullptr; }
  std::string tick(TimeNs, const estimation::Estimate*, const std::optional<SE3>&) override {
    return {};
  }

 private:
  std::vector<sensors::ImuSample> imu_;
  std::vector<estimation::StereoFrame> frames_;
  TimeNs tick_ms_;
};

TEST(Scheduler, ReplaysARecordedRunThroughTheSameLoop) {
  Trace trace;
  FakeSource source(trace, 5, 10, 5);
  source.frames = 4;  // the stream ends at 30 ms
  CountingEstimator estimator(trace);
  std::vector<sensors::ImuSample> imu;
  std::vector<estimation::StereoFrame> frames;
  SchedulerSettings settings = settingsTo(60);
  settings.on_imu = [&](const sensors::ImuSample& m) { imu.push_back(m); };
  settings.on_frame = [&](const estimation::StereoFrame& f, const std::optional<SE3>&) {
    frames.push_back(f);
  };
  EpisodeRecord rec;
  Scheduler(constantLatency(10), RandomStreams(1), settings).run(estimator, {}, source, rec);
  ASSERT_EQ(frames.size(), 4u);
  ASSERT_EQ(imu.size(), 13u);

  Trace replay_trace;
  ReplaySource replay(imu, frames, 5);
  CountingEstimator replayed(replay_trace);
  EpisodeRecord again;
  Scheduler(constantLatency(10), RandomStreams(1), settingsTo(60)).run(replayed, {}, replay, again);
  // the estimator saw the same data at the same instants, so it did the same
  ASSERT_EQ(replayed.imu().size(), imu.size());
  for (std::size_t k = 0; k < imu.size(); ++k) {
    EXPECT_EQ(replayed.imu()[k].t_ns, imu[k].t_ns);
    EXPECT_EQ(replayed.imu()[k].gyro, imu[k].gyro);
  }
  EXPECT_EQ(again.events, rec.events);
  EXPECT_EQ(again.valid_estimate_ns, rec.valid_estimate_ns);
  ASSERT_EQ(again.estimate.size(), rec.estimate.size());
  for (std::size_t i = 0; i < rec.estimate.size(); ++i) {
    EXPECT_EQ(again.estimate[i].t_ns, rec.estimate[i].t_ns);
    EXPECT_EQ(again.estimate[i].T_w_b.matrix(), rec.estimate[i].T_w_b.matrix());
  }
  ASSERT_EQ(again.frames.size(), rec.frames.size());
  for (std::size_t i = 0; i < rec.frames.size(); ++i)
    EXPECT_EQ(again.frames[i].deliver_ns, rec.frames[i].deliver_ns);
  EXPECT_TRUE(again.actual.empty());  // the replay has no truth
  EXPECT_EQ(rec.actual.size(), 13u);
}

/// Reads the truth through its channel: its pose is the true pose at each frame's capture.
class TruthReader final : public estimation::Estimator, public estimation::TruthFeed {
 public:
  bool usesImages() const override { return false; }
  void setTruth(const estimation::TruthSource& truth) override {
    ++set_truth_calls;
    TruthFeed::setTruth(truth);
  }
  void captureTruth(std::int64_t frame, TimeNs t_ns, const SE3& T_w_b) override {
    captured.emplace_back(frame, t_ns, T_w_b.translation().x());
    TruthFeed::captureTruth(frame, t_ns, T_w_b);
  }
  void initialize(const estimation::InitialState&) override {
    initialized_after_truth = set_truth_calls == 1;
  }
  void addImu(const sensors::ImuSample&) override {}
  estimation::VisualResult processFrame(const estimation::StereoFrame& f,
                                        estimation::ReadyMark&) override {
    const SE3 T = takeCaptureTruth(f.index);
    started.emplace_back(f.index, T.translation().x());
    return {.frame = f.index, .capture_ns = f.t_ns, .has_pose = true, .T_w_b = T};
  }
  void deliver(const estimation::VisualResult& r) override { pose_ = r.T_w_b; }
  std::optional<estimation::Estimate> estimate(TimeNs t) const override {
    return estimation::Estimate{.t_ns = t, .T_w_b = pose_};
  }
  estimation::EstimatorStatus status() const override {
    return estimation::EstimatorStatus::kTracking;
  }
  int set_truth_calls = 0;
  bool initialized_after_truth = false;
  std::vector<std::tuple<std::int64_t, TimeNs, double>> captured;  // frame, stamp, true x
  std::vector<std::pair<std::int64_t, double>> started;            // frame, the x it got

 private:
  SE3 pose_ = SE3::Identity();
};

TEST(Scheduler, FeedsTheTruthChannelAtEachCaptureAndNotTheFrame) {
  // frames every 10 ms, 25 ms of compute with the latest-frame policy: frames wait and are
  // dropped, and a started frame gets the truth of its own capture, not of its start
  Trace trace;
  FakeSource source(trace, 5, 10, 5);
  source.truthMoves() = true;  // x = t in s
  TruthReader estimator;
  EpisodeRecord rec;
  Scheduler(constantLatency(25), RandomStreams(1), settingsTo(100)).run(estimator, {}, source, rec);
  EXPECT_EQ(estimator.set_truth_calls, 1);
  EXPECT_TRUE(estimator.initialized_after_truth);
  ASSERT_EQ(estimator.captured.size(), 11u);  // every capture, 0 .. 100 ms
  for (const auto& [frame, t, x] : estimator.captured) {
    EXPECT_EQ(t, frame * 10 * kMs);
    EXPECT_DOUBLE_EQ(x, toSeconds(t));
  }
  ASSERT_GE(estimator.started.size(), 3u);
  EXPECT_LT(estimator.started.size(), estimator.captured.size());  // some were dropped
  for (const auto& [frame, x] : estimator.started) EXPECT_DOUBLE_EQ(x, 0.01 * frame) << frame;
  // a frame that is not truth-aware gets nothing: CountingEstimator runs as before
  Trace other;
  FakeSource plain(other, 5, 10, 5);
  CountingEstimator counting(other);
  EpisodeRecord rec2;
  Scheduler(constantLatency(25), RandomStreams(1), settingsTo(100)).run(counting, {}, plain, rec2);
  EXPECT_FALSE(estimation::readsTruth(counting));
  EXPECT_TRUE(estimation::readsTruth(estimator));
}

/// Tracking from the start, its estimate at x = t (in ms, so the trace shows the stamp),
/// except while blinded: from the IMU sample at the start of a window of `blind_ms` to the
/// one at its end its status is `blind_status`, and it offers its (propagated) estimate
/// only when `offers_estimate`.
class BlindedEstimator final : public estimation::Estimator {
 public:
  std::vector<std::pair<TimeNs, TimeNs>> blind_ms{{100, 600}};
  estimation::EstimatorStatus blind_status = estimation::EstimatorStatus::kLost;
  bool offers_estimate = true;

  bool usesImages() const override { return false; }
  void initialize(const estimation::InitialState&) override {}
  void addImu(const sensors::ImuSample& m) override { imu_ns_ = m.t_ns; }
  estimation::VisualResult processFrame(const estimation::StereoFrame& f,
                                        estimation::ReadyMark&) override {
    return {.frame = f.index, .capture_ns = f.t_ns};
  }
  void deliver(const estimation::VisualResult&) override {}
  std::optional<estimation::Estimate> estimate(TimeNs t_ns) const override {
    if (blind() && !offers_estimate) return std::nullopt;
    return estimation::Estimate{
        .t_ns = t_ns,
        .T_w_b = makeSE3(Mat3::Identity(), Vec3(static_cast<double>(t_ns / kMs), 0, 0))};
  }
  estimation::EstimatorStatus status() const override {
    return blind() ? blind_status : estimation::EstimatorStatus::kTracking;
  }

 private:
  bool blind() const {
    return std::any_of(blind_ms.begin(), blind_ms.end(), [this](const auto& w) {
      return imu_ns_ >= w.first * kMs && imu_ns_ < w.second * kMs;
    });
  }
  TimeNs imu_ns_ = 0;
};

SchedulerSettings lossSettings(TimeNs end_ms, LossPolicy policy, TimeNs max_dead_reckon_ms) {
  SchedulerSettings s = settingsTo(end_ms);
  s.on_loss = policy;
  s.max_dead_reckon_ns = max_dead_reckon_ms * kMs;
  s.max_estimate_error_m = 1e9;  // the estimate's x = t in ms is no position
  return s;
}

TEST(Scheduler, DeadReckoningHandsTheSourceTheEstimateWhileLostAndCountsTheLoss) {
  // blinded from 100 to 600 ms, ticks every 10 ms: the ticks 100 .. 590 ms are the loss
  Trace trace;
  FakeSource source(trace, 5, 10, 10);
  BlindedEstimator estimator;
  EpisodeRecord rec;
  Scheduler(constantLatency(5), RandomStreams(1), lossSettings(1000, LossPolicy::kDeadReckon, 800))
      .run(estimator, {}, source, rec);
  EXPECT_EQ(rec.failure, "");
  for (TimeNs t = 0; t <= 1000; t += 10)
    EXPECT_EQ(trace.at(t).back(), "tick x=" + std::to_string(t)) << t << " ms";
  EXPECT_EQ(rec.loss.count, 1);
  EXPECT_EQ(rec.loss.lost_ns, 500 * kMs);
  EXPECT_EQ(rec.loss.longest_ns, 500 * kMs);
  EXPECT_EQ(rec.loss.dead_reckoned_ns, 500 * kMs);
  // the estimate steered on is recorded; the valid time leaves the loss out
  EXPECT_EQ(rec.estimate.size(), 101u);
  EXPECT_EQ(rec.valid_estimate_ns, (90 + 400) * kMs);
}

TEST(Scheduler, StopHandsTheSourceNothingWhileLost) {
  Trace trace;
  FakeSource source(trace, 5, 10, 10);
  BlindedEstimator estimator;
  EpisodeRecord rec;
  Scheduler(constantLatency(5), RandomStreams(1), lossSettings(1000, LossPolicy::kStop, 200))
      .run(estimator, {}, source, rec);
  EXPECT_EQ(rec.failure, "");  // the bound is dead reckoning's: a stopped robot runs on
  for (TimeNs t = 0; t <= 1000; t += 10) {
    const bool lost = t >= 100 && t < 600;
    EXPECT_EQ(trace.at(t).back(), lost ? "tick none" : "tick x=" + std::to_string(t)) << t << " ms";
  }
  EXPECT_EQ(rec.loss.count, 1);
  EXPECT_EQ(rec.loss.lost_ns, 500 * kMs);
  EXPECT_EQ(rec.loss.dead_reckoned_ns, 0);
  EXPECT_EQ(rec.estimate.size(), 51u);
}

TEST(Scheduler, ALossLongerThanTheBoundIsANavigationFailure) {
  Trace trace;
  FakeSource source(trace, 5, 10, 10);
  BlindedEstimator estimator;
  estimator.blind_ms = {{100, 5000}};
  EpisodeRecord rec;
  Scheduler(constantLatency(5), RandomStreams(1), lossSettings(1000, LossPolicy::kDeadReckon, 300))
      .run(estimator, {}, source, rec);
  // dead-reckoned at 100 .. 400 ms; the tick at 410 ms is lost for more than 300 ms
  EXPECT_EQ(rec.failure,
            "navigation failure: dead reckoning for more than 0.300 s (lost since "
            "0.100 s)");
  EXPECT_EQ(trace.at(400).back(), "tick x=400");
  EXPECT_EQ(trace.at(410).back(), "tick none");
  EXPECT_TRUE(trace.at(420).empty());
  EXPECT_EQ(rec.end_ns, 410 * kMs);
  EXPECT_EQ(rec.events[1], "0.410000 failure " + rec.failure);
  EXPECT_EQ(rec.loss.count, 1);
  EXPECT_EQ(rec.loss.longest_ns, 310 * kMs);
  EXPECT_EQ(rec.loss.dead_reckoned_ns, 310 * kMs);  // the command of 400 ms ran to 410 ms
}

TEST(Scheduler, DeadReckoningNeedsAnEstimateOfAnEstimatorThatHasNotDiverged) {
  for (const bool diverged : {false, true}) {
    SCOPED_TRACE(diverged ? "diverged" : "no estimate while lost");
    Trace trace;
    FakeSource source(trace, 5, 10, 10);
    BlindedEstimator estimator;
    if (diverged) {
      estimator.blind_status = estimation::EstimatorStatus::kDiverged;
    } else {
      estimator.offers_estimate = false;
    }
    EpisodeRecord rec;
    Scheduler(constantLatency(5), RandomStreams(1),
              lossSettings(1000, LossPolicy::kDeadReckon, 200))
        .run(estimator, {}, source, rec);
    // the robot stops as with `stop`, and no bound ends the run
    EXPECT_EQ(rec.failure, "");
    EXPECT_EQ(trace.at(300).back(), "tick none");
    EXPECT_EQ(trace.at(600).back(), "tick x=600");
    EXPECT_EQ(rec.loss.count, 1);
    EXPECT_EQ(rec.loss.lost_ns, 500 * kMs);
    EXPECT_EQ(rec.loss.dead_reckoned_ns, 0);
  }
}

TEST(Scheduler, CountsEachLossAndTheLossAtTheEnd) {
  // lost at 100 .. 190 ms, tracking again, lost from 500 ms to the last tick (1000 ms)
  Trace trace;
  FakeSource source(trace, 5, 10, 10);
  BlindedEstimator estimator;
  estimator.blind_ms = {{100, 200}, {500, 5000}};
  EpisodeRecord rec;
  Scheduler(constantLatency(5), RandomStreams(1), lossSettings(1000, LossPolicy::kDeadReckon, 800))
      .run(estimator, {}, source, rec);
  EXPECT_EQ(rec.failure, "");
  EXPECT_EQ(rec.loss.count, 2);
  EXPECT_EQ(rec.loss.lost_ns, (100 + 500) * kMs);
  EXPECT_EQ(rec.loss.longest_ns, 500 * kMs);
  EXPECT_EQ(rec.loss.dead_reckoned_ns, (100 + 500) * kMs);
}

}  // namespace
}  // namespace clb::sim::internal
