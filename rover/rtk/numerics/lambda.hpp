#pragma once
// Integer least squares (ILS) by the LAMBDA method.
//
// Problem: given a float ambiguity vector â (cycles, n) with covariance Q (n×n, SPD), find
//   ň = argmin_{n ∈ Zⁿ} q(n),   q(n) = (â − n)ᵀ Q⁻¹ (â − n)
// together with the second-best integer vector (for the aperture/difference test).
//
// References:
//   Teunissen (1995), "The least-squares ambiguity decorrelation adjustment", J. Geodesy 70.
//   de Jonge & Tiberius (1996), "The LAMBDA method for integer ambiguity estimation:
//     implementation aspects", LGR-Series 12, TU Delft  (LᵀDL factorisation, Z-transform).
//   Chang, Yang & Zhou (2005), "MLAMBDA: a modified LAMBDA method", J. Geodesy 79
//     (greedy reduction order; shrinking-ellipsoid depth-first search, Schnorr–Euchner zig-zag).
//
// Reduction (decorrelation): find a unimodular integer Z (|det Z| = 1) such that
//   z = Zᵀ a,   Q_z = Zᵀ Q Z = Lᵀ diag(D) L,
// with L unit lower triangular, |L(i,j)| ≤ 1/2 below the diagonal, and D ordered (as far as the
// Lovász-type swap condition D(k) + L(k+1,k)² D(k+1) ≥ D(k+1) allows) so that the small
// conditional variances come last. D(i) = var(z_i | z_{i+1}, …, z_{n−1}).
// The search then enumerates z from index n−1 down to 0:
//   q(z) = Σ_i (ẑ_{i|i+1..} − z_i)² / D(i),  ẑ_{i|…} = ẑ_i + Σ_{j>i} L(j,i) (z_j − ẑ_{j|…}).
// ILS is invariant under the Z-transform: q is the same in both domains and a = Z⁻ᵀ z.
//
// Failure modes: a non-finite or non-positive-definite Q (relative pivot below ~1e−14), or a
// Z with entries beyond 2⁴⁰ (numerically meaningless), give ok = false; never throws.
// Dimension 0 gives ok = false (nothing to resolve). Cost: reduction O(n³), search typically
// O(n²) per visited node; n ≤ ~40 is the design range.
#include <Eigen/Dense>
#include <vector>

namespace ldrn::rtk {

// Result of the decorrelating reduction of an ambiguity covariance.
struct Reduction {
  Eigen::MatrixXd Z;      // n×n integer-valued, unimodular: z = Zᵀ a
  Eigen::MatrixXd Z_inv;  // n×n integer-valued inverse of Z: a = Z_invᵀ z
  Eigen::MatrixXd L;      // n×n unit lower triangular, Zᵀ Q Z = Lᵀ diag(D) L
  Eigen::VectorXd D;      // n conditional variances (cycles²) of the decorrelated ambiguities
  bool ok = false;
};

// LᵀDL factorisation without decorrelation (Q = Lᵀ diag(D) L, L unit lower triangular).
// ok = false when Q is not (numerically) positive definite. Z = Z_inv = I.
Reduction ltdl(const Eigen::MatrixXd& Q);

// LᵀDL straight from an upper-triangular square-root information matrix R (Q⁻¹ = Rᵀ R), as the
// SRIF produces: Q = R⁻¹R⁻ᵀ, so D(i) = 1/R(i,i)² and Lᵀ = R⁻¹ diag(R(i,i)). No Q is formed.
Reduction ltdl_sqrt_info(const Eigen::MatrixXd& R_upper);

// Decorrelate an existing factorisation in place (integer Gauss transforms + permutations).
void decorrelate(Reduction& red);

// ltdl(Q) followed by decorrelate().
Reduction lambda_reduce(const Eigen::MatrixXd& Q);
// ltdl_sqrt_info(R) followed by decorrelate().
Reduction lambda_reduce_sqrt_info(const Eigen::MatrixXd& R_upper);

// Reusable scratch space for ils_search (avoids allocations in tight loops).
struct SearchWorkspace {
  std::vector<double> dist, zb, z, step, S, L_row;
};

// Candidates of a search, ordered by increasing q.
struct SearchResult {
  Eigen::MatrixXd candidates;  // n×m, column j is the j-th best integer vector (z-domain)
  Eigen::VectorXd q;           // m squared norms q(z_j), ascending
  bool ok = false;             // false on bad input or when the node budget was exhausted
};

// Shrinking-ellipsoid search for the m best integer vectors in the domain where
// Q_z = Lᵀ diag(D) L. z_float is ẑ (n). m ≥ 1. The search visits at most max_nodes nodes.
SearchResult ils_search(const Eigen::MatrixXd& L, const Eigen::VectorXd& D,
                        const Eigen::VectorXd& z_float, int m, SearchWorkspace* ws = nullptr,
                        long max_nodes = 10'000'000);

// Full ILS result in the original ambiguity domain.
struct IlsResult {
  Eigen::VectorXd best;    // ň₁, integer-valued (cycles)
  Eigen::VectorXd second;  // ň₂
  double q_best = 0.0;     // q(ň₁)
  double q_second = 0.0;   // q(ň₂) ≥ q(ň₁)
  std::vector<Eigen::VectorXd> candidates;  // all requested candidates, best first
  std::vector<double> q;                    // their q, ascending
  Reduction reduction;                      // Z, L, D used (reduction.Z is the Z-transform)
  double pf_bootstrap = 1.0;  // 1 − P_s(bootstrap): an upper bound on the ILS failure rate
  bool ok = false;
};

// ILS by LAMBDA. n_candidates is raised to at least 2 (best and second best are always given).
IlsResult ils_lambda(const Eigen::VectorXd& a_float, const Eigen::MatrixXd& Q_a,
                     int n_candidates = 2);
// Same, with the ambiguity block given as upper-triangular square-root information R
// (Q_a⁻¹ = Rᵀ R), e.g. the lower-right block of the SRIF after ordering the columns [x, N].
IlsResult ils_lambda_sqrt_info(const Eigen::VectorXd& a_float, const Eigen::MatrixXd& R_upper,
                               int n_candidates = 2);
// ILS on a ready reduction (e.g. shared across many float vectors).
IlsResult ils_with_reduction(const Eigen::VectorXd& a_float, const Reduction& red,
                             int n_candidates = 2);

// Bootstrapped success rate (Teunissen 1998) of the decorrelated model:
//   P_s,B = Π_i (2 Φ(1 / (2 √D(i))) − 1) = Π_i erf(1 / (2 √(2 D(i)))).
// It is a lower bound of the ILS success rate, so 1 − P_s,B bounds the ILS failure rate.
double bootstrap_success_rate(const Eigen::VectorXd& D);
double bootstrap_success_rate(const Reduction& red);
double ils_failure_rate_bound(const Reduction& red);

}  // namespace ldrn::rtk
