// The dynamics-consistency check of a candidate fix (fix_track.hpp; RtkOptions::fix_dynamics_alpha)
// and the start-of-track test (fix_start_pf_ils_max), alone and through the engine.
#include "rover/rtk/fix_track.hpp"

#include <gtest/gtest.h>

#include <random>

#include "rover/rtk/engine.hpp"
#include "rover/rtk/numerics/distributions.hpp"
#include "rover/rtk/tests/synthetic.hpp"

namespace ldrn::rtk {
namespace {

const gnss::Vec3 kR0 = gnss::ecef_from_geodetic({35.1347 * gnss::kDegToRad, 136.9776 * gnss::kDegToRad, 100.0});

FixTrack::Mat6 start_cov(double sp, double sv) {
  FixTrack::Mat6 P = FixTrack::Mat6::Zero();
  P.diagonal() << sp * sp, sp * sp, sp * sp, sv * sv, sv * sv, sv * sv;
  return P;
}

TEST(FixTrack, StatisticIsTheMahalanobisDistanceOfThePrediction) {
  // No process noise to speak of: the prediction after 1 s is r0 + v, P_rr = P_rr0 + P_vv.
  FixTrack tr({1e-6, 1e-6, 0.001, 5.0});
  FixTrack::Vec6 x;
  const gnss::Vec3 v(1.0, -2.0, 0.5);
  x << kR0, v;
  const auto t0 = testing::kStart();
  tr.start(t0, x, start_cov(0.03, 0.04));
  ASSERT_TRUE(tr.recent(t0 + 1.0));
  const Eigen::Matrix3d C = Eigen::Matrix3d::Identity() * 0.02 * 0.02;
  const gnss::Vec3 off(0.1, 0.0, -0.05);
  const FixTrackTest t = tr.test(t0 + 1.0, kR0 + v + off, C);
  const double s2 = 0.03 * 0.03 + 0.04 * 0.04 + 0.02 * 0.02;
  EXPECT_NEAR(t.d2, off.squaredNorm() / s2, 1e-6 * t.d2);
  EXPECT_NEAR(t.threshold, chi2_upper_quantile(0.001, 3), 1e-9);
  EXPECT_EQ(t.passed, t.d2 <= t.threshold);
  EXPECT_TRUE(t.passed);  // 5.3 < 16.3
  EXPECT_FALSE(tr.test(t0 + 1.0, kR0 + v + 3.0 * off, C).passed);  // 48 > 16.3
}

TEST(FixTrack, GapDropsTheTrack) {
  FixTrack tr({0.4, 0.06, 0.001, 5.0});
  FixTrack::Vec6 x;
  x << kR0, gnss::Vec3::Zero();
  const auto t0 = testing::kStart();
  EXPECT_FALSE(tr.recent(t0));
  tr.start(t0, x, start_cov(0.01, 0.1));
  EXPECT_TRUE(tr.recent(t0 + 5.0));
  EXPECT_FALSE(tr.recent(t0 + 5.1));
  EXPECT_FALSE(tr.recent(t0 - 1.0));  // time backwards
  tr.clear();
  EXPECT_FALSE(tr.recent(t0 + 1.0));
}

// Right fixes of a vehicle that follows the model pass at about the nominal rate; a 1 m jump
// after steady tracking at 5 Hz does not. Seed printed.
TEST(FixTrack, RightFixesOfAnNcvVehiclePassAJumpDoesNot) {
  const unsigned seed = 20261217;
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01;
  const double qh = 0.4, qv = 0.06, dt = 0.2, sf = 0.01;
  FixTrack tr({qh, qv, 0.001, 5.0});
  const gnss::Mat3 Renu = gnss::R_enu_from_ecef(gnss::geodetic_from_ecef(kR0));
  gnss::Vec3 r = kR0, v = Renu.transpose() * gnss::Vec3(8.0, 3.0, 0.0);
  const auto t0 = testing::kStart();
  FixTrack::Vec6 x;
  x << r, v;
  tr.start(t0, x, start_cov(sf, 0.5));
  const Eigen::Matrix3d C = Eigen::Matrix3d::Identity() * sf * sf;
  int fails = 0, n = 0;
  for (int k = 1; k <= 3000; ++k) {
    // Exact NCV discretisation per ENU axis: velocity random walk with intensity q.
    r += v * dt;
    for (int a = 0; a < 3; ++a) {
      const double q = (a < 2 ? qh * qh : qv * qv);
      const double w1 = n01(rng), w2 = n01(rng);
      // [dr, dv] ~ N(0, q [dt³/3 dt²/2; dt²/2 dt]) via its Cholesky factor
      const double l11 = std::sqrt(q * dt * dt * dt / 3.0), l21 = q * dt * dt / 2.0 / l11;
      const double l22 = std::sqrt(q * dt - l21 * l21);
      gnss::Vec3 e = gnss::Vec3::Zero();
      e(a) = 1.0;
      const gnss::Vec3 ax = Renu.transpose() * e;
      r += ax * (l11 * w1);
      v += ax * (l21 * w1 + l22 * w2);
    }
    const gnss::Vec3 meas = r + sf * gnss::Vec3(n01(rng), n01(rng), n01(rng));
    const auto t = t0 + dt * k;
    const FixTrackTest res = tr.test(t, meas, C);
    ++n;
    if (!res.passed) ++fails;
    else tr.update(t, meas, C);
  }
  EXPECT_LT(fails, 12) << "seed " << seed << ": " << fails << " of " << n << " right fixes refused (nominal 3)";
  // A 1 m horizontal jump in the next epoch.
  const auto t = t0 + dt * 3001;
  const gnss::Vec3 jump = r + v * dt + Renu.transpose() * gnss::Vec3(1.0, 0.0, 0.0);
  EXPECT_FALSE(tr.test(t, jump, C).passed) << "seed " << seed << " d2 " << tr.test(t, jump, C).d2;
}

// Through the engine: a static rover fixed for 2 s at 5 Hz, then its observations jump 1 m
// (a jump no vehicle of the model makes in 0.2 s) and stay there for 3 s. Without the dynamics
// check the engine fixes at the new place; with it a fix there is refused while the track's
// prediction puts it beyond χ²_α(3) (the prediction widens with time: q dt³/3 per axis, so after
// about 1 s the track takes the new place: the check bounds jumps, not offsets).
TEST(FixDynamics, EngineRefusesFixesThatJump) {
  const nav::NavStore nav = testing::load_test_nav();
  const gnss::Vec3 base = kR0;
  const gnss::Vec3 rover = base + gnss::Vec3(600.0, -300.0, 10.0);
  const gnss::Mat3 Renu = gnss::R_enu_from_ecef(gnss::geodetic_from_ecef(rover));
  const gnss::Vec3 jump = Renu.transpose() * gnss::Vec3(1.0, 0.0, 0.0);
  auto run = [&](double alpha) {
    RtkOptions o;
    o.fix_dynamics_alpha = alpha;
    RtkEngine e(o, nav, base, {}, default_difference_table());
    std::mt19937 rng(5);
    testing::SynthOptions so;
    std::vector<EpochSolution> out;
    for (int k = 0; k < 25; ++k) {
      const auto t = testing::kStart() + 0.2 * k;
      const gnss::Vec3 at = k < 10 ? rover : gnss::Vec3(rover + jump);
      const auto b = testing::synth_epoch(nav, t, base, 2e-4, 1, rng, so);
      const auto r = testing::synth_epoch(nav, t, at, -5e-4, 2, rng, so);
      out.push_back(e.process(r, &b));
    }
    return out;
  };
  const auto off = run(0.0);
  const auto on = run(0.001);
  const double thr = chi2_upper_quantile(0.001, 3);
  for (int k = 1; k < 10; ++k) {
    EXPECT_EQ(on[k].status, FixStatus::kFixed) << "epoch " << k;
    EXPECT_TRUE(on[k].diag.dynamics_tested) << "epoch " << k;
    EXPECT_LE(on[k].diag.dynamics_d2, thr) << "epoch " << k;
  }
  int fixed_off = 0, fixed_on = 0, rejected_on = 0, first_off = -1;
  for (int k = 10; k < 25; ++k) {
    if (off[k].status == FixStatus::kFixed) {
      ++fixed_off;
      if (first_off < 0) first_off = k;
      EXPECT_LT((off[k].r_ecef_m - (rover + jump)).norm(), 0.05) << "epoch " << k;
    }
    fixed_on += on[k].status == FixStatus::kFixed;
    if (on[k].diag.dynamics_rejected) {
      ++rejected_on;
      EXPECT_GT(on[k].diag.dynamics_d2, thr) << "epoch " << k;
      EXPECT_NE(on[k].status, FixStatus::kFixed) << "epoch " << k;
    }
    if (on[k].status == FixStatus::kFixed && on[k].diag.dynamics_tested) {
      EXPECT_LE(on[k].diag.dynamics_d2, thr) << "epoch " << k;
    }
  }
  ASSERT_GE(first_off, 10);
  EXPECT_LE(first_off, 15);
  // The first fixes at the new place are refused ...
  EXPECT_NE(on[first_off].status, FixStatus::kFixed);
  EXPECT_TRUE(on[first_off].diag.dynamics_rejected);
  EXPECT_GE(rejected_on, 3);
  // ... and later ones, once the prediction is wide enough, are published.
  EXPECT_LT(fixed_on, fixed_off);
  EXPECT_GT(fixed_on, 0);
}

// The start-of-track test: with no recent track, a fix needs P_f,B ≤ fix_start_pf_ils_max.
TEST(FixDynamics, StartOfTrackNeedsAStrongModel) {
  const nav::NavStore nav = testing::load_test_nav();
  const gnss::Vec3 base = kR0, rover = base + gnss::Vec3(600.0, -300.0, 10.0);
  auto first = [&](double pf_max) {
    RtkOptions o;
    o.fix_dynamics_alpha = 0.001;
    o.fix_start_pf_ils_max = pf_max;
    RtkEngine e(o, nav, base, {}, default_difference_table());
    std::mt19937 rng(9);
    testing::SynthOptions so;
    const auto t = testing::kStart();
    const auto b = testing::synth_epoch(nav, t, base, 2e-4, 1, rng, so);
    const auto r = testing::synth_epoch(nav, t, rover, -5e-4, 2, rng, so);
    return e.process(r, &b);
  };
  const EpochSolution loose = first(0.0);
  ASSERT_EQ(loose.status, FixStatus::kFixed);
  const double pf = loose.diag.pf_ils;
  ASSERT_GT(pf, 0.0);
  EXPECT_EQ(first(pf * 2.0).status, FixStatus::kFixed);
  const EpochSolution strict = first(pf * 0.5);
  EXPECT_NE(strict.status, FixStatus::kFixed);
  EXPECT_TRUE(strict.diag.start_rejected);
}

}  // namespace
}  // namespace ldrn::rtk
