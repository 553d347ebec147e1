#pragma once
// C/N0 screening relative to the receiver (issue 11: "screening thresholds relative to what the
// receiver reports, learnt from the data's own C/N0 distribution, not one receiver's absolute
// value"; RtkOptions::cn0_mask = relative).
//
// What a C/N0 mask is for: a signal much weaker than the same receiver sees in the open at that
// elevation is attenuated (reflected only, diffracted, through foliage) and its code and phase are
// biased. What the open-sky level is depends on the antenna, the receiver's C/N0 estimator and
// the signal (a geodetic receiver reports its semi-codeless L2 P(Y) 10-15 dB below L1 C/A, a patch
// antenna in a street sees 35 dB-Hz where a choke ring sees 48): one absolute value (the paper's
// 37.5 dB-Hz for its antenna and receiver) removes every signal of one receiver and nothing of
// another.
//
// The reference, per receiver (rover, base) and signal (system, band, tracking attribute), per
// elevation bin of width b (RtkOptions::cn0_rel_bin_deg), is learnt online from every C/N0 that
// receiver reported for that signal so far (this epoch included):
//   ref(s, el) = Q_q { C/N0 of s with elevation in the bins k-w .. k+w },  k = floor(el / b),
// the q-quantile (q = cn0_rel_quantile, 0.9 by default: the open-sky level even where a share of
// the samples is attenuated), with the window half-width w the smallest 0 ≤ w ≤ kMaxPoolBins for
// which the window holds at least cn0_rel_min_samples samples. The threshold a signal must reach
// at that receiver is
//   m(s, el) = ref(s, el) − Δ,   Δ = cn0_rel_margin_db,
// and while no window holds enough samples, the absolute cn0_min_dbhz. Quantiles come from a
// histogram of 0.25 dB bins over [0, 70) dB-Hz (values outside are clamped into the end bins),
// so the reference is exact to 0.25 dB and the memory fixed (about 20 kB per signal and receiver).
//
// Units: dB-Hz, radians for elevations. Failure modes: none (an elevation outside [0, π/2] is
// clamped into the end bins; a non-finite C/N0 or elevation is ignored).
#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <vector>

#include "common/gnss/ids.hpp"
#include "common/gnss/observation.hpp"
#include "common/nav/geometry.hpp"

namespace ldrn::rtk {

struct Cn0ReferenceOptions {
  double quantile = 0.9;    // q of the reference
  double bin_deg = 5.0;     // elevation bin width b
  int min_samples = 30;     // fewest samples in the window for a reference
};

class Cn0Reference {
 public:
  static constexpr int kMaxPoolBins = 3;  // the window grows to ±3 bins (±15° at 5°) at most
  static constexpr double kHistStepDb = 0.25, kHistMaxDbhz = 70.0;

  explicit Cn0Reference(Cn0ReferenceOptions o = {});
  // One sample of signal `sig` at elevation el_rad.
  void add(const gnss::Signal& sig, double el_rad, double cn0_dbhz);
  // Every signal of `epoch` with a C/N0 and a satellite in `geo` (the elevation).
  void observe(const gnss::ObsEpoch& epoch, const std::vector<nav::SatGeometry>& geo);
  // ref(s, el) above; nullopt while no window up to ±kMaxPoolBins holds min_samples samples.
  std::optional<double> reference_dbhz(const gnss::Signal& sig, double el_rad) const;
  // Samples learnt for `sig` (all elevations).
  std::int64_t samples(const gnss::Signal& sig) const;

 private:
  static constexpr int kHistBins = static_cast<int>(kHistMaxDbhz / kHistStepDb);
  struct PerSignal {
    std::vector<std::array<std::uint32_t, kHistBins>> hist;  // per elevation bin
    std::vector<std::int64_t> count;                          // per elevation bin
  };
  int el_bin(double el_rad) const;
  Cn0ReferenceOptions opt_;
  int n_el_bins_ = 0;
  std::map<gnss::Signal, PerSignal> sig_;
};

}  // namespace ldrn::rtk
