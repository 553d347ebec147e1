#include "common/sdr/config/receiver_config.hpp"

namespace ldrn::sdr {

namespace {

// The adaptive carrier loop (tracking/carrier_policy.hpp); its cross-field checks are the
// channel's (TrackingChannel::create), repeated here so a bad file fails at start-up.
void load_carrier_policy(config::Table& t, sdr::ChannelOptions& c) {
  t.get("carrier_adaptive", c.carrier_adaptive);
  t.get("carrier_reduced_bw_hz", c.carrier_reduced_bw_hz, 0.0, 50.0);
  t.get("carrier_gamma1", c.carrier_gamma1, 0.0, 100.0);
  t.get("carrier_gamma0", c.carrier_gamma0, 0.0, 100.0);
  t.get("carrier_hysteresis", c.carrier_hysteresis, 1.0, 10.0);
  t.get("carrier_amplitude_intervals", c.carrier_amplitude_intervals, 1, 1000);
  t.get("carrier_open_loop_relax_intervals", c.carrier_open_loop_relax_intervals, 1, 1000);
  t.get("aided_loss_after_s", c.aided_loss_after_s, 0.0, 600.0);
  t.get("carrier_relock_jump", c.carrier_relock_jump);
  t.get("carrier_aid_step_gain", c.carrier_aid_step_gain, 0.0, 1.0);
  if (!c.carrier_adaptive) return;
  if (c.carrier_reduced_bw_hz > c.pll_bw_hz) t.fail("carrier_reduced_bw_hz", "must not exceed pll_bw_hz (the nominal tier)");
  if (!(c.carrier_gamma0 > 0.0)) t.fail("carrier_gamma0", "must be > 0");
  if (!(c.carrier_gamma1 > c.carrier_gamma0)) t.fail("carrier_gamma1", "must be > carrier_gamma0");
}

void load_vector_filter(config::Table t, vector_tracking::VectorFilterOptions& v) {
  if (t.has("dynamics")) {
    std::string d;
    t.get("dynamics", d);
    if (d == "constant_velocity") v.dynamics = vector_tracking::Dynamics::kConstantVelocity;
    else if (d == "constant_acceleration") v.dynamics = vector_tracking::Dynamics::kConstantAcceleration;
    else if (d == "singer") v.dynamics = vector_tracking::Dynamics::kSinger;
    else t.fail("dynamics", "must be constant_velocity, constant_acceleration or singer");
  }
  t.get("accel_time_constant_s", v.accel_time_constant_s, 0.01, 1e3);
  t.get("accel_psd_m2ps3", v.accel_psd_m2ps3, 0.0, 1e4);
  t.get("jerk_psd_m2ps5", v.jerk_psd_m2ps5, 0.0, 1e6);
  t.get("initial_accel_sigma_mps2", v.initial_accel_sigma_mps2, 0.0, 1e3);
  t.get("clock_bias_psd_m2ps", v.clock_bias_psd_m2ps, 0.0, 1e6);
  t.get("clock_drift_psd_m2ps3", v.clock_drift_psd_m2ps3, 0.0, 1e6);
  t.get("pseudorange_sigma_ref_m", v.pseudorange_sigma_ref_m, 0.0, 1e3);
  t.get("pseudorange_sigma_floor_m", v.pseudorange_sigma_floor_m, 0.0, 1e3);
  t.get("doppler_sigma_ref_hz", v.doppler_sigma_ref_hz, 1e-4, 1e3);
  t.get("doppler_lock_min", v.doppler_lock_min, 0.01, 1.0);
  t.get("innovation_gate", v.innovation_gate, 1.0, 100.0);
  t.get("max_coast_s", v.max_coast_s, 0.1, 600.0);
  t.get("min_sats_init", v.min_sats_init, 4, 64);
  t.get("min_sats_update", v.min_sats_update, 1, 64);
  t.get("troposphere", v.troposphere);
  t.finish();
}

void load_channel(config::Table t, sdr::ChannelOptions& c) {
  t.get("accumulation_s", c.accumulation_s, 1e-3, 0.1);
  t.get("pll_bw_hz", c.pll_bw_hz, 0.0, 50.0);
  t.get("dll_bw_hz", c.dll_bw_hz, 0.0, 10.0);
  t.get("dll_transient1_bw_hz", c.dll_transient1_bw_hz, 0.0, 10.0);
  t.get("dll_transient1_s", c.dll_transient1_s, 0.0, 600.0);
  t.get("dll_transient2_bw_hz", c.dll_transient2_bw_hz, 0.0, 10.0);
  t.get("dll_transient2_s", c.dll_transient2_s, 0.0, 600.0);
  t.get("dll_noncoherent_bw_hz", c.dll_noncoherent_bw_hz, 0.0, 10.0);
  t.get("pullin_pll_bw_hz", c.pullin_pll_bw_hz, 0.0, 100.0);
  t.get("pullin_fll_bw_hz", c.pullin_fll_bw_hz, 0.0, 100.0);
  t.get("pullin_dll_bw_hz", c.pullin_dll_bw_hz, 0.0, 20.0);
  t.get("pullin_min_s", c.pullin_min_s, 0.0, 60.0);
  t.get("pullin_max_s", c.pullin_max_s, 0.01, 600.0);
  t.get("lock_intervals", c.lock_intervals, 1, 1000);
  t.get("lock_sliding", c.lock_sliding);
  t.get("coherent_lock_min", c.coherent_lock_min, -1.0, 1.0);
  t.get("loss_cn0_dbhz", c.loss_cn0_dbhz, 0.0, 60.0);
  t.get("loss_lock_min", c.loss_lock_min, -1.0, 1.0);
  t.get("loss_after_s", c.loss_after_s, 0.0, 600.0);
  t.get("early_late_spacing_chips", c.early_late_spacing_chips, 0.05, 2.0);
  t.get("boc_spacing_chips", c.boc_spacing_chips, 0.05, 0.6);
  t.get("false_lock", c.false_lock.enabled);
  t.get("false_lock_window_s", c.false_lock.window_s, 0.05, 10.0);
  t.get("false_lock_threshold_sigma", c.false_lock.threshold_sigma, 3.0, 30.0);
  load_carrier_policy(t, c);
  t.finish();
}

void load_acquisition(config::Table t, sdr::AcquisitionPolicy& a) {
  t.get("threshold", a.threshold, 1.0, 1000.0);
  t.get("doppler_max_hz", a.doppler_max_hz, 100.0, 50000.0);
  t.get("doppler_step_hz", a.doppler_step_hz, 10.0, 2000.0);
  t.get("noncoherent", a.noncoherent, 1, 1000);
  t.get("retry_s", a.retry_s, 0.0, 3600.0);
  t.get("cold_retry_cost_scaled", a.cold_retry_cost_scaled);
  t.get("assisted_window_hz", a.assisted_window_hz, 10.0, 50000.0);
  t.get("searches_per_block", a.searches_per_block, 1, 1000);
  t.get("assist_from_own_fix", a.assist_from_own_fix);
  t.finish();
}

// Data wipeoff (WipeoffOptions in receiver.hpp): the paper's "bit prediction" switch of Table 1.
void load_wipeoff(config::Table t, sdr::WipeoffOptions& w) {
  t.get("enabled", w.enabled);
  t.get("sbas_lag_s", w.sbas_lag_s, 0.0, 0.499);
  t.get("own_decisions", w.own_decisions);
  t.get("contradiction_sigma", w.contradiction_sigma, 0.5, 20.0);
  t.get("polarity_from_symbols", w.polarity_from_symbols);
  t.get("polarity_min_s", w.polarity_min_s, 0.02, 10.0);
  t.get("half_cycle_check", w.half_cycle_check);
  t.get("half_cycle_h", w.half_cycle_h, 2.0, 100.0);
  t.get("half_cycle_correct", w.half_cycle_correct);
  t.finish();
}

// The assisted anchor (AssistedAnchorOptions in receiver.hpp): re-acquired channels dated from
// the receiver's own solution.
void load_assisted_anchor(config::Table t, sdr::AssistedAnchorOptions& a) {
  t.get("enabled", a.enabled);
  t.get("max_residual_s", a.max_residual_s, 1e-8, 1e-4);
  t.get("max_fix_age_s", a.max_fix_age_s, 0.1, 600.0);
  t.get("feed_vector", a.feed_vector);
  t.finish();
}

// Hot re-acquisition (ReacquisitionOptions in receiver.hpp): lost signals searched narrowly
// around the receiver's prediction every retry_s instead of the cold back-off.
void load_reacquisition(config::Table t, sdr::ReacquisitionOptions& r) {
  t.get("enabled", r.enabled);
  t.get("retry_s", r.retry_s, 0.01, 10.0);
  t.get("retry_growth", r.retry_growth, 0.0, 1.0);
  t.get("retry_max_s", r.retry_max_s, 0.01, 60.0);
  t.get("max_s", r.max_s, 0.0, 3600.0);
  t.get("window_hz", r.window_hz, 0.0, 5000.0);
  t.get("threshold", r.threshold, 1.0, 1000.0);
  t.get("code_window_chips", r.code_window_chips, 0.5, 1000.0);
  t.get("pullin_min_s", r.pullin_min_s, 0.0, 60.0);
  t.get("predicted_doppler_handover", r.predicted_doppler_handover);
  t.get("predicted_symbol_edge", r.predicted_symbol_edge);
  t.get("max_doppler_error_hz", r.max_doppler_error_hz, 1.0, 1000.0);
  t.get("doppler_check_s", r.doppler_check_s, 0.0, 600.0);
  t.get("doppler_watch_s", r.doppler_watch_s, 0.0, 60.0);
  t.get("narrow_threshold", r.narrow_threshold, 0.0, 1000.0);
  if (r.narrow_threshold != 0.0 && r.narrow_threshold < 1.2) t.fail("narrow_threshold", "0 (off) or at least 1.2");
  t.get("narrow_integration_s", r.narrow_integration_s, 0.001, 0.2);
  t.get("narrow_max_periods", r.narrow_max_periods, 1, 200);
  t.finish();
}

}  // namespace

gnss::Status load_receiver_options(config::Table root, sdr::ReceiverOptions& opt) {
  root.get("channels", opt.max_channels_per_band, 1, 256);
  root.get("epoch_interval_s", opt.epoch_interval_s, 0.01, 60.0);
  if (root.has("signals")) {
    std::vector<std::string> names;
    root.get("signals", names);
    std::vector<gnss::Signal> sigs;
    for (const auto& n : names) {
      const auto sys = n.size() == 3 ? gnss::system_from_rinex_char(n[0]) : std::nullopt;
      if (!sys) {
        root.fail("signals", "'" + n + "' is not a RINEX system letter + signal code (e.g. G1C, E1X, S1C, G2X)");
        break;
      }
      sigs.push_back(gnss::Signal{*sys, n[1], n[2]});
    }
    if (names.empty()) root.fail("signals", "no signal named");
    opt.signals = sigs;
  }
  if (root.has("sbas_prns")) {
    root.get("sbas_prns", opt.sbas_prns);
    for (int p : opt.sbas_prns)
      if (p < 120 || p > 158) root.fail("sbas_prns", "PRN " + std::to_string(p) + " is not an SBAS PRN (120-158)");
  }
  root.get("vector", opt.vector);
  root.get("vector_aid_valid_s", opt.vector_aid_valid_s, 0.05, 60.0);
  root.get("vector_min_locked_s", opt.vector_min_locked_s, 0.0, 600.0);
  load_vector_filter(root.sub("vector_filter"), opt.vector_filter);
  load_channel(root.sub("channel"), opt.channel);
  load_acquisition(root.sub("acquisition"), opt.acquisition);
  load_wipeoff(root.sub("wipeoff"), opt.wipeoff);
  load_assisted_anchor(root.sub("assisted_anchor"), opt.assisted_anchor);
  load_reacquisition(root.sub("reacquisition"), opt.reacquisition);
  root.finish();
  return root.status();
}

gnss::Result<sdr::ReceiverOptions> receiver_options(const std::string& config_path, const std::vector<std::string>& sets,
                                                    const sdr::ReceiverOptions& base) {
  sdr::ReceiverOptions opt = base;
  if (!config_path.empty()) {
    auto text = config::Table::read_file(config_path);
    if (!text) return text.error();
    if (auto st = load_receiver_options(config::Table::parse(*text, config_path), opt); !st.ok()) return st.error();
  }
  std::string doc;
  for (const auto& s : sets) {
    const auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0) return gnss::Error{"--set " + s, "expected key=value"};
    doc += s.substr(0, eq) + " = " + s.substr(eq + 1) + "\n";
  }
  if (!doc.empty())
    if (auto st = load_receiver_options(config::Table::parse(doc, "--set"), opt); !st.ok()) return st.error();
  return opt;
}

}  // namespace ldrn::sdr
