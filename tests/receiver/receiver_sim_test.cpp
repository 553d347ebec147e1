// The receiver on simulated IF (sim/ifgen, open sky, static), against the simulator's truth:
// which signals are tracked, C/N0, pseudorange and carrier-phase errors, half cycles.
#include <gtest/gtest.h>

#include "tests/receiver/receiver_sim_util.hpp"

namespace ldrn::receiver_test {
namespace {

TEST(ReceiverSim, TracksEveryVisibleGpsSignalWithUnbiasedCodeAndSlipFreeFullCyclePhase) {
  const nav::NavStore nav = bundled_nav();
  const uint64_t seed = 11;
  std::printf("noise seed %llu\n", static_cast<unsigned long long>(seed));
  const SimRun r = run_receiver(nav, 18.0, /*assistance=*/true, seed);

  const sim::OpenSkySource src(nav, sky_options());
  const auto visible = truth_at(src, kStart + 18.0);
  // Every visible satellite is in lock at the end, with C/N0 near the simulated one.
  ASSERT_EQ(r.channels.size(), visible.size());
  for (const auto& c : r.channels) {
    ASSERT_TRUE(visible.count(c.sat)) << c.sat.to_string();
    EXPECT_EQ(c.state, sdr::ChannelState::kTracking) << c.sat.to_string();
    ASSERT_TRUE(c.cn0_dbhz);
    EXPECT_NEAR(*c.cn0_dbhz, visible.at(c.sat).cn0_dbhz, 2.5) << c.sat.to_string();
  }
  ASSERT_GE(r.epochs.size(), 15u);  // the first subframe anchors time after 6-12 s

  // Errors against truth as single differences to the highest satellite (the receiver clock and
  // its troposphere-model bias cancel; the simulation has no atmosphere).
  const gnss::SatId ref{gnss::System::Gps, 6};
  const double lambda = gnss::kSpeedOfLight_mps / gnss::kFreqL1_hz;
  std::map<gnss::SatId, std::vector<double>> code_err, phase_err;
  std::map<gnss::SatId, double> phase_amb0;
  for (const auto& e : r.epochs) {
    const auto tr = truth_at(src, e.time);
    const auto* ro = e.find(ref);
    ASSERT_TRUE(ro);
    const auto& rs = ro->signals.front();
    const double ref_code = *rs.pseudorange_m - tr.at(ref).paths[0].delay_s * gnss::kSpeedOfLight_mps;
    const double ref_phase = *rs.carrier_cyc - tr.at(ref).paths[0].carrier_phase_cyc;
    for (const auto& so_ : e.sats) {
      if (so_.sat == ref) continue;
      const auto& s = so_.signals.front();
      const auto& t = tr.at(so_.sat).paths[0];
      code_err[so_.sat].push_back(*s.pseudorange_m - t.delay_s * gnss::kSpeedOfLight_mps - ref_code);
      // Single-difference carrier ambiguity: an integer when the half cycle is right.
      const double amb = (*s.carrier_cyc - t.carrier_phase_cyc) - ref_phase;
      if (!phase_amb0.count(so_.sat)) phase_amb0[so_.sat] = std::round(amb);
      phase_err[so_.sat].push_back((amb - phase_amb0[so_.sat]) * lambda);
      EXPECT_EQ(s.lli & 2, 0) << "half cycle unresolved " << so_.sat.to_string();
    }
  }
  // The per-signal flags (docs/receiver.md "Observation flags"): s_θ and the tracking flags in
  // every signal of every epoch; loss of lock (LLI bit 0) on a signal's first epoch only (open
  // sky: no slip); the code loop is coherent (s_θ ≥ 0.6) in at least 95 % of the signal epochs
  // (a signal's first epoch comes after its first subframe, 6 s or more of tracking).
  EXPECT_EQ(r.diag.signals_without_lock_stat, 0);
  std::map<gnss::SatId, gnss::GpsTime> first_seen;
  int coherent = 0, n = 0;
  for (const auto& e : r.epochs)
    for (const auto& so_ : e.sats)
      for (const auto& s : so_.signals) {
        const std::string w = so_.sat.to_string() + " " + e.time.to_string();
        ASSERT_TRUE(s.lock_stat.has_value()) << w;
        EXPECT_GT(*s.lock_stat, 0.2) << w;
        ASSERT_TRUE(s.tracking.has_value()) << w;
        EXPECT_EQ(s.tracking->wipeoff, gnss::Wipeoff::kNone) << w;
        const bool first = first_seen.emplace(so_.sat, e.time).second;
        EXPECT_EQ(s.loss_of_lock(), first) << w;
        ++n, coherent += s.tracking->coherent_code;
      }
  std::printf("coherent code in %d of %d signal epochs\n", coherent, n);
  EXPECT_GT(n, 0);
  EXPECT_GE(coherent, n * 95 / 100);
  for (const auto& [sat, v] : code_err) {
    std::printf("%s code SD error mean %+.2f m sd %.2f m; phase SD error mean %+.4f m sd %.4f m (%zu epochs)\n",
                sat.to_string().c_str(), mean(v), sd(v), mean(phase_err[sat]), sd(phase_err[sat]), v.size());
    EXPECT_LT(std::abs(mean(v)), 1.5) << sat.to_string();
    EXPECT_LT(sd(v), 1.5) << sat.to_string();
    // Full-cycle phase: the fractional single-difference ambiguity is ~0 (not 0.5), no slips.
    for (double x : phase_err[sat]) EXPECT_LT(std::abs(x), 0.02) << sat.to_string();
    EXPECT_LT(sd(phase_err[sat]), 0.005) << sat.to_string();
  }
}

// Time-assisted LNAV sync: with the receiver's time already solved (here from SBAS, dated on the
// SigMF start time, and the assistance's GEO ephemerides), GPS L1 C/A is dated and its half
// cycle resolved by the first TLM/HOW (6 s + 1.2 s into the run: the start is a subframe edge,
// and bit sync misses the first), not by a second one 6 s later (before: the first GPS
// observation at 13.4 s). The pseudoranges are then right to the code noise (a wrong TOW would
// be off by ≥ 20 ms = 6000 km).
TEST(ReceiverSim, LnavDatesGpsOnTheFirstTlmHowOnceTheTimeIsKnown) {
  const nav::NavStore nav = bundled_nav();
  const std::vector<SimBand> bands{{gnss::kFreqL1_hz, {gnss::signals::kGpsL1CA, gnss::signals::kSbasL1}, {}, {}}};
  sdr::ReceiverOptions ro;
  ro.max_channels_per_band = 16;
  const SimRun r = run_receiver_bands(nav, bands, 9.0, /*assistance=*/true, 31, ro);
  const sim::OpenSkySource src(nav, sky(bands[0]));
  std::optional<double> first_gps_s;
  int gps_checked = 0;
  for (const auto& e : r.epochs) {
    std::vector<double> code_minus_truth;
    int gps = 0;
    for (const auto& so : e.sats) {
      if (so.sat.sys != gnss::System::Gps) continue;
      const auto* s = find_signal(so, gnss::signals::kGpsL1CA);
      if (!s || (s->lli & 2)) continue;
      ++gps;
      for (const auto& c : src.channels_at(e.time))
        if (c.sat == so.sat && c.sig == gnss::signals::kGpsL1CA)
          code_minus_truth.push_back(*s->pseudorange_m - c.paths[0].delay_s * gnss::kSpeedOfLight_mps);
    }
    if (gps >= 4 && !first_gps_s) first_gps_s = e.time - kStart;
    if (code_minus_truth.size() >= 2) {
      const auto [lo, hi] = std::minmax_element(code_minus_truth.begin(), code_minus_truth.end());
      EXPECT_LT(*hi - *lo, 20.0) << "epoch " << (e.time - kStart);
      ++gps_checked;
    }
  }
  ASSERT_TRUE(first_gps_s) << "no epoch with 4 dated, half-cycle-resolved GPS signals in 9 s";
  std::printf("first epoch with >= 4 dated GPS L1 C/A signals at %.1f s (%d epochs checked)\n", *first_gps_s, gps_checked);
  EXPECT_LT(*first_gps_s, 8.5);
}

}  // namespace
}  // namespace ldrn::receiver_test
