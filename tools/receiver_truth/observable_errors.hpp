#pragma once
// A receiver's observations against the simulator's truth (issue 8, Shows 2 and 3): per signal,
// the pseudorange and carrier-phase errors, the carrier arcs' ambiguities, cycle slips and the
// receiver clock as it was steered.
//
// Inputs: the receiver's epochs (RINEX) and, per satellite signal and GPS time, the truth
// (sim::ChannelState: c·delay and the carrier phase, whose ambiguity is 0 by construction).
// Truth is taken at the epoch's true instant t_tag − rx_clock_offset (the RINEX epoch clock
// field: the receiver's own solved residual bias), so the residuals carry only what the receiver
// did not know.
//
// Model, per signal i observed at epoch t (metres):
//   code:   r_i(t) = P_i(t) − c·delay_i(t)              = M(t) + b_i + ε_i(t)
//   phase:  q_i(t) = λ_i·L_i(t) − λ_i·φ_i(t)            = m(t) + λ_i·a_k + η_i(t)
// M(t), m(t): the receiver clock (common to every signal of the epoch, in metres); b_i a
// constant code bias per arc; a_k the carrier ambiguity of arc k (cycles, from the receiver's
// arbitrary phase origin). Both are solved by alternating medians (median polish of a two-way
// layout with missing cells): m(t) = median_i(q_i(t) − λ_i a_k), a_k = median_t(q_i(t) − m(t))/λ_i,
// until the change is below 1 µm. ε, η are then the errors reported (zero-median per arc). The
// arc's median rather than its mean: a few epochs whose clock is wrong (few signals, off-carrier
// ones among them) must not shift the ambiguity of every arc through them (a mean did: fake
// common-mode slips wherever an epoch median later fell between arcs shifted differently).
// An arc ends at LLI bit 0 (loss of lock) or a gap of more than max_gap_s. Within an arc, a
// step |η(t) − η(t−1)| above slip_threshold_cyc·λ is a cycle slip (counted; half-cycle if the
// step is within ±1/8 cycle of ½). Half-cycle consistency: every L1 (or L2) arc's ambiguity a_k
// minus the band's reference arc (the longest GPS one, else the longest) should be an integer;
// its fractional part frac_cyc ∈ [−½, ½) is reported per arc (≈ ±½: a wrong half cycle).
// Code biases are reported relative to the mean over the GPS L1 C/A arcs (the clock absorbs
// a common one).
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "common/gnss/ids.hpp"
#include "common/gnss/observation.hpp"
#include "common/gnss/time.hpp"

namespace ldrn::receiver_truth {

// The truth of one satellite signal at a GPS time, nullopt when the simulator has none.
struct Truth {
  double range_m = 0;       // c · delay_s
  double carrier_cyc = 0;   // RINEX sign, ambiguity 0
  double cn0_dbhz = 0;
};
using TruthFn = std::function<std::optional<Truth>(const gnss::SatId&, const gnss::Signal&, const gnss::GpsTime&)>;

struct ErrorOptions {
  double max_gap_s = 1.0;
  double slip_threshold_cyc = 0.25;
  int max_iterations = 200;
};

struct Residual {
  gnss::GpsTime t;          // epoch tag
  gnss::SatId sat;
  gnss::Signal sig;
  double cn0_true_dbhz = 0;
  std::optional<double> cn0_rx_dbhz;
  double code_m = 0;        // ε: code error after the clock and the arc's code bias
  double phase_m = 0;       // η: phase error after the clock and the arc's ambiguity
  uint8_t lli = 0;
  int arc = 0;              // index into ObservableErrors::arcs
};

struct Arc {
  gnss::SatId sat;
  gnss::Signal sig;
  gnss::GpsTime first, last;
  int epochs = 0;
  double code_bias_m = 0;       // b relative to the GPS L1 C/A mean
  double ambiguity_cyc = 0;     // a
  double frac_cyc = 0;          // frac(a − a_ref of the band) ∈ [−½, ½)
  int slips = 0;
  int half_cycle_slips = 0;
  int epochs_half_cycle_unresolved = 0;  // LLI bit 1
};

struct ObservableErrors {
  std::vector<Residual> residuals;
  std::vector<Arc> arcs;
  // Per epoch (in epoch order): the code clock M(t)/c (s; the receiver's time-tag error as the
  // code sees it, the GPS L1 C/A code bias taken as 0) and the RINEX clock field, when present.
  std::vector<gnss::GpsTime> epoch_times;
  std::vector<double> code_clock_s;
  std::vector<std::optional<double>> rinex_clock_s;
  int signals_without_truth = 0;
  int iterations = 0;
};

// Signals without truth (or without C or L) are skipped and counted.
ObservableErrors observable_errors(const std::vector<gnss::ObsEpoch>& epochs, const TruthFn& truth,
                                   const ErrorOptions& opt = {});

}  // namespace ldrn::receiver_truth
