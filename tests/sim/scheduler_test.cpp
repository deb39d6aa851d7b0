#include "sim/scheduler.hpp"

#include "clbench/core/files.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <memory>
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

/// A scripted estimator with a mapping resource: each frame asks for a keyframe (a job)
/// unless, with `declines_while_busy`, the mapping resource is busy. The "map" is a
/// version: a job reads it when it runs and bumps it on commit, so a frame shows which
/// jobs it can see. Its trace says when each frame started, what it found, and when each
/// job ran and was committed.
class MappingEstimator final : public estimation::Estimator {
 public:
  explicit MappingEstimator(Trace& trace) : trace_(trace) {}
  bool declines_while_busy = true;
  TimeNs burn_cpu_ns = 0;  ///< CPU time each job's run spends (for a measured span)

  bool usesImages() const override { return false; }
  void initialize(const estimation::InitialState&) override {}
  void addImu(const sensors::ImuSample&) override {}
  estimation::VisualResult processFrame(const estimation::StereoFrame& f,
                                        estimation::ReadyMark& mark) override {
    const bool busy = mark.mappingBusy();
    trace_.add("start " + std::to_string(f.index) + " busy=" + std::to_string(busy) +
               " map=" + std::to_string(map_version_));
    mark.ready();
    if (!busy || !declines_while_busy) mark.startMapping(std::make_unique<Job>(*this, f.index));
    return {.frame = f.index, .capture_ns = f.t_ns};
  }
  void deliver(const estimation::VisualResult& r) override {
    trace_.add("deliver " + std::to_string(r.frame));
  }
  std::optional<estimation::Estimate> estimate(TimeNs t_ns) const override {
    return estimation::Estimate{.t_ns = t_ns};
  }
  estimation::EstimatorStatus status() const override {
    return estimation::EstimatorStatus::kTracking;
  }

 private:
  class Job final : public estimation::MappingJob {
   public:
    Job(MappingEstimator& e, std::int64_t frame) : e_(e), frame_(frame) {}
    void run() override {
      seen_ = e_.map_version_;
      e_.trace_.add("run " + std::to_string(frame_) + " on map=" + std::to_string(seen_));
      const TimeNs t0 = threadCpuTimeNs();
      volatile double x = 0.0;
      while (threadCpuTimeNs() - t0 < e_.burn_cpu_ns) x = x + 1.0;
    }
    void commit() override {
      e_.map_version_ = seen_ + 1;
      e_.trace_.add("commit " + std::to_string(frame_));
    }

   private:
    MappingEstimator& e_;
    std::int64_t frame_;
    int seen_ = -1;
  };
  Trace& trace_;
  int map_version_ = 0;
};

LatencyParams mappingLatency(double compute_ms, double mapping_ms) {
  LatencyParams p = constantLatency(compute_ms);
  p.mapping_ms = mapping_ms;
  return p;
}

bool contains(const std::vector<std::string>& lines, const std::string& line) {
  return std::find(lines.begin(), lines.end(), line) != lines.end();
}

TEST(MappingResource, ALongMappingSpanDelaysNeitherTheNextFrameNorItsDelivery) {
  // frames every 10 ms, 4 ms of tracking, 25 ms of mapping: frame 0's job runs 4 .. 29 ms
  Trace trace;
  FakeSource source(trace, 5, 10, 5);
  MappingEstimator estimator(trace);
  EpisodeRecord rec;
  Scheduler(mappingLatency(4, 25), RandomStreams(1), settingsTo(70))
      .run(estimator, {}, source, rec);
  // every frame starts at its capture and is delivered 4 ms later: the mapping span is not
  // on the tracking path
  ASSERT_EQ(rec.frames.size(), 8u);
  for (const FrameTiming& t : rec.frames) {
    EXPECT_EQ(t.start_ns, t.capture_ns) << t.frame;
    EXPECT_EQ(t.deliver_ns, t.capture_ns + 4 * kMs) << t.frame;
    EXPECT_EQ(t.free_ns, t.capture_ns + 4 * kMs) << t.frame;
  }
  EXPECT_TRUE(contains(trace.at(4), "run 0 on map=0"));
  EXPECT_TRUE(contains(trace.at(29), "commit 0"));
  // the map update is visible only to frames that start after the span
  EXPECT_TRUE(contains(trace.at(10), "start 1 busy=1 map=0"));
  EXPECT_TRUE(contains(trace.at(20), "start 2 busy=1 map=0"));
  EXPECT_TRUE(contains(trace.at(30), "start 3 busy=0 map=1"));
  // frames 1 and 2 declined their keyframes while mapping was busy; frame 3 made the next
  EXPECT_EQ(rec.frames[0].mapping_start_ns, 4 * kMs);
  EXPECT_EQ(rec.frames[0].mapping_end_ns, 29 * kMs);
  EXPECT_EQ(rec.frames[0].mappingNs(), 25 * kMs);
  EXPECT_EQ(rec.frames[1].mapping_start_ns, -1);
  EXPECT_EQ(rec.frames[2].mapping_start_ns, -1);
  EXPECT_EQ(rec.frames[3].mapping_start_ns, 34 * kMs);
  EXPECT_TRUE(contains(trace.at(60), "start 6 busy=0 map=2"));
}

TEST(MappingResource, AJobHandedOverWhileMappingIsBusyWaitsForIt) {
  // every frame hands a job: frame 1's (handed at 14 ms) waits for frame 0's commit at
  // 29 ms and then runs on the map that commit made
  Trace trace;
  FakeSource source(trace, 5, 10, 5);
  MappingEstimator estimator(trace);
  estimator.declines_while_busy = false;
  EpisodeRecord rec;
  Scheduler(mappingLatency(4, 25), RandomStreams(1), settingsTo(60))
      .run(estimator, {}, source, rec);
  EXPECT_EQ(trace.at(29), (std::vector<std::string>{"commit 0", "run 1 on map=1"}));
  EXPECT_EQ(rec.frames[1].mapping_start_ns, 29 * kMs);
  EXPECT_EQ(rec.frames[2].mapping_start_ns, 54 * kMs);
  EXPECT_EQ(rec.frames[3].mapping_start_ns, -1);  // still waiting at the end
  for (const FrameTiming& t : rec.frames) EXPECT_EQ(t.start_ns, t.capture_ns) << t.frame;
}

TEST(MappingResource, ACommitAndAJobStartComeBeforeAFrameStartingAtTheSameInstant) {
  // 10 ms of tracking on frames every 10 ms and 10 ms of mapping: frame 0's job runs
  // 10 .. 20 ms; at 10 ms it starts before frame 1 (which finds mapping busy), at 20 ms
  // its commit comes before frame 2 (which sees it, finds mapping free and hands a job)
  Trace trace;
  FakeSource source(trace, 5, 10, 5);
  MappingEstimator estimator(trace);
  EpisodeRecord rec;
  Scheduler(mappingLatency(10, 10), RandomStreams(1), settingsTo(30))
      .run(estimator, {}, source, rec);
  EXPECT_EQ(trace.at(10),
            (std::vector<std::string>{"imu", "camera 1", "run 0 on map=0", "start 1 busy=1 map=0",
                                      "deliver 0", "tick x=0"}));
  EXPECT_EQ(trace.at(20),
            (std::vector<std::string>{"imu", "camera 2", "commit 0", "start 2 busy=0 map=1",
                                      "deliver 1", "tick x=0"}));
}

TEST(MappingResource, AModelledRunGivesTheSameBytesTwiceAndItsTraceReplaysIt) {
  auto run = [](const LatencyParams& latency, std::vector<std::string>& lines) {
    Trace trace;
    FakeSource source(trace, 5, 10, 5);
    MappingEstimator estimator(trace);
    EpisodeRecord rec;
    Scheduler(latency, RandomStreams(7), settingsTo(200)).run(estimator, {}, source, rec);
    lines = trace.lines;
    return latencyCsv(rec.frames);
  };
  LatencyParams distribution = mappingLatency(0, 33);
  distribution.model = LatencyKind::kDistribution;
  distribution.mean_ms = 6.0;
  distribution.stddev_ms = 3.0;
  std::vector<std::string> a_lines, b_lines, c_lines;
  const std::string a = run(distribution, a_lines);
  EXPECT_EQ(run(distribution, b_lines), a);
  EXPECT_EQ(b_lines, a_lines);
  EXPECT_NE(a.find("mapping_start_ns,mapping_end_ns,compute_mapping_ns"), std::string::npos);
  EXPECT_NE(a.find(",33000000\n"), std::string::npos);  // a job's span in the trace

  const auto path = std::filesystem::temp_directory_path() / "clbench_mapping_replay.csv";
  writeFileAtomic(path, a);
  LatencyParams replay;
  replay.model = LatencyKind::kReplay;
  replay.replay_file = path.string();
  EXPECT_EQ(run(replay, c_lines), a);
  EXPECT_EQ(c_lines, a_lines);
  std::filesystem::remove(path);
}

TEST(MappingResource, AMeasuredMappingSpanIsTheJobsCpuTimeScaled) {
  Trace trace;
  FakeSource source(trace, 5, 10, 5);
  source.frames = 1;
  MappingEstimator estimator(trace);
  estimator.burn_cpu_ns = 2 * kMs;
  LatencyParams measured;
  measured.model = LatencyKind::kMeasured;
  measured.cpu_scale = 10.0;
  EpisodeRecord rec;
  Scheduler(measured, RandomStreams(1), settingsTo(500)).run(estimator, {}, source, rec);
  ASSERT_EQ(rec.frames.size(), 1u);
  const FrameTiming& t = rec.frames[0];
  EXPECT_EQ(t.mapping_start_ns, t.free_ns);  // handed over when the call ended
  EXPECT_GE(t.mappingNs(), 20 * kMs);
  EXPECT_TRUE(contains(trace.at(t.mapping_end_ns / kMs), "commit 0"));
}

TEST(MappingResource, WithoutAMappingResourceAJobRunsAndCommitsInsideTheCall) {
  // the ReadyMark of a caller that has no mapping resource: one resource, as before
  struct PlainMark final : estimation::ReadyMark {
    void ready() override {}
  } mark;
  Trace trace;
  MappingEstimator estimator(trace);
  EXPECT_FALSE(mark.mappingBusy());
  estimator.processFrame({.index = 0}, mark);
  estimator.processFrame({.index = 1}, mark);
  EXPECT_EQ(trace.lines,
            (std::vector<std::string>{"0 start 0 busy=0 map=0", "0 run 0 on map=0", "0 commit 0",
                                      "0 start 1 busy=0 map=1", "0 run 1 on map=1", "0 commit 1"}));
}

}  // namespace
}  // namespace clb::sim::internal
