#pragma once
// FFT parallel code-phase search (Borre et al., "A Software-Defined GPS and Galileo Receiver",
// ch. 6; GNSS-SDR pcps_acquisition): for each Doppler bin f_d the input block x[n] of one code
// period is wiped off by exp(-j 2 pi (f_if + f_d) n / fs) and circularly correlated with the code
// replica r[n] through the FFT: |IFFT(FFT(x) conj(FFT(r)))|^2, summed non-coherently over
// `noncoherent` consecutive code periods.
//
// Replicas: the signal's code tables (common/sdr/replica.hpp) sampled over one primary code period
// (nearest slot): GPS L1 C/A and SBAS (1 ms), Galileo E1-B / E1-C (4 ms, BOC(1,1); for 1X the B and
// C correlation powers are summed, which tolerates the unknown data/secondary-code signs), GPS L2C
// CM for 2S and 2X (20 ms, CM chips in the even 1.023-Mcps slots, zero in the CL slots). Only
// components whose table repeats up to sign at the primary period are searched (E1-C with its
// CS25 secondary code is; the 1.5 s CL code is not); 2L alone (a 1.5 s period) is an error.
// Computed with one forward FFT per period and residual frequency (bins that differ by a multiple
// of fs / n, the period's resolution, are circular shifts of one spectrum: acquisition.cpp), one
// product and inverse FFT per bin, period and component; FFTW plans are cached per size for the
// process, buffers per Acquirer (reuse one Acquirer across searches to skip its replica FFT).
// search() is const but uses the Acquirer's scratch: one search at a time per Acquirer.
// Metric: peak / mean of the whole search grid (same as shared/data acq_*.txt "peak/mean"); with
// a code window (set_code_window: a receiver that predicts where the code starts) the peak is the
// largest cell within the window, over every Doppler bin, and the mean still the whole grid's.
// Sign convention: input I + jQ with a positive Doppler meaning a carrier above f_centre + f_if.
#include <complex>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "common/gnss/ids.hpp"
#include "common/gnss/result.hpp"

namespace ldrn::sdr {

// The code phases a windowed search takes its peak from: the cells k (samples into the period)
// whose circular distance to centre_samples is at most half_width_samples.
struct CodeWindow {
  double centre_samples = 0;
  double half_width_samples = 0;
};

struct AcqOptions {
  double sample_rate_hz = 4e6;
  double if_hz = 0.0;
  double doppler_center_hz = 0.0;  // search centre (assisted search)
  double doppler_max_hz = 5000.0;
  double doppler_step_hz = 250.0;
  int noncoherent = 10;  // code periods summed
};

struct AcqResult {
  int prn = 0;
  double peak_metric = 0;        // peak / grid mean (with a code window: the window's peak)
  double grid_peak_metric = 0;   // the whole grid's peak / grid mean (= peak_metric without a code window)
  double doppler_hz = 0;         // bin centre of the peak (absolute, incl. doppler_center_hz)
  double code_phase_samples = 0; // delay of the code start within the period, samples
  double code_phase_chips = 0;   // same in chips of the primary code
};

class Acquirer {
 public:
  // Error for a signal without a replica (signal_spec's error), a primary code period above 20 ms
  // (2L), bad options or fewer than 2 samples per chip.
  static gnss::Result<Acquirer> create(const gnss::SatId& sat, const gnss::Signal& signal, const AcqOptions& opt);
  Acquirer(Acquirer&&) noexcept;
  Acquirer& operator=(Acquirer&&) noexcept;
  ~Acquirer();
  int period_samples() const;
  double code_period_s() const;  // primary code period searched (C/A 1 ms, E1 4 ms, CM 20 ms)
  // Moves the Doppler window (AcqOptions::doppler_center_hz, doppler_max_hz; the step, rate,
  // IF and periods stay) so one Acquirer serves a signal's repeated searches around a changing
  // prediction (the receiver's hot re-acquisition) without its replica FFT and buffers again.
  // Error (the Acquirer unchanged) for max_hz < 0, more than 2000 half-window bins, or while a
  // sliced search is in progress.
  gnss::Status set_doppler_window(double center_hz, double max_hz);
  // The peak from a code window only (nullopt: the whole grid, the default), and the code
  // periods summed (AcqOptions::noncoherent), for the next searches. Errors (the Acquirer
  // unchanged): a non-finite or negative window, noncoherent < 1, a sliced search in progress.
  gnss::Status set_code_window(std::optional<CodeWindow> w);
  gnss::Status set_noncoherent(int periods);
  // Needs noncoherent * period_samples() samples (fewer periods are used if shorter; error if < 1).
  gnss::Result<AcqResult> search(std::span<const std::complex<float>> samples) const;

  // The same search a few Doppler bins at a time (bounded work per call: a receiver on a paced
  // source spreads one search over several sample blocks). begin_search copies the samples and
  // replaces a search in progress (errors as search()); step_search processes up to max_bins
  // (at least 1) more bins and returns the result once every bin is done — the same grid,
  // metric and result as search() on the same samples. One search at a time per Acquirer.
  gnss::Status begin_search(std::span<const std::complex<float>> samples);
  std::optional<AcqResult> step_search(int max_bins);
  bool searching() const { return pending_ != nullptr; }
  // Cost of one Doppler bin: correlation points (period samples x periods x components), the
  // unit a slice budget is counted in.
  int64_t points_per_bin() const;

 private:
  Acquirer();
  struct Impl;
  struct SearchState;
  struct SearchStateDeleter {
    void operator()(SearchState* p) const;
  };
  gnss::Status init_search(SearchState& st, std::span<const std::complex<float>> x) const;
  bool advance_search(SearchState& st, int max_bins) const;
  AcqResult finish_search(const SearchState& st) const;
  std::unique_ptr<Impl> impl_;
  std::unique_ptr<SearchState, SearchStateDeleter> pending_;
};

// Readers for the raw sample files used in tests: interleaved int8 I,Q; interleaved float32
// (gr_complex); interleaved int16 little-endian. max_samples 0 = all.
gnss::Result<std::vector<std::complex<float>>> read_ci8(const std::string& path, size_t max_samples = 0);
gnss::Result<std::vector<std::complex<float>>> read_cf32(const std::string& path, size_t max_samples = 0);
std::vector<std::complex<float>> from_ci8(std::span<const int8_t> iq);

}  // namespace ldrn::sdr
