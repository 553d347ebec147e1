#pragma once
// Pure statistics behind the receiver calibration (receiver_calibration.hpp): from what a
// receiver did against the simulator's truth (samples prepared by the I/O edge,
// `ldrn_receiver_truth --scenario ... --calibration-out`) to one measured FamilyCalibration per
// signal family. No files, no receiver, no simulator state here.
//
//  * Re-acquisition: each event is a signal's return after a blockage the receiver lost it in.
//    Times are right-censored when the signal went away again (or the data ended) first; the
//    delay distribution is the Kaplan-Meier estimate (Kaplan & Meier 1958):
//      S(t) = prod_{t_i <= t} (1 - d_i / n_i)   (d_i events at t_i, n_i at risk just before)
//    quantiles of the locked part at p_k = k / (n - 1) of F_max = 1 - S(t_max):
//      q_k = min { t_i : 1 - S(t_i) >= p_k F_max } (q_0 = the first event time);
//    tail share = S(t_max) when the largest time is censored, else 0; horizon = t_max.
//  * Noise: per C/N0 bin (bin_db wide, at least min_per_bin samples) the robust sigma
//    1.4826 * median |x - median x|, then sigma^2 = a / c + b / c^2 by weighted least squares
//    with weights n / (2 sigma^4) (the variance of a variance estimate from n samples), a, b >= 0
//    (one of them 0 if the joint fit makes it negative).
//  * Slips: exposure (s) and count per C/N0 bin (slip_bin_edges_dbhz); the delay to the
//    receiver's flag of a slip, Kaplan-Meier as the re-acquisition (censored at the arc's end).
#include <optional>
#include <utility>
#include <vector>

#include "sim/receiver_model/receiver_calibration.hpp"

namespace ldrn::sim {

struct NoiseSample {
  SignalKind family = SignalKind::kGpsL1CA;
  double cn0_dbhz = 0;
  double code_m = 0, phase_cyc = 0;  // errors against truth after the clock and the arc's bias/ambiguity
};

struct PhaseStep {  // two consecutive phase epochs of one arc
  SignalKind family = SignalKind::kGpsL1CA;
  double cn0_dbhz = 0, dt_s = 0;
  bool slip = false, half_cycle = false;
  // A slip: the time from its epoch to the receiver's flag (flagged) or to its arc's end (censored).
  double flag_s = 0;
  bool flagged = false;
};

struct ReacqEvent {
  SignalKind family = SignalKind::kGpsL1CA;
  double blocked_s = 0;                // how long the signal was absent before the return
  bool coasted = false;                // the receiver still had it at the return (no delay; not in the KM)
  double observed_s = 0;               // how long the signal stayed present after its return
  std::optional<double> code_lock_s;   // return -> first pseudorange (none while present: censored)
  std::optional<double> full_cycle_s;  // return -> first phase without LLI bit 1
  double half_cycle_observed_s = 0;    // first pseudorange -> end of that arc (censors the half cycle)
  std::optional<double> half_cycle_s;  // first pseudorange -> first phase without LLI bit 1
};

struct CalibrationInput {
  std::vector<NoiseSample> noise;
  std::vector<PhaseStep> steps;
  std::vector<ReacqEvent> reacq;
};

struct CalibrationOptions {
  int quantiles = 21;  // p = 0, 0.05, ..., 1
  double noise_bin_db = 2;
  int noise_min_per_bin = 40;
  std::vector<double> slip_bin_edges_dbhz{25, 33, 37, 41, 45, 60};
  // A family with fewer uncensored re-acquisitions than this takes them pooled over every family
  // (acquisition is one machine), and its half-cycle times pooled over the families tracked like
  // it (Costas or pilot); the row's note says so.
  int min_reacq_events = 5;
  // Blockage-length bins of the coasted share (pooled over every family).
  std::vector<double> coast_bin_edges_s{0, 1, 3, 10, 1e6};
};

struct KaplanMeier {
  std::vector<double> t;         // distinct event times, ascending
  std::vector<double> survival;  // S just after t[i]
  double t_max = 0;              // the largest time (event or censored)
  bool last_censored = false;
  int events = 0, censored = 0;
};
// (time, observed) pairs; observed false = censored at that time.
KaplanMeier kaplan_meier(std::vector<std::pair<double, bool>> times);
// Quantiles of the locked part and the tail beyond the horizon. No event: {0, 0}, tail 1.
QuantileTable km_quantiles(const KaplanMeier& km, int n, double& tail_share);

double robust_sigma(std::vector<double> v);  // 1.4826 MAD; 0 for fewer than 2 values

struct NoiseBin {
  double cn0_dbhz = 0, sigma = 0;
  int n = 0;
};
NoiseFit fit_noise(const std::vector<NoiseBin>& bins);
// Bins of (cn0, value) pairs: robust sigma per bin with at least min_per_bin values.
std::vector<NoiseBin> noise_bins(const std::vector<std::pair<double, double>>& cn0_value, double bin_db, int min_per_bin);

// One measured row (wipeoff none) per family present in the input (note: what was pooled). integration_s is the
// receiver's coherent integration of that family (the caller knows the receiver's options).
FamilyCalibration calibrate_family(SignalKind family, const CalibrationInput& in, const CalibrationOptions& opt,
                                   double integration_s);

}  // namespace ldrn::sim
