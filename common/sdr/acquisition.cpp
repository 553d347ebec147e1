#include "common/sdr/acquisition.hpp"

#include <fftw3.h>

#include <algorithm>
#include <limits>
#include <cmath>
#include <fstream>
#include <map>
#include <mutex>

#include "common/gnss/constants.hpp"
#include "common/sdr/acquisition_kernel.hpp"
#include "common/sdr/replica.hpp"

namespace ldrn::sdr {
using cf = std::complex<float>;

namespace {

// FFTW memory (SIMD-aligned, as the plans below assume for fftwf_execute_dft on new arrays).
struct FftwFree {
  void operator()(cf* p) const { fftwf_free(p); }
};
using FftwBuffer = std::unique_ptr<cf[], FftwFree>;
FftwBuffer fftw_buffer(size_t n) { return FftwBuffer(reinterpret_cast<cf*>(fftwf_alloc_complex(n))); }

// Forward and inverse out-of-place plans of one size, made once per process and executed on any
// aligned arrays with fftwf_execute_dft, which is thread-safe; planning is serialised here.
// FFTW_ESTIMATE, not MEASURE: MEASURE was ~12 % faster on 4000 points (bench_acquisition) but
// picks its algorithm by timing, so two runs of the receiver on one file could differ in the last
// float bits of a search; results stay reproducible this way.
struct PlanPair {
  fftwf_plan fwd = nullptr, inv = nullptr;
};
PlanPair plans_for(int n) {
  static std::mutex mu;
  static std::map<int, PlanPair> cache;
  std::lock_guard<std::mutex> lock(mu);
  auto it = cache.find(n);
  if (it != cache.end()) return it->second;
  const auto a = fftw_buffer(static_cast<size_t>(n)), b = fftw_buffer(static_cast<size_t>(n));
  auto* fa = reinterpret_cast<fftwf_complex*>(a.get());
  auto* fb = reinterpret_cast<fftwf_complex*>(b.get());
  const unsigned flags = FFTW_ESTIMATE;
  PlanPair p{fftwf_plan_dft_1d(n, fa, fb, FFTW_FORWARD, flags), fftwf_plan_dft_1d(n, fa, fb, FFTW_BACKWARD, flags)};
  cache.emplace(n, p);
  return p;
}

fftwf_complex* fc(cf* p) { return reinterpret_cast<fftwf_complex*>(p); }

}  // namespace

struct Acquirer::Impl {
  int prn = 0;
  double period_s = 1e-3;
  AcqOptions opt;
  std::optional<CodeWindow> window;  // set_code_window
  int n = 0;
  size_t stride = 0;  // n rounded up to 16 (keeps every stored period spectrum aligned)
  double chips_per_period = 1023;
  std::vector<std::vector<cf>> replica_fft;  // conj(FFT(replica)), one or two (B and C)
  PlanPair plans;
  // scratch reused by every search: wiped-off period, period spectra, product, correlation,
  // wipeoff phasor table, power of one bin
  mutable FftwBuffer wiped, spectra, prod, corr;
  mutable size_t spectra_periods = 0;
  mutable std::vector<cf> phasor;
  mutable std::vector<float> power;
};

Acquirer::Acquirer() : impl_(std::make_unique<Impl>()) {}
Acquirer::Acquirer(Acquirer&&) noexcept = default;
Acquirer& Acquirer::operator=(Acquirer&&) noexcept = default;
Acquirer::~Acquirer() = default;
int Acquirer::period_samples() const { return impl_->n; }
double Acquirer::code_period_s() const { return impl_->period_s; }

namespace {
// True if every primary period of the table equals the first one up to a sign (a secondary code).
bool periodic_up_to_sign(const std::vector<int8_t>& t, size_t period) {
  if (period == 0 || t.size() % period != 0) return false;
  for (size_t p = period; p < t.size(); p += period) {
    const int sign = t[p] == t[0] ? 1 : -1;
    for (size_t j = 0; j < period; ++j)
      if (t[p + j] != sign * t[j]) return false;
  }
  return true;
}

// phasor[j] = exp(-j 2 pi f j / fs), j < n: a double recurrence re-anchored every 256 samples.
void fill_phasor(std::vector<cf>& phasor, double f_hz, double fs_hz) {
  const double w = -2 * gnss::kPi * f_hz / fs_hz;
  const std::complex<double> step(std::cos(w), std::sin(w));
  const size_t n = phasor.size();
  for (size_t k = 0; k < n; k += 256) {
    std::complex<double> rot = std::polar(1.0, w * static_cast<double>(k));
    const size_t kend = std::min(n, k + 256);
    for (size_t j = k; j < kend; ++j) {
      phasor[j] = cf(static_cast<float>(rot.real()), static_cast<float>(rot.imag()));
      rot *= step;
    }
  }
}

void multiply(const cf* a, const cf* b, cf* out, size_t n) {
  if (n) detail::acq_multiply(a, b, out, n);
}
}  // namespace

gnss::Result<Acquirer> Acquirer::create(const gnss::SatId& sat, const gnss::Signal& signal, const AcqOptions& opt) {
  auto spec = signal_spec(sat, signal);
  if (!spec) return spec.error();
  Acquirer a;
  auto& m = *a.impl_;
  m.prn = sat.prn;
  m.opt = opt;
  m.period_s = spec->code_period_s;
  const std::string where = "acquisition:" + sat.to_string() + ":" + signal.code();
  if (opt.sample_rate_hz < 2.0 * 1.023e6)  // 2 samples per 1.023-MHz chip (C/A, E1) or L2C slot
    return gnss::Error{where, "sample rate below 2 samples per chip"};
  if (!(opt.doppler_step_hz > 0) || !(opt.doppler_max_hz >= 0) || opt.doppler_max_hz / opt.doppler_step_hz > 2000)
    return gnss::Error{where, "doppler_step_hz must be > 0 and doppler_max_hz / doppler_step_hz <= 2000"};
  if (opt.noncoherent < 1) return gnss::Error{where, "noncoherent must be >= 1"};
  if (m.period_s > 20e-3) return gnss::Error{where, "code period above 20 ms (CL alone: acquire CM, 2S or 2X)"};
  m.n = static_cast<int>(std::lround(m.period_s * opt.sample_rate_hz));
  m.stride = (static_cast<size_t>(m.n) + 15) / 16 * 16;
  m.chips_per_period = m.period_s * spec->chip_rate_hz;
  const auto period_slots = static_cast<size_t>(spec->primary_period_slots());
  const auto n = static_cast<size_t>(m.n);
  m.plans = plans_for(m.n);
  m.wiped = fftw_buffer(n);
  m.prod = fftw_buffer(n);
  m.corr = fftw_buffer(n);
  for (const auto& comp : spec->components) {
    const auto& t = comp.table.slots;
    if (!periodic_up_to_sign(t, period_slots)) continue;
    for (size_t k = 0; k < n; ++k) {  // nearest slot of sample k: floor(k * slot_rate / fs)
      const auto slot = static_cast<size_t>(std::floor(static_cast<double>(k) * comp.table.slot_rate_hz / opt.sample_rate_hz));
      m.wiped[k] = cf(t[slot % period_slots], 0.0f);
    }
    fftwf_execute_dft(m.plans.fwd, fc(m.wiped.get()), fc(m.corr.get()));
    std::vector<cf> f(n);
    for (size_t k = 0; k < n; ++k) f[k] = std::conj(m.corr[k]);
    m.replica_fft.push_back(std::move(f));
  }
  if (m.replica_fft.empty()) return gnss::Error{where, "no component repeats at the primary code period"};
  m.phasor.resize(n);
  m.power.resize(n);
  return a;
}

// Each Doppler bin's frequency f = f_if + f_d is split as f = q * df + r with df = fs / n the
// period's frequency resolution (1 kHz for C/A) and q an integer: the wipeoff by exp(-j 2 pi q df
// j / fs) = exp(-j 2 pi q j / n) is a circular shift of the spectrum, FFT(x e^{-j2pi qj/n})[k] =
// X[k + q]. So every period is wiped off by the residual r and transformed once per distinct r
// (4 for 250-Hz bins over 1 ms), and each bin costs one product and one inverse FFT per period
// and component. A per-period constant phase (the wipeoff restarts at j = 0 each period) leaves
// |.|^2 unchanged. Same grid, same metric as the direct search.
// The search's state between slices (Acquirer::begin_search / step_search): the samples, the
// bins grouped by residual frequency, where it is, and the running grid sum and peak.
struct Acquirer::SearchState {
  struct Bin {
    double fd = 0;
    long q = 0;
  };
  std::vector<cf> x;
  int periods = 0, nbins = 0;
  std::vector<std::pair<double, std::vector<Bin>>> groups;
  size_t group = 0, bin = 0;  // next bin: groups[group].second[bin]
  bool spectra_ready = false; // the period spectra of groups[group] are computed
  int bins_done = 0;
  double grid_sum = 0;
  float grid_best = -1;  // the whole grid's peak (= best without a code window)
  float best = -1;
  int best_k = 0;
  double best_f = 0;
  int best_bin_order = 0;  // ties go to the lowest bin, as in a search in bin order
};

gnss::Status Acquirer::init_search(SearchState& st, std::span<const cf> x) const {
  auto& m = *impl_;
  const auto n = static_cast<size_t>(m.n);
  st = SearchState{};
  st.periods = std::min<int>(m.opt.noncoherent, static_cast<int>(x.size() / n));
  if (st.periods < 1) return gnss::Error{"acquisition:PRN " + std::to_string(m.prn), "fewer samples than one code period"};
  st.x.assign(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(static_cast<size_t>(st.periods) * n));
  st.nbins = 2 * static_cast<int>(std::floor(m.opt.doppler_max_hz / m.opt.doppler_step_hz)) + 1;
  const double df = m.opt.sample_rate_hz / static_cast<double>(n);
  if (m.spectra_periods < static_cast<size_t>(st.periods)) {
    m.spectra = fftw_buffer(m.stride * static_cast<size_t>(st.periods));
    m.spectra_periods = static_cast<size_t>(st.periods);
  }
  // bins grouped by residual frequency (in bin order within a group)
  for (int bin = 0; bin < st.nbins; ++bin) {
    const double fd = m.opt.doppler_center_hz + (bin - st.nbins / 2) * m.opt.doppler_step_hz;
    const double f = m.opt.if_hz + fd;
    const long q = std::lround(std::floor(f / df + 0.5));
    const double r = f - static_cast<double>(q) * df;
    auto g = std::find_if(st.groups.begin(), st.groups.end(), [&](const auto& e) { return std::abs(e.first - r) < 1e-6; });
    if (g == st.groups.end()) g = st.groups.insert(st.groups.end(), {r, {}});
    g->second.push_back({fd, q});
  }
  return {};
}

bool Acquirer::advance_search(SearchState& st, int max_bins) const {
  auto& m = *impl_;
  const auto n = static_cast<size_t>(m.n);
  for (int done = 0; done < max_bins && st.group < st.groups.size(); ++done) {
    const auto& [r, bins] = st.groups[st.group];
    if (!st.spectra_ready) {
      fill_phasor(m.phasor, r, m.opt.sample_rate_hz);
      for (int per = 0; per < st.periods; ++per) {
        const size_t off = static_cast<size_t>(per) * n;
        multiply(st.x.data() + off, m.phasor.data(), m.wiped.get(), n);
        fftwf_execute_dft(m.plans.fwd, fc(m.wiped.get()), fc(m.spectra.get() + static_cast<size_t>(per) * m.stride));
      }
      st.spectra_ready = true;
    }
    const auto& b = bins[st.bin];
    const auto shift = static_cast<size_t>(((b.q % m.n) + m.n) % m.n);
    std::fill(m.power.begin(), m.power.end(), 0.0f);
    for (int per = 0; per < st.periods; ++per) {
      const cf* X = m.spectra.get() + static_cast<size_t>(per) * m.stride;
      for (const auto& rep : m.replica_fft) {
        // prod[k] = X[(k + shift) mod n] * conj(R[k])
        multiply(X + shift, rep.data(), m.prod.get(), n - shift);
        multiply(X, rep.data() + (n - shift), m.prod.get() + (n - shift), shift);
        fftwf_execute_dft(m.plans.inv, fc(m.prod.get()), fc(m.corr.get()));
        detail::acq_add_power(m.corr.get(), m.power.data(), n);
      }
    }
    const int order = static_cast<int>(std::lround((b.fd - m.opt.doppler_center_hz) / m.opt.doppler_step_hz));
    const auto sm = detail::acq_sum_max(m.power.data(), n);
    st.grid_sum += sm.sum;
    st.grid_best = std::max(st.grid_best, sm.max);
    float bin_max = sm.max;
    int bin_k = -1;  // the first k of the bin's maximum, found below when it is the best so far
    if (m.window) {  // the window's cells, in increasing k from its start (circular)
      const int n_i = m.n;
      const int half = static_cast<int>(std::floor(std::min(m.window->half_width_samples, 0.5 * (n_i - 1))));
      const int c = static_cast<int>(std::lround(m.window->centre_samples));
      bin_max = -1;
      for (int d = -half; d <= half; ++d) {
        const int k = ((c + d) % n_i + n_i) % n_i;
        if (m.power[static_cast<size_t>(k)] > bin_max) {
          bin_max = m.power[static_cast<size_t>(k)];
          bin_k = k;
        }
      }
    }
    if (bin_max > st.best || (bin_max == st.best && order < st.best_bin_order)) {  // first k of the bin's maximum
      st.best = bin_max;
      st.best_k = bin_k >= 0 ? bin_k : static_cast<int>(std::find(m.power.begin(), m.power.end(), sm.max) - m.power.begin());
      st.best_f = b.fd;
      st.best_bin_order = order;
    }
    ++st.bins_done;
    if (++st.bin == bins.size()) {
      st.bin = 0;
      ++st.group;
      st.spectra_ready = false;
    }
  }
  return st.group >= st.groups.size();
}

AcqResult Acquirer::finish_search(const SearchState& st) const {
  const auto& m = *impl_;
  AcqResult res;
  res.prn = m.prn;
  const double mean = st.grid_sum / (static_cast<double>(st.nbins) * m.n);
  res.peak_metric = mean > 0 ? st.best / mean : 0;
  res.grid_peak_metric = mean > 0 ? st.grid_best / mean : 0;
  res.doppler_hz = st.best_f;
  res.code_phase_samples = st.best_k;
  res.code_phase_chips = st.best_k * m.chips_per_period / m.n;
  return res;
}

void Acquirer::SearchStateDeleter::operator()(SearchState* p) const { delete p; }

gnss::Result<AcqResult> Acquirer::search(std::span<const cf> x) const {
  SearchState st;
  if (auto s = init_search(st, x); !s.ok()) return s.error();
  advance_search(st, std::numeric_limits<int>::max());
  return finish_search(st);
}

gnss::Status Acquirer::begin_search(std::span<const cf> x) {
  pending_.reset(new SearchState());
  if (auto s = init_search(*pending_, x); !s.ok()) {
    pending_.reset();
    return s.error();
  }
  return {};
}

std::optional<AcqResult> Acquirer::step_search(int max_bins) {
  if (!pending_ || !advance_search(*pending_, std::max(1, max_bins))) return std::nullopt;
  const auto r = finish_search(*pending_);
  pending_.reset();
  return r;
}

gnss::Status Acquirer::set_doppler_window(double center_hz, double max_hz) {
  auto& m = *impl_;
  const std::string where = "acquisition:PRN " + std::to_string(m.prn);
  if (pending_) return gnss::Error{where, "set_doppler_window during a sliced search"};
  if (!std::isfinite(center_hz) || !(max_hz >= 0) || max_hz / m.opt.doppler_step_hz > 2000)
    return gnss::Error{where, "doppler window: max_hz must be >= 0 and max_hz / doppler_step_hz <= 2000"};
  m.opt.doppler_center_hz = center_hz;
  m.opt.doppler_max_hz = max_hz;
  return {};
}

gnss::Status Acquirer::set_code_window(std::optional<CodeWindow> w) {
  auto& m = *impl_;
  const std::string where = "acquisition:PRN " + std::to_string(m.prn);
  if (pending_) return gnss::Error{where, "set_code_window during a sliced search"};
  if (w && (!std::isfinite(w->centre_samples) || !std::isfinite(w->half_width_samples) || !(w->half_width_samples >= 0)))
    return gnss::Error{where, "code window: finite centre and half width >= 0"};
  m.window = w;
  return {};
}

gnss::Status Acquirer::set_noncoherent(int periods) {
  auto& m = *impl_;
  const std::string where = "acquisition:PRN " + std::to_string(m.prn);
  if (pending_) return gnss::Error{where, "set_noncoherent during a sliced search"};
  if (periods < 1) return gnss::Error{where, "noncoherent must be >= 1"};
  m.opt.noncoherent = periods;
  return {};
}

int64_t Acquirer::points_per_bin() const {
  return static_cast<int64_t>(impl_->n) * impl_->opt.noncoherent * static_cast<int64_t>(impl_->replica_fft.size());
}

std::vector<cf> from_ci8(std::span<const int8_t> iq) {
  std::vector<cf> out(iq.size() / 2);
  for (size_t i = 0; i < out.size(); ++i) out[i] = cf(iq[2 * i], iq[2 * i + 1]);
  return out;
}

gnss::Result<std::vector<cf>> read_ci8(const std::string& path, size_t max_samples) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return gnss::Error{path, "cannot open"};
  std::vector<int8_t> raw((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (max_samples && raw.size() > 2 * max_samples) raw.resize(2 * max_samples);
  return from_ci8(raw);
}

gnss::Result<std::vector<cf>> read_cf32(const std::string& path, size_t max_samples) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return gnss::Error{path, "cannot open"};
  std::vector<cf> out;
  float iq[2];
  while (in.read(reinterpret_cast<char*>(iq), sizeof iq)) {
    out.emplace_back(iq[0], iq[1]);
    if (max_samples && out.size() >= max_samples) break;
  }
  return out;
}

}  // namespace ldrn::sdr
