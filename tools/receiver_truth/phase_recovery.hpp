#pragma once
// Phase-lock recovery after blockages and carrier-phase slips of a receiver's channel trace
// against the simulator's truth (issue 10, Shows 1 and 2; deploy/experiments/receiver_recovery.sh).
// Pure: both series are given on one time grid (the receiver's trace instants, ldrn_receiver
// --trace, every 10 ms).
//
// Per grid instant i of one signal:
//   truth: visible_i (the direct path is present: line of sight, C/N0 ≥ the threshold) and, when
//          visible, the true carrier phase Φ_i (cycles, RINEX sign);
//   receiver (when a channel of that signal covers the instant): its carrier phase L_i (RINEX L,
//          half a cycle added by the receiver's polarity), s_θ, whether it says the half cycle is
//          resolved, its state, and the channel's serial (a re-acquisition is a new serial).
//   claim_i = tracking ∧ dated ∧ s_θ_i ≥ lock_min ∧ half cycle resolved: the receiver publishes
//          a full-cycle observation (dated: it has a transmit time, so the epoch carries it) and says "full-cycle
//          lock" (a wiped or pilot signal's s_θ is signed: ≈ −1 on the wrong half cycle; a Costas
//          loop's half cycle is telemetry's polarity).
//   e_i = wrap(L_i − Φ_i − c) ∈ [−½, ½), c the family's constant (the generator's and the
//          replica's phase conventions; phase_offset_cyc); right_i = |e_i| < ¼ (the replica on
//          the true carrier's full cycle, not the other half).
//   good_i = claim_i ∧ visible_i ∧ right_i.
//
// Show 1, recovery: a return is an instant i with visible_i after at least min_blockage_s not
// visible (and visible at some instant before: a rising satellite's first appearance is not a
// return), at least warmup_s after the grid's start. Its recovery time is t_j − t_i for the first
// j ≥ i such that good holds from j for hold_s (or to the end of the visibility run, at least one
// instant) while visible throughout [i, j]; none (censored, with the observed time) when the
// visibility run ends first. `kept`: the channel covering the last instant before the blockage
// is the one covering the return (it bridged the outage, not re-acquired).
//
// Show 2, slips: within one channel serial, over the instants with claim ∧ visible, N = L − Φ − c
// against a reference N_ref (the first such instant of the channel, then each jump's end): a jump
// is |N − N_ref| ≥ ¼ held for sustain instants and settled (N moved < 0.1 cycle over the last
// sustain of them: a noise spike is no jump, a slip spread over several instants is one), ΔN =
// N − N_ref when it settles, after which N_ref = N. The channel
// never said it lost lock: the jump is unflagged. A cycle slip when ΔN is within ⅛ of a nonzero
// integer, a half-cycle slip within ⅛ of an odd multiple of ½, else a quarter jump. A jump whose
// first offending instant follows an instant without claim ∧ visible is "across an outage" (the
// channel bridged a blockage, or tracked a reflection meanwhile: its phase came back elsewhere)
// and counted apart from the slips in lock.
// Half-cycle errors: entries into a run of claim ∧ visible ∧ ¬right (the receiver claims full-cycle
// lock on the wrong half). Exposure: the time with claim ∧ visible.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace ldrn::receiver_truth {

struct RecoveryRx {
  bool tracking = false;
  double phase_cyc = 0;
  std::optional<double> lock_stat;
  bool half_cycle_resolved = false;
  // The channel is dated (has a transmit time), so its observation is published: a claim needs it
  // (the trace's `dated` column; traces without it count every channel as dated).
  bool dated = true;
  int64_t serial = 0;
};

struct RecoveryInstant {
  double t_s = 0;
  bool visible = false;
  double true_phase_cyc = 0;     // when visible
  std::optional<RecoveryRx> rx;  // a channel of the signal covers the instant
};

struct RecoveryOptions {
  double lock_min = 0.5;        // s_θ of the claim
  double min_blockage_s = 0.05;
  double warmup_s = 10.0;
  double hold_s = 0.1;          // good must hold this long (or to the end of the visibility run)
  int sustain = 5;              // instants a phase jump must hold (slip_counts)
};

struct RecoveryEvent {
  double t_return_s = 0;
  double blocked_s = 0;
  double present_s = 0;                // length of the visibility run from the return
  bool kept = false;                   // the same channel before and after the blockage
  std::optional<double> recovery_s;    // none: censored at present_s
};

struct SlipCounts {
  int cycle_slips = 0, half_cycle_slips = 0, quarter_jumps = 0;  // in lock
  int outage_jumps = 0;                // jumps across an outage (any size ≥ ¼)
  int half_cycle_errors = 0;           // entries into claimed lock on the wrong half cycle
  double exposure_s = 0;               // claim ∧ visible
  double wrong_half_s = 0;             // claim ∧ visible ∧ ¬right
  struct Jump {
    double t_s = 0, delta_cyc = 0;     // at the jump's first offending instant; ΔN
    bool after_gap = false;            // across an outage
  };
  std::vector<Jump> jumps;
  struct WrongEntry {                  // one half-cycle error: an entry into claim ∧ ¬right
    double t_s = 0;                    // its first instant
    int64_t serial = 0;                // the channel
    double error_cyc = 0;              // wrap(L − Φ − c) there
    double since_first_claim_s = 0;    // since the channel's first claimed instant
  };
  std::vector<WrongEntry> wrong_entries;
};

// wrap(x) ∈ [−½, ½).
double wrap_half(double x);

// The family's constant c: the circular mean of L − Φ over instants with claim ∧ visible (none
// when there are none). Series of several signals of one family may be pooled by the caller.
std::optional<double> phase_offset_cyc(const std::vector<const std::vector<RecoveryInstant>*>& series, const RecoveryOptions& o);

std::vector<RecoveryEvent> recovery_events(const std::vector<RecoveryInstant>& s, double offset_cyc, const RecoveryOptions& o);
SlipCounts slip_counts(const std::vector<RecoveryInstant>& s, double offset_cyc, const RecoveryOptions& o);

// Quantile q ∈ [0, 1] of values (linear between order statistics); none when empty.
std::optional<double> quantile(std::vector<double> v, double q);

}  // namespace ldrn::receiver_truth
