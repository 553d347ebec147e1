#pragma once
// The adaptive carrier loop of the paper's "Carrier tracking" (§ sec:carrier-tracking): the
// bandwidth B_θ chosen each accumulation interval in three tiers by the prompt amplitude |S_k|,
// and below the lowest threshold the loop opened, the NCO then driven by the central estimator's
// model Doppler f̄_D alone (hybrid vector tracking). Pure: fed one accumulation at a time.
//
// Amplitude statistic. z̄_k = mean(|S_j|, j = k−N_L+1..k) / σ, the mean prompt magnitude over the
// last N_L intervals (N_L = amplitude_window) over σ, the noise standard deviation per component
// of one accumulation (σ² = N̂/2, N̂ the M2M4 noise power of tracking::CnoEstimator). σ is held
// from the last valid M2M4 estimate: the front end's noise floor does not change in a blockage
// (only the signal does), while the M2M4 window gives no estimate (or a biased one) while the
// amplitude changes, so a held value is the robust choice. A window with a clear signal
// (Ŝ/N̂ ≥ 2 per accumulation) gives M2M4's N̂; a window of noise alone (Ŝ/N̂ ≤ 0.1, or no M2M4
// estimate) its mean power M2 — there M2M4's N̂ = M2 − Ŝ is a difference of noisy moments that
// scatters low (a 3 s blockage gave σ 25 % low); windows in between give none. An amplitude change inside the window
// biases N̂ upwards (Ŝ is underestimated: a window half at S and half blocked gives Ŝ² ≈ 0 and
// N̂ ≈ M2), so σ is the smallest of the last noise_history non-overlapping window estimates:
// about 8 % low in σ for 5 windows of K = 100 (relative std of N̂ ≈ √(2/K)), never inflated by a
// fade. Before the first estimate the loop stays in the nominal tier. For a signal at C/N0, z ≈ √(2·C/N0·T_a) (tracking_params.hpp);
// noise alone gives a Rayleigh |S|/σ of mean √(π/2) = 1.25 (a mean over 10 intervals: ± 0.21).
// One interval's |S_k| is too noisy to pick a tier (at z = 4 its std is 1): the mean over N_L
// intervals is the paper's "|S_k|" smoothed over the lock-statistic window.
//
// Tiers (CarrierTierParams): z̄ ≥ γ1 nominal B_θ; γ0 ≤ z̄ < γ1 reduced; z̄ < γ0 open loop
// (B_θ = 0). Hysteresis: a channel in a lower tier leaves it only when z̄ ≥ γ·hysteresis (γ the
// threshold it fell below), so a channel at a threshold does not toggle every interval.
//
// Aiding (the paper's hybrid): with a model Doppler f̄_D the loop filter is closed around it,
// i.e. the filter's integrators hold the residual Δf̂_D and the NCO frequency is
//   f̂_D = f̄_D + Δf̂_D.
// When an aid first appears (or goes) the residual is rebased by the aid value, so the NCO
// frequency does not jump. In a closed-loop tier only aid_step_gain of the aid's change from one
// interval to the next (δ = f̄_D,k − f̄_D,k−1: its extrapolated rate and the step at each update
// of the central filter) reaches the NCO: the residual is rebased by −(1 − aid_step_gain)·δ.
// aid_step_gain = 1 is the loop closed around f̄_D as the paper words it: every correction of
// the central filter is a frequency step of the NCO, which the loop sees as a dynamics input
// (measured on a moving rover: the phase error 3-5× the scalar loop's; with an acceleration
// state in the filter a feedback — the aided NCO's Doppler, the filter's next measurement,
// echoes the filter's own rate — made it diverge; docs/receiver.md "Vector tracking on a
// moving rover"). 0 (the default): a closed loop's NCO is the loop's own (f̂_D continuous, the
// channel's Doppler an independent measurement for the central filter) and f̄_D takes over in
// open loop through the relaxation below.
// Open loop with an aid: Δf̂_D is driven to zero linearly over
// open_loop_relax_intervals intervals (the paper's "a few"), and f̂_D → f̄_D. Open loop without an
// aid (a scalar channel): the frequency and rate integrators are frozen (the NCO keeps its last
// frequency and rate, CarrierLoopFilter's B_n = 0).
//
// Entering open loop: the amplitude window fills with the blockage's intervals before z̄ falls
// below γ0, and the closed loop spends them integrating noise (its frequency and rate walk). So on
// entering open loop the integrators are restored to their values amplitude_window intervals
// earlier (before the window that triggered it), and the open loop holds (or relaxes) those.
//
// A bandwidth change keeps the NCO continuous: the integrator states are physical (Hz, Hz/s)
// and carry over (CarrierLoopFilter); only the gains and the proportional term change.
//
// Re-lock (CarrierPolicyInput::relock_jump): when the loop leaves open loop (the signal is back)
// its first closed interval's phase error is the drift accumulated in the outage; the caller
// moves the replica's phase by it at once (phase_jump_cyc) instead of letting the loop pull it in
// over ~1/B_θ, during which an atan2 loop may still walk to the next cycle.
//
// s_θ is not computed here: the channel keeps computing it from the same prompts in every tier.
#include <array>
#include <complex>
#include <cstddef>
#include <deque>
#include <optional>

#include "common/gnss/result.hpp"
#include "common/sdr/tracking/cn0_estimator.hpp"
#include "common/sdr/tracking/loop_filter.hpp"
#include "common/sdr/tracking/tracking_params.hpp"

namespace ldrn::sdr::tracking {

struct CarrierPolicyOptions {
  // false: fixed B_θ = tiers.nominal_bw_hz in every interval, never open (the station's loop).
  bool adaptive = true;
  CarrierTierParams tiers;               // B_θ per tier, γ1, γ0, open_loop_relax_intervals
  std::size_t amplitude_window = 10;     // intervals in the mean |S_k| (N_L); ≥ 1
  double hysteresis = 1.2;               // ≥ 1; 1 = none
  std::size_t noise_window = 100;        // K of the M2M4 noise estimate (≈ 1 s at 10 ms); ≥ 2
  std::size_t noise_history = 5;         // window estimates kept; σ from their minimum; ≥ 1
  // Fraction of the aid's change that reaches the NCO in a closed-loop tier (see above), in
  // [0, 1]; open loop always follows the aid.
  double aid_step_gain = 0.0;
};

// Range checks (config errors; `where` is the field): 0 < γ0 < γ1, 0 ≤ reduced ≤ nominal,
// amplitude_window ≥ 1, hysteresis ≥ 1, noise_window ≥ 2, open_loop_relax_intervals ≥ 1,
// 0 ≤ aid_step_gain ≤ 1.
gnss::Status validate(const CarrierPolicyOptions& p);

struct CarrierPolicyInput {
  std::complex<double> prompt{};        // S_k of this interval (units of the accumulation)
  double phase_error_cyc = 0;           // discriminator of this interval (atan2 or Costas), cycles
  double interval_s = 0.01;             // T_a of this interval (> 0)
  // The model Doppler f̄_D (Hz) over the next interval, and its rate (Hz/s), when aided.
  std::optional<double> aid_hz;
  double aid_rate_hzps = 0;
  // Re-lock by a phase jump: at the first interval out of open loop the discriminator's error is
  // returned as phase_jump_cyc for the caller to move the replica by (at once onto the nearest
  // lock point: a full cycle with atan2, a half with Costas) and the filter updates with a zero
  // phase error (the error is corrected once, not also through the proportional path).
  bool relock_jump = false;
};

struct CarrierPolicyOutput {
  double frequency_hz = 0;              // f̂_D, the NCO Doppler for the next interval
  double residual_hz = 0;               // Δf̂_D (the whole f̂_D when not aided)
  CarrierTier tier = CarrierTier::kNominal;
  double bandwidth_hz = 0;              // B_θ used in this update
  std::optional<double> amplitude_over_sigma;  // z̄_k, once σ is known
  std::optional<double> phase_jump_cyc;        // relock_jump: the replica's phase correction, cycles
};

class AdaptiveCarrierLoop {
 public:
  // Preconditions (std::invalid_argument): validate(policy) ok; the loop options as for
  // CarrierLoopFilter; every tier bandwidth within the loop's B·T limit at each update.
  AdaptiveCarrierLoop(const CarrierLoopOptions& loop, const CarrierPolicyOptions& policy);

  // Start at a full Doppler f̂_D and rate (hand-over to tracking). With an aid the residual is
  // frequency − aid. Keeps the held noise estimate (same front end); clears the amplitude window.
  void reset(double frequency_hz, double rate_hzps, std::optional<double> aid_hz = std::nullopt);
  // A noise power N̂ per accumulation of this loop's T_a (both components), e.g. from the
  // channel's pull-in estimate scaled to T_a; replaced by the loop's own M2M4 once it has one.
  void seed_noise_power(double noise_power);

  CarrierPolicyOutput update(const CarrierPolicyInput& in);

  CarrierTier tier() const { return tier_; }
  std::optional<double> noise_sigma() const;
  const CarrierLoopFilter& filter() const { return pll_; }
  const CarrierPolicyOptions& options() const { return opt_; }
  // Intervals spent in each tier since construction (diagnostics), indexed by CarrierTier.
  const std::array<long, 3>& tier_intervals() const { return tier_count_; }

 private:
  CarrierTier choose_tier(double z) const;
  void rebase(double delta_hz, double delta_rate_hzps);

  CarrierPolicyOptions opt_;
  CarrierLoopFilter pll_;
  CnoEstimator noise_;
  std::optional<double> seeded_noise_power_;
  std::deque<double> noise_estimates_;    // the last noise_history window estimates of N̂
  std::size_t noise_adds_ = 0;
  double window_power_ = 0;               // Σ|S_k|² over the current noise window
  std::deque<double> amplitudes_;
  double amplitude_sum_ = 0;
  CarrierTier tier_ = CarrierTier::kNominal;
  std::optional<double> aid_hz_;          // the aid the integrators are referenced to
  double aid_rate_hzps_ = 0;
  std::size_t open_loop_k_ = 0;           // open-loop intervals so far (relaxation progress)
  std::array<long, 3> tier_count_{};
  std::deque<CarrierLoopState> past_;     // the integrators before each of the last intervals
};

}  // namespace ldrn::sdr::tracking
