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
// mean: ŝ_y² = (Σ|y_k|² − |Z|²/N) / (2(N − 1))), Var D± = 2 N s_y². The same statistic at the
// window's own offset θ̂ = arg Z (the loop off the signal by any δf, not only the alias: seen on
// the moving rover's IF as a loop ramping from 125 Hz off onto the alias over seconds),
//     z = (Re(Z e^{−jθ̂}) − Re Z) / (√N ŝ_y |e^{jθ̂} − 1|) = |Z| sin(|θ̂|/2) / (√N ŝ_y),
// equal to D±/(√(2N) ŝ_y) on the alias. The loop is declared off the signal when
//     z > κ    and    |θ̂| ∈ (m·π/2, 3π/4)   (m = min_offset_of_alias: |δf| > m/(2 T_a)),
// and the replica steps by ±1/(2 T_a) when f̂ is within 1/4 of the alias (a window begun before
// the false lock mixes 0 and the alias), by f̂ otherwise.
// Sliding windows at several scales: after every interval the statistic is evaluated over the
// last N = N_min, 2 N_min, 4 N_min, ... ≤ N_max intervals (N_min = min_intervals, N_max =
// window_s / T_a), so a strong signal is caught after N_min intervals wherever the false lock
// began, a weak one by the longer windows. After a decision the windows restart.
// False alarm: z ≤ |Z|/(√N ŝ_y), and on a true lock |Z| sin(θ̂/2) ≈ |Im Z|/2 is noise only, so
// the worst case is noise alone, where |Z|/(√N s_y) is Rayleigh: P(z > κ) ≤ e^{−κ²/2} per look
// for a known s_y; with ŝ_y from the window's N samples the tail is that of an F(2, 2(N−1))
// variable, (1 + κ²/(N−1))^{−(N−1)}: 4e-11 at κ = 9, N = 50 (and the sector |θ̂| > m·π/2 halves
// it again at least). Looks one interval apart share all but one interval: the effective number of
// independent looks per second is about Σ_scales 1/(N T_a) times a small factor (3): ~6e-10 false
// alarms per second of an SBAS channel (scales 50-400 of 2 ms), ~1e-10 of a C/A channel (50-100
// of 10 ms). The CLT makes Z Gaussian to within a few % at N ≥ 50; the measured tail
// (tests/false_lock_test.cpp, noise-only prompts, fixed windows) follows the normal one at D± > 2
// and 3σ, and no look of 500 000 per C/N0 on locked prompts passes κ.
// Detection: on the alias E[D] = N|A1A2| and σ_D = √(2N) s_y with s_y² = 2σ⁴(2 ρ + 1) (ρ =
// |A|²/(2σ²) the SNR of one half, C/N0 · T_a/2 · sinc²(1/4) at the alias), so the z-score is
//     E[D]/σ_D = √N · ρ / √(2ρ + 1):
// SBAS (halves of 1 ms): 25 after 50 intervals (0.1 s) at a true 45 dB-Hz, 10.4 after 100 (0.2 s)
// at 35, 10 after 400 (0.8 s) at 30; C/A (halves of 5 ms): 31 after 50 intervals (0.5 s) at 40
// (κ = 9).
// The correction: the replica's frequency steps by +1/(2 T_a) or −1/(2 T_a) (the caller's NCO
// and loop integrators); its accumulated carrier phase has drifted by an unknown number of half
// cycles during the false lock, so the caller flags the arc broken (loss of lock) and the half
// cycle unresolved until telemetry resolves it again.
#include <complex>
#include <deque>
#include <optional>

#include "common/gnss/result.hpp"

namespace ldrn::sdr::tracking {

struct FalseLockOptions {
  // The longest window in seconds: N_max = max(min_intervals, lround(window_s / T_a)) intervals.
  double window_s = 1.0;
  // N_min: the shortest window (the scales are N_min · 2^j ≤ N_max).
  long min_intervals = 50;
  // κ: the decision threshold on z.
  double threshold_sigma = 9.0;
  // m: the smallest mean frequency error acted on, as a fraction of the alias 1/(2 T_a) (SBAS
  // 31 Hz, C/A at 10 ms 6.25 Hz): a locked loop's mean error over ≥ 50 intervals is far below.
  double min_offset_of_alias = 0.125;
};
gnss::Status validate(const FalseLockOptions& o);

struct FalseLockDecision {
  double estimate_hz = 0;          // arg Z / (2π Δt): the window's mean frequency error δf
  double correction_hz = 0;        // the step to add to the replica's frequency: ±1/(2 T_a) or f̂
  double z_score = 0;              // z at θ̂
  long intervals = 0;              // N of the window that decided
  bool alias = false;              // f̂ within 1/4 of ±1/(2 T_a): stepped by the alias exactly
};

// The statistics of one window (the last `intervals` intervals).
struct FalseLockWindow {
  double estimate_hz = 0;
  double z_plus = 0, z_minus = 0;  // D+ and D− over √(2N) ŝ_y
  double z_offset = 0;             // z at θ̂ = arg Z
  long intervals = 0;
};

class FalseLockDetector {
 public:
  // Preconditions (std::invalid_argument): validate(opt) ok.
  explicit FalseLockDetector(const FalseLockOptions& opt = {});

  // One Costas interval of length interval_s (> 0): the prompts of its first and second halves
  // (T_a/2 apart between centres). A change of interval_s by more than 10 % restarts the windows.
  // Returns a decision when a window shows a false lock; the windows restart after it.
  std::optional<FalseLockDecision> push(std::complex<double> first_half, std::complex<double> second_half,
                                        double interval_s);
  // Forget the intervals held (state change, NCO step, re-lock).
  void reset();
  // The statistics over the last n intervals (nullopt when fewer are held or n < 2).
  std::optional<FalseLockWindow> window(long n) const;
  // Pushes at which at least the shortest window was evaluated.
  long looks() const { return looks_; }
  long max_intervals() const { return n_max_; }

 private:
  FalseLockOptions opt_;
  double interval_s_ = 0;
  long n_max_ = 0;
  // Cumulative sums of y and |y|² at each of the last n_max + 1 pushes (rebased to keep them small).
  std::deque<std::complex<double>> cum_y_;
  std::deque<double> cum_p_;
  long looks_ = 0;
};

}  // namespace ldrn::sdr::tracking
