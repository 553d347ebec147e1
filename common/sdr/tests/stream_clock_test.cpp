#include "common/sdr/stream_clock.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace ldrn::sdr {
namespace {

const gnss::GpsTime kStart = gnss::GpsTime::from_week_tow(2320, 116400.25);

TEST(StreamClock, RejectsRatesThatAreNotFiniteAndPositive) {
  EXPECT_FALSE(StreamClock::create(0.0, kStart));
  EXPECT_FALSE(StreamClock::create(-4e6, kStart));
  EXPECT_FALSE(StreamClock::create(std::nan(""), kStart));
  EXPECT_FALSE(StreamClock::create(INFINITY, kStart));
  auto c = StreamClock::create(4e6, kStart);
  ASSERT_TRUE(c);
  EXPECT_EQ(c->sample_rate_hz(), 4e6);
}

TEST(StreamClock, NominalTimeIsStartPlusIndexOverRate) {
  auto c = StreamClock::create(10e6, kStart);
  ASSERT_TRUE(c);
  EXPECT_FALSE(c->solved());
  const auto t = c->time_of(25'000'000.0);  // 2.5 s of samples
  ASSERT_TRUE(t);
  EXPECT_EQ(t->state, ClockState::kNominal);
  EXPECT_NEAR(t->t - kStart, 2.5, 1e-12);
  EXPECT_NEAR(t->t.tow_s(), 116402.75, 1e-9);
  EXPECT_DOUBLE_EQ(c->seconds_between(1e6, 3e6), 0.2);
}

TEST(StreamClock, WithoutStartOrSolutionThereIsNoGpsTime) {
  auto c = StreamClock::create(4e6, std::nullopt);
  ASSERT_TRUE(c);
  EXPECT_FALSE(c->time_of(100.0));
  EXPECT_FALSE(c->index_at(kStart));
  ASSERT_TRUE(c->set_solution(4e6, kStart, 0.0));
  ASSERT_TRUE(c->time_of(4e6 + 2e6));
  EXPECT_NEAR(c->time_of(6e6)->t - kStart, 0.5, 1e-12);
}

// The solved mapping: a clock running fast by d delivers f_s (1 + d) samples per GPS second.
TEST(StreamClock, SolvedTimeFollowsTheReferenceSampleAndTheRateError) {
  auto c = StreamClock::create(4e6, kStart);
  ASSERT_TRUE(c);
  const double d = 2.5e-6;  // 2.5 ppm fast
  const gnss::GpsTime t_ref = kStart + 10.000123;
  ASSERT_TRUE(c->set_solution(40e6, t_ref, d));
  EXPECT_TRUE(c->solved());
  // One day of samples later: 86400 s of GPS time holds 86400 · 4e6 · (1 + d) samples.
  const double n = 40e6 + 86400.0 * 4e6 * (1.0 + d);
  const auto t = c->time_of(n);
  ASSERT_TRUE(t);
  EXPECT_EQ(t->state, ClockState::kSolved);
  EXPECT_NEAR(t->t - t_ref, 86400.0, 1e-9);
  // Nominally the same samples span 86400 (1 + d) s: 0.216 s more.
  EXPECT_NEAR(c->seconds_between(40e6, n) - 86400.0, 86400.0 * d, 1e-6);
  EXPECT_FALSE(c->set_solution(0.0, t_ref, 2e-3));  // not a crystal
  EXPECT_FALSE(c->set_solution(std::nan(""), t_ref, 0.0));
}

// index_at inverts time_of to far below a sample, nominal and solved, over a day at 10 Msps.
TEST(StreamClock, IndexAtInvertsTimeOf) {
  std::mt19937_64 rng(20261217);
  std::printf("seed 20261217\n");
  std::uniform_real_distribution<double> idx(0.0, 86400.0 * 10e6), frac(0.0, 1.0);
  auto c = StreamClock::create(10e6, kStart);
  ASSERT_TRUE(c);
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1) {
      ASSERT_TRUE(c->set_solution(5e6, kStart + 0.5000001, -4e-6));
    }
    for (int k = 0; k < 1000; ++k) {
      const double n = std::floor(idx(rng)) + frac(rng);
      const auto t = c->time_of(n);
      ASSERT_TRUE(t);
      const auto back = c->index_at(t->t);
      ASSERT_TRUE(back);
      EXPECT_NEAR(*back, n, 1e-3) << "pass " << pass << " n " << n;  // 0.1 ns at 10 Msps
    }
  }
}

}  // namespace
}  // namespace ldrn::sdr
