#pragma once
// Costas false frequency lock: detection and the correction (docs/receiver.md, "Costas false
// frequency lock").
//
// A Costas loop (two-quadrant discriminator, period 1/2 cycle) integrating T_a seconds cannot see
// a carrier frequency error of k/(2 T_a): the phase advances k half cycles per interval, which the
// discriminator folds to zero, and the prompt keeps |sinc(k/2)| of its amplitude (k = 1: 0.64,
// −3.9 dB). Odd k are stable false locks (even k give a zero prompt: no lock). The SBAS channel
// (T_a = one 2 ms symbol) sits 250 Hz off, GPS L1 C/A at 10 ms 50 Hz off; the published carrier
// phase then drifts by 1/(2 T_a) cycles per second against the signal's, and the symbols come out
// inverted every other interval (SBAS: every other 2 ms symbol) while s_θ and C/N0 look locked.
//
// Method (Kaplan & Hegarty 3rd ed. §8.4, the FLL cross/dot discriminator; false-lock detection
// from sub-integrations as in Ward's "frequency-lock" test): each Costas interval k (within one
// data symbol, so no data change inside it) is split into its first ⌊K/2⌋ and its last ⌈K/2⌉ code
// periods, prompts H1_k and H2_k, whose centres are Δt = T_a / 2 apart (K periods of T_c each,
// T_a = K T_c, either split). With the prompt model H = A e^{j2π δf t} + n (δf = f_signal −
// f_replica, n complex white of σ² per component),
//     y_k = H1_k* · H2_k,    E[y_k] = |A1 A2| e^{j2π δf Δt},
//     Z   = Σ_{k=1..N} y_k   over a window of N intervals,
// so arg Z / (2π Δt) estimates δf unambiguously over |δf| < 1/(2 Δt) = 1/T_a, twice the first
// alias 1/(2 T_a), which sits at arg Z = ±π/2 for every T_a. The hypotheses are δf = 0 (true lock,
// arg Z ≈ 0) and δf = ±1/(2 T_a) (false lock, arg Z ≈ ±π/2); the statistic for "+" is the
// projection difference
//     D± = Re(Z · e^{∓jπ/2}) − Re(Z) = ±Im Z − Re Z,
// whose mean is −N|A1A2| under a true lock and +N|A1A2| on the alias. For independent y_k with
// circular noise of per-component variance s_y² (estimated from the window's own y_k about their
// mean), Var D± = 2 N s_y². A false lock at ±1/(2 T_a) is declared when
//     D± > κ · √(2N) · ŝ_y    and    |arg Z| ∈ (π/4, 3π/4)  (nearer the alias than 0 or π).
// False alarm: on a true lock E[D] < 0, so P(D > κσ_D) ≤ Q(κ) per window and sign, whatever the
// signal level (with noise alone, E[D] = 0: exactly Q(κ) for Gaussian D). With κ = 6 (the
// default): 2 Q(6) = 2.0e-9 per window, one false alarm in ~8 years of one SBAS channel at 0.5 s
// windows. The CLT makes D Gaussian to within a few % at N ≥ 50 (the minimum window) and ŝ_y has a
// relative error ~1/√(2N) ≤ 10 %: the measured rate (tests/false_lock_test.cpp, κ = 3 and 4 on
// noise-only and locked prompts) follows Q(κ) within those errors.
// Detection: on the alias E[D] = N|A1A2| and σ_D = √(2N) s_y with s_y² = 2σ⁴(2 ρ + 1) (ρ =
// |A|²/(2σ²) the SNR of one half, C/N0 · T_a/2 · sinc²(1/4) at the alias), so the z-score is
//     E[D]/σ_D = √N · ρ / √(2ρ + 1):
// SBAS (N = 250, halves of 1 ms): 7.9 at a true 30 dB-Hz (detected in ~1 window), 16 at 35; C/A
// (N = 50 intervals of 10 ms, halves of 5 ms): 9.5 at 30 dB-Hz.
// The correction: the replica's frequency steps by +1/(2 T_a) or −1/(2 T_a) (the caller's NCO
// and loop integrators); its accumulated carrier phase has drifted by an unknown number of half
// cycles during the false lock, so the caller flags the arc broken (loss of lock) and the half
// cycle unresolved until telemetry resolves it again.
#include <complex>
#include <optional>

#include "common/gnss/result.hpp"

namespace ldrn::sdr::tracking {

struct FalseLockOptions {
  // Window length in seconds; N = max(min_intervals, lround(window_s / T_a)) Costas intervals.
  double window_s = 0.5;
  long min_intervals = 50;
  // κ: the decision threshold in standard deviations of D (false alarm ≤ Q(κ) per window and sign).
  double threshold_sigma = 6.0;
};
gnss::Status validate(const FalseLockOptions& o);

struct FalseLockDecision {
  double estimate_hz = 0;          // arg Z / (2π Δt): the window's mean frequency error δf
  double correction_hz = 0;        // ±1/(2 T_a): the step to add to the replica's frequency
  double z_score = 0;              // D / (√(2N) ŝ_y) of the chosen sign
};

// One window's statistics at its end (diagnostics and tests).
struct FalseLockWindow {
  double estimate_hz = 0;
  double z_plus = 0, z_minus = 0;  // D+ and D− over √(2N) ŝ_y
  long intervals = 0;
};

class FalseLockDetector {
 public:
  // Preconditions (std::invalid_argument): validate(opt) ok.
  explicit FalseLockDetector(const FalseLockOptions& opt = {});

  // One Costas interval of length interval_s (> 0): the prompts of its first and second halves
  // (T_a/2 apart between centres). A change of interval_s by more than 10 % restarts the window. Returns a decision
  // when a window ends on a false lock; the window restarts after every decision.
  std::optional<FalseLockDecision> push(std::complex<double> first_half, std::complex<double> second_half,
                                        double interval_s);
  // Forget the current window (state change, NCO step, re-lock).
  void reset();
  // The last completed window (nullopt before the first).
  const std::optional<FalseLockWindow>& last_window() const { return last_; }
  long windows() const { return windows_; }

 private:
  FalseLockOptions opt_;
  double interval_s_ = 0;
  long n_ = 0;
  std::complex<double> sum_{};
  double sum_norm_ = 0;  // Σ |y_k|²
  std::optional<FalseLockWindow> last_;
  long windows_ = 0;
};

}  // namespace ldrn::sdr::tracking
