#include "common/metrics/percentile.hpp"

#include <algorithm>
#include <cmath>

namespace ldrn::metrics {

std::optional<double> percentile_nearest_rank(std::vector<double> values, double p) {
  if (values.empty()) return std::nullopt;
  std::sort(values.begin(), values.end());
  const double n = static_cast<double>(values.size());
  // Subtract a tiny epsilon so p/100*n that is an integer in exact arithmetic is not pushed
  // up by floating-point error (e.g. 0.95 * 20 = 19.000000000000004).
  const double k = std::ceil(p / 100.0 * n - 1e-9);
  const std::size_t idx = static_cast<std::size_t>(std::clamp(k, 1.0, n)) - 1;
  return values[idx];
}

std::optional<double> percentile_linear(std::vector<double> values, double p) {
  if (values.empty()) return std::nullopt;
  std::sort(values.begin(), values.end());
  const double pos = std::clamp(p / 100.0, 0.0, 1.0) * static_cast<double>(values.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, values.size() - 1);
  const double f = pos - static_cast<double>(lo);
  return values[lo] + f * (values[hi] - values[lo]);
}

std::vector<std::size_t> run_lengths(const std::vector<bool>& flags) {
  std::vector<std::size_t> out;
  std::size_t run = 0;
  for (const bool f : flags) {
    if (f) {
      ++run;
    } else if (run > 0) {
      out.push_back(run);
      run = 0;
    }
  }
  if (run > 0) out.push_back(run);
  return out;
}

}  // namespace ldrn::metrics
