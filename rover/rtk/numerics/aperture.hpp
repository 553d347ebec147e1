#pragma once
// Fixed-failure-rate difference test (integer aperture test for ILS).
//
// The difference test accepts the ILS solution ň₁ when
//   q(ň₂) − q(ň₁) ≥ μ,     q(n) = (â − n)ᵀ Q_â⁻¹ (â − n),
// where ň₂ is the second-best integer vector. In the fixed failure rate approach (Teunissen &
// Verhagen 2009, "The GNSS ambiguity ratio-test revisited"; Verhagen & Teunissen 2013;
// Wang & Verhagen 2015, "A new ambiguity acceptance test threshold determination method with
// controllable failure rate", J. Geodesy 89) μ is chosen, for the model at hand, as the smallest
// value whose probability of accepting a wrong integer vector is at most P̄_F. μ depends mainly
// on the ambiguity dimension n and on the strength of the model, here expressed by the
// bootstrapped ILS failure-rate bound P_f,B = 1 − Π erf(1/(2√(2 D_i))) (see lambda.hpp).
// The table holds μ(n, P_f,B) obtained by Monte Carlo simulation (aperture_sim.hpp, generated
// by tools/aperture_table).
//
// Lookup (difference_threshold):
//   * P_f,B ≤ target P̄_F: μ = 0 (even accepting every ILS solution meets the target);
//   * P_f,B above the largest bin: +∞ (never accept: the table does not cover such weak models);
//   * otherwise linear interpolation in log10(P_f,B) between bins, and linear in n between the
//     tabulated dimensions; n beyond the table is clamped to the nearest tabulated dimension.
//   * n < 1: +∞ (no ambiguities, nothing to accept).
// Text format (CSV, '#' starts a comment line, blank lines ignored):
//   target_pf,<P̄_F>
//   pf_bins,<P_f,B 1>,<P_f,B 2>,...        strictly increasing, in (0, 1)
//   <dim>,<μ 1>,<μ 2>,...                    one row per dimension, dims strictly increasing
#include <string>
#include <string_view>
#include <vector>

#include "common/gnss/result.hpp"

namespace ldrn::rtk {

struct DifferenceTestTable {
  double target_pf = 0.001;
  std::vector<int> dims;              // ascending ambiguity dimensions
  std::vector<double> pf_ils_bins;    // ascending bootstrapped failure-rate bounds
  std::vector<std::vector<double>> mu;  // mu[dim index][bin index], ≥ 0
};

double difference_threshold(const DifferenceTestTable& table, int dim, double pf_ils_bound);

// The difference test itself: q_second − q_best ≥ μ.
inline bool difference_test_accepts(double q_best, double q_second, double mu) {
  return q_second - q_best >= mu;
}

// Parse the text format; errors name "<source>:<line>:<field>".
gnss::Result<DifferenceTestTable> parse_difference_table(std::string_view text,
                                                         std::string_view source);
// Format as text (shortest round-trip decimal form: parse(format(t)) == t exactly).
std::string format_difference_table(const DifferenceTestTable& table,
                                    std::string_view header_comment = {});

// The table compiled into the library (aperture_table_default.inc, P̄_F = 0.001).
const DifferenceTestTable& default_difference_table();

// Generation parameters of the compiled-in table (for reproduction tests).
struct DefaultTableProvenance {
  unsigned long long seed;
  int n_geometries;
  int samples_per_geometry;
  double confidence_z;
};
DefaultTableProvenance default_difference_table_provenance();

}  // namespace ldrn::rtk
