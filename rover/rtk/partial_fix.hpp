#pragma once
// Fix validation and partial ambiguity fixing (issue 11, beyond the paper; engine.hpp "Partial
// fixing", RtkOptions::partial_fix).
//
// Every candidate fix, of the full ambiguity set or of a subset, passes the same three tests on
// its own ambiguity vector b (dimension k, float b̂ with marginal square-root information R_b):
//   ILS (LAMBDA):   b̌₁ = argmin q(b), q(b) = ‖R_b (b̂ − b)‖², b̌₂ the second best;
//   difference:     q(b̌₂) − q(b̌₁) ≥ μ(k, P_f,B(k))  (aperture.hpp, fixed failure rate P̄_F), with
//                   P_f,B(k) = 1 − Π_i erf(1 / (2√(2 D_i))) of b's own decorrelated model (lambda.hpp);
//   fit:            q(b̌₁) ≤ fit_threshold(k)   (0 = off);
//   precision:      √λ_max(C_r | b = b̌₁) ≤ sigma_max_m   (0 = off; options.hpp fix_radius_m), with
//                   C_r the position covariance conditioned on the fixed b (the free ambiguities
//                   marginalised).
//
// A subset is a set of integer linear combinations of the DD ambiguities N (n of them): a new
// integer basis b = A N, A unimodular (integer, |det A| = 1, integer inverse A⁻¹), of which the
// LAST k are fixed and the first n − k stay float. The float solve's triangular factor T over
// [x, N | rhs] is rewritten over [b_free, x, b_fix | rhs] (N = A⁻¹ b: the N columns times A⁻¹, the
// b_free columns moved first) and re-triangularised by Householder QR; dropping the b_free rows
// marginalises b_free, leaving the square-root information of [x; b_fix] (subset_solve). Its
// lower-right block is the marginal of b_fix (for ILS and the difference test) and
// R_xx x = c_x − R_x,fix b̌ is x conditioned on b_fix = b̌ (condition_on).
//
// Subsets tried (partial_fix), nested, largest first, each k from n − 1 down to min_dim, the
// order depending on the model only (never on the float values, so every test keeps its
// false-alarm meaning):
//   kLambda  (Teunissen's partial ambiguity resolution): b = z = Zᵀ N, the LAMBDA-decorrelated
//            ambiguities, Q_z = Lᵀ diag(D) L with the small conditional variances last; the subset
//            of size k is z_{n−k..n−1}, whose own model is the trailing block of L and D, so
//            P_f,B(k) = 1 − Π_{i ≥ n−k} erf(1/(2√(2 D_i))) decreases as k shrinks. Subsets whose
//            P_f,B is beyond the difference-test table (μ = ∞) are skipped without a trial; the
//            search stops after the largest subset with P_f,B(k) ≤ P̄_F (μ = 0: that subset's
//            bootstrapped success rate is already ≥ 1 − P̄_F, Teunissen's choice; a smaller one
//            would only fix less).
//   kScore   the DD ambiguities themselves (A a permutation), dropping the lowest quality score
//            first (C/N0, lock, elevation: double_difference.hpp quality_score); the search stops
//            at the first subset with P_f,B ≤ P̄_F.
// The first subset that passes all three tests is the fix.
#include <Eigen/Core>
#include <functional>
#include <optional>
#include <utility>
#include <vector>

#include "rover/rtk/numerics/aperture.hpp"
#include "rover/rtk/numerics/lambda.hpp"
#include "rover/rtk/numerics/srif.hpp"
#include "rover/rtk/options.hpp"

namespace ldrn::rtk {

// The float solve reduced to [x; b_fix], b = A N, the first n − k of b marginalised.
struct SubsetSolve {
  MixedSolve ms;          // n_x real states and the k fixed-candidate ambiguities b_fix
  Eigen::MatrixXd A_fix;  // k × n: b_fix = A_fix N (the last k rows of A)
  Eigen::MatrixXd A_inv;  // n × n: N = A_inv b, b = [b_free; b_fix]
};
// nullopt when ms is not ok, the shapes disagree, k ∉ [1, n] or the reduced system is singular.
std::optional<SubsetSolve> subset_solve(const MixedSolve& ms, const Eigen::MatrixXd& A, const Eigen::MatrixXd& A_inv,
                                        int k);

struct FixTests {
  const DifferenceTestTable* table = nullptr;  // the difference test's μ(n, P_f,B)
  std::function<double(int)> fit_threshold;    // q(b̌₁) above this refuses (0 or empty = off), by dimension
  double sigma_max_m = 0;                      // precision check (0 = off)
  int min_dim = 1;                             // fewest ambiguities of a fix (min_ambiguities_to_fix)
  double pf_bar = 0.001;                       // P̄_F: where the subset search stops (kLambda, kScore)
  // When set, replaces the integer-fit test: given ň₁ it returns (statistic, threshold), and a
  // statistic above the threshold refuses (fit_rejected). The engine's current-epoch fit of a fix
  // on carried ambiguities (RtkOptions::persist_epoch_fit_test). Empty: q(ň₁) ≤ fit_threshold(k).
  std::function<std::pair<double, double>(const Eigen::VectorXd&)> fit_override;
};

// One validated (or refused) integer candidate of one ambiguity set.
struct FixTrial {
  bool accepted = false;
  int dim = 0;
  bool ils_ran = false;   // the ILS ran (dimension ≥ min_dim, model factorised): q1 … fit_threshold are set
  double q1 = 0, q2 = 0, mu = 0, pf_ils = 1.0;
  double fit_threshold = 0;
  double fit_stat = 0;    // the fit test's statistic: q(ň₁), or fit_override's
  bool fit_rejected = false, precision_rejected = false, extra_rejected = false;
  bool precision_checked = false;
  double sigma_m = 0;     // √λ_max of the conditioned position covariance (precision_checked)
  Eigen::VectorXd n;      // the integers b̌₁ (accepted only)
  Eigen::VectorXd best;   // the ILS best integers (ils_ran), accepted or not
};
// The three tests on all ambiguities of ms (a full-set solve or SubsetSolve::ms). `extra`, when
// given, runs after the difference test and before the precision check (the engine's carrier
// geometry check); false refuses (extra_rejected).
FixTrial test_fix(const MixedSolve& ms, const FixTests& t, const std::function<bool()>& extra = {});

struct PartialFixResult {
  bool accepted = false;
  int trials = 0;                 // subsets tested (ILS + tests run)
  FixTrial trial;                 // the accepted subset's, else the last tested
  std::optional<SubsetSolve> sub; // the accepted subset's solve
};
// The subset search of the header on the float solve ms (its n ambiguities; score[j] the quality
// score of ambiguity j, used by kScore). kOff, or n ≤ min_dim: nothing tried.
PartialFixResult partial_fix(const MixedSolve& ms, PartialFix mode, const std::vector<double>& score,
                             const FixTests& t);

// The DD ambiguities a fixed subset determines: N = A_inv b, N_j is an integer function of b_fix
// alone when row j of A_inv has no entry in the b_free columns. determined[j] says so; n_cyc[j]
// is its value (0 where not determined).
struct DeterminedAmbiguities {
  std::vector<bool> determined;
  Eigen::VectorXd n_cyc;
};
DeterminedAmbiguities determined_ambiguities(const SubsetSolve& s, const Eigen::VectorXd& b_fix);

}  // namespace ldrn::rtk
