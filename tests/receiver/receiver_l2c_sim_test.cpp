// The receiver on two simulated bands (sim/ifgen, open sky, static; L1 and L2 streams with the
// same sample rate and start): GPS L1 C/A on L1, GPS L2C CM+CL (2X) on L2, against the
// simulator's truth. L2C is handed over from the satellite's L1 C/A (bit edge = CM code epoch,
// Doppler scaled), tracked on CM with Costas until the CL phase (one of 75 CM periods) is found
// by correlation, then on the CL pilot with atan2; dated from the satellite's L1 transmit time
// until CNAV (24 s or more) dates it. C/N0, code and carrier single differences, no half cycle
// open, and epochs that carry both bands of a satellite. The same L2 stream also tracked as CL
// only (2L: CM for pull-in, the CL search and symbols; loops on CL alone).
#include <gtest/gtest.h>

#include "tests/receiver/receiver_sim_util.hpp"

namespace ldrn::receiver_test {
namespace {

TEST(ReceiverSimL2c, TracksL2cOnTheClPilotBesideL1InOneEpochPerSatellite) {
  const nav::NavStore& nav = bundled_nav_cached();
  const uint64_t seed = 41;
  std::printf("noise seed %llu\n", static_cast<unsigned long long>(seed));
  const std::vector<SimBand> bands{{gnss::kFreqL1_hz, {gnss::signals::kGpsL1CA}, {}, {}},
                                   {gnss::kFreqL2_hz, {gnss::signals::kGpsL2CML},
                                    {gnss::signals::kGpsL2CML, gnss::signals::kGpsL2CL}, {}}};
  const double dur = 16.0;
  sdr::ReceiverOptions ro;
  ro.max_channels_per_band = 20;  // 2X and 2L of the 7 L2C satellites (and the 2 without L2C trying)
  // 2.5 Msps (no front-end filter, as at 4 Msps): both bands' main lobes (C/A ±1.023 MHz, L2C ±0.5115 MHz) at
  // 5/8 of the 4 Msps cost, which keeps two bands and three signal kinds within the unit budget.
  const SimRun r = run_receiver_bands(nav, bands, dur, /*assistance=*/true, seed, ro, nullptr, 2.5e6);
  std::printf("searches %lld, channels started %lld (L2 handed over from L1: %lld), losses %lld, cross-band anchors %lld\n",
              static_cast<long long>(r.diag.searches), static_cast<long long>(r.diag.acquisitions),
              static_cast<long long>(r.diag.cross_band_handovers), static_cast<long long>(r.diag.losses),
              static_cast<long long>(r.diag.cross_band_anchors));

  for (const auto& [k, v] : r.diag.loss_reasons) std::printf("  lost (%s): %lld\n", k.c_str(), static_cast<long long>(v));
  const sim::OpenSkySource l2src(nav, sky(bands[1]));
  const auto visible = truth_at(l2src, kStart + dur);
  ASSERT_GE(visible.size(), 4u);
  for (const gnss::Signal sig : {gnss::signals::kGpsL2CML, gnss::signals::kGpsL2CL}) {
    int l2_channels = 0;
    for (const auto& c : r.channels) {
      if (!(c.signal == sig)) continue;
      if (!visible.count(c.sat)) {
        // A satellite without L2C (Block IIR) is handed over too and never pulls in.
        EXPECT_NE(c.state, sdr::ChannelState::kTracking) << c.sat.to_string();
        continue;
      }
      ++l2_channels;
      EXPECT_EQ(c.state, sdr::ChannelState::kTracking) << c.sat.to_string();
      EXPECT_TRUE(c.has_transmit_time) << c.sat.to_string();
      ASSERT_TRUE(c.cn0_dbhz);
      std::printf("%s %s C/N0 %.1f dB-Hz (simulated %.1f)\n", c.sat.to_string().c_str(), sig.code().c_str(),
                  *c.cn0_dbhz, visible.at(c.sat).cn0_dbhz);
      EXPECT_NEAR(*c.cn0_dbhz, visible.at(c.sat).cn0_dbhz, 2.5) << c.sat.to_string();
    }
    EXPECT_EQ(l2_channels, static_cast<int>(visible.size())) << sig.code();
  }

  // Both bands of a satellite in one epoch.
  std::map<gnss::SatId, int> both;
  for (const auto& e : r.epochs)
    for (const auto& so : e.sats)
      if (find_signal(so, gnss::signals::kGpsL1CA) && find_signal(so, gnss::signals::kGpsL2CML) &&
          find_signal(so, gnss::signals::kGpsL2CL))
        ++both[so.sat];
  for (const auto& [sat, cs] : visible) {
    std::printf("%s: %d epochs with 1C, 2X and 2L\n", sat.to_string().c_str(), both[sat]);
    EXPECT_GE(both[sat], 8) << sat.to_string();
  }

  // s_θ and the tracking flags on every signal of every epoch, also on L2C dated from L1 (whose
  // first epoch can come right after pull-in); the pilot-tracked L2C never flags a half cycle.
  EXPECT_EQ(r.diag.signals_without_lock_stat, 0);
  for (const auto& e : r.epochs)
    for (const auto& so : e.sats)
      for (const auto& s : so.signals) {
        const std::string w = so.sat.to_string() + " " + s.sig.code() + " " + e.time.to_string();
        EXPECT_TRUE(s.lock_stat.has_value()) << w;
        EXPECT_TRUE(s.tracking.has_value()) << w;
        if (s.sig.band == '2') {
          EXPECT_TRUE(s.half_cycle_resolved()) << w;
        }
      }

  const gnss::SatId ref{gnss::System::Gps, 6};
  ASSERT_TRUE(visible.count(ref));
  for (const gnss::Signal sig : {gnss::signals::kGpsL2CML, gnss::signals::kGpsL2CL}) {
    const SdErrors e = sd_errors(r, bands, sig, ref, sig, gnss::signals::kGpsL2CML);
    EXPECT_EQ(e.unresolved_half_cycles, 0);  // the CL pilot has none
    EXPECT_EQ(e.code_m.size(), visible.size() - 1);
    for (const auto& [sat, v] : e.code_m) {
      const auto& ph = e.phase_m.at(sat);
      std::printf("%s-%s %s code SD error mean %+.2f m sd %.2f m; phase SD error mean %+.4f m sd %.4f m (%zu epochs)\n",
                  sat.to_string().c_str(), ref.to_string().c_str(), sig.code().c_str(), mean(v), sd(v), mean(ph), sd(ph),
                  v.size());
      EXPECT_GE(v.size(), 8u) << sat.to_string();
      // CL alone has half the power of the joint discriminator's CM + CL.
      const double code_tol_m = sig == gnss::signals::kGpsL2CL ? 2.0 : 1.5;
      EXPECT_LT(std::abs(mean(v)), code_tol_m) << sat.to_string();
      EXPECT_LT(sd(v), code_tol_m) << sat.to_string();
      // Full-cycle phase (a CL sync on the wrong half cycle would leave 12 cm), no slips.
      for (double x : ph) EXPECT_LT(std::abs(x), 0.025) << sat.to_string();
      EXPECT_LT(sd(ph), 0.006) << sat.to_string();
    }
  }
}

}  // namespace
}  // namespace ldrn::receiver_test
