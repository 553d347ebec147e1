// The receiver on simulated Galileo E1 B+C IF (sim/ifgen, open sky, static), against the
// simulator's truth: every visible E1 signal tracked jointly (carrier on the E1-C pilot after the
// CS25 secondary-code sync, E1-B symbols to the I/NAV decoder for the transmit time), C/N0, code
// and carrier single-difference errors, no half-cycle ambiguity, no slips.
#include <gtest/gtest.h>

#include "tests/receiver/receiver_sim_util.hpp"

namespace ldrn::receiver_test {
namespace {

gnss::SatId highest(const std::vector<sdr::ChannelStatus>& chans, const gnss::Signal& sig, const GpsTime& t) {
  const sim::OpenSkySource src(bundled_nav_cached(), sky(SimBand{gnss::kFreqL1_hz, {sig}, {}, {}}));
  gnss::SatId best{};
  double el = -1;
  for (const auto& c : chans)
    if (c.signal == sig && src.elevation_rad(c.sat, t).value_or(-1) > el) {
      el = *src.elevation_rad(c.sat, t);
      best = c.sat;
    }
  return best;
}

TEST(ReceiverSimE1, TracksEveryVisibleGalileoE1OnThePilotWithIInavTimeAndSlipFreePhase) {
  const nav::NavStore& nav = bundled_nav_cached();
  const uint64_t seed = 21;
  std::printf("noise seed %llu\n", static_cast<unsigned long long>(seed));
  const std::vector<SimBand> bands{{gnss::kFreqL1_hz, {gnss::signals::kGalE1BC}, {}, {}}};
  const double dur = 14.0;
  const SimRun r = run_receiver_bands(nav, bands, dur, /*assistance=*/true, seed);

  std::printf("searches %lld, channels started %lld, losses %lld\n", static_cast<long long>(r.diag.searches),
              static_cast<long long>(r.diag.acquisitions), static_cast<long long>(r.diag.losses));
  const sim::OpenSkySource src(nav, sky(bands[0]));
  const auto visible = truth_at(src, kStart + dur);
  ASSERT_GE(visible.size(), 4u);
  ASSERT_EQ(r.channels.size(), visible.size());
  for (const auto& c : r.channels) {
    ASSERT_TRUE(visible.count(c.sat)) << c.sat.to_string();
    EXPECT_EQ(c.state, sdr::ChannelState::kTracking) << c.sat.to_string();
    EXPECT_TRUE(c.has_transmit_time) << c.sat.to_string();
    ASSERT_TRUE(c.cn0_dbhz);
    std::printf("%s 1X C/N0 %.1f dB-Hz (simulated %.1f)\n", c.sat.to_string().c_str(), *c.cn0_dbhz,
                visible.at(c.sat).cn0_dbhz);
    EXPECT_NEAR(*c.cn0_dbhz, visible.at(c.sat).cn0_dbhz, 2.5) << c.sat.to_string();
  }
  ASSERT_GE(r.epochs.size(), 20u);  // I/NAV dates a page within 2-8 s

  const gnss::SatId ref = highest(r.channels, gnss::signals::kGalE1BC, kStart);
  const SdErrors e = sd_errors(r, bands, gnss::signals::kGalE1BC, ref, gnss::signals::kGalE1BC);
  EXPECT_GE(e.epochs_with_ref, 20);
  EXPECT_EQ(e.unresolved_half_cycles, 0);  // a pilot has none
  ASSERT_GE(e.code_m.size(), visible.size() - 2);
  for (const auto& [sat, v] : e.code_m) {
    const auto& ph = e.phase_m.at(sat);
    std::printf("%s-%s 1X code SD error mean %+.2f m sd %.2f m; phase SD error mean %+.4f m sd %.4f m (%zu epochs)\n",
                sat.to_string().c_str(), ref.to_string().c_str(), mean(v), sd(v), mean(ph), sd(ph), v.size());
    EXPECT_LT(std::abs(mean(v)), 1.0) << sat.to_string();
    EXPECT_LT(sd(v), 1.0) << sat.to_string();
    // Full-cycle phase (an E1-C sync on the wrong half cycle would leave 0.5 cycle = 9.5 cm), no slips.
    for (double x : ph) EXPECT_LT(std::abs(x), 0.02) << sat.to_string();
    EXPECT_LT(sd(ph), 0.005) << sat.to_string();
  }
}

}  // namespace
}  // namespace ldrn::receiver_test
