// Screening on the receivers' per-signal flags (issue 8): the half-cycle screen acts on
// SignalObs::half_cycle_resolved() of rover and base, and the candidates carry the code
// measurement's coherent flag when both receivers sent tracking flags (ldrn_v2).
#include <gtest/gtest.h>

#include "rover/rtk/double_difference.hpp"
#include "rover/rtk/engine.hpp"
#include "rover/rtk/tests/synthetic.hpp"

namespace ldrn::rtk {
namespace {

struct Pair {
  nav::NavStore nav = testing::load_test_nav();
  gnss::Vec3 base = gnss::ecef_from_geodetic({35.1347 * gnss::kDegToRad, 136.9776 * gnss::kDegToRad, 100.0});
  gnss::Vec3 rover = base + gnss::Vec3(1200.0, -700.0, 300.0);
  std::mt19937 rng{7};
  testing::SynthOptions so;
  gnss::ObsEpoch eb, er;
  Pair() {
    const auto t = testing::kStart() + 60.0;
    eb = testing::synth_epoch(nav, t, base, 2e-4, 1, rng, so);
    er = testing::synth_epoch(nav, t, rover, -5e-4, 2, rng, so);
  }
  DdCandidates candidates(const RtkOptions& opt) const {
    const nav::GeometryOptions g{opt.troposphere_model, opt.ionosphere_model, opt.troposphere_rel_humidity};
    const auto gr = nav::compute_geometry(er, nav, rover, -5e-4, g);
    const auto gb = nav::compute_geometry(eb, nav, base, 2e-4, g);
    return make_candidates(er, gr, eb, gb, opt, {});
  }
};

int count_reason(const DdCandidates& c, const gnss::SatId& sat, const std::string& reason) {
  int n = 0;
  for (const auto& s : c.screened) n += s.sat == sat && s.reason == reason;
  return n;
}

const DdCandidate* find(const DdCandidates& c, const gnss::SatId& sat, char band) {
  for (const auto& d : c.list)
    if (d.sat == sat && d.freq.band == band) return &d;
  return nullptr;
}

// The first GPS satellite above the elevation mask (a candidate when nothing is flagged).
gnss::SatId usable_gps(const Pair& p) {
  const auto c = p.candidates(RtkOptions{});
  for (const auto& d : c.list)
    if (d.sat.sys == gnss::System::Gps && d.freq.band == '1') return d.sat;
  ADD_FAILURE() << "no GPS candidate";
  return {};
}

void set_flags(gnss::ObsEpoch& e, const gnss::SatId& sat, char band, uint8_t lli, std::optional<gnss::TrackingFlags> t) {
  for (auto& s : e.sats)
    if (s.sat == sat)
      for (auto& o : s.signals)
        if (o.sig.band == band) o.lli = lli, o.tracking = t;
}

TEST(RtkScreeningFlags, HalfCycleUnresolvedAtEitherReceiverIsScreened) {
  for (const bool at_base : {false, true}) {
    Pair p;
    const auto sat = usable_gps(p);
    set_flags(at_base ? p.eb : p.er, sat, '1', gnss::kLliHalfCycle, gnss::TrackingFlags{true, gnss::Wipeoff::kNone});
    const auto c = p.candidates(RtkOptions{});
    EXPECT_EQ(count_reason(c, sat, "half_cycle"), 1) << at_base;
    EXPECT_EQ(find(c, sat, '1'), nullptr);
    EXPECT_NE(find(c, sat, '2'), nullptr) << "L2 of the same satellite is not flagged";
    // Only that satellite: every other candidate of the clean run stays.
    EXPECT_EQ(static_cast<int>(c.list.size()) + 1, static_cast<int>(Pair().candidates(RtkOptions{}).list.size()));
    // Loss of lock alone (bit 0) is no half-cycle flag: the continuity check handles it.
    Pair q;
    set_flags(at_base ? q.eb : q.er, sat, '1', gnss::kLliLossOfLock, std::nullopt);
    EXPECT_EQ(count_reason(q.candidates(RtkOptions{}), sat, "half_cycle"), 0);
    // reject_half_cycle = false keeps it.
    RtkOptions keep;
    keep.reject_half_cycle = false;
    EXPECT_NE(find(p.candidates(keep), sat, '1'), nullptr);
  }
}

// A signal without carrier phase (a u-blox F9P-class receiver in a street) gives a code-only
// candidate when code_without_phase, at either receiver; a half-cycle-unresolved one only when
// code_with_half_cycle: the two switches are independent.
TEST(RtkScreeningFlags, CodeWithoutPhaseAndCodeWithHalfCycleAreSeparateSwitches) {
  for (const bool at_base : {false, true}) {
    const Pair clean;
    const auto sat = usable_gps(clean);
    Pair nophase;  // L1 phase removed
    for (auto& s : (at_base ? nophase.eb : nophase.er).sats)
      if (s.sat == sat)
        for (auto& o : s.signals)
          if (o.sig.band == '1') o.carrier_cyc.reset();
    Pair half;
    set_flags(at_base ? half.eb : half.er, sat, '1', gnss::kLliHalfCycle, std::nullopt);
    RtkOptions off, code, hc;
    off.code_without_phase = false;
    off.code_with_half_cycle = false;
    code = off;
    code.code_without_phase = true;
    hc = off;
    hc.code_with_half_cycle = true;
    EXPECT_EQ(find(nophase.candidates(off), sat, '1'), nullptr) << at_base;
    const DdCandidate* d = find(nophase.candidates(code), sat, '1');
    ASSERT_NE(d, nullptr) << at_base;
    EXPECT_FALSE(d->has_phase);
    // its code DD is the clean run's (the same observations but the phase)
    const DdCandidate* dc = find(clean.candidates(code), sat, '1');
    ASSERT_NE(dc, nullptr);
    EXPECT_TRUE(dc->has_phase);
    EXPECT_DOUBLE_EQ(d->code_sd_m, dc->code_sd_m);
    EXPECT_EQ(find(nophase.candidates(hc), sat, '1'), nullptr) << "code_with_half_cycle does not admit a phase-less signal";
    // the half-cycle signal: dropped unless code_with_half_cycle, then code only
    EXPECT_EQ(find(half.candidates(code), sat, '1'), nullptr) << at_base;
    EXPECT_EQ(count_reason(half.candidates(code), sat, "half_cycle"), 1);
    const DdCandidate* h = find(half.candidates(hc), sat, '1');
    ASSERT_NE(h, nullptr) << at_base;
    EXPECT_FALSE(h->has_phase);
  }
}

TEST(RtkScreeningFlags, CandidateCarriesCoherentCodeWhenBothReceiversSentFlags) {
  Pair p;
  const auto sat = usable_gps(p);
  auto coherent = [&](std::optional<gnss::TrackingFlags> r, std::optional<gnss::TrackingFlags> b) {
    Pair q;
    set_flags(q.er, sat, '1', 0, r);
    set_flags(q.eb, sat, '1', 0, b);
    const auto* d = find(q.candidates(RtkOptions{}), sat, '1');
    EXPECT_NE(d, nullptr);
    return d ? d->coherent_code : std::nullopt;
  };
  const gnss::TrackingFlags yes{true, gnss::Wipeoff::kPredicted}, no{false, gnss::Wipeoff::kNone};
  EXPECT_EQ(coherent(yes, yes), std::optional<bool>(true));
  EXPECT_EQ(coherent(yes, no), std::optional<bool>(false));
  EXPECT_EQ(coherent(no, yes), std::optional<bool>(false));
  EXPECT_EQ(coherent(yes, std::nullopt), std::nullopt);  // a RINEX / v1 base says nothing
  EXPECT_EQ(coherent(std::nullopt, std::nullopt), std::nullopt);
}

// Through the engine: the flagged satellite is reported screened for "half_cycle" every epoch
// it is flagged, and the solution still fixes on the others.
TEST(RtkScreeningFlags, EngineReportsHalfCycleScreen) {
  Pair p;
  const auto sat = usable_gps(p);
  RtkEngine eng(RtkOptions{}, p.nav, p.base, {}, default_difference_table());
  int screened = 0;
  EpochSolution last;
  for (int k = 0; k < 5; ++k) {
    const auto t = testing::kStart() + 60.0 + 0.2 * k;
    auto eb = testing::synth_epoch(p.nav, t, p.base, 2e-4, 1, p.rng, p.so);
    auto er = testing::synth_epoch(p.nav, t, p.rover, -5e-4 + 1e-6 * k, 2, p.rng, p.so);
    set_flags(eb, sat, '1', gnss::kLliHalfCycle, gnss::TrackingFlags{false, gnss::Wipeoff::kNone});
    last = eng.process(er, &eb);
    for (const auto& s : last.diag.screened) screened += s.sat == sat && s.reason == "half_cycle";
  }
  EXPECT_EQ(screened, 5);
  EXPECT_EQ(last.status, FixStatus::kFixed);
  EXPECT_LT((last.r_ecef_m - p.rover).norm(), 0.02);
}

}  // namespace
}  // namespace ldrn::rtk
