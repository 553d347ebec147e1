#pragma once
// Carrier-to-noise density from prompt accumulations: the second- and fourth-moment (M2M4)
// estimator over a sliding window of K accumulations (Pauluzzi & Beaulieu, "A comparison of SNR
// estimation techniques for the AWGN channel", IEEE Trans. Comm. 48(10), 2000; the estimator
// GNSS-SDR and most software receivers use).
//
// Model: P_k = A·exp(jφ_k)·d_k + n_k, n_k complex Gaussian with E|n|² = N (both components),
// S = A² the coherent signal power of one accumulation of length T, and
//   C/N0 = S / (N·T)   (Hz),   i.e. S/N = C/N0·T per accumulation.
// With x_k = |P_k|²:  E[x] = S + N,  E[x²] = S² + 4SN + 2N²,  so S² = 2E[x]² − E[x²]. Over a window
// of K accumulations, with M2 = Σx/K and M4 = Σx²/K, the unbiased estimate of E[x]² is
// (K·M2² − M4)/(K − 1) (a U-statistic), giving
//   Ŝ² = (2K·M2² − (K + 1)·M4) / (K − 1),   Ŝ = √Ŝ²,   N̂ = M2 − Ŝ,   C/N0 = Ŝ / (N̂·T).
//
// Why M2M4: it uses only |P| (independent of the carrier phase, so it works before phase lock,
// under FLL only and open loop, and ignores data symbols), needs no noise correlator and no bit
// synchronisation, and works for any T: the same object serves 1 ms pre-sync prompts and 10 ms
// or longer accumulations. The narrow-to-wide power ratio needs M sub-accumulations inside one
// coherent, symbol-free window, which a 10 ms accumulation on a 20 ms-bit signal cannot give.
// Its cost is variance at low per-accumulation SNR (S/N = C/N0·T ≪ 1): the window must hold
// enough accumulations. Measured (tests/cn0_estimator_test.cpp: 200 independent windows per
// point, seed printed; bias = mean of the dB estimates − truth, std of the dB estimates):
//   T 10 ms, K 100 (1 s):  bias ≤ 0.1 dB over 25–50 dB-Hz, std 1.05 dB at 25, ~0.6 dB above 35
//   T 20 ms, K 50 (1 s):   bias ≤ 0.1 dB, std 0.9–1.2 dB
//   T 1 ms, K 1000 (1 s):  bias ≤ 0.05 dB over 30–50 dB-Hz, std 0.8 dB at 30, 0.2–0.3 dB above;
//                          at 25 dB-Hz (S/N −5 dB per accumulation) 14 % of windows give no
//                          estimate and the std is 2.3 dB
//   T 1 ms, K 4000 (4 s):  25 dB-Hz: bias −0.1 dB, std 1.4 dB, 3 % of windows without estimate.
// The std that does not fall with C/N0 at long T is the estimator's own: N̂ is a difference of
// two nearly equal moments, relative std ≈ √(2/K) at high S/N. Amplitude changes inside the
// window (fading, blockage) bias it: the moments assume a constant A.
//
// Failure modes: no estimate until the window is full; none when Ŝ² ≤ 0 or N̂ ≤ 0 (noise only,
// or an amplitude change within the window): the result is then empty, never a made-up value.
// A change of T by more than kIntervalTolerance (relative) resets the window (the moments of
// different T do not mix); smaller differences — an interval is a whole number of samples, so its
// length jitters by one sample (5e-4 of 1 ms at 2.1 Msps, 2.4e-5 of 20 ms) — are the same T
// (docs/receiver.md "L2C under the adaptive tiers").
#include <complex>
#include <cstddef>
#include <optional>
#include <vector>

namespace ldrn::sdr::tracking {

// Relative change of the accumulation length that counts as a new T (the power per accumulation
// scales with T²: 1 % is 2 % in power, below the estimator's own scatter over a window).
inline constexpr double kIntervalTolerance = 0.01;

struct CnoEstimatorOptions {
  std::size_t window_accumulations = 100;   // K (≥ 2); choose K·T ≈ 1 s (see above)
};

struct CnoEstimate {
  double cn0_dbhz = 0;
  double signal_power = 0;   // Ŝ, in the accumulation's units squared
  double noise_power = 0;    // N̂, per accumulation (both components)
};

class CnoEstimator {
 public:
  // Precondition (throws std::invalid_argument): window_accumulations ≥ 2.
  explicit CnoEstimator(const CnoEstimatorOptions& opt = {});
  // Adds one prompt accumulation of length interval_s (> 0).
  void add(std::complex<double> prompt, double interval_s);
  // The estimate over the last K accumulations, when the window is full and the moments admit one.
  std::optional<CnoEstimate> estimate() const;
  void reset();
  std::size_t count() const { return filled_; }

 private:
  void recompute_sums();
  CnoEstimatorOptions opt_;
  std::vector<double> x_;   // ring of |P|²
  std::size_t next_ = 0, filled_ = 0, since_recompute_ = 0;
  double sum_x_ = 0, sum_x2_ = 0;
  double interval_s_ = 0;
};

}  // namespace ldrn::sdr::tracking
