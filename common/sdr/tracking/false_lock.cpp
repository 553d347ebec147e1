#include "common/sdr/tracking/false_lock.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ldrn::sdr::tracking {

gnss::Status validate(const FalseLockOptions& o) {
  const auto err = [](const std::string& f, const std::string& w) { return gnss::Status(gnss::Error{f, w}); };
  if (!(std::isfinite(o.window_s) && o.window_s > 0.0)) return err("window_s", "must be > 0");
  if (o.min_intervals < 10) return err("min_intervals", "must be >= 10 (the window's own variance estimate)");
  if (!(std::isfinite(o.threshold_sigma) && o.threshold_sigma > 0.0)) return err("threshold_sigma", "must be > 0");
  if (!(o.min_offset_of_alias > 0.0 && o.min_offset_of_alias < 1.0)) return err("min_offset_of_alias", "must be in (0, 1)");
  return gnss::Status::success();
}

namespace {
FalseLockOptions checked(const FalseLockOptions& o) {
  if (const auto st = validate(o); !st.ok())
    throw std::invalid_argument("false lock: " + st.error().where + ": " + st.error().what);
  return o;
}
}  // namespace

FalseLockDetector::FalseLockDetector(const FalseLockOptions& opt) : opt_(checked(opt)) {}

void FalseLockDetector::reset() {
  cum_y_.clear();
  cum_p_.clear();
}

std::optional<FalseLockWindow> FalseLockDetector::window(long n) const {
  if (n < 2 || static_cast<long>(cum_y_.size()) < n + 1) return std::nullopt;
  const size_t last = cum_y_.size() - 1, first = last - static_cast<size_t>(n);
  const std::complex<double> z = cum_y_[last] - cum_y_[first];
  const double p = cum_p_[last] - cum_p_[first];
  const double nd = static_cast<double>(n);
  // Per-component variance of y about the window mean: (Σ|y|² − |Z|²/N) / (2 (N − 1)).
  const double var = std::max(0.0, (p - std::norm(z) / nd) / (2.0 * (nd - 1.0)));
  const double sigma_d = std::sqrt(2.0 * nd * var);
  FalseLockWindow w;
  w.estimate_hz = std::arg(z) / (2.0 * M_PI * 0.5 * interval_s_);
  w.intervals = n;
  if (sigma_d > 0) {
    w.z_plus = (z.imag() - z.real()) / sigma_d;
    w.z_minus = (-z.imag() - z.real()) / sigma_d;
    // At the window's own offset θ̂ = arg Z: (Re(Z e^{−jθ̂}) − Re Z) / (√N ŝ |e^{jθ̂} − 1|).
    w.z_offset = std::abs(z) * std::sin(0.5 * std::abs(std::arg(z))) / std::sqrt(nd * var);
  }
  return w;
}

std::optional<FalseLockDecision> FalseLockDetector::push(std::complex<double> first_half,
                                                         std::complex<double> second_half, double interval_s) {
  if (!(interval_s > 0.0)) throw std::invalid_argument("false lock: interval_s must be > 0");
  // A different T_a restarts the windows (a code period varies by a sample with the Doppler: that
  // is the same T_a).
  if (std::abs(interval_s - interval_s_) > 0.1 * interval_s) {
    reset();
    interval_s_ = interval_s;
    n_max_ = std::max(opt_.min_intervals, std::lround(opt_.window_s / interval_s));
  }
  const std::complex<double> y = std::conj(first_half) * second_half;
  if (cum_y_.empty()) {
    cum_y_.push_back({});
    cum_p_.push_back(0.0);
  }
  cum_y_.push_back(cum_y_.back() + y);
  cum_p_.push_back(cum_p_.back() + std::norm(y));
  if (static_cast<long>(cum_y_.size()) > n_max_ + 1) {
    cum_y_.pop_front();
    cum_p_.pop_front();
    // Rebase once per n_max pushes so that the sums stay of the order of a window's.
    if (cum_p_.front() > 4.0 * (cum_p_.back() - cum_p_.front()) + 1e-300) {
      const std::complex<double> y0 = cum_y_.front();
      const double p0 = cum_p_.front();
      for (auto& c : cum_y_) c -= y0;
      for (auto& c : cum_p_) c -= p0;
    }
  }
  if (static_cast<long>(cum_y_.size()) < opt_.min_intervals + 1) return std::nullopt;
  ++looks_;
  const double alias_hz = 1.0 / (2.0 * interval_s_);
  const double theta_min = opt_.min_offset_of_alias * M_PI / 2.0;
  for (long n = opt_.min_intervals; n <= n_max_; n *= 2) {
    const auto w = window(n);
    if (!w) break;
    const double theta = std::abs(w->estimate_hz) * 2.0 * M_PI * 0.5 * interval_s_;
    if (theta <= theta_min || theta >= 3 * M_PI / 4) continue;
    if (w->z_offset <= opt_.threshold_sigma) continue;
    // Near the alias (within 1/4 of it: a window that began before the false lock mixes 0 and the
    // alias): step by it exactly; else by the window's mean error.
    const double sgn = w->estimate_hz > 0 ? 1.0 : -1.0;
    const bool alias = std::abs(std::abs(w->estimate_hz) - alias_hz) < alias_hz / 4.0;
    reset();
    return FalseLockDecision{w->estimate_hz, alias ? sgn * alias_hz : w->estimate_hz, w->z_offset, n, alias};
  }
  return std::nullopt;
}

}  // namespace ldrn::sdr::tracking
