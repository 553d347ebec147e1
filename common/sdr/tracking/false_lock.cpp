#include "common/sdr/tracking/false_lock.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace ldrn::sdr::tracking {

gnss::Status validate(const FalseLockOptions& o) {
  const auto err = [](const std::string& f, const std::string& w) { return gnss::Status(gnss::Error{f, w}); };
  if (!(std::isfinite(o.window_s) && o.window_s > 0.0)) return err("window_s", "must be > 0");
  if (o.min_intervals < 10) return err("min_intervals", "must be >= 10 (the window's own variance estimate)");
  if (!(std::isfinite(o.threshold_sigma) && o.threshold_sigma > 0.0)) return err("threshold_sigma", "must be > 0");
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
  n_ = 0;
  sum_ = {};
  sum_norm_ = 0;
}

std::optional<FalseLockDecision> FalseLockDetector::push(std::complex<double> first_half,
                                                         std::complex<double> second_half, double interval_s) {
  if (!(interval_s > 0.0)) throw std::invalid_argument("false lock: interval_s must be > 0");
  // A different T_a restarts the window (a code period varies by a sample with the Doppler: that
  // is the same T_a).
  if (std::abs(interval_s - interval_s_) > 0.1 * interval_s) {
    reset();
    interval_s_ = interval_s;
  }
  const std::complex<double> y = std::conj(first_half) * second_half;
  sum_ += y;
  sum_norm_ += std::norm(y);
  ++n_;
  const long n_window = std::max(opt_.min_intervals, std::lround(opt_.window_s / interval_s_));
  if (n_ < n_window) return std::nullopt;
  const double n = static_cast<double>(n_);
  // Per-component variance of y about the window mean: (Σ|y|² − |Z|²/N) / (2 (N − 1)).
  const double var = std::max(0.0, (sum_norm_ - std::norm(sum_) / n) / (2.0 * (n - 1.0)));
  const double sigma_d = std::sqrt(2.0 * n * var);
  FalseLockWindow w;
  const double dt = 0.5 * interval_s_;
  w.estimate_hz = std::arg(sum_) / (2.0 * M_PI * dt);
  w.intervals = n_;
  const double d_plus = sum_.imag() - sum_.real(), d_minus = -sum_.imag() - sum_.real();
  w.z_plus = sigma_d > 0 ? d_plus / sigma_d : 0.0;
  w.z_minus = sigma_d > 0 ? d_minus / sigma_d : 0.0;
  last_ = w;
  ++windows_;
  const std::complex<double> z = sum_;
  reset();
  const double phase = std::abs(std::arg(z));
  if (!(sigma_d > 0) || phase <= M_PI / 4 || phase >= 3 * M_PI / 4) return std::nullopt;
  const bool plus = z.imag() > 0;
  const double zs = plus ? w.z_plus : w.z_minus;
  if (zs <= opt_.threshold_sigma) return std::nullopt;
  const double alias_hz = 1.0 / (2.0 * interval_s_);
  return FalseLockDecision{w.estimate_hz, plus ? alias_hz : -alias_hz, zs};
}

}  // namespace ldrn::sdr::tracking
