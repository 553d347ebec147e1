#include "common/sdr/receiver/realtime.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace ldrn::sdr {
namespace {

TEST(LoadShedding, KeepingUpShedsNothing) {
  LoadShedder s({});
  for (int k = 0; k < 1000; ++k) {
    const auto r = s.update(k * 0.002, 0.001, 1.0, 12);
    EXPECT_FALSE(r.searches_paused);
    EXPECT_FALSE(r.channel_cap);
  }
  EXPECT_EQ(s.stats().pause_events, 0);
}

TEST(LoadShedding, SearchesPauseAboveThePauseLagAndResumeBelowTheResumeLag) {
  LoadSheddingOptions o;
  LoadShedder s(o);
  EXPECT_FALSE(s.update(0.0, 0.004, 1.0, 12).searches_paused);
  EXPECT_TRUE(s.update(0.1, 0.006, 1.0, 12).searches_paused);
  EXPECT_TRUE(s.update(0.2, 0.003, 1.0, 12).searches_paused);  // between the thresholds: still paused
  EXPECT_FALSE(s.update(0.3, 0.001, 1.0, 12).searches_paused);
  EXPECT_FALSE(s.current().channel_cap);  // a short backlog costs no channel
  EXPECT_EQ(s.stats().pause_events, 1);
  EXPECT_NEAR(s.stats().searches_paused_s, 0.2, 1e-12);
  s.update(1.0, 0.01, 1.0, 12);
  EXPECT_NEAR(s.searches_paused_s(1.5), 0.7, 1e-12);  // a running pause counts too
}

TEST(LoadShedding, FarBehindCapsChannelsOneStepAtATimeDownToTheMinimum) {
  LoadSheddingOptions o;
  LoadShedder s(o);
  auto r = s.update(0.0, 0.2, 1.0, 12);
  EXPECT_TRUE(r.searches_paused);
  ASSERT_TRUE(r.channel_cap);
  EXPECT_EQ(*r.channel_cap, 11);
  r = s.update(0.2, 0.3, 1.0, 11);  // within cap_step_s: no further step
  EXPECT_EQ(*r.channel_cap, 11);
  double t = 0.6;
  for (int k = 0; k < 20; ++k, t += o.cap_step_s) r = s.update(t, 0.5, 1.0, *r.channel_cap);
  EXPECT_EQ(*r.channel_cap, o.min_channels);
  EXPECT_EQ(s.stats().lowest_cap, o.min_channels);
  EXPECT_EQ(s.stats().cap_steps, 12 - o.min_channels);
  EXPECT_EQ(s.stats().pause_events, 1);
  EXPECT_DOUBLE_EQ(s.stats().max_lag_s, 0.5);
}

TEST(LoadShedding, ABacklogWithIdleTimeIsSchedulingAndShedsNoChannel) {
  LoadShedder s({});
  for (int k = 0; k < 100; ++k) s.update(k * 0.1, 0.3, 0.4, 12);  // behind, yet idle 60 % of the time
  EXPECT_FALSE(s.current().channel_cap);
  EXPECT_TRUE(s.current().searches_paused);
  s.update(10.0, 0.3, 0.95, 12);
  EXPECT_EQ(s.current().channel_cap, 11);
}

TEST(LoadShedding, NoChannelIsShedWithMinChannelsOrFewerRunning) {
  LoadSheddingOptions o;
  LoadShedder s(o);
  for (int k = 0; k < 10; ++k) s.update(k * 1.0, 0.5, 1.0, o.min_channels);  // e.g. a start-up backlog
  EXPECT_FALSE(s.current().channel_cap);
  EXPECT_TRUE(s.current().searches_paused);
  s.update(10.0, 0.5, 1.0, o.min_channels + 2);
  EXPECT_EQ(s.current().channel_cap, o.min_channels + 1);
}

TEST(LoadShedding, TheCapRisesOneStepPerCalmHoldAndIsLiftedAtTheConfiguredChannels) {
  LoadSheddingOptions o;
  o.max_channels = 12;
  LoadShedder s(o);
  s.update(0.0, 0.2, 1.0, 12);
  s.update(0.5, 0.2, 1.0, 11);
  ASSERT_EQ(s.current().channel_cap, 10);
  const double t = 1.0;
  s.update(t, 0.001, 1.0, 10);
  EXPECT_FALSE(s.current().searches_paused);
  s.update(t + o.recover_hold_s - 0.1, 0.001, 1.0, 10);
  EXPECT_EQ(s.current().channel_cap, 10);  // not calm long enough
  s.update(t + o.recover_hold_s, 0.001, 1.0, 10);
  EXPECT_EQ(s.current().channel_cap, 11);
  s.update(t + o.recover_hold_s + 1, 0.03, 1.0, 11);  // a lag above recover_lag_s restarts the hold
  s.update(t + o.recover_hold_s + 2, 0.001, 1.0, 11);
  s.update(t + 2 * o.recover_hold_s + 1, 0.001, 1.0, 11);
  EXPECT_EQ(s.current().channel_cap, 11);
  s.update(t + 2 * o.recover_hold_s + 2, 0.001, 1.0, 11);
  EXPECT_FALSE(s.current().channel_cap);  // 11 + 1 = the configured 12: lifted
}

// Preempted in bursts (the hog run of bench/receiver/README.md: not scheduled for up to 0.97 s,
// then caught up): far behind at times, but the receiver itself used 3 % of the core: no channel.
TEST(LoadShedding, BurstsOfPreemptionAfterWhichItCatchesUpShedNoChannel) {
  LoadShedder s({});
  for (int n = 0; n < 30; ++n) {
    s.update(n + 0.95, 0.95, 0.03, 12);  // woken after 950 ms
    for (int k = 1; k <= 20; ++k) s.update(n + 0.95 + 0.002 * k, 0.95 - 0.05 * k, 0.03, 12);  // catching up
    s.update(n + 1.0, 0.001, 0.03, 12);
  }
  EXPECT_FALSE(s.current().channel_cap);
}

// Never caught up for sustained_s: the share of the core it is given is short of its need,
// however little of the core that is: shedding cures that.
TEST(LoadShedding, ABacklogThatNeverClearsShedsAChannelEvenWhenTheCoreIsShared) {
  LoadSheddingOptions o;
  LoadShedder s(o);
  double t = 0;
  for (; t < o.sustained_s - 0.1; t += 0.1) s.update(t, 0.2 + 0.01 * t, 0.3, 12);
  EXPECT_FALSE(s.current().channel_cap);
  s.update(o.sustained_s, 0.3, 0.3, 12);
  EXPECT_EQ(s.current().channel_cap, 11);
}

TEST(LatencyWindow, PercentilesOverTheWindowMaxAndCountOverAll) {
  LatencyWindow w(100);
  EXPECT_FALSE(w.percentile(0.5));
  EXPECT_FALSE(w.max());
  for (int k = 1; k <= 100; ++k) w.add(k);
  EXPECT_DOUBLE_EQ(*w.percentile(0.5), 50);
  EXPECT_DOUBLE_EQ(*w.percentile(0.99), 99);
  EXPECT_DOUBLE_EQ(*w.percentile(1.0), 100);
  w.add(1000);  // pushes the 1 out of the window
  for (int k = 0; k < 99; ++k) w.add(0.5);
  EXPECT_DOUBLE_EQ(*w.percentile(0.99), 0.5);
  EXPECT_DOUBLE_EQ(*w.percentile(1.0), 1000);
  for (int k = 0; k < 100; ++k) w.add(0.5);
  EXPECT_DOUBLE_EQ(*w.percentile(1.0), 0.5);  // 1000 left the window ...
  EXPECT_DOUBLE_EQ(*w.max(), 1000);           // ... not the run's maximum
  EXPECT_EQ(w.count(), 300);
}

// A clock that moves only when the test (or a pacer's sleep) moves it.
class FakeClock final : public io::PacingClock {
 public:
  std::chrono::nanoseconds now() const override { return now_; }
  void sleep_until(std::chrono::nanoseconds t) override { now_ = std::max(now_, t); }
  void advance(std::chrono::nanoseconds d) { now_ += d; }

 private:
  std::chrono::nanoseconds now_{std::chrono::seconds(100)};
};

// A clock with the receiver thread's CPU time modelled (or none: thread_cpu() empty): work()
// moves the clock and the CPU time, preempted() only the clock.
class CpuModelClock final : public io::PacingClock {
 public:
  explicit CpuModelClock(bool knows_cpu) : knows_cpu_(knows_cpu) {}
  std::chrono::nanoseconds now() const override { return now_; }
  void sleep_until(std::chrono::nanoseconds t) override { now_ = std::max(now_, t); }
  std::optional<std::chrono::nanoseconds> thread_cpu() const override {
    return knows_cpu_ ? std::optional(cpu_) : std::nullopt;
  }
  void work(std::chrono::nanoseconds d) {
    now_ += d;
    cpu_ += d;
  }
  void preempted(std::chrono::nanoseconds d) { now_ += d; }

 private:
  bool knows_cpu_;
  std::chrono::nanoseconds now_{std::chrono::seconds(100)}, cpu_{0};
};

constexpr double kFs = 2.1e6;
constexpr size_t kBlock = 4200;  // 2 ms
const std::chrono::nanoseconds kBlockDur{2'000'000};

// A paced headerless ci8 stream of `samples` samples of low noise, on `clock`; known start time.
struct PacedRun {
  std::vector<ReceiverStream> streams;
  std::unique_ptr<Receiver> rx;
  gnss::GpsTime start = gnss::GpsTime::from_week_tow(2269, 534600.0);

  PacedRun(std::shared_ptr<io::PacingClock> clock, int64_t samples) {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    const auto path = std::filesystem::temp_directory_path() / ("ldrn_rt_" + std::to_string(::getpid()) + info->name() + ".ci8");
    {
      std::ofstream f(path, std::ios::binary);
      for (int64_t k = 0; k < 2 * samples; ++k) f.put(static_cast<char>((k * 7919) % 7 - 3));
    }
    StreamSpec sp;
    sp.kind = StreamKind::kRawFile;
    sp.path = path.string();
    sp.type = io::SampleType::kCi8;
    sp.sample_rate_hz = kFs;
    sp.center_frequency_hz = 1575.42e6;
    sp.start_time = start;
    auto s = open_streams({sp}, StreamPacing{{}, clock});
    EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().message());
    streams = std::move(*s);
    std::filesystem::remove(path);
    auto r = Receiver::create({streams.front().band}, ReceiverOptions{});
    EXPECT_TRUE(r.ok());
    rx = std::move(*r);
  }
  // One block read and pushed; false at the end. Returns band 0's end index in `end`.
  bool round(int64_t& end) {
    std::vector<std::complex<int16_t>> k;
    auto b = read_block(streams.front(), kBlock, k);
    if (!b || !b->has_value()) return false;
    EXPECT_TRUE(rx->push(0, (*b)->first_sample_index, k).ok());
    end = (*b)->first_sample_index + static_cast<int64_t>((*b)->samples);
    return true;
  }
};

TEST(RealtimeMonitor, AReceiverThatKeepsUpShedsNothingAndHasNoOverruns) {
  auto clock = std::make_shared<FakeClock>();
  PacedRun run(clock, 50 * static_cast<int64_t>(kBlock));
  RealtimeMonitor m({}, clock);
  int64_t end = 0;
  while (run.round(end)) m.after_round(*run.rx, run.streams, end);  // processing takes no clock time
  const auto c = m.counters(*run.rx, run.streams);
  EXPECT_EQ(c.overruns, 0);
  EXPECT_EQ(c.search_pause_events, 0);
  EXPECT_EQ(c.search_rounds_skipped, 0);
  EXPECT_NEAR(c.data_s, 50 * 0.002, 1e-9);
  EXPECT_FALSE(c.processing_rtf);           // never busy: no finite factor
  EXPECT_EQ(c.max_backlog_ms, 0.0);
}

TEST(RealtimeMonitor, AReceiverTwiceTooSlowPausesSearchesCountsOverrunsAndItsFactor) {
  auto clock = std::make_shared<FakeClock>();
  PacedRun run(clock, 50 * static_cast<int64_t>(kBlock));
  RealtimeMonitor m({}, clock);
  int64_t end = 0;
  while (run.round(end)) {
    clock->advance(2 * kBlockDur);  // each 2 ms block takes 4 ms to process
    m.after_round(*run.rx, run.streams, end);
  }
  const auto c = m.counters(*run.rx, run.streams);
  EXPECT_GT(c.search_pause_events, 0);
  EXPECT_GT(c.search_rounds_skipped, 40);  // paused from the 4th block on
  // block k is read (k - 1) * 2 ms late: > 10 ms from the 7th of 50
  EXPECT_EQ(c.overruns, 50 - 6);
  EXPECT_NEAR(c.max_source_lag_ms, 49 * 2.0, 1e-6);
  ASSERT_TRUE(c.processing_rtf);
  EXPECT_NEAR(*c.processing_rtf, 0.5, 0.011);
  EXPECT_TRUE(c.shedding_now.searches_paused);
  EXPECT_FALSE(c.shedding_now.channel_cap);  // no channel running: none to shed
}

// The receiver needs 50 µs of CPU per 2 ms block (2.5 % of the core) but is descheduled 950 ms of
// every second, then catches up and waits. Measured in the thread's CPU time the busy share is
// 2.5 %; as 1 − waited / elapsed (the wall clock, the fallback without thread CPU) it read ~97 %,
// which the shedder took for overload and capped channels on (bench/receiver/README.md, Show 7).
TEST(RealtimeMonitor, BusyShareIsTheThreadsCpuTimeSoPreemptionIsNotOverload) {
  for (const bool knows_cpu : {true, false}) {
    auto clock = std::make_shared<CpuModelClock>(knows_cpu);
    PacedRun run(clock, 1500 * static_cast<int64_t>(kBlock));  // 3 s
    RealtimeMonitor m({}, clock);
    int64_t end = 0;
    double max_busy = 0;
    for (int k = 0; run.round(end); ++k) {
      clock->work(std::chrono::microseconds(50));
      if (k % 500 == 250) clock->preempted(std::chrono::milliseconds(950));
      m.after_round(*run.rx, run.streams, end);
      max_busy = std::max(max_busy, m.busy());
    }
    const auto c = m.counters(*run.rx, run.streams);
    EXPECT_EQ(c.busy_from_cpu, knows_cpu);
    EXPECT_GT(c.max_backlog_ms, 900);
    if (knows_cpu) {
      EXPECT_LT(max_busy, 0.05);
      EXPECT_TRUE(c.overruns_attributed);
      EXPECT_EQ(c.overruns_platform, c.overruns);  // all late blocks: the thread was not running
      EXPECT_EQ(c.overruns_ours, 0);
    } else {
      EXPECT_GT(max_busy, 0.9);
      EXPECT_FALSE(c.overruns_attributed);
    }
  }
}

TEST(RealtimeMonitor, EpochLatencyIsFromItsSamplesDueTimeToWhenItIsOut) {
  auto clock = std::make_shared<FakeClock>();
  PacedRun run(clock, 200 * static_cast<int64_t>(kBlock));
  RealtimeMonitor m({}, clock);
  EXPECT_FALSE(m.due_of(*run.rx, run.streams, run.start + 0.2));  // pacer not started
  int64_t end = 0;
  ASSERT_TRUE(run.round(end));
  // The pacer's clock starts at the first read (sample 0 due then); that block was handed over
  // when its last sample was due, 2 ms later.
  const auto t0 = clock->now() - kBlockDur;
  const auto due = m.due_of(*run.rx, run.streams, run.start + 0.2);
  ASSERT_TRUE(due);
  EXPECT_NEAR(std::chrono::duration<double>(*due - t0).count(), 0.2, 1e-6);
  clock->advance(std::chrono::milliseconds(201));  // 3 ms after the sample of start + 0.2 s was due
  m.epoch_out(due);
  m.epoch_out(std::nullopt);
  const auto c = m.counters(*run.rx, run.streams);
  EXPECT_EQ(c.epochs_measured, 1);
  EXPECT_EQ(c.epochs_without_due, 1);
  EXPECT_NEAR(*c.latency_ms_p50, 3.0, 1e-3);
  EXPECT_NEAR(*c.latency_ms_max, 3.0, 1e-3);
}

}  // namespace
}  // namespace ldrn::sdr
