#pragma once
// The receiver's configuration (ldrn_receiver; the [receiver] table of ldrn_station): a TOML
// table (keys below, sub-tables [channel] and [acquisition]) and --set key=value overrides with
// the same keys ("channels=8", "channel.pll_bw_hz=12"), applied on top of the file. Unknown keys and out-of-range values are errors naming file, line and key.
//
//   channels = 12                 # tracking channels per band
//   epoch_interval_s = 0.2        # observation epochs (5 Hz, the paper's rate)
//   signals = ["G1C"]             # RINEX system letter + code: G1C, S1C, E1X, G2X ...
//   [channel]  accumulation_s, pll_bw_hz, dll_bw_hz, dll_transient1_bw_hz, dll_transient1_s,
//              dll_transient2_bw_hz, dll_transient2_s, dll_noncoherent_bw_hz, pullin_pll_bw_hz,
//              pullin_fll_bw_hz, pullin_dll_bw_hz, pullin_min_s, pullin_max_s, lock_intervals,
//              lock_sliding (false), coherent_lock_min, loss_cn0_dbhz, loss_lock_min, loss_after_s,
//              early_late_spacing_chips, boc_spacing_chips,
//              false_lock (true), false_lock_window_s, false_lock_threshold_sigma (Costas false
//              frequency lock: ChannelOptions::false_lock),
//              carrier_adaptive (false), carrier_reduced_bw_hz, carrier_gamma1, carrier_gamma0,
//              carrier_hysteresis, carrier_amplitude_intervals, carrier_open_loop_relax_intervals,
//              aided_loss_after_s, carrier_relock_jump (false)
//   vector = false                # hybrid vector tracking (central filter's f̄_D to every channel)
//   vector_aid_valid_s = 1.0, vector_min_locked_s = 1.0
//   [vector_filter] accel_psd_m2ps3, clock_bias_psd_m2ps, clock_drift_psd_m2ps3,
//              pseudorange_sigma_ref_m, pseudorange_sigma_floor_m, doppler_sigma_ref_hz,
//              doppler_lock_min, innovation_gate, max_coast_s, min_sats_init, min_sats_update,
//              troposphere
//   [acquisition] threshold, doppler_max_hz, doppler_step_hz, noncoherent, retry_s,
//              cold_retry_cost_scaled, assisted_window_hz, searches_per_block,
//              assist_from_own_fix (false)
//   [wipeoff]  enabled (needs a WipeoffSymbolSource: the rover's network symbols), sbas_lag_s,
//              own_decisions, contradiction_sigma (receiver.hpp WipeoffOptions)
#include <string>
#include <vector>

#include "common/config/toml_table.hpp"
#include "common/gnss/result.hpp"
#include "common/sdr/receiver/receiver.hpp"

namespace ldrn::sdr {

// Reads the keys present in `root` into opt (absent keys keep opt's values).
gnss::Status load_receiver_options(config::Table root, ReceiverOptions& opt);
// File (may be empty: defaults) then the --set overrides, on top of `base` (ReceiverOptions{}
// unless a program has its own defaults: the rover's, rover/live/live_config.hpp).
gnss::Result<ReceiverOptions> receiver_options(const std::string& config_path, const std::vector<std::string>& sets,
                                               const ReceiverOptions& base = {});

}  // namespace ldrn::sdr
