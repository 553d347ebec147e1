#include "common/sdr/io/pacing.hpp"

#include <gtest/gtest.h>

#include "common/sdr/io/tests/io_test_util.hpp"

namespace ldrn::sdr::io {
namespace {
using std::chrono::milliseconds;
using std::chrono::nanoseconds;

// A clock that only moves when the test (or a sleep) moves it.
class FakeClock final : public PacingClock {
 public:
  nanoseconds now() const override { return now_; }
  void sleep_until(nanoseconds t) override {
    sleeps.push_back(t);
    if (t > now_) now_ = t;
  }
  void advance(nanoseconds d) { now_ += d; }
  std::vector<nanoseconds> sleeps;

 private:
  nanoseconds now_{std::chrono::seconds(1000)};
};

TEST(Pacing, DueTimeIsSampleIndexOverRate) {
  const Pacer rt(4e6, {});
  EXPECT_EQ(rt.due_after_start(4'000'000), std::chrono::seconds(1));
  EXPECT_EQ(rt.due_after_start(4'000), milliseconds(1));
  EXPECT_EQ(rt.due_after_start(1), nanoseconds(250));
  PacingOptions fast;
  fast.speed_factor = 2.0;
  EXPECT_EQ(Pacer(4e6, fast).due_after_start(4'000'000), milliseconds(500));
}

std::unique_ptr<PacedSampleSource> paced_file(const std::filesystem::path& dir, std::int64_t samples, double rate_hz,
                                              std::shared_ptr<FakeClock> clock) {
  auto rec = open_sigmf(testutil::write_sigmf(dir / "p", testutil::meta_json(SampleType::kCi8, rate_hz), samples));
  EXPECT_TRUE(rec.ok());
  return std::make_unique<PacedSampleSource>(std::move(rec->source), PacingOptions{}, std::move(clock));
}

TEST(Pacing, FastConsumerWaitsForEachBlocksLastSample) {
  auto clock = std::make_shared<FakeClock>();
  const auto t0 = clock->now();
  auto src = paced_file(testutil::scratch_dir(), 1000, 1000.0, clock);  // 1 s at 1 kHz
  std::vector<SampleI16> buf;
  for (int k = 1; k <= 10; ++k) {
    auto b = src->next_block(100, buf);
    ASSERT_TRUE(b.ok() && b->has_value());
    // Sample index (k*100) over 1 kHz: the block is handed over k*100 ms after the start.
    EXPECT_EQ(clock->now() - t0, milliseconds(100 * k));
  }
  auto end = src->next_block(100, buf);
  ASSERT_TRUE(end.ok());
  EXPECT_FALSE(end->has_value());
  EXPECT_EQ(src->stats().blocks, 10);
  EXPECT_EQ(src->stats().blocks_waited, 10);
  EXPECT_EQ(src->stats().waited, milliseconds(1000));
  EXPECT_EQ(src->stats().blocks_late, 0);
}

// Two aligned streams (L1, L2) sharing a start: the second's first block, read after the first
// stream's first push (here 7 ms of processing), is due with the first's, not 7 ms later.
TEST(Pacing, StreamsOfOneFrontEndShareTheStartInstant) {
  for (const bool shared : {true, false}) {
    auto clock = std::make_shared<FakeClock>();
    const auto dir = testutil::scratch_dir();
    const auto start = shared ? std::make_shared<PacingStart>() : nullptr;
    const auto open = [&](const char* name) {
      auto rec = open_sigmf(testutil::write_sigmf(dir / name, testutil::meta_json(SampleType::kCi8, 1000.0), 1000));
      EXPECT_TRUE(rec.ok());
      return std::make_unique<PacedSampleSource>(std::move(rec->source), PacingOptions{}, clock, start);
    };
    auto l1 = open("l1");
    auto l2 = open("l2");
    std::vector<SampleI16> buf;
    const auto t0 = clock->now();
    ASSERT_TRUE(l1->next_block(10, buf).ok());  // due t0 + 10 ms
    clock->advance(milliseconds(7));            // the L1 push
    ASSERT_TRUE(l2->next_block(10, buf).ok());
    for (int k = 2; k <= 5; ++k) {
      ASSERT_TRUE(l1->next_block(10, buf).ok());
      ASSERT_TRUE(l2->next_block(10, buf).ok());
    }
    // Sample 50 of both streams: due t0 + 50 ms shared; on its own clock (started at its first
    // read: after L1's first block, 10 ms, and the push, 7 ms) the L2 stream runs 17 ms behind.
    EXPECT_EQ(*l1->due_at(50), t0 + milliseconds(50));
    EXPECT_EQ(*l2->due_at(50), t0 + milliseconds(shared ? 50 : 67)) << "shared " << shared;
    EXPECT_EQ(clock->now(), t0 + milliseconds(shared ? 50 : 67)) << "shared " << shared;
  }
}

TEST(Pacing, SlowConsumerIsNotHeldBackAndIsCountedLate) {
  auto clock = std::make_shared<FakeClock>();
  auto src = paced_file(testutil::scratch_dir(), 1000, 1000.0, clock);
  std::vector<SampleI16> buf;
  ASSERT_TRUE(src->next_block(100, buf).ok());  // starts the clock at t0; due t0 + 100 ms
  const auto after_first = clock->now();
  clock->advance(milliseconds(250));          // processing takes 2.5 blocks
  ASSERT_TRUE(src->next_block(100, buf).ok());  // due 200 ms after start; now 350 ms
  EXPECT_EQ(clock->now(), after_first + milliseconds(250));  // no sleep
  EXPECT_EQ(src->stats().blocks_late, 1);
  EXPECT_EQ(src->stats().max_lag, milliseconds(150));
  ASSERT_TRUE(src->next_block(100, buf).ok());  // due 300 ms: still late by 50 ms
  EXPECT_EQ(src->stats().blocks_late, 2);
  ASSERT_TRUE(src->next_block(500, buf).ok());  // due 800 ms: waits
  EXPECT_EQ(clock->sleeps.back(), after_first - milliseconds(100) + milliseconds(800));
}

TEST(Pacing, DueTimeOfASampleIsCountedFromTheFirstBlocksDelivery) {
  auto clock = std::make_shared<FakeClock>();
  auto src = paced_file(testutil::scratch_dir(), 1000, 1000.0, clock);
  EXPECT_FALSE(src->due_at(0).has_value());  // no clock before the first block
  const auto t0 = clock->now();
  std::vector<SampleI16> buf;
  ASSERT_TRUE(src->next_block(100, buf).ok());
  EXPECT_EQ(src->due_at(0), t0);
  EXPECT_EQ(src->due_at(100), t0 + milliseconds(100));  // = the instant the first block was handed over
  EXPECT_EQ(clock->now(), t0 + milliseconds(100));
  EXPECT_EQ(src->due_at(750), t0 + milliseconds(750));
}

// A clock with a model of the consumer thread's CPU time: work() moves both the clock and the CPU
// time (our processing), preempted() only the clock (another process, the host), and a sleep can
// return late (oversleep).
class CpuModelClock final : public PacingClock {
 public:
  nanoseconds now() const override { return now_; }
  void sleep_until(nanoseconds t) override {
    if (t > now_) now_ = t;
    now_ += oversleep;
  }
  std::optional<nanoseconds> thread_cpu() const override { return cpu_; }
  void work(nanoseconds d) {
    now_ += d;
    cpu_ += d;
  }
  void preempted(nanoseconds d) { now_ += d; }
  nanoseconds oversleep{0};

 private:
  nanoseconds now_{std::chrono::seconds(1000)}, cpu_{std::chrono::seconds(5)};
};

// A source whose reads take `read_time` of the clock without CPU (I/O waits), from block `from`.
class SlowReads final : public SampleSource {
 public:
  SlowReads(std::unique_ptr<SampleSource> inner, std::shared_ptr<CpuModelClock> clock) : inner_(std::move(inner)), clock_(std::move(clock)) {}
  const StreamFormat& format() const override { return inner_->format(); }
  const std::string& name() const override { return inner_->name(); }
  std::int64_t next_sample_index() const override { return inner_->next_sample_index(); }
  std::optional<std::int64_t> total_samples() const override { return inner_->total_samples(); }
  gnss::Result<std::optional<BlockInfo>> next_block(std::size_t n, std::vector<SampleI16>& out) override {
    clock_->preempted(read_time);
    return inner_->next_block(n, out);
  }
  gnss::Result<std::optional<BlockInfo>> next_block(std::size_t n, std::vector<SampleF32>& out) override {
    clock_->preempted(read_time);
    return inner_->next_block(n, out);
  }
  gnss::Result<std::int64_t> skip(std::int64_t n) override { return inner_->skip(n); }
  nanoseconds read_time{0};

 private:
  std::unique_ptr<SampleSource> inner_;
  std::shared_ptr<CpuModelClock> clock_;
};

// 2 ms blocks at 1 MHz (2000 samples), a consumer needing 0.2 ms of CPU per block; one event at
// block 100: `event` is applied before that block's read. Returns the stats after 400 blocks.
template <class Event>
PacingStats run_with_event(Event event, SlowReads** slow_out = nullptr) {
  auto clock = std::make_shared<CpuModelClock>();
  auto rec = open_sigmf(testutil::write_sigmf(testutil::scratch_dir() / "a", testutil::meta_json(SampleType::kCi8, 1e6), 400 * 2000));
  EXPECT_TRUE(rec.ok());
  auto slow = std::make_unique<SlowReads>(std::move(rec->source), clock);
  SlowReads* sp = slow.get();
  if (slow_out) *slow_out = sp;
  PacedSampleSource src(std::move(slow), PacingOptions{}, clock);
  std::vector<SampleI16> buf;
  for (int k = 0; k < 400; ++k) {
    if (k == 100) event(*clock, *sp);
    auto b = src.next_block(2000, buf);
    EXPECT_TRUE(b.ok() && b->has_value());
    clock->work(milliseconds(0) + std::chrono::microseconds(200));
    if (k == 100) sp->read_time = nanoseconds{0};
  }
  return src.stats();
}

// A 100 ms gap in which the thread does not run (a descheduled vCPU): every block it makes late
// is the platform's, none ours; the counts by cause add up.
TEST(PacingAttribution, AGapWithoutOurCpuIsThePlatforms) {
  const auto st = run_with_event([](CpuModelClock& c, SlowReads&) { c.preempted(milliseconds(100)); });
  // late by 100 ms at block 100, catching up 1.8 ms per block: blocks 100..150 are > 10 ms late
  EXPECT_GT(st.blocks_late, 40);
  EXPECT_TRUE(st.attributed);
  EXPECT_EQ(st.blocks_late_platform, st.blocks_late);
  EXPECT_EQ(st.blocks_late_ours, 0);
  EXPECT_EQ(st.blocks_late_source, 0);
  EXPECT_LE(st.max_lag_ours, std::chrono::microseconds(200));
}

// The same 100 ms as our own processing (CPU time): every late block is ours.
TEST(PacingAttribution, ALongPushOfOurOwnIsOurs) {
  const auto st = run_with_event([](CpuModelClock& c, SlowReads&) { c.work(milliseconds(100)); });
  EXPECT_GT(st.blocks_late, 40);
  EXPECT_EQ(st.blocks_late_ours, st.blocks_late);
  EXPECT_EQ(st.blocks_late_platform, 0);
  EXPECT_GE(st.max_lag_ours, milliseconds(98));
}

// A read that waits 100 ms for I/O (a page-cache miss): the source's.
TEST(PacingAttribution, ASlowReadIsTheSources) {
  const auto st = run_with_event([](CpuModelClock&, SlowReads& s) { s.read_time = milliseconds(100); });
  EXPECT_GT(st.blocks_late, 40);
  EXPECT_EQ(st.blocks_late_source, st.blocks_late);
  EXPECT_EQ(st.reads_over_late_threshold, 1);
}

// Both in one episode: a 30 ms push of ours, then a 100 ms gap: our push alone would have made
// (30 - 10) / 1.8 ≈ 11 blocks late; the rest of the episode is the platform's.
TEST(PacingAttribution, AnEpisodeIsSplitByWhatOurCpuAloneWouldHaveCaused) {
  const auto st = run_with_event([](CpuModelClock& c, SlowReads&) {
    c.work(milliseconds(30));
    c.preempted(milliseconds(100));
  });
  EXPECT_EQ(st.blocks_late_ours, 11);
  EXPECT_GT(st.blocks_late_platform, 50);
  EXPECT_EQ(st.blocks_late_ours + st.blocks_late_platform + st.blocks_late_source, st.blocks_late);
}

TEST(PacingAttribution, WakeUpLatenciesAreBinnedAndTheLateOnesListed) {
  auto clock = std::make_shared<CpuModelClock>();
  auto rec = open_sigmf(testutil::write_sigmf(testutil::scratch_dir() / "w", testutil::meta_json(SampleType::kCi8, 1e6), 40 * 2000));
  ASSERT_TRUE(rec.ok());
  PacedSampleSource src(std::move(rec->source), PacingOptions{}, clock);
  std::vector<SampleI16> buf;
  for (int k = 0; k < 40; ++k) {
    clock->oversleep = k == 20 ? milliseconds(101) : std::chrono::microseconds(30);
    ASSERT_TRUE(src.next_block(2000, buf).ok());
  }
  const auto& w = src.stats().wakeups;
  EXPECT_EQ(w.total(), src.stats().blocks_waited);
  EXPECT_EQ(w.counts[0], w.total() - 1);                   // < 50 µs
  EXPECT_EQ(w.counts[11], 1);                              // [100, 200) ms
  EXPECT_EQ(src.stats().max_oversleep, milliseconds(101));
  ASSERT_EQ(src.stats().late_wakeups.size(), 1u);  // only the one over late_threshold
  EXPECT_EQ(src.stats().late_wakeups.front().second, milliseconds(101));
  EXPECT_EQ(*w.quantile_bound_us(0.5), 50.0);
  EXPECT_FALSE(WakeupHistogram{}.quantile_bound_us(0.5));
}

// The real steady clock: only a lower bound (a sleep never ends early), so load cannot fail it.
TEST(Pacing, SteadyClockNeverDeliversEarly) {
  auto rec = open_sigmf(
      testutil::write_sigmf(testutil::scratch_dir() / "s", testutil::meta_json(SampleType::kCi8, 10'000.0), 500));
  ASSERT_TRUE(rec.ok());
  PacedSampleSource src(std::move(rec->source), {}, steady_pacing_clock());
  std::vector<SampleI16> buf;
  const auto t_before = std::chrono::steady_clock::now();  // the pacing clock starts after this
  while (true) {
    auto b = src.next_block(100, buf);
    ASSERT_TRUE(b.ok());
    if (!b->has_value()) break;
  }
  // The last block ends at sample 500: at 10 kHz not before 50 ms after the start.
  EXPECT_GE(std::chrono::steady_clock::now() - t_before, milliseconds(50));
}

}  // namespace
}  // namespace ldrn::sdr::io
