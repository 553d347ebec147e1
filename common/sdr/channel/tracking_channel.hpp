#pragma once
// One tracking channel: a satellite signal followed from acquisition hand-over through pull-in to
// steady tracking, over the samples of one stream (docs/receiver.md; the paper's "Carrier and code
// tracking"; Kaplan & Hegarty 3rd ed. ch. 8).
//
// Segments: the channel correlates one primary code period at a time (C/A and SBAS 1 ms, E1 4 ms,
// L2C CM 20 ms), from the first sample at or after a code epoch to the first sample at or after
// the next, with every component of the signal (E1-B + E1-C, CM + CL) in one correlator pass.
// Segments are summed into accumulation intervals of T_a (whole code periods, never across a data
// symbol edge once the symbol edges are known); the loops run once per interval.
//
// States:
//   kPullIn   T = one code period. FLL-assisted PLL (two-quadrant FLL, insensitive to data
//             edges) wide, non-coherent DLL, bit/symbol synchronisation running. Leaves when the
//             symbol edge is known (signals whose symbol is one code period need none), the
//             pilot is synced (below) and the phase lock indicator holds, or fails after
//             pullin_max_s.
//             Pilot sync (E1 1X, L2C 2X): the pilot's table spans several primary periods (E1-C:
//             25 x 4 ms with the CS25 secondary code; CL: 75 x 20 ms) whose phase acquisition
//             does not give. Until it is known the loops run on the data component with Costas
//             (E1-B, CM). Once that is phase locked (s_θ > 0.5):
//               E1-C (table = ± copies of one primary period): the pilot prompt's I over 2 x 25
//                 periods is correlated with the 25 rotations of the secondary code (relative to
//                 the replica's); the best rotation, at least twice the second (CS25's periodic
//                 sidelobes are ≤ 7/25), moves the code phase by whole periods within the table.
//               CL (a long code): the pilot prompt at the 75 candidate offsets m x 20 ms, 25 per
//                 code period (extra single-tap correlations), twice over; the strongest power,
//                 at least 4x the second, is the offset.
//             The chosen prompt's sign says which half cycle the Costas loop sits on: the
//             carrier NCO moves half a cycle when negative, and from then on the loops run on
//             the pilot with atan2 (no half-cycle ambiguity; telemetry's polarity is ignored for
//             the carrier phase). An unclear decision starts the search again. At the end of
//             pull-in a pilot whose prompts since the sync cohere less than 0.5 (|Σp| / Σ|p|: a
//             sync taken on a false carrier lock) loses the channel (kLowLockStatistic).
//             With the pilot synced the code discriminator sums pilot and data E/P/L, the data
//             symbol wiped by its own prompt's sign (joint tracking, E1 and 2X).
//             CL only (2L): the channel adds CM to the spec (spec() then holds CL and CM and a
//             20 ms code period), uses it for pull-in, the CL search and its symbols, and runs
//             both loops on CL alone.
//   kTracking T = T_a aligned to symbol edges. PLL (atan2 on a pilot, Costas on a data-only
//             signal), coherent DLL while s_θ ≥ coherent_lock_min, non-coherent otherwise.
//             The carrier loop starts from pull-in's frequency with a zero rate: pull-in's rate
//             integrator holds that wide loop's transient, not the signal's dynamics.
//             Soft symbols (the data prompt's I summed over one symbol) go to telemetry.
//             T_a = lround(accumulation_s / code period) periods (at least one): with the default
//             10 ms, C/A 10 ms, SBAS 2 ms (capped at one 2 ms symbol: data only), E1 1X 12 ms
//             (3 x 4 ms on the pilot), L2C 2X 20 ms (one CM period on the CL pilot). With known
//             symbols (data wipeoff, below) a data-only signal's intervals are T_a across symbol
//             edges (SBAS 10 ms) on atan2.
//   C/N0      is the whole signal's: the tracked component's estimate + 10 log10(1/power share)
//             (E1-B/E1-C and CM/CL carry half each), over about 0.2 s of intervals (2 s at 20 ms).
//   kLost     C/N0 below loss_cn0_dbhz or s_θ below loss_lock_min for loss_after_s (in an aided
//             outage aided_loss_after_s), or more than aided_loss_after_s of open loop on the aid
//             in one aided outage. The receiver releases the channel and re-acquires near the
//             last Doppler.
//
// Measurement instants: the channel keeps the NCO state at the start of its recent segments, so
// the receiver can ask for the replica's code and carrier phase at any sample instant they cover
// (snapshot_at), the segment in progress included: the loops update only at segment ends, so the
// NCO's start state and its code and carrier rates over a segment are fixed when it starts and its
// replica at any of its samples is known before the samples are (the same numbers the correlator
// will use: not an extrapolation). An epoch therefore need not wait for an L2 CM channel's 20 ms
// period to end. The snapshot's status (C/N0, s_θ, coherent code, half cycle) is the channel's
// when asked: in the segment in progress, that of its intervals completed so far. The carrier phase is minus the replica's accumulated Doppler phase (cycles, the
// RINEX sign: L·λ grows with range, dL/dt = −f_D), continuous while the channel lives; a Costas loop's half-cycle ambiguity is resolved by
// telemetry (set_polarity) and flagged until then.
#include <array>
#include <complex>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "common/gnss/result.hpp"
#include "common/sdr/sample_window.hpp"
#include "common/sdr/replica.hpp"
#include "common/sdr/tracking/tracking_params.hpp"

namespace ldrn::sdr {

enum class ChannelState { kPullIn, kTracking, kLost };
const char* to_string(ChannelState s);

enum class WipeoffMode { kNone, kPredicted, kObserved, kOwnDecisions };
const char* to_string(WipeoffMode m);

enum class LossReason { kNone, kPullInTimeout, kLowCn0, kLowLockStatistic, kOpenLoopOutage };
const char* to_string(LossReason r);

struct ChannelOptions {
  double sample_rate_hz = 4e6;
  double if_hz = 0.0;
  // E−L spacing Δ (BPSK); BOC(1,1) uses boc_spacing_chips; L2C (CM/CL time-multiplexed in
  // half-chip slots, correlation ±1 slot) reads it in slots: 0.5 → 0.5 slot = 0.25 chip.
  double early_late_spacing_chips = 0.5;
  double boc_spacing_chips = 0.2;
  // Pull-in (T = one code period).
  double pullin_pll_bw_hz = 15.0;
  double pullin_fll_bw_hz = 10.0;
  double pullin_dll_bw_hz = 2.0;
  double pullin_min_s = 0.3;   // at least this long before tracking (loop transient)
  double pullin_max_s = 4.0;   // loss (kPullInTimeout) if not locked by then
  // Tracking.
  double accumulation_s = 0.010;  // T_a (rounded to whole code periods, at most one symbol without wipeoff)
  double pll_bw_hz = 10.0;
  // Carrier loop in tracking (tracking/carrier_policy.hpp): fixed B_θ = pll_bw_hz (the station's
  // loop), or adaptive in three tiers by the mean |S_k|/σ over carrier_amplitude_intervals: pll_bw_hz,
  // carrier_reduced_bw_hz below γ1, open loop (B_θ = 0) below γ0 — on the Doppler aid when one is
  // set (set_doppler_aid: the residual driven to zero over carrier_open_loop_relax_intervals), the
  // frequency held otherwise; a lower tier is left at γ·carrier_hysteresis. In open loop the code
  // loop runs on the carrier aiding alone (B = 0). With an aid the carrier loop is closed around
  // it (hybrid vector tracking) in every tier, adaptive or not.
  bool carrier_adaptive = false;
  double carrier_reduced_bw_hz = 3.0;
  double carrier_gamma1 = 4.0;
  double carrier_gamma0 = 2.0;
  double carrier_hysteresis = 1.2;
  int carrier_amplitude_intervals = 4;  // intervals in the mean |S_k| that picks the tier
  int carrier_open_loop_relax_intervals = 5;
  // Fraction of the Doppler aid's change that reaches the NCO in a closed-loop tier
  // (tracking/carrier_policy.hpp, aid_step_gain): 0 the loop's own NCO, 1 closed around f̄_D.
  double carrier_aid_step_gain = 0.0;
  // While open loop on an aid the loss test waits this long instead of loss_after_s: the aid
  // bridges a blockage. It is also the longest open-loop time of one aided outage (from its first
  // open-loop interval until the loop is nominal and phase locked again; reduced-tier intervals
  // hold the count): beyond it the channel is lost (kOpenLoopOutage) whatever C/N0 and s_θ read,
  // since on noise they flicker above the loss floors.
  double aided_loss_after_s = 6.0;
  // Code loop bandwidth by mode (the paper's four): pre-lock (pull-in, above), first and second
  // post-lock transients, steady state. A phase trauma (s_θ below coherent_lock_min) restarts
  // the transients; while it lasts the discriminator is non-coherent at dll_noncoherent_bw_hz.
  double dll_transient1_bw_hz = 1.0;
  double dll_transient1_s = 1.0;
  double dll_transient2_bw_hz = 0.5;
  double dll_transient2_s = 3.0;  // end of the second transient, s after lock
  double dll_bw_hz = 0.2;         // steady state
  double dll_noncoherent_bw_hz = 1.0;
  int lock_intervals = 10;            // N_L: intervals per s_θ
  // s_θ over the last N_L intervals at every interval (sliding) instead of once per N_L
  // (non-overlapping blocks): a lock can be reported one interval after it is regained, not up
  // to 2 N_L T_a later. Off by default (the station's RINEX is unchanged).
  bool lock_sliding = false;
  // Adaptive carrier loop: at the first interval out of open loop move the replica's phase by
  // the discriminator's error at once (tracking/carrier_policy.hpp, relock_jump) and rotate the
  // s_θ window's prompts with it; the RINEX carrier phase steps by the same amount (it is then
  // back on the signal's). Off by default.
  bool carrier_relock_jump = false;
  double coherent_lock_min = 0.6;     // s_θ for the coherent code discriminator
  // Loss of lock.
  double loss_cn0_dbhz = 23.0;
  double loss_lock_min = 0.2;
  double loss_after_s = 1.5;
  // Costas false frequency lock (tracking/false_lock.hpp): in tracking, every Costas interval of
  // K ≥ 2 code periods is split into halves whose cross products over sliding windows (50, 100,
  // ... intervals up to window_s) say whether the loop sits 1/(2 T_a) off the signal (SBAS
  // 250 Hz, C/A at 10 ms 50 Hz), or off it by any mean error above 1/8 of that; if so the
  // replica's frequency steps onto the signal, the half
  // cycle becomes unresolved (telemetry resolves it again) and ChannelDiagnostics::false_locks
  // counts it (the receiver flags loss of lock). Not while Doppler-aided (set_doppler_aid).
  struct FalseLock {
    bool enabled = true;
    double window_s = 1.0;          // the longest window (at least 50 intervals)
    double threshold_sigma = 9.0;   // κ: ~6e-10 false alarms per second of an SBAS channel
  } false_lock;
  // Data wipeoff (below, "Data wipeoff"); off by default: the channel then behaves as without it.
  struct Wipeoff {
    // Accept known symbols (push_known_symbol) on a data-only signal (GPS L1 C/A, SBAS L1).
    bool enabled = false;
    // E1 1X and L2C 2X (pilot synced, not 2L): the data prompt, wiped by its own decided symbol
    // (decision-directed: the sign of Re(data prompt · pilot prompt*), i.e. against the pilot's
    // phase, right at any carrier phase error), joins the pilot's in the carrier discriminator.
    bool own_decisions = false;
    // A symbol piece is contradicted when level · I_piece < −contradiction_sigma · σ_piece.
    double contradiction_sigma = 3.0;
    // Polarity from known symbols (the receiver's assisted anchor: a channel dated from the
    // receiver's solution before its telemetry gave the polarity). While the polarity is unknown
    // the known symbols are not wiped; each whole symbol's Σ level · Re P (Costas-tracked) votes
    // on the half cycle. Decided when at least polarity_min_s of symbols voted, at most
    // polarity_max_disagree of them against the sum's sign (a symbol grid one symbol off, or wrong
    // symbols, disagree about half the time), and |Σ| > polarity_sigma · σ √n (σ² the per-period
    // variance of Im P, n the periods summed). false: only telemetry gives the polarity.
    bool polarity_from_symbols = true;
    double polarity_min_s = 0.1;
    double polarity_max_disagree = 0.1;
    double polarity_sigma = 5.0;
    // Half-cycle check ("Half-cycle check" below): a channel whose carrier sign is known — an
    // interval wiped with known symbols (kPredicted / kObserved), or a synced pilot of a channel
    // with own_decisions (E1-C, L2 CL: the pilot's sign is known; the decided data prompt's is not
    // evidence, its sign *is* the decision) — runs a CUSUM on the normalised in-phase wiped prompt
    // and, past half_cycle_h, declares the loop half a cycle off: counted, the NCO moved back by
    // half a cycle (half_cycle_correct), the snapshots after it flagged (half_cycle_corrections).
    bool half_cycle_check = true;
    double half_cycle_k = 1.0;     // CUSUM reference value (σ units per interval)
    double half_cycle_h = 9.0;     // CUSUM threshold
    double half_cycle_clip = 3.0;  // largest evidence one interval contributes (σ units): a wrong symbol's cap
    bool half_cycle_correct = true;
  } wipeoff;
};

// Where acquisition (and its refinement) put the signal.
struct Handover {
  double code_epoch_sample = 0;  // fractional sample index at which a primary code period starts
  double doppler_hz = 0;         // carrier Doppler (baseband frequency minus IF)
  // Where data symbols start, when known before the channel starts (the receiver's hot
  // re-acquisition: the predicted transmit time of the hand-over's code epoch): the index, mod
  // the periods per symbol, of the code periods that start a symbol, the hand-over's period being
  // 0. Bit synchronisation is then skipped (it needs about 20 sign changes: 0.4-1 s of LNAV).
  std::optional<int64_t> symbol_phase = std::nullopt;
};

// The replica at a sample instant.
struct ChannelSnapshot {
  int64_t code_epoch = 0;          // primary code periods since the channel started
  double code_phase_chips = 0;     // chips into that period
  double carrier_phase_cyc = 0;    // RINEX L, cycles (half a cycle added when the polarity is inverted)
  double doppler_hz = 0;
  std::optional<double> cn0_dbhz;
  std::optional<double> lock_stat;  // s_θ of the last N_L intervals
  bool coherent_code = false;
  bool half_cycle_resolved = false;
  bool half_cycle_added = false;   // carrier_phase_cyc includes the half cycle of an inverted Costas loop
  WipeoffMode wipeoff = WipeoffMode::kNone;
  ChannelState state = ChannelState::kPullIn;
  // Half-cycle detections (ChannelOptions::Wipeoff::half_cycle_check; corrected or not) before
  // this instant's segment: a change between two epochs is a phase discontinuity (LLI loss of lock).
  int64_t half_cycle_detections = 0;
};

// One data symbol for telemetry: the data prompt's I summed over the symbol (sign = decision),
// ending at sample end_sample (the first sample of the next symbol's first segment).
struct ChannelSymbol {
  float soft = 0;
  int64_t end_sample = 0;
};

// The central estimator's model Doppler f̄_D for a channel (hybrid vector tracking), linear in
// the sample index: f̄_D(n) = doppler_hz + rate_hzps · (n − sample) / f_s, valid for n ≤ valid_until_sample.
struct DopplerAid {
  double sample = 0;
  double doppler_hz = 0;
  double rate_hzps = 0;
  double valid_until_sample = 0;
};

struct ChannelDiagnostics {
  int64_t segments = 0;
  int64_t intervals = 0;
  int64_t symbols = 0;
  double pullin_s = 0;  // time spent in pull-in (last one)
  int64_t pilot_sync_attempts = 0;  // pilot-phase decisions taken (clear or not): 1 when the first was clear
  // Data wipeoff (tracking intervals; ChannelOptions::wipeoff).
  int64_t wiped_intervals = 0;         // intervals run wiped (atan2 on known symbols)
  int64_t fallback_intervals = 0;      // intervals run Costas while wipeoff was enabled and the polarity known
  int64_t symbols_wiped = 0;           // symbols (or symbol pieces within one interval) wiped off
  int64_t symbols_missing = 0;         // symbol starts tracked with the polarity known but no known symbol
  int64_t symbols_contradicted = 0;    // pieces failing the contradiction test
  int64_t contradicted_intervals = 0;  // wiped intervals that fell back to Costas for a contradiction
  int64_t own_decision_intervals = 0;  // pilot intervals with the decision-wiped data prompt added
  int64_t relock_jumps = 0;            // ChannelOptions::carrier_relock_jump: replica phase jumps at re-lock
  // Polarity from known symbols (ChannelOptions::Wipeoff::polarity_from_symbols).
  int64_t polarity_votes = 0;          // whole known symbols that voted on the half cycle
  int64_t polarity_vote_restarts = 0;  // votes restarted for too many disagreeing symbols
  bool polarity_from_symbols = false;  // the polarity was decided from known symbols
  // Costas false frequency locks corrected (ChannelOptions::false_lock): their count, the
  // replica's frequency step of the last (±1/(2 T_a), Hz) and the first sample of the first
  // segment correlated after it (the carrier phase is continuous before and after, but the arc
  // is broken: observations at or after this sample follow the signal again).
  int64_t false_lock_looks = 0;    // intervals after which the detector evaluated its windows
  int64_t false_locks = 0;
  std::optional<double> last_false_lock_step_hz;
  std::optional<int64_t> last_false_lock_sample;
  // Half-cycle check (ChannelOptions::Wipeoff::half_cycle_check).
  int64_t half_cycle_checked_intervals = 0;  // intervals that fed the CUSUM
  int64_t half_cycle_detections = 0;         // CUSUM alarms (each one corrected when half_cycle_correct)
  int64_t half_cycle_detections_pilot = 0;   // ... of them on a pilot (own-decision channels)
  std::optional<int64_t> last_half_cycle_sample;  // the first sample after the last correction
  double last_half_cycle_delay_s = 0;  // its CUSUM's run: from the last interval with g = 0 to the alarm
};

// Data wipeoff: a navigation symbol known before it is demodulated (an LNAV prediction, a
// network-observed SBAS symbol; WipeoffSymbolSource), placed on the channel's code epochs by the
// receiver. code_epoch: the channel's primary period index at which the symbol starts (on the
// channel's symbol grid: (code_epoch − grid.phase) mod periods_per_symbol = 0).
struct KnownSymbol {
  int64_t code_epoch = 0;
  int level = 1;  // +1 / −1 as transmitted (bit 0 = +1)
  WipeoffMode mode = WipeoffMode::kPredicted;
};

// Where a channel's data symbols start, once its symbol edge is known (bit synchronisation; at
// once for signals whose symbol is one code period).
struct SymbolGrid {
  int64_t phase = 0;           // code epoch index mod periods_per_symbol at a symbol start
  int periods_per_symbol = 1;
};

class TrackingChannel {
 public:
  // Errors: a spec without components, a sample rate below one sample per slot.
  static gnss::Result<std::unique_ptr<TrackingChannel>> create(const SignalSpec& spec, const Handover& handover,
                                                               const ChannelOptions& opt);
  ~TrackingChannel();
  TrackingChannel(const TrackingChannel&) = delete;
  TrackingChannel& operator=(const TrackingChannel&) = delete;

  const SignalSpec& spec() const;
  ChannelState state() const;
  LossReason loss_reason() const;
  // Index of the first sample of the next segment (the channel needs samples from there on).
  int64_t next_sample() const;
  // Processes every whole segment that `w` holds from next_sample() on. A window that no longer
  // holds next_sample() (the channel fell behind the retention) loses the channel (kLost).
  void advance(const SampleWindow& w);
  // Replica state at fractional sample index n; nullopt outside the recent segments and the
  // segment in progress ([next_sample(), its end]; not for a lost channel).
  std::optional<ChannelSnapshot> snapshot_at(double n) const;
  // Before this sample the replica and the wipeoff flag snapshot_at gives are final (the status
  // fields are the channel's current ones): the end of the segment in progress (its NCO and its flag
  // are set when it starts), or, on the wipeoff path in tracking, settled_sample() (an open
  // interval's wipeoff flag is final only at its end).
  int64_t measurable_until_sample() const;
  // Code epoch (primary period index) starting at the first sample `sample` of a segment, if recent.
  std::optional<int64_t> code_epoch_starting_at(int64_t sample) const;
  // Fractional sample index of the latest code epoch that starts a data symbol (tracking, symbol
  // edge known): the instant of a whole symbol of transmit time, e.g. a 20 ms GPS epoch of L1 C/A
  // that hands the same satellite's L2 CM over. nullopt before.
  std::optional<double> last_symbol_edge_sample() const;
  // The pilot's phase within its long table (E1-C's CS25, CL) is known: true from the start for
  // signals without one.
  bool pilot_synced() const;
  // Symbols completed since the last call.
  std::vector<ChannelSymbol> take_symbols();
  // Telemetry's verdict on the data polarity: true when the loop sits on the inverted half cycle.
  void set_polarity(bool inverted);
  // The data polarity the channel applies (telemetry's, or decided from known symbols), if known.
  std::optional<bool> polarity() const;
  std::optional<double> cn0_dbhz() const;
  std::optional<double> lock_stat() const;
  double doppler_hz() const;
  const ChannelDiagnostics& diagnostics() const;

  // --- Data wipeoff (ChannelOptions::wipeoff; issue 10) ---------------------------------------
  // Tracking, data-only signal, wipeoff enabled, polarity known (set_polarity): each interval of
  // T_a = lround(accumulation_s / code period) periods (10 ms for C/A and for SBAS: across its
  // 2 ms symbol edges) whose every symbol is known is integrated with the symbols wiped off,
  //   S = Σ_k σ_pol · d_k · P_k          (σ_pol = −1 when the loop sits on the inverted half cycle)
  // and the carrier loop runs atan2(Im S, Re S) (four quadrants: no half-cycle ambiguity), the
  // code loop coherently on the wiped E/P/L, s_θ on the unfolded S ((I² − Q²)/(I² + Q²) is blind
  // to the sign of I: a loop on the wrong half cycle shows s_θ ≈ +1 as well; the sign of Re S says
  // the half cycle). Intervals start on symbol edges; one whose symbol is not known (missing,
  // late) runs Costas within its symbol (as without wipeoff; SBAS 2 ms) and is counted. A wiped
  // interval is checked piece by piece (the part of each symbol inside it, n periods): with σ² the
  // per-period variance of Im of the wiped prompt (estimated while wiped), the piece contradicts
  // its symbol when d · σ_pol · Re P_piece < −contradiction_sigma · σ · √n; the interval then falls
  // back to Costas on Σ sign(Re P_piece) · P_piece (the receiver's own decisions) and its code
  // update is skipped (Doppler-aided only). A correct symbol fails with probability
  // Q(κ + A/σ√n) ≤ Q(κ); a wrong one is caught with Q(κ − A/σ√n), → 1 at high C/N0.
  // The mode of the interval a segment belongs to is in ChannelSnapshot::wipeoff (kNone for
  // Costas and fallback intervals).
  //
  // Half-cycle check (ChannelOptions::Wipeoff::half_cycle_*). After wipeoff a loop on the right
  // half cycle has Re S > 0; a loop that slipped by half a cycle (in a fade, a blockage in open
  // loop, a contradiction fallback: Costas holds π as well as 0) has Re S < 0 on every interval
  // that follows, until telemetry's next frame (LNAV 6 s, SBAS 1 s; never for a pilot). Per
  // checked interval of n periods, z = Re S / (σ √n) (σ² the per-period variance of Im of the
  // wiped prompt, estimated while phase locked), and a one-sided CUSUM
  //   g_i = max(0, g_{i−1} + min(−z_i, c) − k),   alarm when g_i > h   (k, h, c: _k, _h, _clip)
  // Under H0 (right half cycle, post-correlation amplitude a = √(2·C/N0·T) ≥ 0) −z ~ N(−a, 1); the
  // worst case is no signal (a = 0: a blockage the channel bridges), for which Siegmund's
  // approximation gives the mean run between false alarms ARL0 ≈ (e^{2k(h+1.166)} − 2k(h+1.166) − 1)/(2k²):
  // 3.4·10⁸ intervals at k = 1, h = 9 (940 h of noise-only 10 ms intervals per channel), and
  // rarer with any signal. Under H1 (−z ~ N(a, 1)) the mean delay is ≈ (h + 1.166)/(min(a, c) − k)
  // intervals, at least ⌊h/(c − k)⌋ + 1 = 5: 50 ms for C/A and SBAS at T 10 ms from about 30 dB-Hz
  // (a ≥ c), ≈ 80 ms at 25 dB-Hz (a = 2.5), ≈ 0.2 s at 21 dB-Hz (a = 1.6); a pilot's a is that
  // of its own power share over its interval (E1-C 12 ms, CL 20 ms). The clip bounds one wrong known symbol's weight: a C/A symbol is
  // two intervals (2(c − k) = 4 < h), so isolated wrong symbols are contradicted (above) but never
  // an alarm; a run of ≥ 3 wrong LNAV symbols (a stale prediction) is indistinguishable from a
  // half-cycle slip and is treated as one (corrected, flagged; corrected back, flagged again, when
  // the symbols are right again: the published phase is never silently on the wrong half cycle).
  // On an alarm the NCO moves half a cycle (the wiped prompt positive again; s_θ's held sums
  // rotated with it), g restarts, and snapshots from the next segment on carry the incremented
  // half_cycle_corrections. Samples from the slip to the alarm keep the slipped phase; the
  // correction makes the arc's phase a whole number of cycles from its phase before the slip
  // (±1 undetermined), which is why the receiver flags it as a loss of lock.
  // Known symbols starting at code epoch >= next_code_epoch() are kept (others ignored).
  void push_known_symbol(const KnownSymbol& s);
  bool has_known_symbol(int64_t code_epoch) const;
  std::optional<SymbolGrid> symbol_grid() const;
  int64_t next_code_epoch() const;
  // The replica's period in samples now (for the receiver's look-ahead).
  double period_samples() const;
  // As advance(), but only segments ending at or before end_sample (a channel run behind its
  // samples: SBAS waiting for the network's observed symbols).
  void advance_until(const SampleWindow& w, int64_t end_sample);
  // The mode of the last completed tracking interval.
  WipeoffMode wipeoff_mode() const;
  // Samples before this one belong to completed intervals, whose snapshot wipeoff flag is final
  // (a contradiction found at an interval's end re-flags its segments kNone): next_sample(), or
  // the start of the open interval of a channel on the wipeoff path.
  int64_t settled_sample() const;
  // Hybrid vector tracking: the model Doppler to close the carrier loop around from the next
  // interval on (replaces the previous aid); clear_doppler_aid() returns to scalar tracking.
  // The NCO frequency does not jump at either (the loop's residual is rebased).
  void set_doppler_aid(const DopplerAid& aid);
  void clear_doppler_aid();
  bool doppler_aided() const;
  // The carrier tier of the last tracking interval (kNominal with the fixed loop), and the
  // intervals spent in each tier (indexed by tracking::CarrierTier) since the channel started.
  tracking::CarrierTier carrier_tier() const;
  // Time phase-locked (tracking, s_θ ≥ coherent_lock_min) without trauma, s: the code loop's
  // transients restart at a trauma, so a measurement is steady only some time after it.
  double locked_s() const;
  std::array<long, 3> carrier_tier_intervals() const;

 private:
  TrackingChannel();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ldrn::sdr
