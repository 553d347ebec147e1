#pragma once
// Shared by the receiver's simulated-IF tests: open-sky IF (sim/ifgen, static station) of one or
// more bands generated in process 1 ms at a time and pushed into the receiver in 20 ms blocks
// (band by band, the same sample indices: an aligned front end).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>
#include <numeric>
#include <set>

#include "common/gnss/constants.hpp"
#include "common/nav/rinex_nav.hpp"
#include "common/sdr/receiver/receiver.hpp"
#include "sim/ifgen/ifgen.hpp"
#include "sim/ifgen/open_sky_source.hpp"

namespace ldrn::receiver_test {

using gnss::GpsTime;

constexpr double kFs = 4e6;
inline const GpsTime kStart = GpsTime::from_week_tow(2269, 534600.0);

inline nav::NavStore bundled_nav() {
  nav::NavStore store;
  const auto nf = nav::read_nav(std::string(LDRN_SOURCE_DIR) + "/sim/data/SEPT1890.23P");
  EXPECT_TRUE(nf.ok());
  if (nf) nav::load_into(store, *nf);
  return store;
}

inline const nav::NavStore& bundled_nav_cached() {
  static const nav::NavStore store = bundled_nav();
  return store;
}

inline gnss::Vec3 station() { return gnss::ecef_from_geodetic({35.68 * gnss::kDegToRad, 139.77 * gnss::kDegToRad, 40.0}); }

struct SimRun {
  std::vector<gnss::ObsEpoch> epochs;
  std::vector<sdr::ChannelStatus> channels;
  sdr::ReceiverDiagnostics diag;
  nav::NavStore decoded;
  std::vector<sdr::SbasSymbolDecision> sbas_symbols;
  std::vector<sdr::SbasCorrectedSymbols> sbas_corrected;
  std::vector<nav::SymbolStream> transmitted;  // the simulator's symbol streams, every band
};

// One band of the simulated front end: its centre and the signals the sky sends on it.
struct SimBand {
  double center_hz = gnss::kFreqL1_hz;
  std::vector<gnss::Signal> signals{gnss::signals::kGpsL1CA};
  std::vector<gnss::Signal> rx_signals;  // what the receiver tracks on the band, if not `signals`
  std::vector<sim::OpenSkyOptions::Fade> fades;  // blockages of the band's sky
};

inline sim::OpenSkyOptions sky(const SimBand& b) {
  sim::OpenSkyOptions so;
  so.r_rx_ecef_m = station();
  so.signals = b.signals;
  so.fades = b.fades;
  return so;
}

// The default band's sky (GPS L1 C/A; also the truth of the tests) and its IF, 1 ms per
// next_block(), for tests that feed the samples themselves (a pipe).
inline sim::OpenSkyOptions sky_options() { return sky(SimBand{}); }
struct StationIf {
  StationIf(const nav::NavStore& nav, double duration_s, uint64_t noise_seed)
      : src(nav, sky_options()), gen(src, nav, if_options(noise_seed), kStart, duration_s) {}
  static sim::IfOptions if_options(uint64_t noise_seed) {
    sim::IfOptions io;
    io.sample_rate_hz = kFs;
    io.noise_seed = noise_seed;
    return io;
  }
  sim::OpenSkySource src;
  sim::IfGenerator gen;
};

// How run_receiver_bands pushes: blocks of block_ms (1 ms multiples) per band, band by band; after
// each push, on_epoch sees every epoch that push completed with the band and the sample index the
// pushed block ended at.
struct PushOptions {
  int block_ms = 20;
  std::function<void(const sdr::Receiver&, int band, int64_t end_index, const gnss::ObsEpoch&)> on_epoch;
};

// duration_s of IF of every band into one receiver (known position; optionally with assistance).
inline SimRun run_receiver_bands(const nav::NavStore& nav, const std::vector<SimBand>& bands, double duration_s,
                                 bool assistance, uint64_t noise_seed, sdr::ReceiverOptions ro = {},
                                 const nav::NavStore* assistance_nav = nullptr, double fs_hz = kFs,
                                 // Called before the first push with the band generators (whose symbol
                                 // streams appear as they render).
                                 const std::function<void(sdr::Receiver&, const std::vector<std::unique_ptr<sim::IfGenerator>>&)>&
                                     before_run = {},
                                 const PushOptions& push = {}) {
  std::vector<std::unique_ptr<sim::OpenSkySource>> srcs;
  std::vector<std::unique_ptr<sim::IfGenerator>> gens;
  std::vector<sdr::BandConfig> bcs;
  ro.signals.clear();
  for (size_t i = 0; i < bands.size(); ++i) {
    srcs.push_back(std::make_unique<sim::OpenSkySource>(nav, sky(bands[i])));
    sim::IfOptions io;
    io.sample_rate_hz = fs_hz;
    io.center_frequency_hz = bands[i].center_hz;
    io.noise_seed = noise_seed + 1000 * i;
    gens.push_back(std::make_unique<sim::IfGenerator>(*srcs.back(), nav, io, kStart, duration_s));
    bcs.push_back(sdr::BandConfig{fs_hz, bands[i].center_hz, kStart});
    for (const auto& s : bands[i].rx_signals.empty() ? bands[i].signals : bands[i].rx_signals) ro.signals.push_back(s);
  }
  ro.position_ecef_m = station();
  auto rx = sdr::Receiver::create(bcs, ro);
  EXPECT_TRUE(rx.ok());
  if (assistance) (*rx)->add_assistance(assistance_nav ? *assistance_nav : nav);
  if (before_run) before_run(**rx, gens);
  SimRun r;
  std::vector<int8_t> iq;
  std::vector<std::complex<int16_t>> block;
  int64_t index = 0;
  const int blocks_ms = static_cast<int>(duration_s * 1000);
  for (int ms = 0; ms < blocks_ms; ms += push.block_ms) {
    for (size_t bi = 0; bi < gens.size(); ++bi) {
      block.clear();
      for (int k = 0; k < push.block_ms && ms + k < blocks_ms; ++k) {
        gens[bi]->next_block(iq);
        for (size_t i = 0; i + 1 < iq.size(); i += 2) block.emplace_back(iq[i], iq[i + 1]);
      }
      EXPECT_TRUE((*rx)->push(static_cast<int>(bi), index, block).ok());
      for (auto& e : (*rx)->take_epochs()) {
        if (push.on_epoch) push.on_epoch(**rx, static_cast<int>(bi), index + static_cast<int64_t>(block.size()), e);
        r.epochs.push_back(std::move(e));
      }
    }
    index += static_cast<int64_t>(block.size());
    for (auto& s : (*rx)->take_sbas_symbols()) r.sbas_symbols.push_back(s);
    for (auto& s : (*rx)->take_sbas_corrected()) r.sbas_corrected.push_back(std::move(s));
  }
  r.channels = (*rx)->channels();
  r.diag = (*rx)->diagnostics();
  for (const auto& sat : (*rx)->nav().satellites())
    for (const auto& e : (*rx)->nav().records(sat)) r.decoded.add(e);
  for (const auto& g : gens)
    for (const auto* s : g->symbol_streams())
      if (s) r.transmitted.push_back(*s);
  return r;
}

// duration_s of GPS L1 C/A IF into the receiver (known position; optionally with assistance).
inline SimRun run_receiver(const nav::NavStore& nav, double duration_s, bool assistance, uint64_t noise_seed) {
  return run_receiver_bands(nav, {SimBand{}}, duration_s, assistance, noise_seed);
}

inline std::map<gnss::SatId, sim::ChannelState> truth_at(const sim::OpenSkySource& src, const GpsTime& t) {
  std::map<gnss::SatId, sim::ChannelState> m;
  for (auto& c : src.channels_at(t)) m[c.sat] = c;
  return m;
}

// The records of one system's satellites (assistance without the others).
inline nav::NavStore only_system(const nav::NavStore& nav, gnss::System sys) {
  nav::NavStore out;
  for (const auto& sat : nav.satellites())
    if (sat.sys == sys)
      for (const auto& e : nav.records(sat)) out.add(e);
  return out;
}

// Truth per (satellite, signal) over every band's source.
inline std::map<std::pair<gnss::SatId, gnss::Signal>, sim::ChannelState> truth_all(
    const std::vector<std::unique_ptr<sim::OpenSkySource>>& srcs, const GpsTime& t) {
  std::map<std::pair<gnss::SatId, gnss::Signal>, sim::ChannelState> m;
  for (const auto& s : srcs)
    for (auto& c : s->channels_at(t)) m[{c.sat, c.sig}] = c;
  return m;
}

inline double mean(const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size()); }
inline double sd(const std::vector<double>& v) {
  const double m = mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size()));
}

// Single-difference errors of signal `sig` against truth, each satellite minus satellite `ref` on
// signal `ref_sig` (the receiver clock cancels; the same carrier frequency so the SD carrier
// ambiguity is an integer when both half cycles are right). Per satellite: code errors (m), phase
// errors after removing the first epoch's rounded ambiguity (m); counts unresolved half cycles.
struct SdErrors {
  std::map<gnss::SatId, std::vector<double>> code_m, phase_m;
  int unresolved_half_cycles = 0;
  int epochs_with_ref = 0;
};

inline const gnss::SignalObs* find_signal(const gnss::SatObs& so, const gnss::Signal& sig) {
  for (const auto& s : so.signals)
    if (s.sig == sig) return &s;
  return nullptr;
}

// truth_sig: the simulated signal `sig` is part of (2L of 2X), if not sig itself.
inline SdErrors sd_errors(const SimRun& r, const std::vector<SimBand>& bands, const gnss::Signal& sig,
                          const gnss::SatId& ref, const gnss::Signal& ref_sig,
                          std::optional<gnss::Signal> truth_sig = std::nullopt) {
  const gnss::Signal ts = truth_sig.value_or(sig);
  const nav::NavStore& nav = bundled_nav_cached();
  std::vector<std::unique_ptr<sim::OpenSkySource>> srcs;
  for (const auto& b : bands) srcs.push_back(std::make_unique<sim::OpenSkySource>(nav, sky(b)));
  SdErrors out;
  const double lambda = sig.wavelength_m();
  std::map<gnss::SatId, double> amb0;
  for (const auto& e : r.epochs) {
    const auto tr = truth_all(srcs, e.time);
    const auto* ro = e.find(ref);
    if (!ro) continue;
    const auto* rs = find_signal(*ro, ref_sig);
    if (!rs || !tr.count({ref, ref_sig == sig ? ts : ref_sig})) continue;
    ++out.epochs_with_ref;
    const auto& rt = tr.at({ref, ref_sig == sig ? ts : ref_sig}).paths[0];
    const double ref_code = *rs->pseudorange_m - rt.delay_s * gnss::kSpeedOfLight_mps;
    const double ref_phase = *rs->carrier_cyc - rt.carrier_phase_cyc;
    for (const auto& so : e.sats) {
      if (so.sat == ref) continue;
      const auto* s = find_signal(so, sig);
      if (!s || !tr.count({so.sat, ts})) continue;
      const auto& t = tr.at({so.sat, ts}).paths[0];
      out.code_m[so.sat].push_back(*s->pseudorange_m - t.delay_s * gnss::kSpeedOfLight_mps - ref_code);
      const double amb = (*s->carrier_cyc - t.carrier_phase_cyc) - ref_phase;
      if (!amb0.count(so.sat)) amb0[so.sat] = std::round(amb);
      out.phase_m[so.sat].push_back((amb - amb0[so.sat]) * lambda);
      if (s->lli & 2) ++out.unresolved_half_cycles;
    }
  }
  return out;
}

}  // namespace ldrn::receiver_test
