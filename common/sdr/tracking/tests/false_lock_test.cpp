// The Costas false-lock detector on synthetic half-interval prompts (false_lock.hpp): the alias
// is found with its sign, a true lock never triggers, and the statistic's tail is the Q(κ) the
// threshold is derived from.
#include "common/sdr/tracking/false_lock.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <optional>
#include <random>

namespace ldrn::sdr::tracking {
namespace {

using cd = std::complex<double>;
constexpr double kTwoPi = 6.283185307179586;

// The two halves of one interval k of T_a: a data symbol d (±1, constant within the interval), a
// frequency error δf (the carrier phase 2π δf t from the interval's start), noise σ = 1 per
// component per half; SNR per half ρ = C/N0 · T_a/2 (before the sinc loss of δf within a half).
struct Halves {
  cd first, second;
};
Halves halves(double cn0_dbhz, double df_hz, double t_a_s, long k, double phase0_cyc, std::mt19937_64& rng,
              bool signal = true) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::bernoulli_distribution coin(0.5);
  const double th = 0.5 * t_a_s;
  const double x = df_hz * th;
  const double sinc = x == 0.0 ? 1.0 : std::sin(M_PI * x) / (M_PI * x);
  const double a = signal ? std::sqrt(2.0 * std::pow(10.0, cn0_dbhz / 10.0) * th) * sinc : 0.0;
  const double d = coin(rng) ? 1.0 : -1.0;
  const double t0 = static_cast<double>(k) * t_a_s;
  const auto at = [&](double t_centre) { return d * a * std::polar(1.0, kTwoPi * (phase0_cyc + df_hz * t_centre)); };
  return {at(t0 + 0.5 * th) + cd{n(rng), n(rng)}, at(t0 + 1.5 * th) + cd{n(rng), n(rng)}};
}

// Intervals until the first decision (or max_intervals).
struct RunResult {
  long decisions = 0;
  long first_decision_interval = -1;
  double correction_hz = 0;
};
RunResult run(FalseLockDetector& det, double cn0_dbhz, double df_hz, double t_a_s, long max_intervals, uint64_t seed,
        bool stop_at_first = true) {
  std::mt19937_64 rng(seed);
  RunResult r;
  for (long k = 0; k < max_intervals; ++k) {
    const Halves h = halves(cn0_dbhz, df_hz, t_a_s, k, 0.17, rng);
    if (const auto d = det.push(h.first, h.second, t_a_s)) {
      if (r.decisions++ == 0) {
        r.first_decision_interval = k;
        r.correction_hz = d->correction_hz;
      }
      if (stop_at_first) break;
    }
  }
  return r;
}

// SBAS (T_a = 2 ms) on its 250 Hz alias, both signs, 30-45 dB-Hz (the C/N0 the loop would report
// is 3.9 dB lower): found with the right sign within the derived delay — the z-score
// √N ρ/√(2ρ+1) passes κ = 9 at the 50-interval window at 40-45 dB-Hz (17, 25), the 100 one at 35
// (10.4, within 200 intervals), the 400 one at 30 (10 ± 1: within 2 s).
TEST(FalseLock, SbasAliasIsFoundWithItsSign) {
  for (const double cn0 : {30.0, 35.0, 40.0, 45.0})
    for (const double df : {250.0, -250.0})
      for (uint64_t seed = 1; seed <= 5; ++seed) {
        SCOPED_TRACE(::testing::Message() << cn0 << " dB-Hz, " << df << " Hz, seed " << seed);
        FalseLockDetector det;
        const RunResult r = run(det, cn0, df, 0.002, 2000, seed);
        ASSERT_EQ(r.decisions, 1);
        EXPECT_DOUBLE_EQ(r.correction_hz, df);
        EXPECT_LT(r.first_decision_interval, cn0 >= 40.0 ? 60 : cn0 >= 35.0 ? 200 : 1000);
      }
}

// GPS L1 C/A (T_a = 10 ms): the alias is 50 Hz; N = 50 intervals (the minimum window).
TEST(FalseLock, CaAliasAtFiftyHzIsFound) {
  for (const double df : {50.0, -50.0}) {
    FalseLockDetector det;
    const RunResult r = run(det, 30.0, df, 0.010, 500, 3);
    ASSERT_EQ(r.decisions, 1);
    EXPECT_DOUBLE_EQ(r.correction_hz, df);
    EXPECT_LT(r.first_decision_interval, 100);
  }
}

// A loop off the signal by a frequency that is not the alias (seen on the moving rover's IF: a
// loop ramping from 125 Hz off onto the alias) is stepped by its mean error f̂; one near the alias
// by the alias exactly.
TEST(FalseLock, OffsetsOtherThanTheAliasAreSteppedByTheEstimate) {
  for (const double df : {160.0, -100.0, 60.0}) {
    FalseLockDetector det;
    const RunResult r = run(det, 40.0, df, 0.002, 2000, 21);
    ASSERT_EQ(r.decisions, 1) << df;
    EXPECT_NEAR(r.correction_hz, df, 5.0) << df;
  }
  FalseLockDetector det;
  const RunResult r = run(det, 40.0, 220.0, 0.002, 2000, 22);
  ASSERT_EQ(r.decisions, 1);
  EXPECT_DOUBLE_EQ(r.correction_hz, 250.0);
}

// A true lock (residual frequency error up to ±20 Hz: far more than a locked loop keeps) never
// triggers: 500 000 intervals per C/N0 = 1000 s of an SBAS channel, each a look at 4 windows.
TEST(FalseLock, TrueLockNeverTriggers) {
  for (const double cn0 : {25.0, 30.0, 35.0, 45.0})
    for (const double df : {0.0, 20.0, -20.0}) {
      FalseLockDetector det;
      const RunResult r = run(det, cn0, df, 0.002, 250L * 2000, 11, false);
      EXPECT_EQ(r.decisions, 0) << cn0 << " dB-Hz " << df << " Hz";
      EXPECT_GT(det.looks(), 400000);
      // The estimate is the residual (σ ≈ 1.3 Hz over 500 intervals at 45 dB-Hz).
      const auto w = det.window(det.max_intervals());
      ASSERT_TRUE(w);
      if (cn0 >= 45.0) {
        EXPECT_NEAR(w->estimate_hz, df, 6.0);
      }
    }
}

// A false lock that begins after a long true lock is caught as fast as one from the start (the
// windows slide): 20 s locked, then the alias, at 35 and 45 dB-Hz.
TEST(FalseLock, AliasAfterALongTrueLockIsCaughtAsFast) {
  for (const double cn0 : {35.0, 45.0}) {
    FalseLockDetector det;
    std::mt19937_64 rng(3);
    long k = 0;
    for (; k < 10000; ++k) {
      const Halves h = halves(cn0, 0.0, 0.002, k, 0.1, rng);
      ASSERT_FALSE(det.push(h.first, h.second, 0.002));
    }
    std::optional<long> at;
    for (; k < 12000 && !at; ++k) {
      const Halves h = halves(cn0, 250.0, 0.002, k, 0.1, rng);
      if (const auto d = det.push(h.first, h.second, 0.002)) {
        at = k - 10000;
        EXPECT_DOUBLE_EQ(d->correction_hz, 250.0);
      }
    }
    ASSERT_TRUE(at) << cn0;
    std::printf("%.0f dB-Hz: alias caught %ld intervals after it began\n", cn0, *at);
    EXPECT_LT(*at, cn0 >= 45.0 ? 50 : 100) << cn0;
  }
}

// The threshold's derivation: D / (√(2N) ŝ_y) is (nearly) standard normal on noise alone
// (E[D] = 0; Student-t with 249 dof), so the tail above κ is Q(κ). 20000 disjoint windows of 250
// intervals: the fraction above 2 and 3 against Q(2) = 2.28e-2, Q(3) = 1.35e-3 (binomial σ 4 %
// and 19 % there; CLT and ŝ error a few % more).
TEST(FalseLock, StatisticTailIsGaussianOnNoise) {
  FalseLockDetector det;
  std::mt19937_64 rng(5);
  long windows = 0, above2 = 0, above3 = 0;
  for (long k = 1; windows < 20000; ++k) {
    const Halves h = halves(0.0, 0.0, 0.002, k, 0.0, rng, false);
    ASSERT_FALSE(det.push(h.first, h.second, 0.002));
    if (k % 250 != 0) continue;
    const auto w = det.window(250);
    ASSERT_TRUE(w);
    ++windows;
    for (const double z : {w->z_plus, w->z_minus}) {
      above2 += z > 2.0;
      above3 += z > 3.0;
    }
  }
  const double q2 = 0.5 * std::erfc(2.0 / std::sqrt(2.0)), q3 = 0.5 * std::erfc(3.0 / std::sqrt(2.0));
  const double f2 = static_cast<double>(above2) / (2.0 * static_cast<double>(windows)), f3 = static_cast<double>(above3) / (2.0 * static_cast<double>(windows));
  std::printf("noise only: P(z > 2) = %.3e (Q = %.3e), P(z > 3) = %.3e (Q = %.3e)\n", f2, q2, f3, q3);
  EXPECT_NEAR(f2 / q2, 1.0, 0.15);
  EXPECT_NEAR(f3 / q3, 1.0, 0.5);
}

TEST(FalseLock, OptionsAreValidated) {
  FalseLockOptions o;
  EXPECT_TRUE(validate(o).ok());
  o.threshold_sigma = 0;
  EXPECT_FALSE(validate(o).ok());
  o = {};
  o.min_intervals = 2;
  EXPECT_FALSE(validate(o).ok());
  o = {};
  o.window_s = -1;
  EXPECT_FALSE(validate(o).ok());
  EXPECT_THROW(FalseLockDetector{o}, std::invalid_argument);
}

}  // namespace
}  // namespace ldrn::sdr::tracking
