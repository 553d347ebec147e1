// Confirmed carried fixes (fix_confirmation.hpp; RtkOptions ambiguity_mode = confirmed): the rule
// alone on hand-made sequences, and through the engine against an epoch-mode and a
// persistent-mode engine on the same data.
#include "rover/rtk/fix_confirmation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "rover/rtk/engine.hpp"
#include "rover/rtk/tests/synthetic.hpp"

namespace ldrn::rtk {
namespace {

const gnss::Vec3 kR{-3.8e6, 3.5e6, 3.6e6};
gnss::GpsTime at(double s) { return gnss::GpsTime::from_week_tow(2200, 1000.0 + s); }

// One epoch of the sequence: E = epoch engine fixed (at kR + de), C = carried engine fixed (kR + dc).
struct Step {
  bool e;
  bool c;
  double de = 0, dc = 0;  // metres along x
};

std::vector<bool> run(FixConfirmation& f, const std::vector<Step>& steps, double dt = 0.2) {
  std::vector<bool> out;
  for (size_t k = 0; k < steps.size(); ++k) {
    const auto& s = steps[k];
    out.push_back(f.take_carried(at(dt * static_cast<double>(k)), s.e, kR + gnss::Vec3(s.de, 0, 0), s.c,
                                 kR + gnss::Vec3(s.dc, 0, 0)));
  }
  return out;
}

TEST(FixConfirmation, NothingIsTakenWithoutAConfirmation) {
  FixConfirmation f({0.05, 30.0, 1.0});
  // The carried engine fixed throughout, the epoch engine never: no epoch fix vouched for it.
  const auto out = run(f, std::vector<Step>(20, Step{false, true}));
  for (size_t k = 0; k < out.size(); ++k) EXPECT_FALSE(out[k]) << k;
  EXPECT_EQ(f.strength(), 0);
}

TEST(FixConfirmation, OneAgreeingEpochVouchesForTheSingleWindowOnly) {
  FixConfirmation f({0.05, 30.0, 1.0});
  std::vector<Step> s{{true, true, 0.0, 0.01}};          // t = 0: both fixed, 1 cm apart
  for (int k = 1; k <= 10; ++k) s.push_back({false, true});  // t = 0.2 .. 2.0
  const auto out = run(f, s);
  EXPECT_FALSE(out[0]);  // the epoch engine's own fix is published where it has one
  for (int k = 1; k <= 5; ++k) EXPECT_TRUE(out[static_cast<size_t>(k)]) << k;   // ≤ 1 s after
  for (int k = 6; k <= 10; ++k) EXPECT_FALSE(out[static_cast<size_t>(k)]) << k; // > 1 s after
  EXPECT_EQ(f.strength(), 1);
}

TEST(FixConfirmation, TwoAgreeingEpochsVouchForTheLongWindow) {
  FixConfirmation f({0.05, 3.0, 1.0});
  std::vector<Step> s{{true, true}, {true, true, 0.0, -0.02}};
  for (int k = 0; k < 20; ++k) s.push_back({false, true});  // t = 0.4 .. 4.2
  const auto out = run(f, s);
  EXPECT_EQ(f.strength(), 2);
  for (size_t k = 2; k < out.size(); ++k) {
    const double since = 0.2 * static_cast<double>(k) - 0.2;  // the last confirmation was at 0.2 s
    EXPECT_EQ(out[k], since <= 3.0 + 1e-9) << k;
  }
}

TEST(FixConfirmation, ARunEndsWhenTheCarriedEngineLosesItsFixOrTheTwoDisagree) {
  FixConfirmation f({0.05, 30.0, 30.0});
  // Confirmed, then a float epoch of the carried engine: its next fixes are a new run.
  const auto a = run(f, {{true, true}, {true, true}, {false, true}, {false, false}, {false, true}, {false, true}});
  EXPECT_TRUE(a[2]);
  EXPECT_FALSE(a[3]);
  EXPECT_FALSE(a[4]);
  EXPECT_FALSE(a[5]);
  FixConfirmation g({0.05, 30.0, 30.0});
  // Confirmed, then both fixed 6 cm apart: the carried run is no longer vouched for.
  const auto b = run(g, {{true, true}, {true, true}, {false, true}, {true, true, 0.0, 0.06}, {false, true}});
  EXPECT_TRUE(b[2]);
  EXPECT_FALSE(b[3]);
  EXPECT_FALSE(b[4]);
  EXPECT_EQ(g.strength(), 0);
}

TEST(FixConfirmation, ConfirmationsMustBeConsecutiveToCountTwice) {
  FixConfirmation f({0.05, 30.0, 1.0});
  // Two agreeing epochs with an epoch-float epoch between: strength 1 each time, the short window.
  std::vector<Step> s{{true, true}, {false, true}, {true, true}};
  for (int k = 0; k < 10; ++k) s.push_back({false, true});
  const auto out = run(f, s);
  EXPECT_TRUE(out[1]);
  EXPECT_EQ(f.strength(), 1);
  EXPECT_TRUE(out[3]);    // 0.2 s after the second confirmation
  EXPECT_FALSE(out[12]);  // 2.0 s after it
}

// --- through the engine ---

struct EngineRun {
  std::vector<EpochSolution> sols;
  std::vector<double> err_m;
};

// Epochs of 0.2 s, Doppler at both receivers. The first 10 dual-frequency open sky; then in every
// 10: two such epochs, then L1 alone on kKeep satellites, with a gap of kGapS in the data before
// the fifth. The epoch mode fixes the open-sky epochs and, on its tight prior, the L1 epochs after
// them, but not those after the gap (its prior grows loose over it); carried ambiguities bridge
// the gap.
constexpr size_t kKeep = 9;
constexpr double kGapS = 3.0;
EngineRun run_engine(AmbiguityMode mode, double tolerance_m) {
  const nav::NavStore nav = testing::load_test_nav();
  const gnss::Vec3 base = gnss::ecef_from_geodetic({35.1347 * gnss::kDegToRad, 136.9776 * gnss::kDegToRad, 100.0});
  const gnss::Vec3 rover0 = base + gnss::Vec3(1200.0, -700.0, 300.0), vel(6.0, -4.0, 0.2);
  testing::SynthOptions so;
  std::mt19937 rng{42};
  RtkOptions opt;
  opt.ambiguity_mode = mode;
  opt.confirm_tolerance_m = tolerance_m;
  RtkEngine eng(opt, nav, base, {}, default_difference_table());
  EngineRun r;
  gnss::ObsEpoch pb, pr;
  double t_prev = 0;
  for (int k = -1; k < 60; ++k) {
    const double dt = 0.2 * k + (k >= 14 ? kGapS * ((k - 4) / 10) : 0.0);
    const auto t = testing::kStart() + 60.0 + dt;
    auto eb = testing::synth_epoch(nav, t, base, 2e-4, 1, rng, so);
    auto er = testing::synth_epoch(nav, t, rover0 + vel * dt, -5e-4 + 1e-6 * k, 2, rng, so);
    for (auto* e : {&eb, &er}) {
      const auto& prev = e == &eb ? pb : pr;
      if (k >= 0)
        for (auto& s : e->sats)
          if (const auto* ps = prev.find(s.sat))
            for (auto& o : s.signals)
              if (const auto* po = ps->find(o.sig)) o.doppler_hz = -(*o.carrier_cyc - *po->carrier_cyc) / (dt - t_prev);
    }
    pb = eb;
    pr = er;
    t_prev = dt;
    if (k < 0) continue;
    if (k >= 10 && k % 10 >= 2) {
      if (er.sats.size() > kKeep) er.sats.resize(kKeep);
      for (auto& s : er.sats)
        std::erase_if(s.signals, [](const auto& o) { return std::abs(o.sig.carrier_hz() - gnss::kFreqL1_hz) > 1.0; });
    }
    r.sols.push_back(eng.process(er, &eb));
    r.err_m.push_back((r.sols.back().r_ecef_m - (rover0 + vel * dt)).norm());
  }
  return r;
}

TEST(RtkEngineConfirmed, PublishesTheEpochModeAndOnlyConfirmedCarriedFixes) {
  const EngineRun e = run_engine(AmbiguityMode::kEpoch, 0.05);
  const EngineRun p = run_engine(AmbiguityMode::kPersistent, 0.05);
  const EngineRun c = run_engine(AmbiguityMode::kConfirmed, 0.05);
  ASSERT_EQ(c.sols.size(), e.sols.size());
  int e_fixed = 0, p_fixed = 0, c_fixed = 0, carried = 0;
  for (size_t k = 0; k < c.sols.size(); ++k) {
    const auto& s = c.sols[k];
    e_fixed += e.sols[k].status == FixStatus::kFixed;
    p_fixed += p.sols[k].status == FixStatus::kFixed;
    c_fixed += s.status == FixStatus::kFixed;
    if (s.diag.carried_confirmed) {
      ++carried;
      // the persistent engine's fix, where the epoch mode has none
      EXPECT_NE(e.sols[k].status, FixStatus::kFixed) << k;
      EXPECT_EQ(p.sols[k].status, FixStatus::kFixed) << k;
      EXPECT_EQ(s.r_ecef_m, p.sols[k].r_ecef_m) << k;
      EXPECT_GE(s.diag.confirm_strength, 1) << k;
      EXPECT_LT(c.err_m[k], 0.05) << k;
    } else {
      // otherwise exactly the epoch mode's solution: the two engines share no state
      EXPECT_EQ(s.status, e.sols[k].status) << k;
      EXPECT_EQ(s.r_ecef_m, e.sols[k].r_ecef_m) << k;
    }
  }
  std::printf("fixed of %zu: epoch %d, persistent %d, confirmed %d (%d carried)\n", c.sols.size(), e_fixed, p_fixed,
              c_fixed, carried);
  // The scenario is one where carried ambiguities fix more (measured: epoch 30, persistent 59 of
  // 60, confirmed 54, 24 of them carried).
  EXPECT_GT(p_fixed, e_fixed + 10);
  EXPECT_GE(carried, 10);
  EXPECT_EQ(c_fixed, e_fixed + carried);
  // No agreement can be close enough: no carried fix is ever taken.
  const EngineRun strict = run_engine(AmbiguityMode::kConfirmed, 1e-12);
  for (size_t k = 0; k < strict.sols.size(); ++k) {
    EXPECT_FALSE(strict.sols[k].diag.carried_confirmed) << k;
    EXPECT_EQ(strict.sols[k].r_ecef_m, e.sols[k].r_ecef_m) << k;
  }
}

}  // namespace
}  // namespace ldrn::rtk
