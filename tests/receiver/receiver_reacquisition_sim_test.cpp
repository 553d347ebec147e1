// Hot re-acquisition (issue 10, Show 1; receiver.hpp ReacquisitionOptions) on simulated GPS L1
// C/A IF (sim/ifgen, open sky, the station's known position, ephemeris assistance, data wipeoff
// from the simulator's symbols, the assisted anchor), against the simulator's truth: a satellite
// blocked for 2-3 s whose channel is lost while it is still predicted visible is searched
// narrowly around the predicted Doppler and code phase every 0.2 s, started on the predicted
// Doppler and symbol edges, and is back in full-cycle lock within
//   retry_s (0.2 s: the next hot search) + the search's 10 ms + pull-in (pullin_min_s 0.1 s and the
//   lock indicator's window, ~0.1 s) + the polarity vote (polarity_min_s 0.1 s) + one epoch (0.2 s)
//   = 0.71 s, bounded here by 0.8 s,
// where the cold back-off (the first failed search at the loss, the next 2 s later) takes more
// than 1.5 s. A hot channel handed over 300 Hz off (fault injection) that pulls in on a false lock
// is caught by the Doppler check and re-acquired on the right carrier.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "common/sdr/receiver/wipeoff_source.hpp"
#include "tests/receiver/receiver_sim_util.hpp"

namespace ldrn::receiver_test {
namespace {

constexpr double kRate = 2.5e6;
constexpr double kBlockFrom_s = 14.0;  // the first LNAV subframes (dating, clock) come at 6-12 s
const gnss::SatId kRef{gnss::System::Gps, 6};

std::vector<gnss::SatId> sats_by_cn0() {
  const sim::OpenSkySource src(bundled_nav_cached(), sky(SimBand{}));
  auto ch = src.channels_at(kStart);
  std::sort(ch.begin(), ch.end(), [](const auto& a, const auto& b) { return a.cn0_dbhz > b.cn0_dbhz; });
  std::vector<gnss::SatId> v;
  for (const auto& c : ch)
    if (c.sig == gnss::signals::kGpsL1CA && c.sat != kRef) v.push_back(c.sat);
  return v;
}

// The simulator's LNAV symbols as the network's predictions.
class SimLnavSource : public sdr::WipeoffSymbolSource {
 public:
  explicit SimLnavSource(const std::vector<std::unique_ptr<sim::IfGenerator>>& gens) : gens_(gens) {}
  std::optional<sdr::WipeoffSymbol> symbol_at(const gnss::SatId& sat, const gnss::Signal& sig,
                                              const gnss::GpsTime& t) const override {
    for (const auto& g : gens_)
      for (const auto* st : g->symbol_streams()) {
        if (st->sat() != sat || !(st->sig() == sig)) continue;
        const auto b = st->symbol_at(t + 0.25 * st->symbol_period_s());
        if (!b) return std::nullopt;
        return sdr::WipeoffSymbol{*b, sdr::WipeoffMode::kPredicted};
      }
    return std::nullopt;
  }

 private:
  const std::vector<std::unique_ptr<sim::IfGenerator>>& gens_;
};

struct Blocked {
  gnss::SatId sat;
  double to_s = 0;  // the blockage's end, s after the start
};

struct Outcome {
  sdr::ReceiverDiagnostics diag;
  // Per blocked satellite: the first epoch after the blockage with a full-cycle phase (no LLI half
  // cycle; SD fractional ambiguity against kRef within 0.1 cycle), s after the blockage's end.
  std::map<gnss::SatId, std::optional<double>> full_cycle_after_s;
  // Per blocked satellite: the largest Doppler error against the truth of its epochs published
  // after the blockage with the half cycle resolved (a false lock shows here), Hz.
  std::map<gnss::SatId, double> max_doppler_err_hz;
  std::map<gnss::SatId, int> wrong_full_cycle;  // full-cycle epochs with |frac| ≥ 0.1 after the return
};

Outcome run(const std::vector<Blocked>& blocked, sdr::ReceiverOptions ro, double seconds, uint64_t seed,
            const std::vector<sim::OpenSkyOptions::Fade>& more_fades = {}) {
  SimBand band;
  for (const auto& b : blocked) band.fades.push_back({kStart + kBlockFrom_s, kStart + b.to_s, 80.0, {b.sat}});
  for (const auto& f : more_fades) band.fades.push_back(f);
  ro.assisted_anchor.enabled = true;
  ro.wipeoff.enabled = true;
  std::unique_ptr<SimLnavSource> source;
  const SimRun r = run_receiver_bands(bundled_nav_cached(), {band}, seconds, /*assistance=*/true, seed, ro, nullptr, kRate,
                                      [&](sdr::Receiver& rx, const std::vector<std::unique_ptr<sim::IfGenerator>>& gens) {
                                        source = std::make_unique<SimLnavSource>(gens);
                                        rx.set_wipeoff_source(source.get());
                                      });
  Outcome o;
  o.diag = r.diag;
  const sim::OpenSkySource src(bundled_nav_cached(), sky(band));
  const gnss::Signal sig = gnss::signals::kGpsL1CA;
  for (const auto& b : blocked) {
    o.full_cycle_after_s[b.sat] = std::nullopt;
    o.max_doppler_err_hz[b.sat] = 0;
    o.wrong_full_cycle[b.sat] = 0;
  }
  for (const auto& e : r.epochs) {
    const double t_s = e.time - kStart;
    const auto tr = truth_at(src, e.time);
    const auto* ro_ = e.find(kRef);
    const auto* rs = ro_ ? find_signal(*ro_, sig) : nullptr;
    if (!rs || !tr.count(kRef) || (rs->lli & gnss::kLliHalfCycle)) continue;
    const auto& rt = tr.at(kRef).paths[0];
    for (const auto& b : blocked) {
      if (t_s <= b.to_s) continue;
      const auto* so = e.find(b.sat);
      const auto* s = so ? find_signal(*so, sig) : nullptr;
      if (!s || !tr.count(b.sat) || (s->lli & gnss::kLliHalfCycle)) continue;
      const auto& t = tr.at(b.sat).paths[0];
      const double amb = (*s->carrier_cyc - t.carrier_phase_cyc) - (*rs->carrier_cyc - rt.carrier_phase_cyc);
      const double frac = amb - std::round(amb);
      o.max_doppler_err_hz[b.sat] = std::max(o.max_doppler_err_hz[b.sat], std::abs(*s->doppler_hz - t.doppler_hz));
      if (std::abs(frac) < 0.1) {
        if (!o.full_cycle_after_s[b.sat]) o.full_cycle_after_s[b.sat] = t_s - b.to_s;
      } else {
        ++o.wrong_full_cycle[b.sat];
      }
    }
  }
  std::printf("hot: losses %lld, searches %lld, acquisitions %lld, code-window misses %lld, no prediction %lld, "
              "predicted Dopplers %lld, symbol edges %lld, Doppler rejections %lld, velocity fixes %lld\n",
              static_cast<long long>(o.diag.reacquisition.losses_hot), static_cast<long long>(o.diag.reacquisition.searches),
              static_cast<long long>(o.diag.reacquisition.acquisitions),
              static_cast<long long>(o.diag.reacquisition.code_window_misses),
              static_cast<long long>(o.diag.reacquisition.no_prediction),
              static_cast<long long>(o.diag.reacquisition.predicted_dopplers),
              static_cast<long long>(o.diag.reacquisition.predicted_symbol_edges),
              static_cast<long long>(o.diag.reacquisition.doppler_rejections),
              static_cast<long long>(o.diag.reacquisition.velocity_fixes));
  for (const auto& b : blocked)
    std::printf("%s blocked to %.1f s: full cycle %s s after the return, max Doppler error %.1f Hz, %d wrong full-cycle epochs\n",
                b.sat.to_string().c_str(), b.to_s,
                o.full_cycle_after_s[b.sat] ? std::to_string(*o.full_cycle_after_s[b.sat]).c_str() : "never",
                o.max_doppler_err_hz[b.sat], o.wrong_full_cycle[b.sat]);
  return o;
}

std::vector<Blocked> two_blocked() {
  const auto sats = sats_by_cn0();
  EXPECT_GE(sats.size(), 4u);
  return {{sats[2], kBlockFrom_s + 2.0}, {sats[3], kBlockFrom_s + 3.0}};
}

TEST(ReceiverReacquisition, ABlockedSatelliteIsBackInFullCycleLockWithinTheDerivedTime) {
  const auto blocked = two_blocked();
  sdr::ReceiverOptions ro;
  ro.reacquisition.enabled = true;
  const Outcome o = run(blocked, ro, 21.0, 61);
  EXPECT_GE(o.diag.reacquisition.losses_hot, 2);
  EXPECT_GE(o.diag.reacquisition.acquisitions, 2);
  EXPECT_GE(o.diag.reacquisition.predicted_symbol_edges, 2);
  EXPECT_EQ(o.diag.assisted_anchor_mismatches, 0);
  EXPECT_EQ(o.diag.symbol_polarity_mismatches, 0);
  for (const auto& b : blocked) {
    ASSERT_TRUE(o.full_cycle_after_s.at(b.sat)) << b.sat.to_string();
    EXPECT_LE(*o.full_cycle_after_s.at(b.sat), 0.8) << b.sat.to_string();
    EXPECT_EQ(o.wrong_full_cycle.at(b.sat), 0) << b.sat.to_string();
    EXPECT_LT(o.max_doppler_err_hz.at(b.sat), 5.0) << b.sat.to_string();
  }
}

// The same blockages with the cold back-off: the first search at the loss fails (still blocked),
// the next waits retry_s = 2 s.
TEST(ReceiverReacquisition, TheColdBackOffTakesLonger) {
  const auto blocked = two_blocked();
  const Outcome o = run(blocked, {}, 21.0, 61);
  EXPECT_EQ(o.diag.reacquisition.searches, 0);
  for (const auto& b : blocked)
    if (o.full_cycle_after_s.at(b.sat)) {
      EXPECT_GT(*o.full_cycle_after_s.at(b.sat), 1.0) << b.sat.to_string();
    }
}

// A hot start 300 Hz off (beyond the two-quadrant FLL's ±250 Hz at 1 ms: it pulls away to the
// Costas false lock 500 Hz off): the Doppler check releases it, the next hot search starts it
// right; nothing full-cycle is published off the carrier.
TEST(ReceiverReacquisition, AHotPullInStarted300HzOffIsRejectedAndReacquiredRight) {
  const auto blocked = two_blocked();
  sdr::ReceiverOptions ro;
  ro.reacquisition.enabled = true;
  ro.reacquisition.fault_sat = blocked[0].sat;
  ro.reacquisition.fault_doppler_offset_hz = 300.0;
  const Outcome o = run(blocked, ro, 21.0, 61);
  EXPECT_GE(o.diag.reacquisition.doppler_rejections, 1);
  for (const auto& b : blocked) {
    ASSERT_TRUE(o.full_cycle_after_s.at(b.sat)) << b.sat.to_string();
    EXPECT_LE(*o.full_cycle_after_s.at(b.sat), 2.5) << b.sat.to_string();
    EXPECT_EQ(o.wrong_full_cycle.at(b.sat), 0) << b.sat.to_string();
    EXPECT_LT(o.max_doppler_err_hz.at(b.sat), 5.0) << b.sat.to_string();
  }
}

// The same false lock with the hot check's window closed at once (doppler_check_s 0): the Doppler
// watch (doppler_watch_s 0.5 s) releases it instead, half a second later; with the watch off too
// the false lock stays until the loss test and the signal is not back in full-cycle lock in time.
TEST(ReceiverReacquisition, TheDopplerWatchReleasesAFalseLockTheCheckMissed) {
  const auto blocked = two_blocked();
  sdr::ReceiverOptions ro;
  ro.reacquisition.enabled = true;
  ro.reacquisition.fault_sat = blocked[0].sat;
  ro.reacquisition.fault_doppler_offset_hz = 300.0;
  ro.reacquisition.doppler_check_s = 0.0;
  const Outcome o = run(blocked, ro, 21.0, 61);
  EXPECT_EQ(o.diag.reacquisition.doppler_rejections, 0);
  EXPECT_GE(o.diag.reacquisition.doppler_watch_releases, 1);
  for (const auto& b : blocked) {
    ASSERT_TRUE(o.full_cycle_after_s.at(b.sat)) << b.sat.to_string();
    EXPECT_LE(*o.full_cycle_after_s.at(b.sat), 3.0) << b.sat.to_string();
    EXPECT_EQ(o.wrong_full_cycle.at(b.sat), 0) << b.sat.to_string();
  }
  ro.reacquisition.doppler_watch_s = 0.0;
  const Outcome u = run(blocked, ro, 21.0, 61);
  EXPECT_EQ(u.diag.reacquisition.doppler_watch_releases, 0);
  // Without the watch the false lock stays until the loss test (1.5 s of low C/N0) and the hot
  // search after it: at least a second later than the watch's release (measured 2.2 s against
  // 1.0 s with the narrow search; 3.2 s with the whole-grid search before it).
  const auto& f = u.full_cycle_after_s.at(blocked[0].sat);
  const double watched = *o.full_cycle_after_s.at(blocked[0].sat);
  EXPECT_TRUE(!f || *f > watched + 1.0) << "the false lock was released without the watch";
}

// A weak return (issue 10, Show 1: the vector rows' lost returns were the long weak ones): the
// satellite comes back from an 80 dB blockage at about 34 dB-Hz for the rest of the run. The
// whole grid's peak (10 periods, threshold 7) does not find it; the narrow search
// (narrow_threshold 2.5, 40 ms, the ±5-chip window around the predicted code phase) does, and the
// channel is in full-cycle lock within 2 s of the return with every published full-cycle epoch on
// the right integer.
TEST(ReceiverReacquisition, AWeakReturnIsFoundByTheNarrowSearchAndNotByTheWholeGrid) {
  const sim::OpenSkySource src(bundled_nav_cached(), sky(SimBand{}));
  const auto sats = sats_by_cn0();
  ASSERT_GE(sats.size(), 3u);
  const gnss::SatId weak = sats[2];
  double cn0 = 0;
  for (const auto& c : src.channels_at(kStart))
    if (c.sat == weak && c.sig == gnss::signals::kGpsL1CA) cn0 = c.cn0_dbhz;
  ASSERT_GT(cn0, 38.0);
  constexpr double kReturn_s = kBlockFrom_s + 2.0, kRun_s = 22.0;
  auto run_weak = [&](double narrow_threshold) {
    sdr::ReceiverOptions ro;
    ro.reacquisition.enabled = true;
    ro.reacquisition.narrow_threshold = narrow_threshold;
    return run({{weak, kReturn_s}}, ro, kRun_s, 61, {{kStart + kReturn_s, kStart + kRun_s, cn0 - 34.0, {weak}}});
  };
  const Outcome narrow = run_weak(2.5);
  EXPECT_GE(narrow.diag.reacquisition.narrow_searches, 1);
  EXPECT_GE(narrow.diag.reacquisition.narrow_acquisitions, 1);
  ASSERT_TRUE(narrow.full_cycle_after_s.at(weak));
  EXPECT_LE(*narrow.full_cycle_after_s.at(weak), 2.0);
  EXPECT_EQ(narrow.wrong_full_cycle.at(weak), 0);
  const Outcome whole = run_weak(0.0);
  EXPECT_EQ(whole.diag.reacquisition.narrow_searches, 0);
  EXPECT_FALSE(whole.full_cycle_after_s.at(weak)) << *whole.full_cycle_after_s.at(weak);
}

}  // namespace
}  // namespace ldrn::receiver_test
