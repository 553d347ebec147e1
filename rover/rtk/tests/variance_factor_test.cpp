// Online variance factors (variance_factor.hpp): the robust running estimate recovers a known
// factor from χ² samples of mixed dof, resists outliers, forgets, respects floor and warm-up; the
// position fits give the projection's χ²; in the engine the factors converge to the ratio of the
// synthetic noise to the configured σ and make the float NIS χ²-consistent.
#include "rover/rtk/variance_factor.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "rover/rtk/engine.hpp"
#include "rover/rtk/numerics/aperture.hpp"
#include "rover/rtk/tests/synthetic.hpp"

namespace ldrn::rtk {
namespace {

gnss::GpsTime t0() { return testing::kStart(); }

// χ²(d) samples scaled by k_true, as the engine's fits give them with variances scaled by k_used.
double draw_chi2(std::mt19937& rng, int d) {
  std::chi_squared_distribution<double> c(d);
  return c(rng);
}

TEST(VarianceFactor, RecoversAKnownFactorFromMixedDof) {
  const unsigned seed = 20261218;
  std::mt19937 rng(seed);
  VarianceFactorEstimate e({1e9, 30.0, 1e-4, 1e3});
  std::uniform_int_distribution<int> dof(1, 12);
  const double k_true = 0.04;
  for (int i = 0; i < 3000; ++i) {
    const int d = dof(rng);
    e.add(t0() + i, k_true * draw_chi2(rng, d), d, 1.0);
  }
  ASSERT_TRUE(e.median());
  EXPECT_NEAR(*e.median() / k_true, 1.0, 0.06) << "seed " << seed;
  EXPECT_NEAR(e.factor() / k_true, 1.0, 0.06) << "seed " << seed;
}

TEST(VarianceFactor, SamplesTakenWithAScaledModelGiveTheSameFactor) {
  // A χ² computed with variances already scaled by k_used is χ²_unit / k_used.
  const unsigned seed = 7;
  std::mt19937 rng(seed);
  VarianceFactorEstimate e({1e9, 30.0, 1e-4, 1e3});
  const double k_true = 0.2, k_used = 0.05;
  for (int i = 0; i < 2000; ++i) e.add(t0() + i, k_true / k_used * draw_chi2(rng, 6), 6, k_used);
  EXPECT_NEAR(*e.median() / k_true, 1.0, 0.06) << "seed " << seed;
}

TEST(VarianceFactor, OutliersMoveTheMedianLittle) {
  const unsigned seed = 11;
  std::mt19937 rng(seed);
  std::bernoulli_distribution outlier(0.2);
  VarianceFactorEstimate robust({1e9, 30.0, 1e-4, 1e3});
  double sum_chi2 = 0, sum_dof = 0;
  const double k_true = 0.04;
  for (int i = 0; i < 3000; ++i) {
    double c = k_true * draw_chi2(rng, 8);
    if (outlier(rng)) c *= 100.0;  // an NLOS code error or a wrong fix: 10 σ
    robust.add(t0() + i, c, 8, 1.0);
    sum_chi2 += c;
    sum_dof += 8;
  }
  EXPECT_LT(*robust.median() / k_true, 1.45) << "seed " << seed;  // 20 % contamination: the median's bias
  EXPECT_GT(*robust.median() / k_true, 1.0) << "seed " << seed;
  EXPECT_GT(sum_chi2 / sum_dof / k_true, 15.0);  // the mean would be 20x off
}

TEST(VarianceFactor, ForgetsWithItsTimeConstant) {
  const unsigned seed = 3;
  std::mt19937 rng(seed);
  VarianceFactorEstimate e({60.0, 30.0, 1e-4, 1e3});
  for (int i = 0; i < 600; ++i) e.add(t0() + i, 0.04 * draw_chi2(rng, 8), 8, 1.0);
  EXPECT_NEAR(*e.median() / 0.04, 1.0, 0.15);
  // The noise changes: after 5 τ the old samples weigh e^-5 of the new.
  for (int i = 600; i < 900; ++i) e.add(t0() + i, 1.0 * draw_chi2(rng, 8), 8, 1.0);
  EXPECT_NEAR(*e.median(), 1.0, 0.15) << "seed " << seed;
  // Forgotten weight: at 1 sample of 8 dof per second, 8 / (1 − e^(−1/60)) ≈ 484.
  EXPECT_NEAR(e.weight(), 8.0 / (1.0 - std::exp(-1.0 / 60.0)), 5.0);
}

TEST(VarianceFactor, OneUntilWarmAndClampedToItsFloor) {
  VarianceFactorEstimate e({600.0, 30.0, 0.05, 10.0});
  EXPECT_FALSE(e.median());
  EXPECT_EQ(e.factor(), 1.0);
  e.add(t0(), 0.001 * 10, 10, 1.0);  // 10 dof: below min_dof
  e.add(t0() + 1.0, 0.001 * 10, 10, 1.0);
  EXPECT_EQ(e.factor(), 1.0);
  e.add(t0() + 2.0, 0.001 * 10, 10, 1.0);  // 10 (1 + e^(-1/600) + e^(-2/600)) < 30: still below
  EXPECT_LT(e.weight(), 30.0);
  EXPECT_EQ(e.factor(), 1.0);
  e.add(t0() + 3.0, 0.001 * 10, 10, 1.0);
  EXPECT_GE(e.weight(), 30.0);
  EXPECT_LT(*e.median(), 0.01);
  EXPECT_EQ(e.factor(), 0.05);  // the floor
  for (int i = 4; i < 200; ++i) e.add(t0() + i, 1e3 * 10, 10, 1.0);
  EXPECT_EQ(e.factor(), 10.0);  // the ceiling
}

TEST(VarianceFactor, IgnoresSamplesWithoutDegreesOfFreedom) {
  VarianceFactorEstimate e({600.0, 1.0, 1e-4, 1e3});
  e.add(t0(), 5.0, 0, 1.0);
  e.add(t0(), std::nan(""), 4, 1.0);
  e.add(t0(), -1.0, 4, 1.0);
  EXPECT_FALSE(e.median());
}

TEST(VarianceFactor, PositionFitChi2IsTheProjectionsResidual) {
  std::mt19937 rng(5);
  std::normal_distribution<double> n01;
  Eigen::MatrixXd H(9, 3);
  Eigen::VectorXd y(9);
  for (int i = 0; i < 9; ++i) {
    for (int j = 0; j < 3; ++j) H(i, j) = n01(rng);
    y(i) = n01(rng);
  }
  const FitChi2 f = position_fit_chi2(H, y);
  const Eigen::MatrixXd P = Eigen::MatrixXd::Identity(9, 9) - H * (H.transpose() * H).inverse() * H.transpose();
  EXPECT_EQ(f.dof, 6);
  EXPECT_NEAR(f.chi2, y.dot(P * y), 1e-10);
  // Three rows: no redundancy.
  EXPECT_EQ(position_fit_chi2(H.topRows(3), y.head(3)).dof, 0);
  // Rank-deficient geometry (two directions): not a sample.
  Eigen::MatrixXd H2 = H;
  H2.col(2) = H2.col(0);
  EXPECT_EQ(position_fit_chi2(H2, y).dof, 0);
}

TEST(VarianceFactor, PhaseFitRemovesTheIntegers) {
  // Two groups worth of rows: code (4) then phase (5) with whitened ambiguity columns.
  std::mt19937 rng(9);
  std::normal_distribution<double> n01;
  DdSystem sys;
  sys.n_code = 4;
  sys.n_phase = 5;
  sys.H_pos.resize(9, 3);
  for (int i = 0; i < 9; ++i)
    for (int j = 0; j < 3; ++j) sys.H_pos(i, j) = n01(rng);
  sys.H_amb = Eigen::MatrixXd::Zero(9, 5);
  sys.H_amb.bottomRows(5) = 47.6 * Eigen::MatrixXd::Identity(5, 5);
  const Eigen::Vector3d dr(0.3, -0.2, 0.1);
  Eigen::VectorXd n(5);
  n << 3, -7, 12, 0, 5;
  sys.y = sys.H_pos * dr + sys.H_amb * n;
  EXPECT_NEAR(phase_fit_chi2(sys, n).chi2, 0.0, 1e-9);
  EXPECT_EQ(phase_fit_chi2(sys, n).dof, 2);
  Eigen::VectorXd wrong = n;
  wrong(1) += 1;
  EXPECT_GT(phase_fit_chi2(sys, wrong).chi2, 100.0);
  EXPECT_NEAR(code_fit_chi2(sys).chi2, 0.0, 1e-9);
  EXPECT_EQ(code_fit_chi2(sys).dof, 1);
}

// The engine on synthetic data whose noise is a known fraction of the configured σ: code 0.3 m
// against 0.9 m (k 0.111), phase 2 mm against 4 mm (k 0.25), no elevation weighting on either.
TEST(VarianceFactor, EngineFactorsConvergeAndTheNisBecomesConsistent) {
  nav::NavStore nav = testing::load_test_nav();
  ASSERT_GT(nav.size(), 10u);
  const gnss::Vec3 base = gnss::ecef_from_geodetic({35.1347 * gnss::kDegToRad, 136.9776 * gnss::kDegToRad, 100.0});
  const gnss::Vec3 rover = base + gnss::Vec3(1200.0, -700.0, 300.0);
  testing::SynthOptions so;
  RtkOptions opt;
  opt.weighting = ElevationWeighting::kNone;
  opt.cn0_mask = Cn0Mask::kAbsolute;
  auto run = [&](bool on, double& nis_mean, int& fixed, double& k_code, double& k_phase) {
    std::mt19937 rng(42);
    RtkOptions o = opt;
    o.variance_factor = on;
    RtkEngine eng(o, nav, base, {}, default_difference_table());
    double nis = 0;
    int n = 0;
    fixed = 0;
    for (int k = 0; k < 400; ++k) {
      const auto t = testing::kStart() + 60.0 + 0.2 * k;
      auto eb = testing::synth_epoch(nav, t, base, 2e-4, 1, rng, so);
      auto er = testing::synth_epoch(nav, t, rover, -5e-4, 2, rng, so);
      const EpochSolution s = eng.process(er, &eb);
      if (k >= 200 && s.diag.nis_dof > 0) {
        nis += s.diag.nis_per_dof;
        ++n;
      }
      if (s.status == FixStatus::kFixed) {
        ++fixed;
        EXPECT_LT((s.r_ecef_m - rover).norm(), 0.02) << "epoch " << k;
      }
      k_code = s.diag.variance_factor_code;
      k_phase = s.diag.variance_factor_phase;
    }
    nis_mean = n ? nis / n : 0.0;
  };
  double nis_off = 0, nis_on = 0, kc = 0, kp = 0;
  int fixed_off = 0, fixed_on = 0;
  run(false, nis_off, fixed_off, kc, kp);
  EXPECT_EQ(kc, 1.0);
  EXPECT_EQ(kp, 1.0);
  run(true, nis_on, fixed_on, kc, kp);
  EXPECT_NEAR(kc / (0.3 * 0.3 / (0.9 * 0.9)), 1.0, 0.2);
  EXPECT_NEAR(kp / (0.002 * 0.002 / (0.004 * 0.004)), 1.0, 0.2);
  EXPECT_LT(nis_off, 0.3);             // the configured σ: far below nominal
  EXPECT_NEAR(nis_on, 1.0, 0.3);       // scaled: consistent
  EXPECT_GE(fixed_on, fixed_off);
}

}  // namespace
}  // namespace ldrn::rtk
