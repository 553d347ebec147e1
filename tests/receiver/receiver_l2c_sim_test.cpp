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


// Latency (issue 10 Show 4): pushed in 2 ms blocks, as a paced front end delivers them, every
// epoch comes out of the push that brings the last of its samples on both bands: the L2C channels
// answer from their 20 ms CM period in progress (its NCO is set at its start), so the epoch does
// not wait for the period to end (before: up to 20 ms of samples later, p50 ~20 ms in
// `ldrn_rover live`). The observables of those epochs are the simulator's truth within the noise,
// as in the test above.
TEST(ReceiverSimL2c, EpochComesOutWithItsLastSampleNotAtTheEndOfTheL2cCodePeriods) {
  const nav::NavStore& nav = bundled_nav_cached();
  const uint64_t seed = 43;
  std::printf("noise seed %llu\n", static_cast<unsigned long long>(seed));
  const std::vector<SimBand> bands{{gnss::kFreqL1_hz, {gnss::signals::kGpsL1CA}, {}, {}},
                                   {gnss::kFreqL2_hz, {gnss::signals::kGpsL2CML}, {}, {}}};
  const double fs = 2.5e6;
  const int block_ms = 2;
  const auto block = static_cast<int64_t>(block_ms * 1e-3 * fs);
  int64_t epochs = 0, late = 0, l2_obs = 0, l2_in_progress = 0;
  int64_t max_lag = 0;
  PushOptions push;
  push.block_ms = block_ms;
  push.on_epoch = [&](const sdr::Receiver& rx, int band, int64_t end_index, const gnss::ObsEpoch& e) {
    const auto n_e = rx.sample_index_of(e.time);
    ASSERT_TRUE(n_e.has_value());
    // Samples of the push's block past the epoch's instant: at most one block (the push that
    // brought the last of them: the L2 band's, pushed after L1's).
    const auto lag = end_index - static_cast<int64_t>(std::floor(*n_e));
    ++epochs;
    max_lag = std::max(max_lag, lag);
    if (lag > block + 1 || band != 1) {
      ++late;
      std::printf("epoch %s: formed at band %d's push, %lld samples after its instant\n", e.time.to_string().c_str(), band,
                  static_cast<long long>(lag));
    }
    // An L2C signal whose CM period holding the instant had not ended at that push: its transmit
    // time t_e − ρ/c is that far into its 20 ms period (ignoring the code Doppler, < 1e-5).
    for (const auto& so : e.sats)
      if (const auto* o = find_signal(so, gnss::signals::kGpsL2CML)) {
        ++l2_obs;
        const double into_s = std::fmod((e.time - *o->pseudorange_m / gnss::kSpeedOfLight_mps).tow_s(), 0.02);
        if ((0.02 - into_s) * fs > static_cast<double>(lag) + 1.0) ++l2_in_progress;
      }
  };
  sdr::ReceiverOptions ro;
  ro.max_channels_per_band = 12;
  const double dur = 16.0;
  const SimRun r = run_receiver_bands(nav, bands, dur, /*assistance=*/true, seed, ro, nullptr, fs, {}, push);
  std::printf("%lld epochs (%lld formed later than the push with their last sample; largest lag %lld samples = %.2f ms); "
              "%lld L2C observations, %lld of them from a CM period in progress\n",
              static_cast<long long>(epochs), static_cast<long long>(late), static_cast<long long>(max_lag),
              1e3 * static_cast<double>(max_lag) / fs, static_cast<long long>(l2_obs), static_cast<long long>(l2_in_progress));
  EXPECT_GE(epochs, 10);  // from 13.4 s (the first LNAV subframe dates the channels)
  EXPECT_EQ(late, 0);
  EXPECT_GE(l2_obs, 40);
  // With 2 ms blocks and 20 ms periods about 90 % of them: the case the epochs used to wait for.
  EXPECT_GT(l2_in_progress, l2_obs / 2);

  // Against the simulator's truth: single differences to G06 (the receiver clock cancels).
  const gnss::SatId ref{gnss::System::Gps, 6};
  for (const gnss::Signal sig : {gnss::signals::kGpsL1CA, gnss::signals::kGpsL2CML}) {
    const SdErrors e = sd_errors(r, bands, sig, ref, sig);
    EXPECT_GE(e.epochs_with_ref, 8) << sig.code();
    EXPECT_GE(e.code_m.size(), 3u) << sig.code();
    for (const auto& [sat, v] : e.code_m) {
      const auto& ph = e.phase_m.at(sat);
      std::printf("%s-%s %s code SD error mean %+.2f m sd %.2f m; phase SD error mean %+.4f m sd %.4f m (%zu epochs)\n",
                  sat.to_string().c_str(), ref.to_string().c_str(), sig.code().c_str(), mean(v), sd(v), mean(ph), sd(ph),
                  v.size());
      EXPECT_LT(std::abs(mean(v)), 1.5) << sat.to_string();
      EXPECT_LT(sd(v), 1.5) << sat.to_string();
      for (double x : ph) EXPECT_LT(std::abs(x), 0.025) << sat.to_string();
      EXPECT_LT(sd(ph), 0.006) << sat.to_string();
    }
  }
}

}  // namespace
}  // namespace ldrn::receiver_test
