#pragma once
// Monte Carlo simulation behind the fixed-failure-rate difference-test table.
//
// For one cell (dimension n, bootstrapped failure-rate bound P_f,B):
//   1. draw a geometry-like float-ambiguity covariance Q (random_ambiguity_covariance: single-
//      epoch DD code + carrier on 1 or 2 frequencies over a random sky, elevation-weighted,
//      with a random-strength position prior as a propagated RTK state would give);
//   2. decorrelate it (lambda_reduce) and scale it by s so that 1 − P_s,B(s·Q) = P_f,B exactly
//      (the reduction is scale invariant, so only D is scaled);
//   3. draw ẑ ~ N(0, s·Q_z) in the decorrelated domain (the true integer is 0 without loss of
//      generality), run the ILS search for the two best candidates and record
//      (q₂ − q₁, correct = [ž₁ = 0]).
// fixed_failure_rate_mu() then picks the smallest μ with #(wrong ∧ q₂−q₁ ≥ μ) ≤ k, where
// k = ⌊P̄_F·N − z·√(P̄_F·N)⌋ (≥ 0): the allowed count is lowered by z Poisson standard deviations
// so that the tabulated μ meets P̄_F with one-sided confidence ≈ Φ(z) despite the Monte Carlo
// noise (z = 0 gives the plain empirical quantile, whose true P_F scatters around P̄_F).
// Randomness: std::mt19937_64 (its output sequence is fixed by the C++ standard) with our own
// uniform/normal transforms, so tables are reproducible across standard libraries.
#include <Eigen/Dense>
#include <cstdint>
#include <functional>
#include <random>
#include <vector>

#include "rover/rtk/numerics/aperture.hpp"

namespace ldrn::rtk {

class SimRng {
 public:
  explicit SimRng(std::uint64_t seed) : eng_(seed) {}
  double uniform();  // (0, 1)
  double normal();   // N(0, 1), Box–Muller
 private:
  std::mt19937_64 eng_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

// Seed of one table cell, derived from the table seed, the dimension and the bin index.
std::uint64_t cell_seed(std::uint64_t seed, int dim, int bin);

// A random SPD geometry-like float-ambiguity covariance (cycles²) of dimension dim ≥ 1.
Eigen::MatrixXd random_ambiguity_covariance(int dim, SimRng& rng);

struct DifferenceSample {
  double diff;   // q₂ − q₁ ≥ 0
  bool correct;  // ILS solution equals the truth
};

struct CellOptions {
  int dim = 1;
  double pf_ils = 0.01;  // bootstrapped failure-rate bound to scale each Q to
  int n_geometries = 100;
  int samples_per_geometry = 500;
  std::uint64_t seed = 1;
};
std::vector<DifferenceSample> simulate_difference_cell(const CellOptions& opt);

// Smallest μ whose accepted-and-wrong count is ≤ k (see above; 0 if the ILS failures fit).
double fixed_failure_rate_mu(const std::vector<DifferenceSample>& samples, double target_pf,
                             double confidence_z = 0.0);

struct ApertureRates {
  double p_success = 0.0;    // accepted and correct
  double p_fail = 0.0;       // accepted and wrong
  double p_undecided = 0.0;  // rejected
};
ApertureRates evaluate_difference_threshold(const std::vector<DifferenceSample>& samples,
                                            double mu);

struct TableOptions {
  double target_pf = 0.001;
  std::vector<int> dims;
  std::vector<double> pf_bins;
  int n_geometries = 100;
  int samples_per_geometry = 500;
  std::uint64_t seed = 1;
  double confidence_z = 1.2816;  // one-sided ≈ 90 %
  std::function<void(int dim, double pf_bin, double mu)> on_cell;  // progress (optional)
};
// Builds the table cell by cell (cell_seed per cell, so any subset of dims reproduces the same
// rows). Each row is then made non-decreasing in P_f,B (running maximum), and μ = 0 wherever
// the bin is at or below the target.
DifferenceTestTable build_difference_table(const TableOptions& opt);

}  // namespace ldrn::rtk
