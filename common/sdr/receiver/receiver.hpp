#pragma once
// The software receiver of one antenna (DESIGN §3; docs/receiver.md): sample blocks of one or
// more bands in; tracking channels, decoded navigation data and 5 Hz observation epochs out.
// Pure and single-threaded: the caller owns the sample sources, pacing and output.
//
// Per pushed block of a band:
//   1. the block joins the band's SampleWindow;
//   2. every channel of the band processes the whole code periods it now has; symbols go to the
//      signal's telemetry decoder (GPS L1 C/A: LNAV; Galileo E1-B: I/NAV; SBAS: SBAS; GPS L2C
//      CM: CNAV), whose frames give the channel its transmit-time anchor, its polarity (half
//      cycle; a pilot-tracked signal has none) and the ephemerides (into nav()). SBAS dates its
//      messages by the GPS second they start on, so it needs the receiver's time (from another
//      system). A signal not dated yet by its own telemetry is dated from the same satellite's
//      dated signal on another band (L2C from L1 C/A: its CNAV needs 24 s or more);
//   3. lost channels are released and their satellite re-searched soon near the last Doppler;
//   4. free channels take signals from the search list: an FFT search over the latest samples,
//      cold (±doppler_max_hz) or, with an ephemeris, the receiver's position and time, assisted
//      (predicted Doppler ± assisted_window_hz, bins ≤ half the inverse code period; a rover
//      without a known position: its latest single-point fix, else approx_position_ecef_m); assisted,
//      a satellite below the horizon is not searched and a PRN the nav store does not list (while
//      it lists others of its system) is searched 10 times less often. SBAS: only the PRNs of
//      sbas_prns and of the nav store. GPS L2C with L1 C/A on another band: no search, handed
//      over from the satellite's L1 C/A once that knows its bit edges;
//   5. epochs whose sample instant every band's samples have passed are formed, as soon as they
//      have: each channel's replica at the instant comes from the code period holding it, the one in
//      progress included (its NCO is set at its start: TrackingChannel::snapshot_at), so an epoch
//      does not wait for an L2 CM channel's 20 ms period to end (with wipeoff, the wipeoff-path
//      channels' interval holding the instant must have ended: below). GPS-time epochs
//      every epoch_interval_s, each signal's pseudorange from its transmit time, carrier phase,
//      Doppler, C/N0, s_θ (always), LLI (loss of lock since the signal's previous epoch,
//      half-cycle unresolved) and the tracking flags (coherent code, wipeoff; docs/receiver.md
//      "Observation flags"). The receiver clock is solved from the pseudoranges (known
//      position: clock only) and steered, so epoch instants are on GPS time.
// Bands are pushed in any order; an epoch is formed from the bands' channels at the same GPS time.
#include <array>
#include <complex>
#include <functional>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "common/gnss/frames.hpp"
#include "common/gnss/observation.hpp"
#include "common/gnss/result.hpp"
#include "common/nav/nav_store.hpp"
#include "common/sdr/channel/tracking_channel.hpp"
#include "common/sdr/receiver/wipeoff_source.hpp"
#include "common/sdr/telemetry/lnav_decoder.hpp"
#include "common/sdr/vector_tracking/vector_filter.hpp"

namespace ldrn::sdr {

struct BandConfig {
  double sample_rate_hz = 4e6;
  double center_frequency_hz = 1575.42e6;
  std::optional<gnss::GpsTime> start_time;  // GPS time of sample 0 (SigMF), if known
};

struct AcquisitionPolicy {
  double doppler_max_hz = 5000.0;
  double doppler_step_hz = 250.0;
  int noncoherent = 10;             // code periods summed
  double threshold = 7.0;           // peak / grid mean (noise-only grids peak at 4-6: shared/data acq_*.txt)
  double retry_s = 2.0;             // a signal not found is searched again after this, doubling per failure (to 32 s)
  // A cold search (no Doppler centre: no hint, no nav-store prediction) that fails waits
  // retry_s x doubling x its cost factor (up to 32 s): the factor is the search's correlation
  // points per Doppler bin over those of a 1 ms single-component search at the same rate and
  // noncoherent count (GPS L1 C/A and SBAS 1, Galileo E1 B+C 8: 4 ms x 2 components, L2 CM 20),
  // so every PRN costs about the same CPU per second of cold searching whatever its family. A
  // station starting cold spent two thirds of its first 20 s of CPU on E1 searches of the
  // Galileo PRNs not in view (bench/receiver/README.md); false: every family waits retry_s.
  bool cold_retry_cost_scaled = true;
  double assisted_window_hz = 800.0;
  int searches_per_block = 2;       // bounds the search work per pushed block
  // No known position (a rover): true, assisted searches (visibility, predicted Doppler) use the
  // receiver's latest single-point fix once it has one (before: approx_position_ecef_m, if
  // given). A rover with ephemerides then stops searching the satellites below its horizon and
  // searches the others in the assisted window. Off by default: in the DDS rover test
  // (tests/dds/rover_receiver_test.cpp) it fixed 99 epochs instead of >= 100, not looked into;
  // bench/receiver/README.md has its cost (the rover's 60 s: 13.0 -> 11.4 CPU s).
  bool assist_from_own_fix = false;
};

// Data wipeoff (issue 10; the paper's "Navigation data bit wipeoff"; TrackingChannel's "Data
// wipeoff" for the channel's side). Off by default: the receiver is then what it was without it.
//   * GPS L1 C/A and SBAS L1 (no pilot): with `enabled` and a source (set_wipeoff_source), each
//     tracked channel whose telemetry has given it a transmit-time anchor and its polarity asks
//     the source, before it integrates them, for the symbols starting on its next code epochs:
//     symbol k starts at t = t_anchor + (k − k_anchor) · T_code (rounded to the symbol period),
//     GPS transmit time, never arrival time. Known symbols are wiped off (atan2, T_a across symbol
//     edges); an unknown one (missing, late) or a contradicted one falls back to Costas for that
//     interval, counted in the diagnostics, and the snapshot of that interval says kNone.
//     A channel started before the source was set does not ask it (set the source before push()).
//     A channel dated by the assisted anchor (AssistedAnchorOptions) asks from its anchor on,
//     before its telemetry: its polarity is decided from the known symbols first (Costas until then).
//   * SBAS: the network's observed symbols reach the rover after the signal (station latency
//     25-60 ms + the network), so with wipeoff active every SBAS channel runs sbas_lag_s behind the
//     newest sample of its band (the band's SampleWindow retains that much more); epochs are formed
//     once every channel on the wipeoff path (C/A, SBAS), the lagged ones included, has completed
//     its interval holding the epoch's instant (its wipeoff flag final), so all observables of an
//     epoch are at one GPS instant and the epochs come out sbas_lag_s later.
//   * Galileo E1 B+C and GPS L2C CM+CL: `own_decisions` wipes the data component (E1-B, CM) by the
//     sign of its own prompt (decision-directed, symbol = one code period) and adds it to the
//     pilot's prompt in the carrier discriminator (atan2): the pilot fixes the half cycle, the
//     decisions double the power in the loop. The paper does so for CM ("symbol value estimates
//     based ... merely on observation"); no network symbols are asked for these signals.
struct WipeoffOptions {
  bool enabled = false;
  double sbas_lag_s = 0.1;   // [0, 0.5): the channels' snapshot history must still cover an epoch
  bool own_decisions = false;
  double contradiction_sigma = 3.0;  // > 0; ChannelOptions::Wipeoff::contradiction_sigma
  // A channel dated by the assisted anchor (no polarity from telemetry yet) decides its polarity
  // from the known symbols (ChannelOptions::Wipeoff::polarity_from_symbols) over at least
  // polarity_min_s, then wipes them; false: it waits for telemetry's polarity.
  bool polarity_from_symbols = true;
  double polarity_min_s = 0.1;  // [0.02, 10]
  // The channels' half-cycle check (ChannelOptions::Wipeoff::half_cycle_*, tracking_channel.hpp
  // "Half-cycle check"): acts on intervals wiped with known symbols and, with own_decisions, on the
  // synced pilots; a detection is a loss of lock (LLI bit 0) at the first epoch after it.
  bool half_cycle_check = true;
  double half_cycle_h = 9.0;  // [2, 100]
  bool half_cycle_correct = true;
};

// The assisted anchor (issue 10): a channel that (re-)acquires is dated from the receiver's own
// solution instead of waiting for its telemetry (the next LNAV subframe TOW, I/NAV page or SBAS
// message: 6-15 s). Once the receiver has solved its time (a clock fix no older than
// max_fix_age_s), has a position (the known one; else the vector filter's state or the last
// single-point fix, no older than max_fix_age_s) and the satellite's ephemeris (nav store), at a
// sample n the tracking channel covers
//   t_tx(n) = t_rx(n) − τ + Δt_sv,   τ = |r_sat(t_rx − τ) − r_rx| / c (Sagnac), Δt_sv the satellite clock
// is the predicted satellite transmit time; less the channel's code phase it is the predicted start
// of the channel's code epoch k, which must be a whole code period of satellite time:
//   t_k = round_T(t_tx(n) − φ/f_chip),  residual r = t_tx(n) − φ/f_chip − t_k.
// |r| is the prediction error modulo T (the pseudorange's prediction error / c). Accepted when
// |r| ≤ max_residual_s: the integer code period is then right unless the prediction error is at
// least T − max_residual_s (C/A 1 ms: ≈ 300 km of position or 1 ms of clock — impossible with a
// clock fix and a position that recent), and a false lock (random code phase) passes with
// probability 2 max_residual_s / T (0.6 % for C/A). The data symbol grid (bit synchronisation)
// must fall on the transmit-time grid (LNAV 20 ms, SBAS 2 ms; E1 and L2C symbols are a code
// period): else refused. Refusals are counted by reason and retried at the next push.
// With the anchor the channel has pseudoranges at once; a Costas channel's phase carries LLI bit 1
// until the polarity is known (telemetry, or with data wipeoff the known symbols' vote:
// ChannelOptions::Wipeoff::polarity_from_symbols), then LLI bit 0 if the half cycle moved it.
// When the channel's telemetry dates it, the anchors are compared: a difference > 1 µs is counted
// (assisted_anchor_mismatches), the telemetry's anchor replaces it and the next epoch carries LLI
// loss of lock; a polarity from symbols that telemetry contradicts likewise.
// Off by default: a station's RINEX is then what it was (every Costas phase resolved by telemetry
// before its first epoch); the rover turns it on (`[assisted_anchor] enabled`).
struct AssistedAnchorOptions {
  bool enabled = false;
  double max_residual_s = 3e-6;  // (0, 1e-4]
  double max_fix_age_s = 30.0;   // (0, 600]
  // Assisted-dated channels feed the vector filter (ReceiverOptions::vector) before their
  // telemetry verified them. false: only telemetry-dated channels do (the filter's inputs are then
  // what they were without the assisted anchor; a channel re-acquired on a reflection is dated at
  // once, its pseudorange biased by the path excess, which mis-aided the others on the urban drive).
  bool feed_vector = false;
  // Fault injection (tests of the telemetry verification only): the assisted anchors of fault_sat
  // are moved by fault_offset_s (a wrong integer code period when it is a multiple of one).
  std::optional<gnss::SatId> fault_sat;
  double fault_offset_s = 0;
};

// Hot re-acquisition (issue 10, Show 1): a signal whose channel is lost while the receiver knows
// where it is re-acquires as soon as the signal is back, not after the cold back-off (retry_s
// doubling to 32 s while the signal is away). Needs what the assisted anchor needs — a solved
// clock no older than AssistedAnchorOptions::max_fix_age_s, a position (known; else the vector
// filter's state or the last single-point fix, no older than that) and the satellite's ephemeris —
// and a Doppler prediction: the vector filter's f̄_D and its σ (ReceiverOptions::vector), else a
// velocity fix from the Dopplers of the channels tracking steadily (s_θ ≥ coherent_lock_min,
// ≥ 30 dB-Hz, locked ≥ 1 s; at least 5 rows; worst residual > 1.5 m/s screened while 6 or more):
//   −λ_i f_i − u_i·v_sat,i + c ḃ_sat,i = −u_i·v_rx + c ḃ_rx        (u_i receiver → satellite)
//   f̄_j = −(u_j·(v_sat,j − v_rx) + c ḃ_rx − c ḃ_sat,j) / λ_j,  σ_j = s·√(h_j (HᵀH)⁻¹ h_jᵀ) / λ_j
// (s the rms residual, at least 0.2 m/s; σ at least 1 Hz). Without a fix now (too few steady
// channels), the last one no older than max_fix_age_s with s grown by 2 m/s per second of age
// (a car's acceleration bound). The predicted transmit time at the
// search's first sample n0, t_tx(n0) = t_rx(n0) − τ + Δt_sv (the assisted anchor's), gives the
// code phase: the next code epoch starts (T − (t_tx mod T))·f_s samples after n0.
// For max_s after the loss, every retry_s (+ retry_growth per second since the loss), while the satellite is predicted above the horizon: an
// FFT search of f̄_j ± max(window_hz, 3σ_j) (bins ≤ half the inverse code period), found when its
// peak passes threshold AND lies within code_window_chips of the predicted code phase (a
// noise peak does so with probability 2·code_window_chips / code length: 1 % for C/A at 5 chips).
// The channel then starts on the acquisition's code phase with
//   * the Doppler f̄_j instead of the bin centre (± step/2 off) when predicted_doppler_handover,
//     σ_j ≤ min(step/4, max_doppler_error_hz/2) and f̄_j lies within step/2 + 3σ_j of the bin;
//   * its symbol edges from the predicted transmit time of its first code epoch (t_k = that
//     epoch's transmit time rounded to T: symbols start where t_k / T ≡ 0 mod periods per
//     symbol; Handover::symbol_phase) when predicted_symbol_edge: no bit synchronisation;
//   * pullin_min_s instead of ChannelOptions::pullin_min_s.
// A hot-started channel whose Doppler in its first doppler_check_s of tracking leaves f̄_j by more
// than max_doppler_error_hz while σ_j ≤ max_doppler_error_hz / 3 is a false lock (the Costas loop
// k · 50 Hz off: a π per 10 ms interval): released (loss reason "doppler_mismatch") and searched
// hot again at once. After that window every tracking channel (hot or cold started) stays
// watched: one whose Doppler stays off f̄_j by more than max_doppler_error_hz (σ_j as above) for
// doppler_watch_s in a row is released the same way (counted as doppler_watch_releases): a
// channel that lost the signal in a fade but whose C/N0 and s_θ estimates flicker above the loss
// floors (ChannelOptions::loss_after_s needs them below for 1.5 s in a row) drifts off in noise
// by tens of Hz per second and claims lock on a wandering phase (urban-core drive, seed 9: one
// such arc gave 105 of 153 half-cycle-error entries); released, the signal is searched hot again.
// Without a prediction, or max_s after the loss, the cold back-off as before.
// Off by default: a station's receiver is unchanged. The rover's receiver (ldrn_rover live)
// starts from rover::rover_receiver_defaults(), which turns it and the assisted anchor on.
struct ReacquisitionOptions {
  bool enabled = false;
  // The wait between hot searches: retry_s + retry_growth × the time since the loss, at most
  // retry_max_s (a one-bin C/A search at 2.1 Msps costs about 0.09 ms of CPU with the signal's
  // Acquirer reused, 0.8 ms with a new one: bench_acquisition BM_CaHot*; a long blockage's
  // searches thin out).
  double retry_s = 0.2;             // [0.01, 10]
  double retry_growth = 0.0;        // [0, 1] s per s
  double retry_max_s = 1.0;         // [0.01, 60]
  double max_s = 120.0;             // [0, 3600]
  double window_hz = 0.0;           // [0, 5000]: half-window at least; 3σ_j (up to 1000 Hz) when wider (0: one bin while 3σ_j < step)
  double threshold = 7.0;           // [1, 1000]: peak / grid mean (AcquisitionPolicy::threshold's metric)
  double code_window_chips = 5.0;   // [0.5, 1000]
  double pullin_min_s = 0.1;        // [0, 60]
  bool predicted_doppler_handover = true;
  bool predicted_symbol_edge = true;
  double max_doppler_error_hz = 20.0;  // [1, 1000]
  double doppler_check_s = 2.0;        // [0, 600]; 0: no hot check
  double doppler_watch_s = 0.5;        // [0, 60]; 0: no watch after doppler_check_s
  // The narrow search (issue 10, Show 1; docs/receiver.md "Re-acquisition from the prediction"):
  // the receiver predicts where the code starts (above; on the urban drive within a sample of
  // where the signal is found), so a hot search need only look there. With narrow_threshold > 0
  // the peak is taken from the code window alone (Acquirer::set_code_window: ± code_window_chips
  // around the predicted code phase, every Doppler bin) and accepted when it reaches
  // narrow_threshold × the grid mean, the search summing max(AcquisitionPolicy::noncoherent,
  // round(narrow_integration_s / T)) code periods (at most narrow_max_periods and 0.2 s). A
  // whole-grid peak that passes `threshold` outside the window and above the window's peak says
  // the prediction is wrong: not started, counted as a code-window miss. White noise alone would
  // allow a far lower threshold (21 cells at K = 40 pass 2.5 with probability 6e-11); real noise
  // and cross-correlations do not: on the PocketSDR L1 recording the 26 absent PRNs' whole grids
  // at 40 periods reach 4.18 (acquisition_test PocketSdrRealNarrowWindowThreshold), so the
  // default is 4 (a C/A signal found from about 35 dB-Hz instead of 37-38 at 7 over 10 periods).
  // 0: the whole grid's peak must pass `threshold` and lie in the window (before this option).
  double narrow_threshold = 4.0;       // 0 or [1.2, 1000]
  double narrow_integration_s = 0.04;  // [0.001, 0.2]
  int narrow_max_periods = 40;         // [1, 200]
  // Fault injection (tests of the false-lock check only): the first hot start of fault_sat is
  // handed over fault_doppler_offset_hz off the prediction.
  std::optional<gnss::SatId> fault_sat;
  double fault_doppler_offset_hz = 0;
};

struct ReceiverOptions {
  std::vector<gnss::Signal> signals{gnss::signals::kGpsL1CA};
  int max_channels_per_band = 12;
  double epoch_interval_s = 0.2;
  std::optional<gnss::Vec3> position_ecef_m;  // station: the known antenna position
  // A rover's rough position (ECEF, m: its last fix, the network's nearest station; tens of km
  // off shift a predicted Doppler by tens of Hz): acquisition assistance only (visibility,
  // predicted Doppler), for the whole run or, with AcquisitionPolicy::assist_from_own_fix, until
  // the receiver's own single-point fix replaces it; never a known position in the solution.
  // Ignored with position_ecef_m.
  std::optional<gnss::Vec3> approx_position_ecef_m;
  ChannelOptions channel;                     // sample rate and IF set per band
  AcquisitionPolicy acquisition;
  double clock_steer_threshold_s = 50e-9;  // re-steer when the solved bias exceeds this
  // SBAS PRNs (120-158) searched even without a nav-store record; those add_assistance brings
  // are searched too. Searching all 39 cold would cost 39 FFT searches per retry_s for the few
  // GEOs in view.
  std::vector<int> sbas_prns;
  WipeoffOptions wipeoff;
  AssistedAnchorOptions assisted_anchor;
  ReacquisitionOptions reacquisition;
  // Hybrid vector tracking (the paper's): every epoch feeds a central nearly-constant-velocity
  // Kalman filter (vector_tracking/vector_filter.hpp) whose model Doppler f̄_D each tracking
  // channel closes its carrier loop around (set_doppler_aid, valid vector_aid_valid_s); false:
  // scalar channels. The channels' carrier tiers are ChannelOptions::carrier_adaptive.
  bool vector = false;
  vector_tracking::VectorFilterOptions vector_filter;
  double vector_aid_valid_s = 1.0;
  // Only channels phase locked without trauma for this long feed the filter (after an outage the
  // code loop is in its transients: tens of metres that the coasted filter cannot tell from motion).
  double vector_min_locked_s = 1.0;
};

// The central estimator's counts (ReceiverOptions::vector).
struct VectorTrackingDiagnostics {
  int64_t updates = 0;            // epochs fed
  int64_t initialisations = 0;    // (re)starts from a least-squares fix
  int64_t pseudoranges_used = 0, dopplers_used = 0;
  int64_t rejected = 0;           // measurements that failed the innovation test
  int64_t aids_set = 0;           // channel aids handed out
};

// One raw SBAS 2 ms symbol decision as demodulated (telemetry::SbasDecoder), for the station to
// publish as observed symbols.
struct SbasSymbolDecision {
  gnss::SatId sat;
  int64_t end_sample = 0;                 // sample index (band of the SBAS channel) at the symbol's end
  std::optional<gnss::GpsTime> end_time;  // receiver's GPS time of end_sample, once the clock is known
  float soft = 0;                         // the prompt's I summed over the symbol
  uint8_t bit = 0;                        // hard decision, 1 = level −1; polarity removed when polarity_known
  bool polarity_known = false;            // the decoder is in message sync
  // Transmit GPS time of the symbol's leading edge, when polarity_known and a message of this
  // sync has been dated: t = T_m + (k − k_m) · 2 ms, T_m the GPS second on which the last dated
  // message starts (named from the receiver's time of its first symbol less the GEO travel time,
  // sbas_message_time), k_m that message's first symbol index, k this symbol's. Exact on the
  // 2 ms grid (no range or clock model), and the same at every station.
  std::optional<gnss::GpsTime> t_transmit;
};

// The 500 symbols of one decoded SBAS message, re-encoded from its Viterbi-decoded, CRC-checked
// bits (telemetry::ConvFrame::reencoded_symbols): what the satellite sent if the CRC is right,
// available once the Viterbi traceback has decided the message's last bit (≈ 256 ms after its
// last symbol ended).
struct SbasCorrectedSymbols {
  gnss::SatId sat;
  gnss::GpsTime t_first;          // transmit GPS time of the first symbol (the message's second)
  std::vector<uint8_t> symbols;   // 0/1, 1 = level −1
  int64_t start_sample = 0;       // sample index at the start of the message's first symbol
  int64_t end_sample = 0;         // ... at the end of its last symbol
  int64_t decided_sample = 0;     // ... at the end of the symbol whose push completed the decoding
};

struct ChannelStatus {
  gnss::SatId sat;
  gnss::Signal signal;
  ChannelState state = ChannelState::kPullIn;
  std::optional<double> cn0_dbhz;
  std::optional<double> lock_stat;
  double doppler_hz = 0;
  bool has_transmit_time = false;
  bool transmit_time_from_own_telemetry = false;  // not (or no longer) dated from another band or the solution
  bool transmit_time_assisted = false;            // dated from the receiver's solution (AssistedAnchorOptions)
  // Phase locked now: tracking, or still in pull-in (e.g. a recording too short for bit
  // synchronisation) with s_θ at or above ChannelOptions::coherent_lock_min.
  bool phase_locked = false;
  WipeoffMode wipeoff = WipeoffMode::kNone;  // the mode of the channel's last tracking interval
  bool doppler_aided = false;  // the carrier loop is closed around the vector filter's f̄_D
  tracking::CarrierTier carrier_tier = tracking::CarrierTier::kNominal;
};

// One channel's replica at a sample instant (Receiver::channel_snapshots): for tracing the
// channels at a finer grid than the epochs (deploy/experiments/receiver_recovery.sh).
struct ChannelTraceRow {
  gnss::SatId sat;
  gnss::Signal signal;
  int64_t channel_serial = 0;  // distinct per started channel (a re-acquisition is a new one)
  ChannelSnapshot snapshot;
  bool dated = false;  // the channel has a transmit time: its observables are published
  tracking::CarrierTier carrier_tier = tracking::CarrierTier::kNominal;  // of the channel's last interval
  bool doppler_aided = false;
};

// Hot re-acquisition (ReacquisitionOptions).
struct ReacquisitionDiagnostics {
  int64_t losses_hot = 0;          // losses that started a hot period
  int64_t searches = 0;            // hot searches run
  int64_t acquisitions = 0;        // ... that started a channel
  int64_t code_window_misses = 0;  // peaks above threshold outside the predicted code window
  int64_t narrow_searches = 0;     // searches with the peak from the code window (narrow_threshold)
  int64_t narrow_acquisitions = 0; // ... that started a channel whose whole-grid peak was below threshold
  int64_t no_prediction = 0;       // hot periods ended early for want of a prediction (cold back-off)
  int64_t predicted_dopplers = 0;  // channels started on f̄ instead of the bin centre
  int64_t predicted_symbol_edges = 0;
  int64_t doppler_rejections = 0;  // hot-started channels released as false locks
  int64_t doppler_watch_releases = 0;  // channels released by the Doppler watch (after doppler_check_s)
  int64_t velocity_fixes = 0;      // Doppler velocity fixes solved (scalar receivers)
};

struct ReceiverDiagnostics {
  int64_t searches = 0;
  int64_t acquisitions = 0;       // searches above threshold (channels started)
  int64_t losses = 0;
  std::map<std::string, int64_t> loss_reasons;
  int64_t ephemerides_decoded = 0;
  // By decoding signal ("G1C", "E1X", "S1C", "G2X"): ephemerides the decoders completed (new or
  // changed content; the nav store may already have held them), frames/pages/messages decoded.
  std::map<std::string, int64_t> ephemerides_by_signal;
  std::map<std::string, int64_t> frames_by_signal;
  int64_t epochs = 0;
  int64_t clock_solutions = 0;
  int64_t sample_gaps = 0;        // blocks that did not follow the previous one
  int64_t sbas_messages = 0;
  int64_t sbas_symbols_dropped = 0;  // untaken decisions beyond the kept number (oldest dropped)
  int64_t sbas_corrected_dropped = 0;  // untaken re-encoded messages beyond the kept number
  int64_t sbas_dating_changes = 0;   // a dated message whose second disagreed with the running dating
  int64_t cross_band_handovers = 0;  // L2C channels started from the satellite's L1 C/A
  int64_t cross_band_anchors = 0;    // signals dated from the satellite's dated signal on another band
  int64_t cross_band_anchor_mismatches = 0;  // ... whose own telemetry later disagreed by > 1 µs
  int64_t shed_search_rounds = 0; // search rounds skipped while Shedding::searches_paused
  int64_t shed_channels = 0;      // channels released by Shedding::channel_cap
  int64_t search_slices = 0;      // search slices run (Shedding::search_slice_points)
  int64_t searches_outlived = 0;  // sliced searches whose samples left the retention before the end (retried)
  int64_t signals_without_lock_stat = 0;  // tracking signals left out of an epoch for want of s_θ (0 by construction)
  // Data wipeoff (WipeoffOptions): source look-ups (a symbol not known yet is asked again at the
  // next push while the channel has not reached it), those it did not answer, and the channels'
  // counts summed (ChannelDiagnostics: wiped / fallback intervals, missing and contradicted symbols).
  int64_t wipeoff_queries = 0;
  int64_t wipeoff_query_misses = 0;
  int64_t wipeoff_wiped_intervals = 0;
  int64_t wipeoff_fallback_intervals = 0;
  int64_t wipeoff_symbols_missing = 0;
  std::map<std::string, int64_t> wipeoff_symbols_missing_by_signal;  // key: Signal::to_string() ("G1C", "S1C")
  int64_t wipeoff_symbols_contradicted = 0;
  int64_t wipeoff_contradicted_intervals = 0;
  // Half-cycle check (WipeoffOptions::half_cycle_check): the channels' detections by signal
  // ("G1C", "E1X", ...; pilots included), and the checked intervals.
  std::map<std::string, int64_t> half_cycle_detections_by_signal;
  int64_t half_cycle_checked_intervals = 0;
  // Each detection: the satellite and signal ("G12 G2X"), the CUSUM run's length (s: from its
  // last interval with no evidence to the alarm) and the channel's C/N0 then.
  struct HalfCycleDetection {
    std::string signal;
    double delay_s = 0;
    double cn0_dbhz = 0;
  };
  std::vector<HalfCycleDetection> half_cycle_events;
  // Assisted anchors (AssistedAnchorOptions): channels dated from the solution; refusals by
  // reason ("no_time", "no_position", "no_ephemeris", "residual", "symbol_grid"; counted once per
  // reason and channel); verified / contradicted by the channel's own telemetry later;
  // polarities decided from known symbols, and those telemetry contradicted.
  int64_t assisted_anchors = 0;
  std::map<std::string, int64_t> assisted_anchor_refusals;
  int64_t assisted_anchors_verified = 0;
  int64_t assisted_anchor_mismatches = 0;
  double assisted_anchor_max_residual_s = 0;  // largest |r| accepted
  double assisted_anchor_max_verified_error_s = 0;  // largest |Δt_tx| at verification (≤ 1 µs ones)
  int64_t symbol_polarities = 0;
  int64_t symbol_polarity_mismatches = 0;
  std::map<std::string, int64_t> wipeoff_obs_by_mode;  // observations in epochs, by the snapshot's WipeoffMode
  // Costas false frequency locks corrected by the channels (ChannelOptions::false_lock), in all
  // and by "SAT:code" (e.g. "S37:1C"); each breaks its arc (LLI loss of lock).
  int64_t false_locks = 0;
  std::map<std::string, int64_t> false_locks_by_signal;
  VectorTrackingDiagnostics vector;
  ReacquisitionDiagnostics reacquisition;
};

// Bounded work and load shedding for strict real time, set by the caller that owns the pacing
// (common/sdr/receiver/realtime.hpp: ldrn_receiver --realtime, ldrn_station's paced source).
// Bounded work: with search_slice_points, an acquisition search runs a few Doppler bins per
// pushed block (at most this many correlation points, at least one bin: Acquirer::step_search),
// one search in progress per band, so no block waits for a whole search (a cold C/A search at
// 4 Msps is ~4 ms of CPU, E1 B+C ~36 ms, L2 CM ~160 ms). Shedding, cheapest loss first:
//   1. searches_paused: no acquisition searches (new signals and re-acquisitions) at all; a
//      search in progress waits;
//   2. channel_cap: at most this many channels per band; beyond it the lowest-C/N0 channels
//      (those without an estimate yet first) are released, counted, and not restarted while the
//      cap holds. Their signals are searched again near their last Doppler once it is lifted.
struct Shedding {
  bool searches_paused = false;
  std::optional<int> channel_cap;
  std::optional<int64_t> search_slice_points;  // none: whole searches (searches_per_block per block)
};

// Where a push() spends its time (strict real time: finding the pushes that run long), on the
// profile clock (Receiver::set_profile_clock). The phases are exclusive (a channel started inside a search counts as kChannelStart, not kSearch):
//   kTrack        the channels' correlation and loops over the new samples (TrackingChannel::advance);
//   kTelemetry    symbols into the decoders, frames into the slots, ephemerides into the nav store;
//   kSearchSetup  a search's set-up: candidate selection, prediction, Acquirer::create (replica
//                 FFTs, FFTW plan on first use of a size), samples to float, begin_search;
//   kSearchSlice  search bins (Acquirer::step_search / search);
//   kChannelStart TrackingChannel::create and the signal's decoder;
//   kCatchUp      newly started channels over the retained samples (and their first symbols);
//   kEpochs       epoch formation: snapshots, the clock solution, steering, the vector filter;
//   kOther        the window append, releases, the channel cap.
enum class PushPhase : int { kTrack, kTelemetry, kSearchSetup, kSearchSlice, kChannelStart, kCatchUp, kEpochs, kOther };
inline constexpr int kPushPhases = 8;
const char* to_string(PushPhase p);
struct PushProfile {
  std::array<double, kPushPhases> phase_s{};  // by PushPhase, s of the profile clock
  double total_s = 0;                         // the whole push
};

// Hot re-acquisition's prediction and window (ReacquisitionOptions; pure, for the tests):
// where the code epoch after a search's first sample starts, given the predicted transmit time
// t_tx of the signal arriving at that sample — (T − (t_tx mod T)) f_s samples later, modulo the
// searched period's samples, in [0, period_samples);
double predicted_code_phase_samples(const gnss::GpsTime& t_tx, double code_period_s, double sample_rate_hz,
                                    double period_samples);
// |found − predicted| modulo the period (the nearest way round), samples;
double code_phase_offset_samples(double found_samples, double predicted_samples, double period_samples);
// the code periods a narrow search sums: max(noncoherent, round(narrow_integration_s / T)), at
// most narrow_max_periods and 0.2 s of samples, at least 1.
int narrow_periods(const ReacquisitionOptions& ro, int noncoherent, double code_period_s);

class Receiver {
 public:
  // Errors: no bands, a band rate too low for a requested signal, no requested signal on any band.
  static gnss::Result<std::unique_ptr<Receiver>> create(const std::vector<BandConfig>& bands,
                                                        const ReceiverOptions& opt);
  ~Receiver();
  Receiver(const Receiver&) = delete;
  Receiver& operator=(const Receiver&) = delete;

  // Ephemerides known in advance (assistance, tests). Decoded ones are added as they arrive.
  void add_assistance(const nav::NavStore& nav);
  // A block of band `band` whose first sample has index first_index.
  gnss::Status push(int band, int64_t first_index, std::span<const std::complex<int16_t>> block);
  // Epochs completed since the last call, in time order.
  std::vector<gnss::ObsEpoch> take_epochs();
  // SBAS symbol decisions since the last call, in order of processing (per satellite in time order).
  std::vector<SbasSymbolDecision> take_sbas_symbols();
  // Re-encoded SBAS messages since the last call (dated messages with re-encoded symbols only).
  std::vector<SbasCorrectedSymbols> take_sbas_corrected();

  std::vector<ChannelStatus> channels() const;
  // The replica of every channel of `band` whose recent segments cover band sample index `sample`
  // (TrackingChannel::snapshot_at: about the last 0.6 s of each channel's samples). Read only:
  // the receiver is unchanged.
  std::vector<ChannelTraceRow> channel_snapshots(int band, double sample) const;
  // Applies from the next push().
  void set_shedding(const Shedding& s);
  // With a clock (s; ldrn_receiver passes the monotonic clock, whose reads cost ~30 ns, where
  // the thread's CPU clock costs ~1.4 µs a read on the project's VM and two dozen per push would
  // take 2 % of a core; tests inject one), every push() measures its phases into
  // last_push_profile(); without (the default) nothing is measured. Beside the push's thread CPU
  // time (measured once around it by the caller) the phases show where a long push went; a push
  // whose wall time exceeds its CPU time was descheduled, not busy.
  void set_profile_clock(std::function<double()> cpu_now_s);
  const PushProfile& last_push_profile() const;
  // Creates the FFT plans and replica tables every search of the configured signals will use, so
  // that the first search of each does not pay for them inside a push (call before pacing starts;
  // Receiver::create does not, as an unpaced run does not need it). Results are unchanged.
  void prepare();
  // Where GPS L1 C/A and SBAS L1 channels find known symbols (WipeoffOptions; not owned, nullptr =
  // none). Used only with ReceiverOptions::wipeoff.enabled; set it before the first push().
  void set_wipeoff_source(const WipeoffSymbolSource* source);
  // Band-0 sample index of a GPS instant on the receiver clock (after any steering); none before
  // the receiver has a time (SigMF start time or a decoded TOW).
  std::optional<double> sample_index_of(const gnss::GpsTime& t) const;
  const nav::NavStore& nav() const;
  const ReceiverDiagnostics& diagnostics() const;

 private:
  Receiver();
  struct Impl;
  std::unique_ptr<Impl> impl_;

 public:
  // The LNAV decoder of every GPS satellite heard on L1 C/A (its last copy of each subframe and
  // SF4/SF5 page: LnavDecoder::last_subframe / last_page), kept across losses of lock. The
  // pointers are valid until the next push().
  std::map<gnss::SatId, const telemetry::LnavDecoder*> lnav_decoders() const;
};

}  // namespace ldrn::sdr
