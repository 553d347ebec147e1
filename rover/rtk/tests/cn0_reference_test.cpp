// The C/N0 reference learnt from a receiver's own data (cn0_reference.hpp) and the relative C/N0
// mask through the screening and the engine (RtkOptions::cn0_mask = relative).
#include "rover/rtk/cn0_reference.hpp"

#include <gtest/gtest.h>

#include "rover/rtk/double_difference.hpp"
#include "rover/rtk/engine.hpp"
#include "rover/rtk/tests/synthetic.hpp"

namespace ldrn::rtk {
namespace {

constexpr double kDeg = gnss::kDegToRad;
const gnss::Signal kL1 = gnss::signals::kGpsL1CA;

TEST(Cn0Reference, QuantileOfTheBinExactToTheHistogramStep) {
  Cn0Reference r({0.9, 5.0, 10});
  // 100 samples at 42.5° (bin 8): 30.0, 30.1, ..., 39.9 dB-Hz. The 0.9-quantile is the 90th
  // value, 38.9, in the histogram bin [38.75, 39.0): reported at its centre.
  for (int i = 0; i < 100; ++i) r.add(kL1, 42.5 * kDeg, 30.0 + 0.1 * i);
  const auto q = r.reference_dbhz(kL1, 41.0 * kDeg);
  ASSERT_TRUE(q);
  EXPECT_NEAR(*q, 38.875, 1e-9);
  EXPECT_EQ(r.samples(kL1), 100);
  // Another signal has learnt nothing.
  EXPECT_FALSE(r.reference_dbhz(gnss::signals::kGpsL2CL, 41.0 * kDeg));
}

TEST(Cn0Reference, TooFewSamplesGiveNoReferenceThenTheWindowWidens) {
  Cn0Reference r({0.5, 5.0, 20});
  for (int i = 0; i < 19; ++i) r.add(kL1, 62.0 * kDeg, 45.0);
  EXPECT_FALSE(r.reference_dbhz(kL1, 62.0 * kDeg));
  r.add(kL1, 62.0 * kDeg, 45.0);
  ASSERT_TRUE(r.reference_dbhz(kL1, 62.0 * kDeg));
  EXPECT_NEAR(*r.reference_dbhz(kL1, 62.0 * kDeg), 45.125, 1e-9);
  // 15° away (3 bins): the window reaches the samples; 20° away (4 bins) it does not.
  EXPECT_TRUE(r.reference_dbhz(kL1, 47.0 * kDeg));
  EXPECT_FALSE(r.reference_dbhz(kL1, 42.0 * kDeg));
  // A sparse bin next to a full one takes the window: 5 samples at 30 dB-Hz in bin 11, the
  // 20 at 45 in bin 12: the window ±1 holds 25, median 45.
  for (int i = 0; i < 5; ++i) r.add(kL1, 57.0 * kDeg, 30.0);
  EXPECT_NEAR(*r.reference_dbhz(kL1, 57.0 * kDeg), 45.125, 1e-9);
}

TEST(Cn0Reference, BinsSeparateElevationsAndSignals) {
  Cn0Reference r({0.9, 5.0, 10});
  for (int i = 0; i < 50; ++i) {
    r.add(kL1, 17.0 * kDeg, 36.0);  // low satellites weaker ...
    r.add(kL1, 80.0 * kDeg, 49.0);  // ... than high ones
    r.add(gnss::signals::kGpsL2CL, 80.0 * kDeg, 30.0);
  }
  EXPECT_NEAR(*r.reference_dbhz(kL1, 16.0 * kDeg), 36.125, 1e-9);
  EXPECT_NEAR(*r.reference_dbhz(kL1, 81.0 * kDeg), 49.125, 1e-9);
  EXPECT_NEAR(*r.reference_dbhz(gnss::signals::kGpsL2CL, 81.0 * kDeg), 30.125, 1e-9);
  // Non-finite input is ignored.
  r.add(kL1, std::nan(""), 40.0);
  r.add(kL1, 20.0 * kDeg, std::numeric_limits<double>::infinity());
  EXPECT_EQ(r.samples(kL1), 100);
}

// A u-blox-like receiver pair: every signal 8 dB weaker than the synthetic default (37 dB-Hz,
// under the paper's 37.5 absolute mask).
struct WeakPair {
  nav::NavStore nav = testing::load_test_nav();
  gnss::Vec3 base = gnss::ecef_from_geodetic({35.1347 * gnss::kDegToRad, 136.9776 * gnss::kDegToRad, 100.0});
  gnss::Vec3 rover = base + gnss::Vec3(800.0, -500.0, 20.0);
  std::mt19937 rng{11};
  testing::SynthOptions so;
  WeakPair() { so.cn0_dbhz = 37.0; }
  std::pair<gnss::ObsEpoch, gnss::ObsEpoch> epoch(double t_s) {
    const auto t = testing::kStart() + t_s;
    return {testing::synth_epoch(nav, t, rover, -5e-4, 2, rng, so), testing::synth_epoch(nav, t, base, 2e-4, 1, rng, so)};
  }
};

TEST(Cn0Mask, AbsoluteMaskScreensAWeakReceiverTheRelativeOneDoesNot) {
  WeakPair p;
  RtkOptions abs;
  abs.cn0_mask = Cn0Mask::kAbsolute;
  RtkOptions rel = abs;
  rel.cn0_mask = Cn0Mask::kRelative;
  rel.cn0_rel_min_samples = 10;
  RtkEngine ea(abs, p.nav, p.base, {}, default_difference_table());
  RtkEngine er(rel, p.nav, p.base, {}, default_difference_table());
  EpochSolution sa, sr;
  for (int k = 0; k < 20; ++k) {
    auto [r, b] = p.epoch(0.2 * k);
    sa = ea.process(r, &b);
    sr = er.process(r, &b);
  }
  EXPECT_EQ(sa.diag.n_candidates, 0);
  EXPECT_GT(sa.diag.n_screened, 8);
  EXPECT_NE(sa.status, FixStatus::kFixed);
  EXPECT_GE(sr.diag.n_candidates, 8);
  int cn0_screened = 0;
  for (const auto& s : sr.diag.screened) cn0_screened += s.reason == "cn0";
  EXPECT_EQ(cn0_screened, 0);
  EXPECT_EQ(sr.status, FixStatus::kFixed);
  EXPECT_LT((sr.r_ecef_m - p.rover).norm(), 0.05);
}

TEST(Cn0Mask, RelativeMaskScreensASignalFarBelowTheReceiversOwnLevel) {
  WeakPair p;
  RtkOptions rel;
  rel.cn0_mask = Cn0Mask::kRelative;
  rel.cn0_rel_min_samples = 10;
  rel.cn0_rel_margin_db = 8.0;
  rel.cn0_rel_bin_deg = 90.0;  // one bin: the synthetic C/N0 does not depend on elevation
  RtkEngine e(rel, p.nav, p.base, {}, default_difference_table());
  for (int k = 0; k < 10; ++k) {
    auto [r, b] = p.epoch(0.2 * k);
    e.process(r, &b);
  }
  // One rover signal attenuated by 10 dB (reflected only), one by 6 dB: the reference is 37,
  // the threshold 29: the first is screened, the second is not.
  auto [r, b] = p.epoch(2.0);
  ASSERT_GE(r.sats.size(), 3u);
  const gnss::SatId weak = r.sats[0].sat, mid = r.sats[1].sat;
  for (auto& o : r.sats[0].signals) o.cn0_dbhz = 27.0;
  for (auto& o : r.sats[1].signals) o.cn0_dbhz = 31.0;
  const EpochSolution s = e.process(r, &b);
  int weak_cn0 = 0, mid_cn0 = 0;
  for (const auto& x : s.diag.screened) {
    weak_cn0 += x.sat == weak && x.reason == "cn0";
    mid_cn0 += x.sat == mid && x.reason == "cn0";
  }
  EXPECT_GE(weak_cn0, 1);
  EXPECT_EQ(mid_cn0, 0);
}

TEST(Cn0Mask, RelativeMaskFallsBackToTheAbsoluteOneUntilLearnt) {
  WeakPair p;
  RtkOptions rel;
  rel.cn0_mask = Cn0Mask::kRelative;
  rel.cn0_rel_min_samples = 1000000;  // never learnt
  RtkEngine e(rel, p.nav, p.base, {}, default_difference_table());
  auto [r, b] = p.epoch(0.0);
  const EpochSolution s = e.process(r, &b);
  EXPECT_EQ(s.diag.n_candidates, 0);  // 37 < cn0_min_dbhz = 37.5 everywhere
}

}  // namespace
}  // namespace ldrn::rtk
