#include "common/sdr/tracking/cn0_estimator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>

namespace ldrn::sdr::tracking {
namespace {

struct Bias {
  double mean_db = 0;   // mean of the estimates (dB) minus the truth
  double std_db = 0;
  int missing = 0;      // windows without an estimate
};

// Independent windows of simulated prompts: P = A·exp(jφ)·d + n with a slowly rotating phase
// (a 2 Hz residual) and random data symbols every 20 ms, S/N = C/N0·T.
Bias run(double cn0_dbhz, double T, std::size_t K, int windows, unsigned seed) {
  std::mt19937_64 rng(seed);
  const double amp = 1000.0;
  const double noise_power = amp * amp / (std::pow(10.0, cn0_dbhz / 10.0) * T);
  std::normal_distribution<double> n(0.0, std::sqrt(noise_power / 2.0));
  std::bernoulli_distribution bit(0.5);
  CnoEstimator est({.window_accumulations = K});
  double sum = 0, sum_sq = 0;
  int got = 0;
  Bias b;
  double t = 0, d = 1;
  for (int w = 0; w < windows; ++w) {
    est.reset();
    for (std::size_t k = 0; k < K; ++k) {
      if (std::fmod(t, 0.02) < T * 0.5) d = bit(rng) ? 1.0 : -1.0;
      const std::complex<double> p = amp * d * std::polar(1.0, 2.0 * 3.141592653589793 * 2.0 * t) +
                                     std::complex<double>(n(rng), n(rng));
      est.add(p, T);
      t += T;
    }
    const auto e = est.estimate();
    if (!e) {
      ++b.missing;
      continue;
    }
    sum += e->cn0_dbhz - cn0_dbhz;
    sum_sq += (e->cn0_dbhz - cn0_dbhz) * (e->cn0_dbhz - cn0_dbhz);
    ++got;
  }
  b.mean_db = sum / got;
  b.std_db = std::sqrt(std::max(0.0, sum_sq / got - b.mean_db * b.mean_db));
  return b;
}

TEST(CnoEstimator, UnbiasedWithinHalfADbFrom25To50DbHz) {
  const unsigned seed = 4242;
  std::printf("seed %u\n", seed);
  struct Case {
    double T;
    std::size_t K;
    double min_cn0;
    int max_missing_at_25;  // windows of 200 where Ŝ² ≤ 0 (S/N per accumulation −5 dB at 1 ms)
  };
  for (const Case c : {Case{0.01, 100, 25.0, 0}, Case{0.001, 1000, 30.0, 200}, Case{0.001, 4000, 25.0, 10},
                       Case{0.02, 50, 25.0, 0}}) {
    for (double cn0 = 25.0; cn0 <= 50.0; cn0 += 5.0) {
      const Bias b = run(cn0, c.T, c.K, 200, seed + static_cast<unsigned>(cn0));
      std::printf("T %4.0f ms K %4zu (%.1f s) C/N0 %2.0f dB-Hz: bias %+.2f dB, std %.2f dB, no estimate %d/200\n",
                  c.T * 1e3, c.K, c.T * static_cast<double>(c.K), cn0, b.mean_db, b.std_db, b.missing);
      if (cn0 < c.min_cn0) continue;
      EXPECT_LT(std::abs(b.mean_db), 0.5) << c.T << " " << c.K << " " << cn0;
      EXPECT_LE(b.missing, cn0 < 27.0 ? c.max_missing_at_25 : 0) << c.T << " " << c.K << " " << cn0;
    }
  }
}

TEST(CnoEstimator, WindowAndIntervalHandling) {
  CnoEstimator est({.window_accumulations = 4});
  EXPECT_FALSE(est.estimate());
  for (int i = 0; i < 3; ++i) est.add({1.0, 0.0}, 0.01);
  EXPECT_FALSE(est.estimate());  // window not full
  est.add({1.0, 0.0}, 0.01);
  // A constant amplitude with no noise: N̂ = 0, no estimate rather than infinity.
  EXPECT_FALSE(est.estimate());
  EXPECT_EQ(est.count(), 4U);
  est.add({1.0, 0.0}, 0.001);  // T changed: the window restarts
  EXPECT_EQ(est.count(), 1U);
  EXPECT_THROW(CnoEstimator({.window_accumulations = 1}), std::invalid_argument);
  EXPECT_THROW(est.add({1.0, 0.0}, 0.0), std::invalid_argument);
  // Noise only: no estimate in most windows, never a finite value that is high.
  std::mt19937_64 rng(1);
  std::normal_distribution<double> n(0.0, 1.0);
  CnoEstimator noise({.window_accumulations = 100});
  int high = 0;
  for (int w = 0; w < 200; ++w) {
    noise.reset();
    for (int k = 0; k < 100; ++k) noise.add({n(rng), n(rng)}, 0.01);
    if (const auto e = noise.estimate(); e && e->cn0_dbhz > 25.0) ++high;
  }
  EXPECT_EQ(high, 0);
}

// An interval is a whole number of samples, its code period is not: a GPS L2C interval (20 ms at
// 2.1 Msps, 42 000 samples) is one sample longer about every eighth time. That is the same T: the
// window fills and estimates (compared exactly, it restarted every eighth interval and never gave
// an estimate: the L2C tiers' noise floor, docs/receiver.md "L2C under the adaptive tiers").
TEST(CnoEstimator, OneSampleOfJitterInTheIntervalIsTheSameT) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  CnoEstimator est({.window_accumulations = 50});
  const double T = 0.02, one_sample = 1.0 / 2.1e6;
  const double a = std::sqrt(2.0 * std::pow(10.0, 3.7) * T);  // 37 dB-Hz, σ = 1 per component
  for (int k = 0; k < 400; ++k) est.add({a + n(rng), n(rng)}, k % 8 == 3 ? T + one_sample : T);
  EXPECT_EQ(est.count(), 50U);
  const auto e = est.estimate();
  ASSERT_TRUE(e.has_value());
  EXPECT_NEAR(e->noise_power, 2.0, 0.8);
  EXPECT_NEAR(e->cn0_dbhz, 37.0, 2.0);
  est.add({a, 0.0}, 0.9 * T);  // a real change of T still restarts the window
  EXPECT_EQ(est.count(), 1U);
}

}  // namespace
}  // namespace ldrn::sdr::tracking
