#include "tools/receiver_truth/scenario_calibration.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <tuple>

#include "common/gnss/constants.hpp"
#include "common/rinex/obs.hpp"
#include "sim/receiver_model/calibration_stats.hpp"
#include "sim/run/run.hpp"
#include "tools/receiver_truth/observable_errors.hpp"

namespace ldrn::receiver_truth {
namespace {

using sim::SignalKind;

// The simulated signal an observed one is part of (E1X = E1 B+C, G2X = L2 CM+CL).
gnss::Signal simulated(const gnss::Signal& s) {
  if (s.sys == gnss::System::Gps && s.band == '2') return gnss::signals::kGpsL2CML;
  if (s.sys == gnss::System::Galileo && s.band == '1') return gnss::signals::kGalE1BC;
  return s;
}

// The receiver's coherent integration per family (tracking_channel.hpp: T_a in whole periods
// aligned to symbols; SBAS one 2 ms symbol, E1 3 x 4 ms, L2 one 20 ms period).
double integration_s(SignalKind f, const sdr::ChannelOptions& c, bool wiped) {
  auto periods = [&](double p) { return std::max(1.0, std::round(c.accumulation_s / p)) * p; };
  switch (f) {
    case SignalKind::kGpsL1CA: return periods(1e-3);
    case SignalKind::kSbasL1: return wiped ? periods(2e-3) : 2e-3;  // wiped: T_a across symbol edges
    case SignalKind::kGalE1: return periods(4e-3);
    case SignalKind::kGpsL2C: return 20e-3;
  }
  return c.accumulation_s;
}

struct TruthCell {
  sim::PathState state = sim::PathState::kBlocked;
  double cn0_dbhz = 0;
  bool clean = false;  // line of sight, no reflection
  Truth truth;
  double doppler_hz = 0;  // of the tracked path
};
using Key = std::pair<gnss::SatId, gnss::Signal>;  // simulated signal

struct RxObs {
  bool code = false, phase = false;
  uint8_t lli = 0;
};

struct ReceiverRun {
  std::vector<gnss::ObsEpoch> epochs;
  std::vector<std::map<Key, TruthCell>> truth;  // per epoch
};

gnss::Result<ReceiverRun> load_run(const sim::World& w, const std::string& id, const std::string& path) {
  ReceiverRun run;
  auto ep = rinex::read_obs(path, nullptr);
  if (!ep) return ep.error();
  run.epochs = std::move(*ep);
  std::optional<sim::ReceiverModel> model;
  if (id == "rover") model = w.rover_model();
  for (const auto& s : w.stations)
    if (s.spec.id == id) model = w.station_model(s);
  if (!model) return gnss::Error{"--rx " + id, "not a receiver of " + w.sc.name + " (rover or a station id)"};
  const sim::World& cw = w;
  sim::ScenarioChannelSource src(*w.geo, w.sc, *model, [&cw](const gnss::GpsTime& t, gnss::Vec3& p, gnss::Vec3& v) {
    const sim::RouteState s = cw.rover_at(std::max(0.0, t - cw.sc.start_time));
    p = s.p_enu_m;
    v = s.v_enu_mps;
  });
  for (const auto& e : run.epochs) {
    std::map<Key, TruthCell> m;
    for (const auto& c : src.channels_at(e.time - e.rx_clock_offset_s.value_or(0.0))) {
      TruthCell t;
      t.state = c.state;
      t.cn0_dbhz = c.cn0_dbhz;
      t.clean = c.state == sim::PathState::kLineOfSight && c.paths.size() == 1;
      if (!c.paths.empty()) {
        t.truth = {c.paths[0].delay_s * gnss::kSpeedOfLight_mps, c.paths[0].carrier_phase_cyc, c.cn0_dbhz};
        t.doppler_hz = c.paths[0].doppler_hz;
      }
      m[{c.sat, c.sig}] = t;
    }
    run.truth.push_back(std::move(m));
  }
  return run;
}

// Re-acquisition events of one receiver (see the header).
void reacquisition_events(const ReceiverRun& run, const ScenarioCalibrationArgs& a, double threshold_dbhz,
                          std::vector<sim::ReacqEvent>& out, int& coasted, std::string& csv) {
  const size_t n = run.epochs.size();
  if (n == 0) return;
  std::map<Key, std::vector<RxObs>> rx;  // per simulated signal, per epoch
  std::set<Key> keys;
  for (size_t i = 0; i < n; ++i)
    for (const auto& [k, c] : run.truth[i]) keys.insert(k);
  for (const auto& k : keys) rx[k].assign(n, RxObs{});
  for (size_t i = 0; i < n; ++i)
    for (const auto& so : run.epochs[i].sats)
      for (const auto& s : so.signals) {
        auto it = rx.find({so.sat, simulated(s.sig)});
        if (it == rx.end()) continue;
        it->second[i] = {s.pseudorange_m.has_value(), s.carrier_cyc.has_value(), s.lli};
      }
  const gnss::GpsTime t0 = run.epochs.front().time;
  for (const auto& k : keys) {
    const auto& r = rx[k];
    auto present = [&](size_t i) {
      const auto it = run.truth[i].find(k);
      return it != run.truth[i].end() && it->second.state != sim::PathState::kBlocked && it->second.cn0_dbhz >= threshold_dbhz;
    };
    bool seen = false;
    size_t absent_from = 0;
    for (size_t i = 0; i < n; ++i) {
      const bool p = present(i);
      if (!p) {
        if (i == 0 || present(i - 1)) absent_from = i;
        continue;
      }
      const bool was_absent = i > 0 && !present(i - 1);
      const bool event = seen && was_absent && run.epochs[i].time - run.epochs[absent_from].time >= a.min_blockage_s - 1e-9 &&
                         run.epochs[i].time - t0 >= a.warmup_s;
      seen = true;
      if (!event) continue;
      sim::ReacqEvent e;
      e.family = sim::family_of(k.second);
      e.blocked_s = run.epochs[i].time - run.epochs[absent_from].time;
      if (r[i].code) {
        ++coasted;
        e.coasted = true;
        out.push_back(e);
        csv += fmt::format("{},{},{},{:.3f},{:.1f},,coasted,,\n", k.first.to_string(), k.second.code(), to_string(e.family),
                           run.epochs[i].time - t0, e.blocked_s);
        continue;
      }
      size_t j = i, end = i;
      while (end + 1 < n && present(end + 1)) ++end;
      e.observed_s = run.epochs[end].time - run.epochs[i].time;
      while (j <= end && !r[j].code) ++j;
      if (j <= end) {
        e.code_lock_s = run.epochs[j].time - run.epochs[i].time;
        size_t h = j, last = j;
        while (last + 1 < n && r[last + 1].code) ++last;
        while (h <= last && !(r[h].phase && !(r[h].lli & 2))) ++h;
        e.half_cycle_observed_s = run.epochs[last].time - run.epochs[j].time;
        if (h <= last) {
          e.half_cycle_s = run.epochs[h].time - run.epochs[j].time;
          e.full_cycle_s = run.epochs[h].time - run.epochs[i].time;
        }
      }
      out.push_back(e);
      csv += fmt::format("{},{},{},{:.3f},{:.1f},{:.1f},{},{},{}\n", k.first.to_string(), k.second.code(), to_string(e.family),
                         run.epochs[i].time - t0, e.blocked_s, e.observed_s, e.code_lock_s ? fmt::format("{:.1f}", *e.code_lock_s) : "",
                         e.half_cycle_s ? fmt::format("{:.1f}", *e.half_cycle_s) : "",
                         e.full_cycle_s ? fmt::format("{:.1f}", *e.full_cycle_s) : "");
      continue;
    }
  }
}

// Noise samples and phase steps of one receiver from its residuals against the direct path.
void noise_and_steps(const ReceiverRun& run, const ScenarioCalibrationArgs& a, sim::CalibrationInput& in, std::string& slips_csv,
                     std::string& residuals_csv) {
  std::map<double, size_t> epoch_of;  // time tag (s since the first epoch) -> index
  const gnss::GpsTime t0 = run.epochs.front().time;
  for (size_t i = 0; i < run.epochs.size(); ++i) epoch_of[std::round((run.epochs[i].time - t0) * 1e3)] = i;
  auto cell = [&](const gnss::GpsTime& t, const gnss::SatId& sat, const gnss::Signal& sig) -> const TruthCell* {
    const auto e = epoch_of.find(std::round((t - t0) * 1e3));
    if (e == epoch_of.end()) return nullptr;
    const auto it = run.truth[e->second].find({sat, simulated(sig)});
    return it == run.truth[e->second].end() ? nullptr : &it->second;
  };
  // Truth only where the receiver sees the direct path (line of sight): reflected-only carriers
  // hold no integer and are left out. observable_errors asks at each epoch's true instant.
  std::map<int64_t, size_t> idx_of_true;
  for (size_t i = 0; i < run.epochs.size(); ++i) {
    const gnss::GpsTime tt = run.epochs[i].time - run.epochs[i].rx_clock_offset_s.value_or(0.0);
    idx_of_true[std::llround((tt - t0) * 1e7)] = i;
  }
  const TruthFn truth_fn = [&](const gnss::SatId& sat, const gnss::Signal& sig, const gnss::GpsTime& t) -> std::optional<Truth> {
    const auto e = idx_of_true.find(std::llround((t - t0) * 1e7));
    if (e == idx_of_true.end()) return std::nullopt;
    const auto it = run.truth[e->second].find({sat, simulated(sig)});
    if (it == run.truth[e->second].end() || it->second.state != sim::PathState::kLineOfSight) return std::nullopt;
    return it->second.truth;
  };
  const ObservableErrors r = observable_errors(run.epochs, truth_fn);
  // The receiver clock is solved per epoch by a median over the signals: with few of them one bad
  // signal moves every residual of the epoch (seen as simultaneous equal "slips" of all), so only
  // epochs with at least min_signals residuals count.
  std::map<int64_t, int> per_epoch;
  for (const auto& x : r.residuals) ++per_epoch[std::llround((x.t - t0) * 1e3)];
  auto enough = [&](const gnss::GpsTime& t) { return per_epoch[std::llround((t - t0) * 1e3)] >= a.min_signals; };
  std::map<int, const Residual*> prev;  // arc -> previous residual
  std::map<int, bool> prev_jump;        // arc -> the previous step was a jump
  // A slip's flag: the receiver's next arc of the signal starting right after (no gap: a loss of
  // lock, LLI bit 0) — else censored at the arc's end.
  auto flag_of = [&](int arc_index, const gnss::GpsTime& t) -> std::pair<double, bool> {
    const Arc& slipped = r.arcs[static_cast<size_t>(arc_index)];
    std::optional<gnss::GpsTime> next;
    for (const auto& b : r.arcs)
      if (b.sat == slipped.sat && b.sig == slipped.sig && b.first - slipped.last > 0 && (!next || b.first - *next < 0))
        next = b.first;
    if (next && *next - slipped.last < 0.3) return {*next - t, true};
    return {slipped.last - t, false};
  };
  for (const auto& x : r.residuals) {
    const Arc& arc = r.arcs[static_cast<size_t>(x.arc)];
    const SignalKind fam = sim::family_of(x.sig);
    const double lambda = x.sig.wavelength_m();
    const TruthCell* c = cell(x.t, x.sat, x.sig);
    const bool ok = enough(x.t);
    residuals_csv += fmt::format("{},{},{:.3f},{:.4f},{:.3f},{:.1f},{},{},{}\n", x.sat.to_string(), x.sig.code(), x.t - t0,
                                 x.phase_m / lambda, x.code_m, x.cn0_true_dbhz, x.lli, x.arc,
                                 per_epoch[std::llround((x.t - t0) * 1e3)]);
    if (ok && c && c->clean && x.t - arc.first >= a.settle_s && arc.slips == 0 && !(x.lli & 2))
      in.noise.push_back({fam, x.cn0_true_dbhz, x.code_m, x.phase_m / lambda});
    const auto p = prev.find(x.arc);
    if (p != prev.end()) {
      const double dt = x.t - p->second->t;
      // a step of the truth itself (the simulated satellite's state switching between ephemeris
      // records, e.g. an SBAS GEO every 128 s) is not the receiver's: left out
      const TruthCell* c0 = cell(p->second->t, x.sat, x.sig);
      const bool truth_smooth = c && c0 &&
                                std::abs(c->truth.carrier_cyc - c0->truth.carrier_cyc + 0.5 * (c->doppler_hz + c0->doppler_hz) * dt) < 0.05;
      if (dt > 0 && dt < 0.3 && ok && enough(p->second->t) && truth_smooth) {
        const double step = std::abs(x.phase_m - p->second->phase_m) / lambda;
        // a run of consecutive jumps (a carrier drifting off for a while) is one slip
        const bool jump = step > 0.25;
        const bool slip = jump && !prev_jump[x.arc];
        prev_jump[x.arc] = jump;
        sim::PhaseStep st{fam, 0.5 * (x.cn0_true_dbhz + p->second->cn0_true_dbhz), dt, slip,
                          slip && std::abs(step - std::floor(step) - 0.5) <= 0.125};
        if (slip) std::tie(st.flag_s, st.flagged) = flag_of(x.arc, x.t);
        in.steps.push_back(st);
        if (jump)
          slips_csv += fmt::format("{},{},{:.3f},{:.3f},{:.1f},{},{},{}\n", x.sat.to_string(), x.sig.code(), x.t - t0,
                                   (x.phase_m - p->second->phase_m) / lambda, x.cn0_true_dbhz, x.lli, slip ? 1 : 0,
                                   slip ? fmt::format("{:.1f}{}", st.flag_s, st.flagged ? "" : "+") : "");
      }
    }
    prev[x.arc] = &x;
  }
}

}  // namespace

gnss::Result<sim::ReceiverMode> receiver_mode_of(const sdr::ReceiverOptions& rx) {
  sim::ReceiverMode m;
  m.wipeoff = rx.wipeoff.enabled ? sim::WipeoffMode::kData : sim::WipeoffMode::kNone;
  if (rx.vector && !rx.channel.carrier_adaptive)
    return gnss::Error{"receiver options", "vector tracking with a fixed B_theta (vector = true, carrier_adaptive = false) "
                                           "is not one of the calibrated receivers (Table 1: vector_adaptive, "
                                           "scalar_adaptive, scalar_fixed)"};
  m.carrier = rx.vector ? sim::CarrierTracking::kVectorAdaptive
                        : (rx.channel.carrier_adaptive ? sim::CarrierTracking::kScalarAdaptive : sim::CarrierTracking::kScalarFixed);
  const bool cl = std::find(rx.signals.begin(), rx.signals.end(), gnss::signals::kGpsL2CL) != rx.signals.end();
  const bool cm_cl = std::find(rx.signals.begin(), rx.signals.end(), gnss::signals::kGpsL2CML) != rx.signals.end();
  if (cl && cm_cl) return gnss::Error{"receiver options", "signals: both G2L and G2X (one L2C tracking per calibration)"};
  m.l2c = cl ? sim::L2cTracking::kPilotOnly : sim::L2cTracking::kJoint;
  return m;
}

int run_scenario_calibration(const ScenarioCalibrationArgs& a, const sdr::ReceiverOptions& rx) {
  auto sc = sim::load_scenario(a.scenario, a.length == "full" ? sim::LengthMode::kFull : sim::LengthMode::kShort);
  if (!sc) {
    std::fprintf(stderr, "ldrn_receiver_truth: %s\n", sc.error().message().c_str());
    return 1;
  }
  sc->receiver.model = sim::ReceiverModelKind::kIdeal;  // the truth needs no receiver model (and may be making it)
  std::map<uint64_t, std::unique_ptr<sim::World>> worlds;  // by seed
  for (const auto& x : a.inputs) {
    const uint64_t seed = x.seed.value_or(sc->seed);
    if (worlds.count(seed)) continue;
    auto w = sim::build_world(*sc, seed);
    if (!w) {
      std::fprintf(stderr, "ldrn_receiver_truth: %s\n", w.error().message().c_str());
      return 1;
    }
    worlds[seed] = std::move(*w);
  }
  const sim::World* w = worlds.begin()->second.get();
  sim::CalibrationInput in;
  int coasted = 0;
  // slip: the first jump of a run (a counted slip); flag_s: from it to the receiver's flag, or to
  // the arc's end with a '+' (censored)
  std::string slips_csv = "receiver,sat,signal,t_s,step_cyc,cn0_true_dbhz,lli,slip,flag_s\n";
  std::string residuals_csv = "receiver,sat,signal,t_s,phase_cyc,code_m,cn0_true_dbhz,lli,arc,epoch_signals\n";
  std::string events_csv = "receiver,sat,signal,family,t_return_s,blocked_s,present_s,code_lock_s,half_cycle_s,full_cycle_lock_s\n";
  for (const auto& x : a.inputs) {
    const std::string& path = x.rinex;
    const std::string id = x.seed ? fmt::format("{}:{}", x.receiver, *x.seed) : x.receiver;
    auto run = load_run(*worlds.at(x.seed.value_or(sc->seed)), x.receiver, path);
    if (!run) {
      std::fprintf(stderr, "ldrn_receiver_truth: %s\n", run.error().message().c_str());
      return 1;
    }
    if (run->epochs.empty()) {
      std::fprintf(stderr, "ldrn_receiver_truth: %s: no epochs\n", path.c_str());
      return 1;
    }
    std::string csv;
    reacquisition_events(*run, a, w->sc.channel.track_threshold_dbhz, in.reacq, coasted, csv);
    for (size_t p = 0, q; p < csv.size(); p = q + 1) {
      q = csv.find('\n', p);
      events_csv += id + "," + csv.substr(p, q - p + 1);
    }
    std::string sl, res;
    noise_and_steps(*run, a, in, sl, res);
    for (size_t p = 0, q; p < sl.size(); p = q + 1) {
      q = sl.find('\n', p);
      slips_csv += id + "," + sl.substr(p, q - p + 1);
    }
    for (size_t p = 0, q; p < res.size(); p = q + 1) {
      q = res.find('\n', p);
      residuals_csv += id + "," + res.substr(p, q - p + 1);
    }
  }
  sim::ReceiverCalibration cal;
  cal.scenario = w->sc.name;
  for (const auto& x : a.inputs)
    cal.receiver += (cal.receiver.empty() ? "" : ",") + (x.seed ? fmt::format("{}:{}", x.receiver, *x.seed) : x.receiver);
  cal.made_with = a.made_with;
  sim::CalibrationOptions co;
  std::vector<std::string> table;
  auto mode = receiver_mode_of(rx);
  if (!mode) {
    std::fprintf(stderr, "ldrn_receiver_truth: %s\n", mode.error().message().c_str());
    return 1;
  }
  const bool station_channel = *mode == sim::ReceiverMode{};
  for (SignalKind f : w->sc.sky.signals) {
    sim::FamilyCalibration m =
        sim::calibrate_family(f, in, co, integration_s(f, rx.channel, mode->wipeoff == sim::WipeoffMode::kData));
    m.wipeoff = mode->wipeoff;
    m.carrier = mode->carrier;
    if (f == SignalKind::kGpsL2C) m.l2c = mode->l2c;
    m.note = fmt::format("measured: ldrn_receiver on the IF of {} ({}), {}{}", cal.receiver, w->sc.name,
                         station_channel ? "station channel (no wipeoff)" : to_string(*mode),
                         m.note.empty() ? "" : "; " + m.note);
    const double t_w = sim::pilot_tracked(f) ? m.integration_s : std::max(m.integration_s, a.wipeoff_integration_s);
    std::optional<sim::FamilyCalibration> d;
    if (mode->wipeoff == sim::WipeoffMode::kNone) {  // the theory row of the same receiver with wipeoff
      d = sim::derive_wipeoff_row(m, t_w);
      d->carrier = m.carrier;
      d->l2c = m.l2c;
    }
    double exposure = 0, slips = 0;
    for (const auto& b : m.slips) {
      exposure += b.exposure_s;
      slips += b.slips;
    }
    table.push_back(fmt::format("{:9s} T {:5.3f} s | reacq events {:3d} (+{} censored) code lock p50 {:5.1f} s p90 {:5.1f} s "
                                "tail {:4.2f} | half cycle p50 {:4.1f} s p90 {:4.1f} s | noise n {:6d}: code {:.3f} m, phase "
                                "{:.2f} mm at 40 dB-Hz | slips {:.0f} in {:.0f} s",
                                to_string(f), m.integration_s, m.reacq_events, m.reacq_censored, m.code_lock_delay_s.at(0.5),
                                m.code_lock_delay_s.at(0.9), m.reacq_tail_share, m.half_cycle_s.at(0.5), m.half_cycle_s.at(0.9),
                                m.noise_samples, m.code_m.sigma(40), 1e3 * m.phase_cyc.sigma(40) * gnss::kSpeedOfLight_mps / 1.57542e9,
                                slips, exposure));
    cal.rows.push_back(std::move(m));
    if (d) cal.rows.push_back(std::move(*d));
  }
  const std::vector<std::string> header{
      "LDRN receiver calibration of the observation-level simulator (format_version 1; reader and model:",
      "sim/receiver_model/receiver_calibration.hpp, used by sim/obs/observer.cpp through receiver_behaviour.hpp).",
      "Made by deploy/experiments/calibrate_receiver.sh: ldrn_sim if (IF of the receivers below) -> ldrn_receiver ->",
      "ldrn_receiver_truth --scenario ... --calibration-out (tools/receiver_truth/scenario_calibration.hpp: which",
      "epochs count as events, noise and slips). Commands: see made_with.",
      "",
      "Units: seconds (_s), metres (_m), cycles (_cyc), dB-Hz (_dbhz). Per [[row]] (family, wipeoff):",
      "  code_lock_delay_s: quantiles (p = 0, 1/(n-1), ..., 1) of the delay from a signal's return after a",
      "    blockage (>= the scenario's track threshold) to the receiver's first pseudorange, Kaplan-Meier over",
      "    right-censored events, conditional on a lock before reacq_horizon_s; reacq_tail_share beyond it",
      "    (the simulator draws those as horizon (1 + Exp(1)): an extrapolation, not a measurement); returns",
      "    the receiver coasted through (still had a pseudorange at the return) are not in it: coast_share of",
      "    the returns by blockage length [coast_blocked_lo_s, coast_blocked_hi_s) (coast_events returns), pooled",
      "    over every family; the simulator outputs those at once (with a new lock);",
      "  half_cycle_s: quantiles of the time from the first pseudorange to the first phase without LLI bit 1;",
      "  full_cycle_lock_delay_s: signal return -> full-cycle phase (for reporting; the simulator draws the two above);",
      "  noise: sigma^2 = a / c + b / c^2, c = 10^(C/N0 / 10): code_sigma_a_m2hz (m^2 Hz), code_sigma_b_m2hz2",
      "    (m^2 Hz^2), phase_sigma_a_cyc2hz, phase_sigma_b_cyc2hz2 (cycles), fitted on 2 dB bins of robust sigmas",
      "    (1.4826 MAD) of line-of-sight signals without reflections, arcs without slips, 5 s after the arc start,",
      "    at the row's coherent integration integration_s; noise_cn0_min/max_dbhz: the fitted bins' range;",
      "  slips: unflagged phase steps > 1/4 cycle between consecutive epochs of an arc, count and exposure (s)",
      "    per true-C/N0 bin [slip_cn0_lo_dbhz, slip_cn0_hi_dbhz); half_cycle_slip_share of them within 1/8 of 1/2;",
      "    slip_flag_delay_s: quantiles of the time from such a slip to the receiver's flag of it (LLI bit 0 at a",
      "    later epoch of the same arc, no gap: its half-cycle check, telemetry's polarity), Kaplan-Meier over the",
      "    slips censored at their arc's end, conditional on a flag; slip_flag_tail_share never flagged (rows",
      "    without these keys: never flagged); slip_flag_events / _censored the counts.",
      "wipeoff = \"none\": measured on the station channel (Costas on data signals, no wipeoff).",
      "wipeoff = \"data\": source = \"theory\", NOT measured (the rover's wipeoff does not exist yet): derived",
      "  from the none row by the coherent-integration gain of the thermal-noise formulas (derive_wipeoff_row,",
      "  receiver_calibration.hpp): phase b = 0, code b x T_none / T_data, no half-cycle state, equal-jitter slips.",
      "",
      "Summary at the time of writing (measured rows):",
  };
  std::vector<std::string> h = header;
  for (const auto& t : table) h.push_back("  " + t);
  const std::string text = sim::format_receiver_calibration(cal, h);
  if (auto back = sim::parse_receiver_calibration(text, a.out_file); !back) {
    std::fprintf(stderr, "ldrn_receiver_truth: the calibration written does not read back: %s\n", back.error().message().c_str());
    return 1;
  }
  std::ofstream(a.out_file) << text;
  if (!a.out_dir.empty()) {
    std::filesystem::create_directories(a.out_dir);
    std::ofstream(a.out_dir + "/events.csv") << events_csv;
    std::ofstream(a.out_dir + "/slips.csv") << slips_csv;
    std::ofstream(a.out_dir + "/residuals.csv") << residuals_csv;
    std::ofstream bins(a.out_dir + "/noise_bins.csv");
    bins << "family,cn0_dbhz,code_sigma_m,phase_sigma_cyc,samples\n";
    for (SignalKind f : w->sc.sky.signals) {
      std::vector<std::pair<double, double>> cc, cp;
      for (const auto& s : in.noise)
        if (s.family == f) {
          cc.emplace_back(s.cn0_dbhz, s.code_m);
          cp.emplace_back(s.cn0_dbhz, s.phase_cyc);
        }
      const auto bc = sim::noise_bins(cc, co.noise_bin_db, co.noise_min_per_bin);
      const auto bp = sim::noise_bins(cp, co.noise_bin_db, co.noise_min_per_bin);
      for (size_t i = 0; i < bc.size() && i < bp.size(); ++i)
        bins << fmt::format("{},{:.2f},{:.4f},{:.5f},{}\n", to_string(f), bc[i].cn0_dbhz, bc[i].sigma, bp[i].sigma, bc[i].n);
    }
  }
  std::printf("%s: %zu re-acquisition events (%d coasted through the blockage), %zu noise samples, %zu phase steps\n",
              a.out_file.c_str(), in.reacq.size(), coasted, in.noise.size(), in.steps.size());
  for (const auto& t : table) std::printf("%s\n", t.c_str());
  return 0;
}

}  // namespace ldrn::receiver_truth
