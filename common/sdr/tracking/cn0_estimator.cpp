#include "common/sdr/tracking/cn0_estimator.hpp"

#include <cmath>
#include <stdexcept>

namespace ldrn::sdr::tracking {

CnoEstimator::CnoEstimator(const CnoEstimatorOptions& opt) : opt_(opt) {
  if (opt_.window_accumulations < 2) throw std::invalid_argument("CnoEstimator: window_accumulations must be >= 2");
  x_.assign(opt_.window_accumulations, 0.0);
}

void CnoEstimator::reset() {
  next_ = filled_ = since_recompute_ = 0;
  sum_x_ = sum_x2_ = 0;
  interval_s_ = 0;
}

void CnoEstimator::recompute_sums() {
  sum_x_ = sum_x2_ = 0;
  for (std::size_t i = 0; i < filled_; ++i) {
    sum_x_ += x_[i];
    sum_x2_ += x_[i] * x_[i];
  }
  since_recompute_ = 0;
}

void CnoEstimator::add(std::complex<double> prompt, double interval_s) {
  if (!(interval_s > 0.0) || !std::isfinite(interval_s)) throw std::invalid_argument("CnoEstimator: interval_s must be > 0");
  // A change of T resets; the jitter of one sample in an interval's length (a segment is a whole
  // number of samples, its code period is not: at 20 ms and 2.1 Msps one interval in about eight
  // is a sample longer) does not. Compared exactly, every L2C window reset before it was full.
  if (filled_ > 0 && std::abs(interval_s - interval_s_) > kIntervalTolerance * interval_s_) reset();
  interval_s_ = interval_s;
  const double x = std::norm(prompt);
  const std::size_t k = x_.size();
  if (filled_ == k) {
    const double old = x_[next_];
    sum_x_ -= old;
    sum_x2_ -= old * old;
  } else {
    ++filled_;
  }
  x_[next_] = x;
  sum_x_ += x;
  sum_x2_ += x * x;
  next_ = (next_ + 1) % k;
  // Running sums drift by rounding as values leave the window; rebuild them once per window.
  if (++since_recompute_ >= k) recompute_sums();
}

std::optional<CnoEstimate> CnoEstimator::estimate() const {
  const std::size_t k = x_.size();
  if (filled_ < k) return std::nullopt;
  const double kd = static_cast<double>(k);
  const double m2 = sum_x_ / kd, m4 = sum_x2_ / kd;
  const double s2 = (2.0 * kd * m2 * m2 - (kd + 1.0) * m4) / (kd - 1.0);
  if (!(s2 > 0.0)) return std::nullopt;
  const double s = std::sqrt(s2);
  const double n = m2 - s;
  if (!(n > 0.0)) return std::nullopt;
  CnoEstimate e;
  e.signal_power = s;
  e.noise_power = n;
  e.cn0_dbhz = 10.0 * std::log10(s / (n * interval_s_));
  return e;
}

}  // namespace ldrn::sdr::tracking
