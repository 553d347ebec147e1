// The other signal families' telemetry from the air on simulated IF (label slow: 40-55 s of
// samples): Galileo I/NAV ephemerides from E1-B without Galileo assistance, and GPS CNAV from L2C
// CM (types 10, 11, 30 every 36 s), whose own transmit time then replaces the L1-derived one
// with no disagreement. Every record in the store then came from the air: each equals the
// simulated (nav file) one.
#include <gtest/gtest.h>

#include "tests/receiver/receiver_sim_util.hpp"

namespace ldrn::receiver_test {
namespace {

int64_t count_of(const std::map<std::string, int64_t>& m, const std::string& k) {
  const auto it = m.find(k);
  return it == m.end() ? 0 : it->second;
}

void expect_equal_to_file(const SimRun& r, const nav::NavStore& nav, gnss::System sys, double tol_scale) {
  int n = 0;
  for (const auto& sat : r.decoded.satellites()) {
    if (sat.sys != sys) continue;
    for (const auto& rec : r.decoded.records(sat)) {
      const auto& g = std::get<nav::KeplerEph>(rec);
      const auto* want = nav.select(sat, g.toe, true);
      ASSERT_TRUE(want) << sat.to_string();
      const auto& w = std::get<nav::KeplerEph>(*want);
      ++n;
      EXPECT_NEAR(g.sqrt_a_sqrtm, w.sqrt_a_sqrtm, 1e-6 * tol_scale) << sat.to_string();
      EXPECT_NEAR(g.e, w.e, 1e-9) << sat.to_string();
      EXPECT_NEAR(g.m0_rad, w.m0_rad, 1e-8) << sat.to_string();
      EXPECT_NEAR(g.omega_rad, w.omega_rad, 1e-8) << sat.to_string();
      EXPECT_NEAR(g.af0_s, w.af0_s, 1e-11) << sat.to_string();
    }
  }
  EXPECT_GE(n, 3) << gnss::to_string(sys);
}

TEST(ReceiverSimSlow, DecodesGalileoInavEphemeridesFromE1B) {
  const nav::NavStore& nav = bundled_nav_cached();
  const std::vector<SimBand> bands{{gnss::kFreqL1_hz, {gnss::signals::kGalE1BC}, {}, {}}};
  const nav::NavStore none;
  const SimRun r = run_receiver_bands(nav, bands, 40.0, /*assistance=*/true, 23, {}, &none);
  for (const auto& [k, v] : r.diag.ephemerides_by_signal) std::printf("%s ephemerides %lld\n", k.c_str(), static_cast<long long>(v));
  EXPECT_GE(count_of(r.diag.ephemerides_by_signal, "E1X"), 3);
  expect_equal_to_file(r, nav, gnss::System::Galileo, 1.0);
  EXPECT_GT(r.epochs.size(), 10u);  // the clock solved from the decoded ephemerides
}

TEST(ReceiverSimSlow, DecodesCnavFromL2cAndDatesL2cByItself) {
  const nav::NavStore& nav = bundled_nav_cached();
  const std::vector<SimBand> bands{{gnss::kFreqL1_hz, {gnss::signals::kGpsL1CA}, {}, {}},
                                   {gnss::kFreqL2_hz, {gnss::signals::kGpsL2CML}, {}, {}}};
  const nav::NavStore none;
  const SimRun r = run_receiver_bands(nav, bands, 55.0, /*assistance=*/true, 43, {}, &none);
  for (const auto& [k, v] : r.diag.ephemerides_by_signal) std::printf("%s ephemerides %lld\n", k.c_str(), static_cast<long long>(v));
  for (const auto& [k, v] : r.diag.frames_by_signal) std::printf("%s frames %lld\n", k.c_str(), static_cast<long long>(v));
  EXPECT_GE(count_of(r.diag.ephemerides_by_signal, "G2X"), 3);
  EXPECT_EQ(r.diag.cross_band_anchor_mismatches, 0);
  int own = 0;
  for (const auto& c : r.channels)
    if (c.signal == gnss::signals::kGpsL2CML && c.state == sdr::ChannelState::kTracking) own += c.transmit_time_from_own_telemetry;
  EXPECT_GE(own, 3);
  // LNAV and CNAV records alike (no assistance: all from the air).
  expect_equal_to_file(r, nav, gnss::System::Gps, 1.0);
}

}  // namespace
}  // namespace ldrn::receiver_test
