// Data wipeoff in the receiver (issue 10) on simulated GPS L1 C/A + SBAS L1 IF (sim/ifgen, open
// sky, static), against the simulator's transmitted symbols.
//
// NoSourceLeavesTheRinexByteIdentical: without a WipeoffSymbolSource (and with the wipeoff options
// at their defaults) the receiver's RINEX on this IF is byte-identical to the golden file written
// by the receiver before wipeoff existed (commit da48a71; LDRN_WRITE_GOLDEN=1 rewrites it).
// The other tests give the receiver the simulator's transmitted symbols as a WipeoffSymbolSource
// (LNAV as predicted, SBAS as observed by a network `latency_s` after it received them at the
// rover's place), right, wrong for a while, or late.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "common/rinex/obs.hpp"
#include "common/sdr/receiver/wipeoff_source.hpp"
#include "tests/receiver/receiver_sim_util.hpp"

namespace ldrn::receiver_test {
namespace {

const std::vector<SimBand> kL1Bands{{gnss::kFreqL1_hz, {gnss::signals::kGpsL1CA, gnss::signals::kSbasL1}, {}, {}}};

sdr::ReceiverOptions l1_options(const nav::NavStore& nav) {
  sdr::ReceiverOptions ro;
  ro.max_channels_per_band = 16;
  for (const auto& sat : nav.satellites())
    if (sat.sys == gnss::System::Sbas) ro.sbas_prns.push_back(sat.prn);
  return ro;
}

std::string rinex_of(const std::vector<gnss::ObsEpoch>& epochs) {
  rinex::ObsHeader h;
  h.program = "receiver_wipeoff_sim_test";
  h.run_by = "LDRN";
  h.marker_name = "SIM";
  h.approx_position_ecef_m = station();
  h.interval_s = 0.2;
  if (!epochs.empty()) h.time_first_obs = epochs.front().time;
  h.obs_types[gnss::System::Gps] = {"C1C", "L1C", "D1C", "S1C"};
  h.obs_types[gnss::System::Sbas] = {"C1C", "L1C", "D1C", "S1C"};
  return rinex::format_obs(h, epochs);
}

TEST(ReceiverWipeoff, NoSourceLeavesTheRinexByteIdentical) {
  const nav::NavStore& nav = bundled_nav_cached();
  const uint64_t seed = 41;
  std::printf("noise seed %llu\n", static_cast<unsigned long long>(seed));
  const nav::NavStore gps_only = only_system(nav, gnss::System::Gps);
  const SimRun r = run_receiver_bands(nav, kL1Bands, 12.0, /*assistance=*/true, seed, l1_options(nav), &gps_only);
  ASSERT_GE(r.epochs.size(), 10u);
  const std::string got = rinex_of(r.epochs);
  const std::string path = std::string(LDRN_SOURCE_DIR) + "/tests/receiver/golden/wipeoff_off_l1_sbas.obs";
  if (const char* w = std::getenv("LDRN_WRITE_GOLDEN"); w && std::string(w) == "1") {
    std::ofstream(path) << got;
    GTEST_SKIP() << "wrote " << path;
  }
  std::ifstream in(path);
  ASSERT_TRUE(in) << path;
  std::stringstream want;
  want << in.rdbuf();
  EXPECT_TRUE(got == want.str()) << "RINEX differs from " << path << " (" << got.size() << " vs " << want.str().size()
                                 << " bytes)";
}

// The simulator's symbol streams (sim::IfGenerator, created as it renders) as the network's.
class SimSymbolSource : public sdr::WipeoffSymbolSource {
 public:
  SimSymbolSource(const std::vector<std::unique_ptr<sim::IfGenerator>>& gens, const sim::OpenSkySource& sky)
      : gens_(gens), sky_(sky) {}
  // SBAS: known once received at the station (here the rover's place) and latency_s later.
  double sbas_latency_s = 0.0;
  // Flipped symbols (a wrong source).
  std::function<bool(const gnss::SatId&, const gnss::GpsTime&)> flip = [](const auto&, const auto&) { return false; };
  mutable int64_t flipped = 0;

  std::optional<sdr::WipeoffSymbol> symbol_at(const gnss::SatId& sat, const gnss::Signal& sig,
                                              const gnss::GpsTime& t) const override {
    for (const auto& g : gens_)
      for (const auto* st : g->symbol_streams()) {
        if (st->sat() != sat || !(st->sig() == sig)) continue;
        const double period_s = st->symbol_period_s();
        if (sat.sys == gnss::System::Sbas && !(transmit_time_now(sat) >= t + period_s + sbas_latency_s)) return std::nullopt;
        const auto b = st->symbol_at(t + 0.25 * period_s);  // inside the symbol that starts at t
        if (!b) return std::nullopt;
        uint8_t bit = *b;
        if (flip(sat, t)) bit ^= 1, ++flipped;
        return sdr::WipeoffSymbol{bit, sat.sys == gnss::System::Sbas ? sdr::WipeoffMode::kObserved : sdr::WipeoffMode::kPredicted};
      }
    return std::nullopt;
  }

 private:
  // The transmit time of the signal of sat arriving now (the newest rendered sample).
  gnss::GpsTime transmit_time_now(const gnss::SatId& sat) const {
    const gnss::GpsTime now = gens_.front()->next_block_time();
    if (!(now == now_)) {
      now_ = now;
      tx_.clear();
      for (const auto& c : sky_.channels_at(now)) tx_[c.sat] = c.t_tx;
    }
    const auto it = tx_.find(sat);
    return it != tx_.end() ? it->second : now - 1.0;
  }
  const std::vector<std::unique_ptr<sim::IfGenerator>>& gens_;
  const sim::OpenSkySource& sky_;
  mutable gnss::GpsTime now_;
  mutable std::map<gnss::SatId, gnss::GpsTime> tx_;
};

struct WipeoffRun {
  SimRun r;
  int64_t flipped = 0;
};

WipeoffRun run_with_source(uint64_t seed, double dur, sdr::WipeoffOptions wo, double sbas_latency_s,
                           std::function<bool(const gnss::SatId&, const gnss::GpsTime&)> flip = {}) {
  const nav::NavStore& nav = bundled_nav_cached();
  std::printf("noise seed %llu, SBAS lag %.3f s, network latency %.3f s\n", static_cast<unsigned long long>(seed), wo.sbas_lag_s,
              sbas_latency_s);
  const nav::NavStore gps_only = only_system(nav, gnss::System::Gps);
  sdr::ReceiverOptions ro = l1_options(nav);
  ro.wipeoff = wo;
  const sim::OpenSkySource sky_src(nav, sky(kL1Bands[0]));
  std::unique_ptr<SimSymbolSource> source;
  WipeoffRun out;
  out.r = run_receiver_bands(nav, kL1Bands, dur, /*assistance=*/true, seed, ro, &gps_only, kFs,
                             [&](sdr::Receiver& rx, const std::vector<std::unique_ptr<sim::IfGenerator>>& gens) {
                               source = std::make_unique<SimSymbolSource>(gens, sky_src);
                               source->sbas_latency_s = sbas_latency_s;
                               if (flip) source->flip = flip;
                               rx.set_wipeoff_source(source.get());
                             });
  out.flipped = source->flipped;
  const auto& d = out.r.diag;
  std::printf("queries %lld (misses %lld); intervals wiped %lld, fallback %lld; symbols missing %lld, contradicted %lld "
              "(intervals %lld); flipped %lld\n",
              static_cast<long long>(d.wipeoff_queries), static_cast<long long>(d.wipeoff_query_misses),
              static_cast<long long>(d.wipeoff_wiped_intervals), static_cast<long long>(d.wipeoff_fallback_intervals),
              static_cast<long long>(d.wipeoff_symbols_missing), static_cast<long long>(d.wipeoff_symbols_contradicted),
              static_cast<long long>(d.wipeoff_contradicted_intervals), static_cast<long long>(out.flipped));
  for (const auto& [mode, n] : d.wipeoff_obs_by_mode) std::printf("observations %s: %lld\n", mode.c_str(), static_cast<long long>(n));
  return out;
}

// Code and carrier against G06 on L1 (as receiver_sbas_sim_test): full-cycle phase, no slip.
void expect_clean_phase(const SimRun& r, const gnss::Signal& sig, size_t min_sats) {
  const gnss::SatId ref{gnss::System::Gps, 6};
  const SdErrors e = sd_errors(r, kL1Bands, sig, ref, gnss::signals::kGpsL1CA);
  EXPECT_EQ(e.unresolved_half_cycles, 0) << sig.to_string();
  EXPECT_GE(e.phase_m.size(), min_sats) << sig.to_string();
  for (const auto& [sat, ph] : e.phase_m) {
    if (sat == ref) continue;
    EXPECT_GE(ph.size(), 5u) << sat.to_string();
    for (double x : ph) EXPECT_LT(std::abs(x), 0.02) << sat.to_string();
  }
}

// Right symbols, a network 50 ms behind, SBAS run 100 ms behind its samples: GPS L1 C/A wiped from
// its predictions once LNAV dates it, SBAS from the observed symbols once its messages date it;
// none contradicted (C/N0 ≥ 40 dB-Hz: a right 10 ms piece fails the 3σ test with Q(3 + 14) ≈ 0),
// none late; the observables full-cycle and on the same epochs as GPS (a GEO's phase measured
// 100 ms off would be metres off in the single differences).
TEST(ReceiverWipeoff, RightSymbolsAreWipedOffGpsPredictedAndSbasObservedBehindTheLag) {
  sdr::WipeoffOptions wo;
  wo.enabled = true;
  wo.sbas_lag_s = 0.1;
  const auto w = run_with_source(41, 13.0, wo, 0.05);
  const auto& d = w.r.diag;
  EXPECT_GT(d.wipeoff_wiped_intervals, 2000);
  EXPECT_EQ(d.wipeoff_symbols_contradicted, 0);
  EXPECT_EQ(d.wipeoff_symbols_missing, 0);
  ASSERT_TRUE(d.wipeoff_obs_by_mode.count("predicted"));
  ASSERT_TRUE(d.wipeoff_obs_by_mode.count("observed"));
  EXPECT_GT(d.wipeoff_obs_by_mode.at("predicted"), 50);
  EXPECT_GT(d.wipeoff_obs_by_mode.at("observed"), 100);
  int gps_wiped = 0, sbas_wiped = 0;
  for (const auto& c : w.r.channels) {
    gps_wiped += c.sat.sys == gnss::System::Gps && c.wipeoff == sdr::WipeoffMode::kPredicted;
    sbas_wiped += c.sat.sys == gnss::System::Sbas && c.wipeoff == sdr::WipeoffMode::kObserved;
  }
  EXPECT_GE(gps_wiped, 5);
  EXPECT_GE(sbas_wiped, 4);
  expect_clean_phase(w.r, gnss::signals::kGpsL1CA, 5);
  expect_clean_phase(w.r, gnss::signals::kSbasL1, 4);
}

// The same network without the lag: every SBAS symbol arrives after the channel needed it (late),
// so SBAS falls back to Costas throughout (counted), while GPS is still wiped.
TEST(ReceiverWipeoff, WithoutTheLagSbasSymbolsAreLateAndSbasRunsCostas) {
  sdr::WipeoffOptions wo;
  wo.enabled = true;
  wo.sbas_lag_s = 0.0;
  const auto w = run_with_source(41, 10.0, wo, 0.05);
  const auto& d = w.r.diag;
  EXPECT_GT(d.wipeoff_symbols_missing, 1000);  // SBAS: 500 a second per GEO
  EXPECT_EQ(d.wipeoff_obs_by_mode.count("observed"), 0u);
  EXPECT_GT(d.wipeoff_obs_by_mode.count("predicted") ? d.wipeoff_obs_by_mode.at("predicted") : 0, 20);
  expect_clean_phase(w.r, gnss::signals::kSbasL1, 4);
}

// A source wrong about every GPS symbol for 1 s: the intervals are contradicted (C/N0 ≥ 40 dB-Hz:
// caught with certainty), fall back to Costas and are flagged kNone in the observables — until
// the channels' half-cycle check takes the run for a half-cycle slip (a run of wrong symbols is
// indistinguishable from one: tracking_channel.hpp "Half-cycle check") after 5 intervals, moves the
// NCO half a cycle and flags the next epoch (LLI bit 0); at the window's end the same again. The
// single differences stay full-cycle (every GPS channel moved alike; no half cycle left).
TEST(ReceiverWipeoff, WrongSymbolsAreContradictedFallBackToCostasAndAreFlagged) {
  sdr::WipeoffOptions wo;
  wo.enabled = true;
  const gnss::GpsTime from = kStart + 10.0, to = kStart + 11.0;
  const auto w = run_with_source(41, 12.5, wo, 0.05, [&](const gnss::SatId& sat, const gnss::GpsTime& t) {
    return sat.sys == gnss::System::Gps && from <= t && t < to;
  });
  const auto& d = w.r.diag;
  ASSERT_GT(w.flipped, 100);
  const int64_t channels = w.flipped / 50;  // 50 symbols a second per GPS channel
  std::printf("GPS channels %lld: half-cycle detections %lld, contradicted intervals %lld\n", static_cast<long long>(channels),
              static_cast<long long>(d.half_cycle_detections_by_signal.count("G1C") ? d.half_cycle_detections_by_signal.at("G1C") : 0),
              static_cast<long long>(d.wipeoff_contradicted_intervals));
  ASSERT_TRUE(d.half_cycle_detections_by_signal.count("G1C"));
  EXPECT_EQ(d.half_cycle_detections_by_signal.at("G1C"), 2 * channels);
  EXPECT_EQ(d.wipeoff_symbols_contradicted, d.wipeoff_contradicted_intervals);
  EXPECT_GE(d.wipeoff_contradicted_intervals, 2 * 5 * channels);
  EXPECT_LE(d.wipeoff_contradicted_intervals, 2 * 6 * channels);
  ASSERT_EQ(d.half_cycle_events.size(), static_cast<size_t>(2 * channels));
  for (const auto& e : d.half_cycle_events) EXPECT_LE(e.delay_s, 0.061) << e.signal;
  // Every detection breaks the arc at the next epoch: LLI bit 0 on GPS L1 C/A twice per channel.
  int lli_breaks = 0;
  for (const auto& e : w.r.epochs)
    if (kStart + 10.0 <= e.time && e.time < kStart + 11.4)
      for (const auto& so : e.sats)
        if (so.sat.sys == gnss::System::Gps)
          if (const auto* o = so.find(gnss::signals::kGpsL1CA); o && (o->lli & gnss::kLliLossOfLock)) ++lli_breaks;
  EXPECT_EQ(lli_breaks, 2 * channels);
  expect_clean_phase(w.r, gnss::signals::kGpsL1CA, 5);
}

// Own decisions on Galileo E1 B+C (no source): the E1-B prompt, wiped by its own sign, joins the
// E1-C pilot's in the carrier discriminator once the pilot is synced; the observables say so, and
// the phase stays full-cycle and slip-free (single differences against the strongest E1 satellite).
TEST(ReceiverWipeoff, OwnDecisionsOnE1KeepTheFullCyclePhase) {
  const nav::NavStore& nav = bundled_nav_cached();
  const uint64_t seed = 21;
  std::printf("noise seed %llu\n", static_cast<unsigned long long>(seed));
  const std::vector<SimBand> bands{{gnss::kFreqL1_hz, {gnss::signals::kGalE1BC}, {}, {}}};
  sdr::ReceiverOptions ro;
  ro.wipeoff.own_decisions = true;
  const SimRun r = run_receiver_bands(nav, bands, 12.0, /*assistance=*/true, seed, ro);
  ASSERT_TRUE(r.diag.wipeoff_obs_by_mode.count("own-decisions"));
  EXPECT_GT(r.diag.wipeoff_obs_by_mode.at("own-decisions"), 50);
  gnss::SatId ref{};
  double best = -1;
  for (const auto& c : r.channels)
    if (c.cn0_dbhz && *c.cn0_dbhz > best) best = *c.cn0_dbhz, ref = c.sat;
  const SdErrors e = sd_errors(r, bands, gnss::signals::kGalE1BC, ref, gnss::signals::kGalE1BC);
  EXPECT_EQ(e.unresolved_half_cycles, 0);
  EXPECT_GE(e.phase_m.size(), 3u);
  for (const auto& [sat, ph] : e.phase_m) {
    if (sat == ref) continue;
    std::printf("%s-%s phase SD error sd %.4f m (%zu epochs)\n", sat.to_string().c_str(), ref.to_string().c_str(), sd(ph), ph.size());
    for (double x : ph) EXPECT_LT(std::abs(x), 0.02) << sat.to_string();
  }
}

}  // namespace
}  // namespace ldrn::receiver_test
