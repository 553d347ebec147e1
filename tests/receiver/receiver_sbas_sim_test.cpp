// The receiver on simulated GPS L1 C/A + SBAS L1 IF (sim/ifgen, open sky, static), against the
// simulator's truth: every visible GEO tracked (2 ms symbols, Costas), its messages decoded (the
// half cycle from their polarity, the transmit time from the GPS second a message starts on),
// code and carrier single differences against a GPS satellite, and the raw 2 ms symbol decisions
// the receiver hands out (take_sbas_symbols) against the transmitted symbols.
#include <gtest/gtest.h>

#include "tests/receiver/receiver_sim_util.hpp"

namespace ldrn::receiver_test {
namespace {

TEST(ReceiverSimSbas, TracksTheVisibleGeosDecodesTheirMessagesAndHandsOutTheirSymbols) {
  const nav::NavStore& nav = bundled_nav_cached();
  const uint64_t seed = 31;
  std::printf("noise seed %llu\n", static_cast<unsigned long long>(seed));
  const std::vector<SimBand> bands{{gnss::kFreqL1_hz, {gnss::signals::kGpsL1CA, gnss::signals::kSbasL1}, {}, {}}};
  const double dur = 17.0;
  // GPS assistance only; the SBAS PRNs the scenario simulates configured (sbas_prns), their GEO
  // ephemerides decoded from MT9. Room for 9 GPS + 5 GEOs.
  sdr::ReceiverOptions ro;
  ro.max_channels_per_band = 16;
  for (const auto& sat : nav.satellites())
    if (sat.sys == gnss::System::Sbas) ro.sbas_prns.push_back(sat.prn);
  const nav::NavStore gps_only = only_system(nav, gnss::System::Gps);
  const SimRun r = run_receiver_bands(nav, bands, dur, /*assistance=*/true, seed, ro, &gps_only);
  std::printf("searches %lld, channels started %lld, losses %lld, SBAS messages %lld\n",
              static_cast<long long>(r.diag.searches), static_cast<long long>(r.diag.acquisitions),
              static_cast<long long>(r.diag.losses), static_cast<long long>(r.diag.sbas_messages));

  const sim::OpenSkySource src(nav, sky(bands[0]));
  std::map<gnss::SatId, sim::ChannelState> geos;
  for (const auto& [sat, cs] : truth_at(src, kStart + dur))
    if (sat.sys == gnss::System::Sbas) geos[sat] = cs;
  ASSERT_GE(geos.size(), 1u);
  int sbas_channels = 0;
  for (const auto& c : r.channels) {
    if (c.sat.sys != gnss::System::Sbas) continue;
    ++sbas_channels;
    ASSERT_TRUE(geos.count(c.sat)) << c.sat.to_string();
    EXPECT_EQ(c.state, sdr::ChannelState::kTracking) << c.sat.to_string();
    EXPECT_TRUE(c.has_transmit_time) << c.sat.to_string();
    ASSERT_TRUE(c.cn0_dbhz);
    std::printf("%s 1C C/N0 %.1f dB-Hz (simulated %.1f)\n", c.sat.to_string().c_str(), *c.cn0_dbhz, geos.at(c.sat).cn0_dbhz);
    EXPECT_NEAR(*c.cn0_dbhz, geos.at(c.sat).cn0_dbhz, 2.5) << c.sat.to_string();
  }
  EXPECT_EQ(sbas_channels, static_cast<int>(geos.size()));
  EXPECT_GE(r.diag.sbas_messages, static_cast<int64_t>(5 * geos.size()));
  // MT9 (every 2 s in the simulation) from the air into the nav store: the broadcast GEO state.
  for (const auto& [sat, cs] : geos) {
    const auto* got = r.decoded.select(sat, kStart + dur, true);
    const auto* want = nav.select(sat, kStart + dur, true);
    ASSERT_TRUE(got && want) << sat.to_string() << " GEO ephemeris not decoded";
    const auto& g = std::get<nav::SbasGeoEph>(*got);
    const auto& w = std::get<nav::SbasGeoEph>(*want);
    EXPECT_NEAR((g.r_ecef_m - w.r_ecef_m).norm(), 0.0, 1.0) << sat.to_string();  // MT9 LSBs 0.08 m (X, Y), 0.4 m (Z)
  }

  // Code and carrier against G06 (the highest GPS satellite) on the same frequency.
  const gnss::SatId ref{gnss::System::Gps, 6};
  const SdErrors e = sd_errors(r, bands, gnss::signals::kSbasL1, ref, gnss::signals::kGpsL1CA);
  EXPECT_EQ(e.unresolved_half_cycles, 0);
  EXPECT_EQ(e.code_m.size(), geos.size());
  for (const auto& [sat, v] : e.code_m) {
    const auto& ph = e.phase_m.at(sat);
    std::printf("%s-%s code SD error mean %+.2f m sd %.2f m; phase SD error mean %+.4f m sd %.4f m (%zu epochs)\n",
                sat.to_string().c_str(), ref.to_string().c_str(), mean(v), sd(v), mean(ph), sd(ph), v.size());
    EXPECT_GE(v.size(), 10u) << sat.to_string();
    EXPECT_LT(std::abs(mean(v)), 1.5) << sat.to_string();
    EXPECT_LT(sd(v), 1.5) << sat.to_string();
    // Full-cycle phase: the message polarity resolved the Costas half cycle; no slips.
    for (double x : ph) EXPECT_LT(std::abs(x), 0.02) << sat.to_string();
    EXPECT_LT(sd(ph), 0.005) << sat.to_string();
  }

  // The raw symbol decisions (polarity known, time known) against the transmitted symbols: the
  // transmit time of a symbol's end is its receive time less the true delay.
  std::map<gnss::SatId, std::pair<int, int>> wrong_of;  // (wrong, compared)
  for (const auto& d : r.sbas_symbols) {
    if (!d.polarity_known || !d.end_time) continue;
    const auto tr = truth_at(src, *d.end_time);
    if (!tr.count(d.sat)) continue;
    const GpsTime t_tx = *d.end_time - tr.at(d.sat).paths[0].delay_s;
    for (const auto& st : r.transmitted) {
      if (st.sat() != d.sat) continue;
      const auto k = std::lround((t_tx - st.t_first()) / st.symbol_period_s()) - 1;  // the symbol ending at t_tx
      if (k < 0 || k >= static_cast<long>(st.size())) continue;
      auto& [w, n] = wrong_of[d.sat];
      ++n;
      w += st.symbols()[static_cast<size_t>(k)] != d.bit;
    }
  }
  EXPECT_EQ(wrong_of.size(), geos.size());
  for (const auto& [sat, wn] : wrong_of) {
    std::printf("%s raw 2 ms decisions: %d of %d differ from the transmitted symbols\n", sat.to_string().c_str(),
                wn.first, wn.second);
    EXPECT_GE(wn.second, 2000) << sat.to_string();  // ≥ 4 s of symbols with polarity and time
    EXPECT_LT(wn.first, wn.second / 100 + 1) << sat.to_string();
  }

  // The transmit time the receiver gives each decision (t_transmit, from the dated messages):
  // exactly the leading edge of the symbol it decided, on the 2 ms grid.
  auto sent_at = [&](const gnss::SatId& sat, const GpsTime& t) -> std::optional<uint8_t> {
    for (const auto& st : r.transmitted)
      if (st.sat() == sat)
        if (auto b = st.symbol_at(t + 1e-4)) return b;  // 0.1 ms into the symbol
    return std::nullopt;
  };
  std::map<gnss::SatId, std::pair<int, int>> dated_wrong_of;
  for (const auto& d : r.sbas_symbols) {
    if (!d.t_transmit) continue;
    EXPECT_TRUE(d.polarity_known);
    const auto tr = truth_at(src, *d.end_time);
    ASSERT_TRUE(tr.count(d.sat));
    // The symbol's end in transmit time is its receive time less the true delay: within the
    // receiver's clock error (µs) of t_transmit + 2 ms.
    EXPECT_NEAR((*d.end_time - tr.at(d.sat).paths[0].delay_s) - (*d.t_transmit + 0.002), 0.0, 1e-4) << d.sat.to_string();
    EXPECT_EQ(gnss::gps_ns(*d.t_transmit) % 2'000'000, 0) << d.t_transmit->to_string();
    const auto b = sent_at(d.sat, *d.t_transmit);
    if (!b) continue;
    auto& [w, n] = dated_wrong_of[d.sat];
    ++n;
    w += *b != d.bit;
  }
  EXPECT_EQ(dated_wrong_of.size(), geos.size());
  for (const auto& [sat, wn] : dated_wrong_of) {
    std::printf("%s dated decisions: %d of %d differ\n", sat.to_string().c_str(), wn.first, wn.second);
    EXPECT_GE(wn.second, 2000) << sat.to_string();
    EXPECT_LT(wn.first, wn.second / 100 + 1) << sat.to_string();
  }
  // The re-encoded messages: the transmitted symbols of that second, exactly.
  std::map<gnss::SatId, int> corrected_of;
  for (const auto& c : r.sbas_corrected) {
    ASSERT_EQ(c.symbols.size(), 500u);
    EXPECT_EQ(gnss::gps_ns(c.t_first) % 1'000'000'000, 0);
    EXPECT_GT(c.decided_sample, c.end_sample);  // after the traceback
    int wrong = 0;
    for (size_t k = 0; k < 500; ++k) {
      const auto b = sent_at(c.sat, c.t_first + 0.002 * static_cast<double>(k));
      ASSERT_TRUE(b);
      wrong += *b != c.symbols[k];
    }
    EXPECT_EQ(wrong, 0) << c.sat.to_string() << " " << c.t_first.to_string();
    ++corrected_of[c.sat];
  }
  EXPECT_EQ(corrected_of.size(), geos.size());
  for (const auto& [sat, n] : corrected_of) EXPECT_GE(n, 4) << sat.to_string();
}

}  // namespace
}  // namespace ldrn::receiver_test
