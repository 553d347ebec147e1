// ldrn_receiver_truth: a receiver's RINEX observations of a simulated open-sky station
// (ldrn_ifgen) against the simulator's truth (issue 8, Show 2; observable_errors.hpp has the
// model): per signal and C/N0 band, pseudorange and carrier-phase errors beside the thermal-noise
// formulas (common/sdr/tracking/thermal_noise.hpp) with the receiver's loop parameters; per
// signal the arcs, cycle slips, half-cycle consistency, code biases; the receiver clock.
//
//   ldrn_receiver_truth --obs R.obs --nav NAV --llh LAT,LON,H [--config receiver.toml] [--set k=v]
//                       [--settle-s 5] [--band-db 2] [--out-dir DIR] [--decoded-nav RX.nav]
//
// DIR gets residuals.csv (every signal and epoch), arcs.csv, table.md (also printed) and
// summary.json. --settle-s leaves each arc's first seconds (the loops' transients after
// acquisition, DLL 1 → 0.5 → 0.2 Hz over 3 s) out of the statistics.
//
//   ldrn_receiver_truth --scenario S.toml [--length short] --rx ID[:SEED]=R.obs [--rx ...]
//                       --calibration-out CAL.toml [--out-dir DIR] [--made-with TEXT] [--config/--set]
//
// measures the receiver calibration of the observation-level simulator against the scenario's
// own truth (scenario_calibration.hpp; deploy/experiments/calibrate_receiver.sh).
//
//   ldrn_receiver_truth --trace TRACE.csv --scenario S.toml [--length short] --rx ID[:SEED]
//                       [--label L] [--visible-cn0-dbhz X] [--lock-min 0.5] --out-dir DIR
//
// scores a channel trace (ldrn_receiver --trace) against the scenario's truth at every trace
// instant: recovery of full-cycle lock after blockages and unflagged phase jumps (phase_recovery.hpp,
// trace_scoring.hpp; deploy/experiments/receiver_recovery.sh).
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "common/gnss/constants.hpp"
#include "common/gnss/frames.hpp"
#include "common/nav/rinex_nav.hpp"
#include "common/rinex/obs.hpp"
#include "common/sdr/config/receiver_config.hpp"
#include "common/sdr/tracking/thermal_noise.hpp"
#include "sim/ifgen/open_sky_source.hpp"
#include "tools/receiver_truth/observable_errors.hpp"
#include "tools/receiver_truth/scenario_calibration.hpp"
#include "tools/receiver_truth/trace_scoring.hpp"

namespace {

using namespace ldrn;
namespace tr = sdr::tracking;

// The signal the simulator renders that an observed signal is part of.
gnss::Signal simulated(const gnss::Signal& s) {
  if (s.sys == gnss::System::Gps && s.band == '2') return gnss::signals::kGpsL2CML;
  if (s.sys == gnss::System::Galileo && s.band == '1') return gnss::signals::kGalE1BC;
  return s;
}

// Thermal-noise one-sigma of the receiver's loops for a signal at a C/N0 (whole signal, dB-Hz),
// with the channel's tracking-state parameters (tracking_channel.hpp): pilots atan2 on half the
// power, data-only Costas; code on every component, coherent, steady-state bandwidth.
struct Theory {
  double phase_m = 0, code_m = 0;
};
Theory theory(const gnss::Signal& s, double cn0_dbhz, const sdr::ChannelOptions& c) {
  const double lambda = s.wavelength_m();
  Theory t;
  auto periods = [&](double period_s) { return std::max(1.0, std::round(c.accumulation_s / period_s)) * period_s; };
  if (s.sys == gnss::System::Galileo) {  // E1-C pilot, 3 dB, 4 ms periods; code BOC(1,1) on B + C
    t.phase_m = tr::pll_thermal_jitter_rad(c.pll_bw_hz, cn0_dbhz - 3.0103, periods(4e-3), false) * lambda / (2 * gnss::kPi);
    t.code_m = tr::dll_thermal_jitter_chips(c.dll_bw_hz, cn0_dbhz, periods(4e-3), c.boc_spacing_chips, tr::Modulation::kBoc11, true) *
               gnss::kSpeedOfLight_mps / 1.023e6;
  } else if (s.band == '2') {  // CL pilot, 3 dB, 20 ms; code CM + CL, BPSK at the 1.023 MHz slot rate
    t.phase_m = tr::pll_thermal_jitter_rad(c.pll_bw_hz, cn0_dbhz - 3.0103, 20e-3, false) * lambda / (2 * gnss::kPi);
    t.code_m = tr::dll_thermal_jitter_chips(c.dll_bw_hz, cn0_dbhz, 20e-3, c.early_late_spacing_chips, tr::Modulation::kBpsk, true) *
               gnss::kSpeedOfLight_mps / 1.023e6;
  } else {  // C/A (T_a in 1 ms periods) or SBAS (one 2 ms symbol): Costas on the data
    const double ta = s.sys == gnss::System::Sbas ? 2e-3 : periods(1e-3);
    t.phase_m = tr::pll_thermal_jitter_rad(c.pll_bw_hz, cn0_dbhz, ta, true) * lambda / (2 * gnss::kPi);
    t.code_m = tr::dll_thermal_jitter_chips(c.dll_bw_hz, cn0_dbhz, ta, c.early_late_spacing_chips, tr::Modulation::kBpsk, true) *
               gnss::kSpeedOfLight_mps / 1.023e6;
  }
  return t;
}

struct Stats {
  std::vector<double> code, phase, cn0_diff;
  double cn0_sum = 0;
};
double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}
double rms(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x * x;
  return v.empty() ? 0.0 : std::sqrt(s / static_cast<double>(v.size()));
}
double pct(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(std::ceil(p * static_cast<double>(v.size())) - 1))];
}

// Decoded ephemerides against the simulated ones: each decoded record against the simulated
// record(s) of the same satellite and reference time (the closest of them: Galileo's file has
// I/NAV and F/NAV records of one toe), satellite position and clock at the reference time and
// ± half an hour (SBAS ± 60 s). The LNAV/I/NAV/SBAS quantisation leaves sub-millimetre orbits.
std::string compare_nav(const std::string& decoded_path, const nav::NavStore& sim, nlohmann::json& j) {
  auto df = nav::read_nav(decoded_path);
  if (!df) return "decoded nav: " + df.error().message() + "\n";
  struct Sys {
    int records = 0, matched = 0, iod_equal = 0;
    double max_dr_m = 0, max_dclk_m = 0;
    std::vector<std::string> unmatched;
  };
  std::map<char, Sys> by;
  for (const auto& d : df->ephemerides) {
    const auto sat = nav::sat_of(d);
    auto& s = by[sat.to_string()[0]];
    ++s.records;
    const gnss::GpsTime t0 = nav::reference_time(d);
    const double span = sat.sys == gnss::System::Sbas ? 60.0 : 1800.0;
    double best_dr = 1e30, best_dclk = 0;
    bool best_iod = false;
    for (const auto& e : sim.records(sat)) {
      if (std::abs(nav::reference_time(e) - t0) > 0.5) continue;
      double dr = 0, dclk = 0;
      for (double off : {-span, 0.0, span}) {
        const auto a = nav::ephemeris_state(d, t0 + off), b = nav::ephemeris_state(e, t0 + off);
        dr = std::max(dr, (a.r_ecef_m - b.r_ecef_m).norm());
        dclk = std::max(dclk, std::abs(a.clock_s - b.clock_s) * gnss::kSpeedOfLight_mps);
      }
      if (dr + dclk < best_dr + best_dclk) {
        best_dr = dr;
        best_dclk = dclk;
        const auto* kd = std::get_if<nav::KeplerEph>(&d);
        const auto* ke = std::get_if<nav::KeplerEph>(&e);
        best_iod = kd && ke ? kd->iode == ke->iode : std::get<nav::SbasGeoEph>(d).iodn == std::get<nav::SbasGeoEph>(e).iodn;
      }
    }
    if (best_dr > 1e29) {
      s.unmatched.push_back(sat.to_string() + "@" + fmt::format("{:.0f}", t0.tow_s()));
      continue;
    }
    ++s.matched;
    s.iod_equal += best_iod;
    s.max_dr_m = std::max(s.max_dr_m, best_dr);
    s.max_dclk_m = std::max(s.max_dclk_m, best_dclk);
  }
  std::string t = "\n| decoded ephemerides | records | equal to a simulated record (toe, IOD) | max position difference m | max clock difference m | no simulated record |\n|---|---|---|---|---|---|\n";
  for (const auto& [c, s] : by) {
    t += fmt::format("| {} | {} | {} ({} same IOD) | {:.2e} | {:.2e} | {} |\n", c, s.records, s.matched, s.iod_equal, s.max_dr_m,
                     s.max_dclk_m, fmt::join(s.unmatched, " "));
    j["decoded_nav"].push_back({{"system", std::string(1, c)}, {"records", s.records}, {"matched", s.matched},
                                {"iod_equal", s.iod_equal}, {"max_position_diff_m", s.max_dr_m},
                                {"max_clock_diff_m", s.max_dclk_m}, {"unmatched", s.unmatched}});
  }
  return t;
}

int run(const std::string& obs_path, const std::string& nav_path, const std::vector<double>& llh, const std::string& config,
        const std::vector<std::string>& sets, double settle_s, double band_db, const std::string& out_dir,
        const std::string& decoded_nav) {
  auto opt = sdr::receiver_options(config, sets);
  if (!opt) {
    std::fprintf(stderr, "ldrn_receiver_truth: %s\n", opt.error().message().c_str());
    return 1;
  }
  auto nf = nav::read_nav(nav_path);
  if (!nf) {
    std::fprintf(stderr, "ldrn_receiver_truth: %s\n", nf.error().message().c_str());
    return 1;
  }
  nav::NavStore store;
  nav::load_into(store, *nf);
  rinex::ObsHeader hdr;
  auto epochs = rinex::read_obs(obs_path, &hdr);
  if (!epochs) {
    std::fprintf(stderr, "ldrn_receiver_truth: %s\n", epochs.error().message().c_str());
    return 1;
  }
  sim::OpenSkyOptions so;
  so.r_rx_ecef_m = gnss::ecef_from_geodetic({llh[0] * gnss::kDegToRad, llh[1] * gnss::kDegToRad, llh[2]});
  so.signals = {gnss::signals::kGpsL1CA, gnss::signals::kGalE1BC, gnss::signals::kSbasL1, gnss::signals::kGpsL2CML};
  so.elevation_mask_deg = -90;  // the receiver decides what it sees; truth for every satellite
  sim::OpenSkySource src(store, so);
  std::optional<gnss::GpsTime> cached_t;
  std::map<std::pair<gnss::SatId, gnss::Signal>, receiver_truth::Truth> cache;
  const receiver_truth::TruthFn truth = [&](const gnss::SatId& sat, const gnss::Signal& sig, const gnss::GpsTime& t)
      -> std::optional<receiver_truth::Truth> {
    if (!cached_t || !(*cached_t == t)) {
      cache.clear();
      for (const auto& c : src.channels_at(t))
        if (!c.paths.empty())
          cache[{c.sat, c.sig}] = {c.paths[0].delay_s * gnss::kSpeedOfLight_mps, c.paths[0].carrier_phase_cyc, c.cn0_dbhz};
      cached_t = t;
    }
    const auto it = cache.find({sat, simulated(sig)});
    if (it == cache.end()) return std::nullopt;
    return it->second;
  };
  const auto r = receiver_truth::observable_errors(*epochs, truth);

  std::filesystem::create_directories(out_dir);
  std::ofstream res(out_dir + "/residuals.csv");
  res << "gps_week,gps_tow_s,sat,signal,cn0_true_dbhz,cn0_rx_dbhz,code_err_m,phase_err_m,lli,arc\n";
  for (const auto& x : r.residuals)
    res << fmt::format("{},{:.3f},{},{},{:.2f},{},{:.4f},{:.6f},{},{}\n", x.t.week(), x.t.tow_s(), x.sat.to_string(),
                       x.sig.code(), x.cn0_true_dbhz, x.cn0_rx_dbhz ? fmt::format("{:.2f}", *x.cn0_rx_dbhz) : "", x.code_m,
                       x.phase_m, x.lli, x.arc);
  std::ofstream arcs(out_dir + "/arcs.csv");
  arcs << "arc,sat,signal,first_tow_s,last_tow_s,epochs,code_bias_m,frac_ambiguity_cyc,slips,half_cycle_slips,"
          "epochs_half_cycle_unresolved\n";
  for (size_t k = 0; k < r.arcs.size(); ++k) {
    const auto& a = r.arcs[k];
    arcs << fmt::format("{},{},{},{:.1f},{:.1f},{},{:.3f},{:.4f},{},{},{}\n", k, a.sat.to_string(), a.sig.code(), a.first.tow_s(),
                        a.last.tow_s(), a.epochs, a.code_bias_m, a.frac_cyc, a.slips, a.half_cycle_slips,
                        a.epochs_half_cycle_unresolved);
  }

  // Statistics per signal and C/N0 band (truth C/N0), after each arc's settling time.
  std::map<std::string, std::map<int, Stats>> by;  // "G1C" -> band floor -> stats
  std::map<std::string, Stats> all;
  for (const auto& x : r.residuals) {
    const auto& a = r.arcs[static_cast<size_t>(x.arc)];
    if (x.t - a.first < settle_s) continue;
    const std::string name = x.sig.to_string();
    const int band = static_cast<int>(std::floor(x.cn0_true_dbhz / band_db) * band_db);
    for (Stats* s : {&by[name][band], &all[name]}) {
      s->code.push_back(x.code_m);
      s->phase.push_back(x.phase_m);
      s->cn0_sum += x.cn0_true_dbhz;
      if (x.cn0_rx_dbhz) s->cn0_diff.push_back(*x.cn0_rx_dbhz - x.cn0_true_dbhz);
    }
  }
  std::ostringstream t;
  t << fmt::format("{}: {} epochs, {} signal observations, {} without truth; each arc's first {:.0f} s left out\n\n",
                   obs_path, epochs->size(), r.residuals.size(), r.signals_without_truth, settle_s);
  t << "| signal | C/N0 band dB-Hz | samples | C/N0 rx − true dB | code σ m | theory m | phase σ mm | theory mm |\n";
  t << "|---|---|---|---|---|---|---|---|\n";
  nlohmann::json j;
  for (const auto& [name, bands] : by) {
    const gnss::Signal sig{gnss::system_from_rinex_char(name[0]).value(), name[1], name[2]};
    for (const auto& [band, s] : bands) {
      const double cn0 = s.cn0_sum / static_cast<double>(s.code.size());
      const auto th = theory(sig, cn0, opt->channel);
      t << fmt::format("| {} | {}-{} | {} | {:+.1f} | {:.3f} | {:.3f} | {:.2f} | {:.2f} |\n", name, band, band + band_db,
                       s.code.size(), mean(s.cn0_diff), rms(s.code), th.code_m, 1e3 * rms(s.phase), 1e3 * th.phase_m);
      j["bands"].push_back({{"signal", name}, {"cn0_lo_dbhz", band}, {"cn0_hi_dbhz", band + band_db}, {"samples", s.code.size()},
                            {"cn0_mean_dbhz", cn0}, {"cn0_rx_minus_true_db", mean(s.cn0_diff)}, {"code_sigma_m", rms(s.code)},
                            {"code_theory_m", th.code_m}, {"phase_sigma_m", rms(s.phase)}, {"phase_theory_m", th.phase_m}});
    }
  }
  t << "\n| signal | arcs | epochs | slips | half-cycle slips | epochs LLI half-cycle | max abs frac ambiguity cyc | code bias vs G1C m (min / mean / max) | code σ m | phase σ mm |\n";
  t << "|---|---|---|---|---|---|---|---|---|---|\n";
  std::map<std::string, std::vector<const receiver_truth::Arc*>> arcs_by;
  for (const auto& a : r.arcs) arcs_by[a.sig.to_string()].push_back(&a);
  int total_slips = 0, total_half = 0;
  double worst_frac = 0;
  for (const auto& [name, v] : arcs_by) {
    int ep = 0, sl = 0, hs = 0, hu = 0;
    double fr = 0, bmin = 1e9, bmax = -1e9, bsum = 0;
    for (const auto* a : v) {
      ep += a->epochs;
      sl += a->slips;
      hs += a->half_cycle_slips;
      hu += a->epochs_half_cycle_unresolved;
      if (a->epochs_half_cycle_unresolved < a->epochs) fr = std::max(fr, std::abs(a->frac_cyc));
      bmin = std::min(bmin, a->code_bias_m);
      bmax = std::max(bmax, a->code_bias_m);
      bsum += a->code_bias_m;
    }
    total_slips += sl;
    total_half += hs;
    worst_frac = std::max(worst_frac, fr);
    const auto& s = all[name];
    t << fmt::format("| {} | {} | {} | {} | {} | {} | {:.3f} | {:+.2f} / {:+.2f} / {:+.2f} | {:.3f} | {:.2f} |\n", name, v.size(), ep,
                     sl, hs, hu, fr, bmin, bsum / static_cast<double>(v.size()), bmax, rms(s.code), 1e3 * rms(s.phase));
    j["signals"].push_back({{"signal", name}, {"arcs", v.size()}, {"epochs", ep}, {"slips", sl}, {"half_cycle_slips", hs},
                            {"epochs_half_cycle_unresolved", hu}, {"max_abs_frac_ambiguity_cyc", fr},
                            {"code_bias_min_m", bmin}, {"code_bias_max_m", bmax}, {"code_sigma_m", rms(s.code)},
                            {"phase_sigma_m", rms(s.phase)}});
  }
  std::vector<double> clk_ns, clk_vs_field_ns;
  for (size_t i = 0; i < r.code_clock_s.size(); ++i) {
    clk_ns.push_back(std::abs(r.code_clock_s[i]) * 1e9);
    if (r.rinex_clock_s[i]) clk_vs_field_ns.push_back(std::abs(r.code_clock_s[i] - *r.rinex_clock_s[i]) * 1e9);
  }
  t << fmt::format("\nepoch time-tag error (code common mode, |·|): p50 {:.1f} ns, p95 {:.1f} ns, max {:.1f} ns; "
                   "minus the RINEX clock field: p50 {:.1f} ns, max {:.1f} ns ({} epochs with the field)\n",
                   pct(clk_ns, 0.5), pct(clk_ns, 0.95), pct(clk_ns, 1.0), pct(clk_vs_field_ns, 0.5), pct(clk_vs_field_ns, 1.0),
                   clk_vs_field_ns.size());
  t << fmt::format("slips {}, half-cycle slips {}, worst |fractional ambiguity| of a resolved arc {:.3f} cycle\n", total_slips,
                   total_half, worst_frac);
  j["slips"] = total_slips;
  j["half_cycle_slips"] = total_half;
  j["max_abs_frac_ambiguity_cyc"] = worst_frac;
  j["clock_residual_ns_p50"] = pct(clk_ns, 0.5);
  j["clock_residual_ns_max"] = pct(clk_ns, 1.0);
  j["clock_minus_field_ns_max"] = pct(clk_vs_field_ns, 1.0);
  j["epochs"] = epochs->size();
  if (!decoded_nav.empty()) t << compare_nav(decoded_nav, store, j);
  std::fputs(t.str().c_str(), stdout);
  std::ofstream(out_dir + "/table.md") << t.str();
  std::ofstream(out_dir + "/summary.json") << j.dump(2) << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"A receiver's RINEX observations of a simulated open-sky station against the simulator's truth"};
  std::string obs, nav_path, config, out_dir = ".";
  std::vector<double> llh;
  std::vector<std::string> sets;
  double settle_s = 5, band_db = 2;
  app.add_option("--obs", obs, "the receiver's RINEX observation file (open-sky mode)");
  app.add_option("--nav", nav_path, "the RINEX navigation file the simulator rendered from (open-sky mode)");
  app.add_option("--llh", llh, "the antenna: latitude,longitude (deg), height (m), as given to ldrn_ifgen")
      ->expected(3)->delimiter(',');
  ldrn::receiver_truth::ScenarioCalibrationArgs ca;
  std::vector<std::string> rx_inputs;
  app.add_option("--scenario", ca.scenario, "scenario mode: the scenario TOML the IF came from (ldrn_sim if)");
  app.add_option("--length", ca.length, "scenario length")->check(CLI::IsMember({"short", "full"}));
  app.add_option("--rx", rx_inputs, "scenario mode: RECEIVER[:SEED]=RINEX (rover or a station id, the scenario seed of "
                                    "its run; repeatable)");
  app.add_option("--calibration-out", ca.out_file, "scenario mode: the receiver calibration to write (TOML)");
  app.add_option("--made-with", ca.made_with, "scenario mode: how the inputs were made (written to the file)");
  app.add_option("--config", config, "the receiver's TOML configuration (loop parameters of the theory)");
  app.add_option("--set", sets, "receiver option override key=value (repeatable)");
  app.add_option("--settle-s", settle_s, "seconds of each arc left out of the statistics");
  app.add_option("--band-db", band_db, "width of the C/N0 bands, dB")->check(CLI::PositiveNumber);
  app.add_option("--out-dir", out_dir, "output directory");
  std::string decoded_nav;
  app.add_option("--decoded-nav", decoded_nav, "the receiver's decoded ephemerides (ldrn_receiver --nav-out) to compare");
  ldrn::receiver_truth::TraceScoringArgs ta;
  double visible_cn0 = 0;
  app.add_option("--trace", ta.trace, "trace mode: a channel trace (ldrn_receiver --trace) of the scenario's IF");
  app.add_option("--label", ta.label, "trace mode: the run's name in the CSV files");
  app.add_option("--visible-cn0-dbhz", visible_cn0, "trace mode: a direct path below this C/N0 counts as absent (default: the "
                                                    "scenario's track threshold)");
  app.add_option("--lock-min", ta.recovery.lock_min, "trace mode: s_θ of a claimed full-cycle lock (default 0.5)");
  app.add_option("--hold-s", ta.recovery.hold_s, "trace mode: how long a lock must hold to count as recovered (default 0.1)");
  app.add_option("--warmup-s", ta.recovery.warmup_s, "trace mode: returns before this many s of trace are not counted (default 10)");
  CLI11_PARSE(app, argc, argv);
  if (!ta.trace.empty()) {
    if (ca.scenario.empty() || rx_inputs.size() != 1) {
      std::fprintf(stderr, "ldrn_receiver_truth: --trace needs --scenario and one --rx ID[:SEED]\n");
      return 2;
    }
    ta.scenario = ca.scenario;
    ta.length = ca.length;
    ta.receiver = rx_inputs.front();
    if (const auto colon = ta.receiver.find(':'); colon != std::string::npos) {
      try {
        ta.seed = std::stoull(ta.receiver.substr(colon + 1));
      } catch (const std::exception&) {
        std::fprintf(stderr, "ldrn_receiver_truth: --rx %s: the seed after ':' is not a number\n", ta.receiver.c_str());
        return 2;
      }
      ta.receiver.resize(colon);
    }
    if (visible_cn0 > 0) ta.visible_cn0_dbhz = visible_cn0;
    ta.out_dir = out_dir;
    return ldrn::receiver_truth::run_trace_scoring(ta);
  }
  if (!ca.scenario.empty()) {
    if (rx_inputs.empty() || ca.out_file.empty()) {
      std::fprintf(stderr, "ldrn_receiver_truth: --scenario needs --rx ID=RINEX and --calibration-out\n");
      return 2;
    }
    for (const auto& x : rx_inputs) {
      const auto eq = x.find('=');
      if (eq == std::string::npos || eq == 0 || eq + 1 == x.size()) {
        std::fprintf(stderr, "ldrn_receiver_truth: --rx %s: expected RECEIVER=RINEX\n", x.c_str());
        return 2;
      }
      ldrn::receiver_truth::ScenarioCalibrationArgs::Input in;
      in.receiver = x.substr(0, eq);
      in.rinex = x.substr(eq + 1);
      if (const auto colon = in.receiver.find(':'); colon != std::string::npos) {
        try {
          in.seed = std::stoull(in.receiver.substr(colon + 1));
        } catch (const std::exception&) {
          std::fprintf(stderr, "ldrn_receiver_truth: --rx %s: the seed after ':' is not a number\n", x.c_str());
          return 2;
        }
        in.receiver.resize(colon);
      }
      ca.inputs.push_back(in);
    }
    ca.settle_s = settle_s;
    ca.out_dir = out_dir == "." ? "" : out_dir;
    auto opt = ldrn::sdr::receiver_options(config, sets);
    if (!opt) {
      std::fprintf(stderr, "ldrn_receiver_truth: %s\n", opt.error().message().c_str());
      return 1;
    }
    return ldrn::receiver_truth::run_scenario_calibration(ca, *opt);
  }
  if (obs.empty() || nav_path.empty() || llh.size() != 3) {
    std::fprintf(stderr, "ldrn_receiver_truth: --obs, --nav and --llh are required (or --scenario)\n");
    return 2;
  }
  return run(obs, nav_path, llh, config, sets, settle_s, band_db, out_dir, decoded_nav);
}
