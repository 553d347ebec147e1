#include "common/sdr/stream_clock.hpp"

#include <cmath>
#include <string>

namespace ldrn::sdr {

const char* to_string(ClockState s) {
  switch (s) {
    case ClockState::kNominal: return "nominal";
    case ClockState::kSolved: return "solved";
  }
  return "?";
}

gnss::Result<StreamClock> StreamClock::create(double sample_rate_hz, std::optional<gnss::GpsTime> start_of_sample0) {
  if (!std::isfinite(sample_rate_hz) || !(sample_rate_hz > 0))
    return gnss::Error{"sample_rate_hz", "must be finite and positive, got " + std::to_string(sample_rate_hz)};
  return StreamClock(sample_rate_hz, start_of_sample0);
}

gnss::Status StreamClock::set_solution(double n_ref, const gnss::GpsTime& t_ref, double rate_error_s_per_s) {
  if (!std::isfinite(n_ref)) return gnss::Error{"n_ref", "not finite"};
  if (!std::isfinite(rate_error_s_per_s) || std::abs(rate_error_s_per_s) >= 1e-3)
    return gnss::Error{"rate_error_s_per_s", "must be finite with |d| < 1e-3, got " + std::to_string(rate_error_s_per_s)};
  solution_ = Solution{n_ref, t_ref, fs_hz_ * (1.0 + rate_error_s_per_s)};
  return {};
}

std::optional<StreamTime> StreamClock::time_of(double n) const {
  if (solution_) return StreamTime{solution_->t_ref + (n - solution_->n_ref) / solution_->rate_hz, ClockState::kSolved};
  if (start_) return StreamTime{*start_ + n / fs_hz_, ClockState::kNominal};
  return std::nullopt;
}

std::optional<double> StreamClock::index_at(const gnss::GpsTime& t) const {
  if (solution_) return solution_->n_ref + (t - solution_->t_ref) * solution_->rate_hz;
  if (start_) return (t - *start_) * fs_hz_;
  return std::nullopt;
}

}  // namespace ldrn::sdr
