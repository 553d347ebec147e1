#pragma once
// Order statistics used by the scorer.
//
// Percentile method: NEAREST RANK. For n sorted values x_1 <= ... <= x_n and p in (0, 100],
//   P_p = x_k,  k = ceil(p / 100 * n)   (1-based; k = 1 for p = 0).
// The result is always one of the data values (no interpolation), and "95 % of epochs have an
// error <= d95" holds exactly. It differs from numpy's default (linear interpolation between
// ranks, P = x at position 1 + (n - 1) p / 100) by at most the gap between adjacent order
// statistics; percentile_linear() provides that method for comparison with peer tools.
// Returns std::nullopt for an empty input.
#include <cstddef>
#include <optional>
#include <vector>

namespace ldrn::metrics {

std::optional<double> percentile_nearest_rank(std::vector<double> values, double p);
std::optional<double> percentile_linear(std::vector<double> values, double p);

// Lengths of maximal runs of consecutive `true` values (in order of occurrence).
std::vector<std::size_t> run_lengths(const std::vector<bool>& flags);

}  // namespace ldrn::metrics
