// The assisted anchor (issue 10; receiver.hpp AssistedAnchorOptions) on simulated GPS L1 C/A IF
// (sim/ifgen, open sky, the station's known position, ephemeris assistance), against the
// simulator's truth: a channel that (re-)acquires is dated from the receiver's own time, position
// and the ephemeris at once instead of at its next LNAV subframe; its Costas phase carries LLI
// bit 1 until telemetry gives the polarity; telemetry later verifies the anchor, and a wrong one
// (fault injection: one satellite's assisted anchors moved by one C/A period, 1 ms) is counted and
// the arc broken (LLI loss of lock), never published silently after the verification.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "common/sdr/receiver/wipeoff_source.hpp"
#include "tests/receiver/receiver_sim_util.hpp"

namespace ldrn::receiver_test {
namespace {

constexpr double kRate = 2.5e6;
constexpr double kFadeFrom_s = 9.0, kFadeTo_s = 11.0;  // the blockage of one satellite, s after the start
const gnss::SatId kRef{gnss::System::Gps, 6};

// The satellites of the sky at the start, highest elevation first (the truth's C/N0 follows it).
std::vector<gnss::SatId> sats_by_cn0() {
  const sim::OpenSkySource src(bundled_nav_cached(), sky(SimBand{}));
  auto ch = src.channels_at(kStart);
  std::sort(ch.begin(), ch.end(), [](const auto& a, const auto& b) { return a.cn0_dbhz > b.cn0_dbhz; });
  std::vector<gnss::SatId> v;
  for (const auto& c : ch)
    if (c.sig == gnss::signals::kGpsL1CA && c.sat != kRef) v.push_back(c.sat);
  return v;
}

struct PerEpoch {
  double t_s = 0;          // since the start
  double code_err_m = 0;   // single difference against kRef, truth removed
  double frac_cyc = 0;     // SD carrier minus truth, fractional part in [-0.5, 0.5)
  uint8_t lli = 0;
};

// Per satellite, every epoch it has with kRef.
std::map<gnss::SatId, std::vector<PerEpoch>> per_epoch(const SimRun& r, const SimBand& band) {
  std::vector<std::unique_ptr<sim::OpenSkySource>> srcs;
  srcs.push_back(std::make_unique<sim::OpenSkySource>(bundled_nav_cached(), sky(band)));
  std::map<gnss::SatId, std::vector<PerEpoch>> out;
  const gnss::Signal sig = gnss::signals::kGpsL1CA;
  for (const auto& e : r.epochs) {
    const auto tr = truth_all(srcs, e.time);
    const auto* ro = e.find(kRef);
    const auto* rs = ro ? find_signal(*ro, sig) : nullptr;
    if (!rs || !tr.count({kRef, sig}) || (rs->lli & gnss::kLliHalfCycle)) continue;
    const auto& rt = tr.at({kRef, sig}).paths[0];
    for (const auto& so : e.sats) {
      const auto* s = find_signal(so, sig);
      if (so.sat == kRef || !s || !tr.count({so.sat, sig})) continue;
      const auto& t = tr.at({so.sat, sig}).paths[0];
      PerEpoch p;
      p.t_s = e.time - kStart;
      p.code_err_m = (*s->pseudorange_m - t.delay_s * gnss::kSpeedOfLight_mps) - (*rs->pseudorange_m - rt.delay_s * gnss::kSpeedOfLight_mps);
      const double amb = (*s->carrier_cyc - t.carrier_phase_cyc) - (*rs->carrier_cyc - rt.carrier_phase_cyc);
      p.frac_cyc = amb - std::round(amb);
      p.lli = s->lli;
      out[so.sat].push_back(p);
    }
  }
  return out;
}

TEST(ReceiverAssistedAnchor, ChannelsAreDatedFromTheSolutionAndAWrongAnchorIsCaughtByTelemetry) {
  const uint64_t seed = 61;
  const auto sats = sats_by_cn0();
  ASSERT_GE(sats.size(), 5u);
  const gnss::SatId faded = sats[0], faulty = sats[1];
  std::printf("noise seed %llu; %s and %s blocked %.0f-%.0f s; the second's assisted anchors moved by 1 ms\n",
              static_cast<unsigned long long>(seed), faded.to_string().c_str(), faulty.to_string().c_str(), kFadeFrom_s, kFadeTo_s);
  SimBand band;
  band.fades.push_back({kStart + kFadeFrom_s, kStart + kFadeTo_s, 80.0, {faded, faulty}});
  sdr::ReceiverOptions ro;
  ro.assisted_anchor.enabled = true;
  ro.assisted_anchor.fault_sat = faulty;
  ro.assisted_anchor.fault_offset_s = 1e-3;
  const SimRun r = run_receiver_bands(bundled_nav_cached(), {band}, 33.0, /*assistance=*/true, seed, ro, nullptr, kRate);
  const auto& d = r.diag;
  std::printf("assisted anchors %lld, verified %lld, mismatches %lld, max residual %.3g s, max verified error %.3g s\n",
              static_cast<long long>(d.assisted_anchors), static_cast<long long>(d.assisted_anchors_verified),
              static_cast<long long>(d.assisted_anchor_mismatches), d.assisted_anchor_max_residual_s,
              d.assisted_anchor_max_verified_error_s);
  for (const auto& [why, n] : d.assisted_anchor_refusals) std::printf("refused %s: %lld\n", why.c_str(), static_cast<long long>(n));
  // GPS subframes start together: at the start every satellite is dated by LNAV at once. The two
  // blocked satellites re-acquire after the blockage and are dated from the solution at once, then
  // verified by their own TLM/HOW: the faulty one's is caught.
  EXPECT_GE(d.assisted_anchors, 2);
  EXPECT_LE(d.assisted_anchor_max_residual_s, 1e-6);  // known position, clock solved: metres
  EXPECT_LE(d.assisted_anchor_max_verified_error_s, 1e-9);
  EXPECT_GE(d.assisted_anchor_mismatches, 1);

  const auto pe = per_epoch(r, band);
  for (const auto& [sat, v] : pe) {
    if (sat == faulty) continue;
    for (const auto& p : v) EXPECT_LT(std::abs(p.code_err_m), 15.0) << sat.to_string() << " at " << p.t_s << " s";
  }

  // The re-acquired satellites: back soon after the blockage (re-acquisition + pull-in), not at
  // their next subframe; LLI bit 1 (Costas, half cycle unknown) until LNAV gives the polarity;
  // right code throughout (the faulty one: below), full-cycle phase once resolved. (G19 of this
  // seed is not LNAV-dated again within the run at all: without the assisted anchor it has no
  // observation after the blockage, ReceiverAssistedAnchor.OffByDefault.)
  int resolved_all = 0;
  for (const auto& sat : {faded, faulty}) {
    ASSERT_TRUE(pe.count(sat)) << sat.to_string();
    const auto& fv = pe.at(sat);
    const auto back = std::find_if(fv.begin(), fv.end(), [](const PerEpoch& p) { return p.t_s > kFadeTo_s; });
    ASSERT_NE(back, fv.end());
    std::printf("%s back at %.1f s (blockage end %.1f s), lli %d\n", sat.to_string().c_str(), back->t_s, kFadeTo_s, back->lli);
    EXPECT_LT(back->t_s, kFadeTo_s + 4.0);
    EXPECT_TRUE(back->lli & gnss::kLliHalfCycle);
    EXPECT_TRUE(back->lli & gnss::kLliLossOfLock);
    int unresolved = 0, resolved = 0;
    for (auto it = back; it != fv.end(); ++it) {
      if (it->lli & gnss::kLliHalfCycle) {
        EXPECT_EQ(resolved, 0) << "half cycle unresolved again at " << it->t_s;
        ++unresolved;
        continue;
      }
      ++resolved;
      EXPECT_LT(std::abs(it->frac_cyc), 0.1) << sat.to_string() << " at " << it->t_s << " s";
    }
    std::printf("%s after the blockage: %d epochs with the half cycle unresolved, %d resolved\n", sat.to_string().c_str(),
                unresolved, resolved);
    EXPECT_GE(unresolved, 1);
    resolved_all += resolved;
  }
  EXPECT_GE(resolved_all, 5);

  // The faulty satellite: 1 ms (299.8 km) wrong while assisted; from the verification on right, and
  // the first right epoch carries LLI loss of lock.
  ASSERT_TRUE(pe.count(faulty));
  const auto& qv = pe.at(faulty);
  int wrong = 0;
  std::optional<size_t> first_right;
  for (size_t i = 0; i < qv.size(); ++i) {
    if (std::abs(std::abs(qv[i].code_err_m) - 1e-3 * gnss::kSpeedOfLight_mps) < 100.0) {
      EXPECT_FALSE(first_right) << "wrong again at " << qv[i].t_s;
      ++wrong;
    } else if (!first_right) {
      first_right = i;
    }
  }
  std::printf("%s: %d epochs 1 ms off before its telemetry caught it\n", faulty.to_string().c_str(), wrong);
  EXPECT_GE(wrong, 1);
  ASSERT_TRUE(first_right);
  EXPECT_TRUE(qv[*first_right].lli & gnss::kLliLossOfLock);
  for (size_t i = *first_right; i < qv.size(); ++i) EXPECT_LT(std::abs(qv[i].code_err_m), 15.0) << qv[i].t_s;
}

// The simulator's LNAV symbols (sim::IfGenerator's streams, created as it renders) as the
// network's predictions.
class SimLnavSource : public sdr::WipeoffSymbolSource {
 public:
  explicit SimLnavSource(const std::vector<std::unique_ptr<sim::IfGenerator>>& gens) : gens_(gens) {}
  std::optional<sdr::WipeoffSymbol> symbol_at(const gnss::SatId& sat, const gnss::Signal& sig,
                                              const gnss::GpsTime& t) const override {
    for (const auto& g : gens_)
      for (const auto* st : g->symbol_streams()) {
        if (st->sat() != sat || !(st->sig() == sig)) continue;
        const auto b = st->symbol_at(t + 0.25 * st->symbol_period_s());  // inside the symbol that starts at t
        if (!b) return std::nullopt;
        return sdr::WipeoffSymbol{*b, sdr::WipeoffMode::kPredicted};
      }
    return std::nullopt;
  }

 private:
  const std::vector<std::unique_ptr<sim::IfGenerator>>& gens_;
};

// With data wipeoff, a channel dated from the solution decides its polarity from the known symbols
// (ChannelOptions::Wipeoff::polarity_from_symbols) within a few epochs of its return and is then
// wiped: full-cycle phase long before its telemetry (G19 of this seed is never LNAV-dated again in
// the run), the half cycle right.
TEST(ReceiverAssistedAnchor, WithWipeoffTheKnownSymbolsResolveTheHalfCycleAtOnce) {
  const uint64_t seed = 61;
  const auto sats = sats_by_cn0();
  SimBand band;
  const std::vector<gnss::SatId> blocked{sats[2], sats[3]};
  band.fades.push_back({kStart + kFadeFrom_s, kStart + kFadeTo_s, 80.0, blocked});
  sdr::ReceiverOptions ro;
  ro.assisted_anchor.enabled = true;
  ro.wipeoff.enabled = true;
  std::unique_ptr<SimLnavSource> source;
  const SimRun r = run_receiver_bands(bundled_nav_cached(), {band}, 20.0, /*assistance=*/true, seed, ro, nullptr, kRate,
                                      [&](sdr::Receiver& rx, const std::vector<std::unique_ptr<sim::IfGenerator>>& gens) {
                                        source = std::make_unique<SimLnavSource>(gens);
                                        rx.set_wipeoff_source(source.get());
                                      });
  const auto& d = r.diag;
  std::printf("assisted anchors %lld, polarities from symbols %lld (contradicted by telemetry %lld), wiped intervals %lld\n",
              static_cast<long long>(d.assisted_anchors), static_cast<long long>(d.symbol_polarities),
              static_cast<long long>(d.symbol_polarity_mismatches), static_cast<long long>(d.wipeoff_wiped_intervals));
  EXPECT_GE(d.assisted_anchors, 2);
  EXPECT_GE(d.symbol_polarities, 1);
  EXPECT_EQ(d.symbol_polarity_mismatches, 0);
  EXPECT_EQ(d.assisted_anchor_mismatches, 0);
  // The carrier of each re-acquired channel at the end against the truth: a re-acquisition can end
  // in the Costas false lock 50 Hz off (half a cycle per 10 ms interval; seen on 3 of 4
  // re-acquisitions of seeds 61's G09, G19, G20: a pull-in problem, not the anchor's). Its known
  // symbols then do not correlate with its prompts: the vote must not decide a polarity.
  std::map<gnss::SatId, double> doppler_err_hz;
  {
    const sim::OpenSkySource src(bundled_nav_cached(), sky(band));
    const auto tr = truth_at(src, kStart + 20.0);
    for (const auto& c : r.channels)
      if (tr.count(c.sat)) doppler_err_hz[c.sat] = c.doppler_hz - tr.at(c.sat).paths[0].doppler_hz;
  }
  const auto pe = per_epoch(r, band);
  int resolved_right = 0;
  for (const auto& sat : blocked) {
    ASSERT_TRUE(pe.count(sat)) << sat.to_string();
    ASSERT_TRUE(doppler_err_hz.count(sat)) << sat.to_string();
    const auto& v = pe.at(sat);
    const auto back = std::find_if(v.begin(), v.end(), [](const PerEpoch& p) { return p.t_s > kFadeTo_s; });
    ASSERT_NE(back, v.end());
    EXPECT_LT(back->t_s, kFadeTo_s + 4.0);
    const auto full = std::find_if(back, v.end(), [](const PerEpoch& p) { return !(p.lli & gnss::kLliHalfCycle); });
    const bool carrier_right = std::abs(doppler_err_hz.at(sat)) < 5.0;
    std::printf("%s: Doppler error at the end %.1f Hz; first epoch after the blockage %.1f s, first full-cycle %s s\n",
                sat.to_string().c_str(), doppler_err_hz.at(sat), back->t_s,
                full != v.end() ? std::to_string(full->t_s).c_str() : "none");
    for (auto it = back; it != v.end(); ++it) EXPECT_LT(std::abs(it->code_err_m), 15.0) << sat.to_string() << " at " << it->t_s;
    if (!carrier_right) {
      EXPECT_EQ(full, v.end()) << sat.to_string() << ": a false carrier lock claimed full-cycle";
      continue;
    }
    ASSERT_NE(full, v.end()) << sat.to_string();
    EXPECT_LE(full->t_s - back->t_s, 0.61);  // the vote: 0.1 s of symbols once phase locked
    ++resolved_right;
    for (auto it = full; it != v.end(); ++it) {
      EXPECT_FALSE(it->lli & gnss::kLliHalfCycle) << sat.to_string() << " at " << it->t_s;
      EXPECT_LT(std::abs(it->frac_cyc), 0.1) << sat.to_string() << " at " << it->t_s;
    }
  }
  EXPECT_GE(resolved_right, 1);
}

// Without the option nothing is dated before its own telemetry (the station's RINEX is unchanged:
// ReceiverWipeoff.NoSourceLeavesTheRinexByteIdentical), and the blocked satellite comes back only
// at its next subframe.
TEST(ReceiverAssistedAnchor, OffByDefault) {
  SimBand band;
  const auto sats = sats_by_cn0();
  band.fades.push_back({kStart + kFadeFrom_s, kStart + kFadeTo_s, 80.0, {sats[0]}});
  const SimRun r = run_receiver_bands(bundled_nav_cached(), {band}, 33.0, /*assistance=*/true, 61, {}, nullptr, kRate);
  EXPECT_EQ(r.diag.assisted_anchors, 0);
  std::optional<double> back_s;
  for (const auto& e : r.epochs)
    for (const auto& so : e.sats) {
      if (so.sat == sats[0] && e.time - kStart > kFadeTo_s && !back_s) back_s = e.time - kStart;
      for (const auto& s : so.signals) EXPECT_FALSE(s.lli & gnss::kLliHalfCycle);
    }
  std::printf("%s back at %s s without the assisted anchor\n", sats[0].to_string().c_str(), back_s ? std::to_string(*back_s).c_str() : "never");
}

}  // namespace
}  // namespace ldrn::receiver_test
