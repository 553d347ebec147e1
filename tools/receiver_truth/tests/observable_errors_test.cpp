// observable_errors on synthetic epochs with known defects: a receiver clock that drifts, a
// common phase offset per band, integer ambiguities, noise (seeded), and injected a code bias, a
// wrong half cycle, a cycle slip and a loss of lock. Each must show where it was put and nowhere
// else.
#include "tools/receiver_truth/observable_errors.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <random>

#include "common/gnss/constants.hpp"

namespace ldrn::receiver_truth {
namespace {

using gnss::GpsTime;
using gnss::SatId;
using gnss::Signal;
namespace sg = gnss::signals;

struct Sim {
  SatId sat;
  Signal sig;
  double r0_m, v_mps;
  double n_cyc;          // integer ambiguity
  double code_bias_m = 0;
  double extra_cyc = 0;  // a wrong half cycle: 0.5
  int slip_at = -1;      // epoch index from which one cycle is added (no LLI)
  int lli_at = -1;       // epoch index with LLI bit 0 (a new arc)
};

struct Fixture {
  std::vector<Sim> sims{
      {{gnss::System::Gps, 1}, sg::kGpsL1CA, 2.1e7, 300, 1000},
      {{gnss::System::Gps, 2}, sg::kGpsL1CA, 2.2e7, -400, -2000},
      {{gnss::System::Gps, 3}, sg::kGpsL1CA, 2.3e7, 100, 33, 0, 0.5},                 // wrong half cycle
      {{gnss::System::Gps, 4}, sg::kGpsL1CA, 2.0e7, -50, 77, 0, 0, 50},               // slip
      {{gnss::System::Galileo, 5}, sg::kGalE1BC, 2.4e7, 200, 5, 2.0},                  // code bias
      {{gnss::System::Gps, 1}, sg::kGpsL2CML, 2.1e7, 300, 17},
      {{gnss::System::Gps, 2}, sg::kGpsL2CML, 2.2e7, -400, -9, 0, 0, -1, 70},          // loss of lock
  };
  static constexpr int kEpochs = 100;
  GpsTime t0 = GpsTime::from_week_tow(2269, 534600.0);
  std::vector<gnss::ObsEpoch> epochs;
  uint64_t seed = 20261217;

  double clock_s(double t) const { return 1e-7 + 2e-9 * t; }
  double range(const Sim& s, double t) const { return s.r0_m + s.v_mps * t; }

  Fixture() { build(); }
  void build() {
    epochs.clear();
    std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> code_noise(0, 0.3), phase_noise(0, 0.002);
    for (int k = 0; k < kEpochs; ++k) {
      const double t = 0.2 * k;
      gnss::ObsEpoch e;
      e.time = t0 + t;
      for (const auto& s : sims) {
        const double lambda = s.sig.wavelength_m();
        const double band_offset_cyc = s.sig.band == '1' ? 0.3 : -0.2;
        gnss::SignalObs o;
        o.sig = s.sig;
        o.pseudorange_m = range(s, t) + gnss::kSpeedOfLight_mps * clock_s(t) + s.code_bias_m + code_noise(rng);
        o.carrier_cyc = (range(s, t) + gnss::kSpeedOfLight_mps * clock_s(t)) / lambda + s.n_cyc + band_offset_cyc + s.extra_cyc +
                        (s.slip_at >= 0 && k >= s.slip_at ? 1.0 : 0.0) + phase_noise(rng) / lambda;
        o.cn0_dbhz = 45;
        if (k == s.lli_at) o.lli = 1;
        auto it = std::find_if(e.sats.begin(), e.sats.end(), [&](const gnss::SatObs& x) { return x.sat == s.sat; });
        if (it == e.sats.end()) {
          e.sats.push_back({s.sat, {}});
          it = e.sats.end() - 1;
        }
        it->signals.push_back(o);
      }
      epochs.push_back(e);
    }
  }

  TruthFn truth() const {
    return [this](const SatId& sat, const Signal& sig, const GpsTime& t) -> std::optional<Truth> {
      for (const auto& s : sims)
        if (s.sat == sat && s.sig == sig) return Truth{range(s, t - t0), range(s, t - t0) / sig.wavelength_m(), 45};
      return std::nullopt;
    };
  }
};

const Arc* find_arc(const ObservableErrors& r, const SatId& sat, const Signal& sig, int nth = 0) {
  for (const auto& a : r.arcs)
    if (a.sat == sat && a.sig == sig && nth-- == 0) return &a;
  return nullptr;
}

TEST(ObservableErrors, FindsEachInjectedDefectAndOnlyThere) {
  Fixture f;
  const auto r = observable_errors(f.epochs, f.truth());
  ASSERT_EQ(r.arcs.size(), 8u);  // 7 signals, one of them split by the loss of lock
  EXPECT_EQ(r.signals_without_truth, 0);
  for (const auto& a : r.arcs) {
    const bool half = a.sat.prn == 3;
    const bool slip = a.sat.prn == 4;
    EXPECT_NEAR(std::abs(a.frac_cyc), half ? 0.5 : 0.0, slip ? 0.5 : 0.02) << a.sat.to_string() << a.sig.code();
    EXPECT_EQ(a.slips, slip ? 1 : 0) << a.sat.to_string() << a.sig.code();
    EXPECT_NEAR(a.code_bias_m, a.sat.sys == gnss::System::Galileo ? 2.0 : 0.0, 0.15) << a.sat.to_string() << a.sig.code();
  }
  const auto* lost0 = find_arc(r, {gnss::System::Gps, 2}, sg::kGpsL2CML, 0);
  const auto* lost1 = find_arc(r, {gnss::System::Gps, 2}, sg::kGpsL2CML, 1);
  ASSERT_TRUE(lost0 && lost1);
  EXPECT_EQ(lost0->epochs, 70);
  EXPECT_EQ(lost1->epochs, 30);
  // The code clock is the receiver clock (GPS L1 C/A biases taken as 0), to the code noise.
  ASSERT_EQ(r.code_clock_s.size(), static_cast<size_t>(Fixture::kEpochs));
  for (size_t k = 0; k < r.code_clock_s.size(); ++k)
    EXPECT_NEAR(r.code_clock_s[k], f.clock_s(0.2 * static_cast<double>(k)), 1.5e-9) << k;
  // Residuals away from the slipped arc: the injected noise (2 mm, 0.3 m).
  double ss_phase = 0, ss_code = 0;
  int n = 0;
  for (const auto& x : r.residuals) {
    if (x.sat.prn == 4 && x.sig == sg::kGpsL1CA) continue;
    ss_phase += x.phase_m * x.phase_m;
    ss_code += x.code_m * x.code_m;
    ++n;
  }
  EXPECT_NEAR(std::sqrt(ss_phase / n), 0.002, 0.0006);
  EXPECT_NEAR(std::sqrt(ss_code / n), 0.3, 0.06);
}

TEST(ObservableErrors, CountsHalfCycleSlipsAndUnresolvedEpochs) {
  Fixture f;
  f.sims = {f.sims[0], f.sims[1], f.sims[2], f.sims[5]};
  f.sims[2].extra_cyc = 0;
  f.build();
  // A half-cycle step on PRN 2 (L1) at epoch 40, flagged LLI bit 1 before it.
  for (int k = 40; k < Fixture::kEpochs; ++k)
    for (auto& so : f.epochs[static_cast<size_t>(k)].sats)
      for (auto& s : so.signals)
        if (so.sat.prn == 2 && s.sig == sg::kGpsL1CA) *s.carrier_cyc -= 0.5;
  for (int k = 0; k < 40; ++k)
    for (auto& so : f.epochs[static_cast<size_t>(k)].sats)
      for (auto& s : so.signals)
        if (so.sat.prn == 2 && s.sig == sg::kGpsL1CA) s.lli |= 2;
  const auto r = observable_errors(f.epochs, f.truth());
  const auto* a = find_arc(r, {gnss::System::Gps, 2}, sg::kGpsL1CA);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->slips, 1);
  EXPECT_EQ(a->half_cycle_slips, 1);
  EXPECT_EQ(a->epochs_half_cycle_unresolved, 40);
}

}  // namespace
}  // namespace ldrn::receiver_truth

namespace ldrn::receiver_truth {
namespace {

// Few signals and off-carrier ones must not make fake slips elsewhere (urban-core-drive rover
// seed 7, issue 10): group A (3 signals) is absent during epochs 40-51, where group B (2 signals)
// shares the epochs with two SBAS signals whose carriers are 600 and 700 cycles off there (a false
// lock; the same side, so the epoch median is half of one). At epoch 70 one A signal ends: with
// two each of A, B and SBAS the median falls between groups. No signal may step outside the bad
// epochs. (With an arc's ambiguity the mean over its epochs, B's and the SBAS arcs' were pulled by
// the bad epochs, and every signal showed the same step at 70.)
TEST(ObservableErrors, OffCarrierSignalsInAFewSignalEpochMakeNoSlipsOnOtherArcs) {
  struct S {
    SatId sat;
    Signal sig;
    double r0_m, v_mps;
    int to;                 // epochs present [0, to)
    bool absent_40_52 = false;
    double off_cyc = 0;     // carrier error over epochs 40-51
  };
  const std::vector<S> sims{
      {{gnss::System::Gps, 1}, sg::kGpsL1CA, 2.1e7, 300, 70, true},
      {{gnss::System::Gps, 2}, sg::kGpsL1CA, 2.2e7, -400, 100, true},
      {{gnss::System::Galileo, 5}, sg::kGalE1BC, 2.4e7, 200, 100, true},
      {{gnss::System::Gps, 3}, sg::kGpsL1CA, 2.3e7, 100, 100},
      {{gnss::System::Gps, 4}, sg::kGpsL1CA, 2.0e7, -50, 100},
      {{gnss::System::Sbas, 130}, sg::kSbasL1, 3.7e7, 5, 100, false, 600},
      {{gnss::System::Sbas, 122}, sg::kSbasL1, 3.8e7, -5, 100, false, 700},
  };
  const GpsTime t0 = GpsTime::from_week_tow(2269, 534600.0);
  auto range = [](const S& s, double t) { return s.r0_m + s.v_mps * t; };
  std::mt19937_64 rng(20261217);
  std::normal_distribution<double> code_noise(0, 0.3), phase_noise(0, 0.002);
  std::vector<gnss::ObsEpoch> epochs;
  for (int k = 0; k < 100; ++k) {
    const double t = 0.2 * k, clock_m = gnss::kSpeedOfLight_mps * (1e-7 + 2e-9 * t);
    gnss::ObsEpoch e;
    e.time = t0 + t;
    for (const auto& s : sims) {
      const bool bad = k >= 40 && k < 52;
      if (k >= s.to || (s.absent_40_52 && bad)) continue;
      gnss::SignalObs o;
      o.sig = s.sig;
      o.pseudorange_m = range(s, t) + clock_m + code_noise(rng);
      o.carrier_cyc = (range(s, t) + clock_m + phase_noise(rng)) / s.sig.wavelength_m() + 1000 + (bad ? s.off_cyc : 0.0);
      o.cn0_dbhz = 45;
      e.sats.push_back({s.sat, {o}});
    }
    epochs.push_back(e);
  }
  const TruthFn truth = [&](const SatId& sat, const Signal& sig, const GpsTime& t) -> std::optional<Truth> {
    for (const auto& s : sims)
      if (s.sat == sat && s.sig == sig) return Truth{range(s, t - t0), range(s, t - t0) / sig.wavelength_m(), 45};
    return std::nullopt;
  };
  const auto r = observable_errors(epochs, truth);
  ASSERT_EQ(r.arcs.size(), sims.size() + 3);  // the A signals: new arcs after their 2.4 s gap
  // Steps between epochs outside the bad ones (inside them every signal follows a clock the false
  // locks set; ldrn_receiver_truth --calibration-out leaves epochs of fewer than 5 signals out).
  std::map<int, std::pair<double, double>> last;  // arc -> (epoch index, eta m)
  int steps_outside = 0;
  for (const auto& x : r.residuals) {
    const double k = std::round((x.t - t0) / 0.2);
    const bool bad = k >= 40 && k < 52;
    if (auto it = last.find(x.arc); it != last.end() && !bad && !(it->second.first >= 40 && it->second.first < 52) &&
                                    std::abs(x.phase_m - it->second.second) / x.sig.wavelength_m() > 0.25) {
      ++steps_outside;
      ADD_FAILURE() << "step on " << x.sat.to_string() << " at epoch " << k;
    }
    last[x.arc] = {k, x.phase_m};
  }
  EXPECT_EQ(steps_outside, 0);
  // Away from the bad epochs the residuals are the noise.
  for (const auto& x : r.residuals) {
    const double k = std::round((x.t - t0) / 0.2);
    if (k < 40 || k >= 52) {
      EXPECT_LT(std::abs(x.phase_m), 0.02) << x.sat.to_string() << " " << k;
    }
  }
}

}  // namespace
}  // namespace ldrn::receiver_truth
