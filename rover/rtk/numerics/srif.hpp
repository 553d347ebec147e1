#pragma once
// Square-root information filter (SRIF) over Eigen, with the mixed real/integer operations the
// RTK engine needs (Bierman 1977, "Factorization Methods for Discrete Sequential Estimation";
// Psiaki & Mohiuddin 2007 / Psiaki 2010 for the mixed real-integer use).
//
// State information: an upper-triangular R (n×n) and z (n) with the data equation
//   R x = z − w,   w ~ N(0, I),   so  P⁻¹ = Rᵀ R,  x̂ = R⁻¹ z.
// R may be singular (diffuse directions): estimate()/covariance() then return nullopt.
//
// All updates stack data equations and re-triangularise them with Householder QR (orthogonal
// transforms keep the least-squares cost ‖A x − b‖² unchanged):
//   measurement update   [R; H] x = [z; y]                  → [R⁺; 0] x = [z⁺; e]
//   time update          x⁺ = F x + G w,  w ~ N(0, Q_w),  Q_w = S Sᵀ,  R_w = S⁻¹
//                        [R_w 0; −R F⁻¹G  R F⁻¹] [w; x⁺] = [0; z] → keep the x⁺ block
// Measurement rows must be whitened (unit-variance, uncorrelated noise): use whiten().
//
// Mixed real/integer solve (RTK, one epoch; N = new diffuse float ambiguities):
//   rows  [R_x 0 | z_x]  (prior on x)  and  [H_x H_N | y]  (whitened DD code and carrier),
//   columns ordered [x, N | rhs] and triangularised:
//     [ R11 R12 | c1 ]      R22 (n_N×n_N) is the marginal square-root information of N:
//     [  0  R22 | c2 ]      Q_N̂⁻¹ = R22ᵀ R22,  N̂ = R22⁻¹ c2;
//     [  0   0  | e  ]      x̂ = R11⁻¹ (c1 − R12 N̂);  χ² = e² (see below).
//   Conditioning on N = n:  R11 x = c1 − R12 n   (sqrt information of x | N = n), i.e.
//     x̌ = x̂ − Q_xN Q_N⁻¹ (N̂ − n),  cov = Q_x − Q_xN Q_N⁻¹ Q_Nx = R11⁻¹ R11⁻ᵀ.
//   Marginalising N: re-triangularise the rows [R12 R11 | c1; R22 0 | c2] with columns ordered
//     [N, x | rhs]; the lower-right block is the marginal sqrt information of x.
//   χ² of the float solve: with a full-rank prior and diffuse N this is the normalised
//   innovation squared of the measurements against the prior with N marginalised, with
//   dof = m − n_N (the carrier rows spend their information on N). After fixing,
//   χ²_fixed = χ² + q(n), q(n) = ‖R22 (N̂ − n)‖² = (N̂ − n)ᵀ Q_N̂⁻¹ (N̂ − n).
#include <Eigen/Dense>
#include <optional>

namespace ldrn::rtk {

struct SrifState {
  Eigen::MatrixXd R;  // n×n upper triangular square-root information
  Eigen::VectorXd z;  // n, R x̂ = z
  int dim() const { return static_cast<int>(z.size()); }
  // x̂ = R⁻¹ z; nullopt when R is (numerically) singular.
  std::optional<Eigen::VectorXd> estimate() const;
  // P = R⁻¹ R⁻ᵀ; nullopt when R is (numerically) singular.
  std::optional<Eigen::MatrixXd> covariance() const;
};

// A state with no information (R = 0, z = 0) of dimension n.
SrifState srif_diffuse(int n);
// From mean and covariance (P SPD); nullopt when P is not positive definite.
std::optional<SrifState> srif_from_moments(const Eigen::VectorXd& x, const Eigen::MatrixXd& P);
// Append n_new diffuse parameters (zero information) after the existing ones.
SrifState augment_diffuse(const SrifState& s, int n_new);

// Whitened measurement rows: H_w x = y_w + v, v ~ N(0, I).
struct WhitenedRows {
  Eigen::MatrixXd H;
  Eigen::VectorXd y;
};
// With measurement covariance C = S Sᵀ (Cholesky): H_w = S⁻¹ H, y_w = S⁻¹ y.
// nullopt when C is not positive definite or shapes disagree.
std::optional<WhitenedRows> whiten(const Eigen::MatrixXd& H, const Eigen::VectorXd& y,
                                   const Eigen::MatrixXd& C);

// Upper-triangular factor T (cols×cols) with Tᵀ T = Aᵀ A by Householder QR; zero rows are
// appended when A has fewer rows than columns.
Eigen::MatrixXd triangularize(const Eigen::MatrixXd& A);

// Time update with G = I (Q full rank, n×n). nullopt when F is singular or Q not SPD.
std::optional<SrifState> time_update(const SrifState& s, const Eigen::MatrixXd& F,
                                     const Eigen::MatrixXd& Q);
// Time update x⁺ = F x + G w, w ~ N(0, Q_w) (G n×k, Q_w k×k SPD).
std::optional<SrifState> time_update(const SrifState& s, const Eigen::MatrixXd& F,
                                     const Eigen::MatrixXd& G, const Eigen::MatrixXd& Q_w);

struct MeasurementUpdate {
  SrifState posterior;
  // Residual sum of squares of the stacked system. With a full-rank prior it equals the
  // normalised innovation squared  νᵀ (H P Hᵀ + I)⁻¹ ν,  ν = y − H x̂⁻.
  double chi2 = 0.0;
  int dof = 0;  // m + rank(R⁻) − rank(R⁺)
};
// Measurement update with whitened rows (H_w m×n, y_w m).
MeasurementUpdate measurement_update(const SrifState& prior, const Eigen::MatrixXd& H_w,
                                     const Eigen::VectorXd& y_w);
// Normalised innovation squared of whitened measurements against the prior (same as
// measurement_update(...).chi2, without keeping the posterior).
double innovation_nis(const SrifState& prior, const Eigen::MatrixXd& H_w,
                      const Eigen::VectorXd& y_w);
// Post-fit residual chi-square ‖H_w x − y_w‖² at a given state estimate.
double postfit_chi2(const Eigen::MatrixXd& H_w, const Eigen::VectorXd& y_w,
                    const Eigen::VectorXd& x);

// One-epoch mixed real/integer solve (see the header comment for the algebra).
struct MixedSolve {
  int n_x = 0;
  int n_n = 0;
  Eigen::MatrixXd T;        // (n_x+n_n+1)² triangular factor, columns [x, N | rhs]
  Eigen::VectorXd x_float;  // x̂ (n_x)
  Eigen::VectorXd n_float;  // N̂ (n_n), cycles if H_N is in cycles
  Eigen::MatrixXd R_n;      // n_n×n_n upper: marginal sqrt information of N (Q_N̂⁻¹ = R_nᵀ R_n)
  Eigen::VectorXd z_n;      // R_n N̂ = z_n
  double chi2 = 0.0;        // residual sum of squares (float-level NIS, see above)
  int dof = 0;              // rows − (n_x + n_n) with the prior's rank counted as rows
  bool ok = false;          // false when x or N is not (numerically) determined
};
// prior: n_x-dimensional state; Hx (m×n_x), Hn (m×n_n), y (m) already whitened.
MixedSolve solve_mixed(const SrifState& prior, const Eigen::MatrixXd& Hx,
                       const Eigen::MatrixXd& Hn, const Eigen::VectorXd& y);

// q(n) = (N̂ − n)ᵀ Q_N̂⁻¹ (N̂ − n) = ‖z_n − R_n n‖².
double ambiguity_cost(const MixedSolve& ms, const Eigen::VectorXd& n_fixed);

// Real states conditioned on N = n_fixed, as sqrt information (R11 x = c1 − R12 n).
// nullopt when ms is not ok or the size of n_fixed is wrong.
std::optional<SrifState> condition_on(const MixedSolve& ms, const Eigen::VectorXd& n_fixed);
// χ² of the fixed solution: ms.chi2 + ambiguity_cost(ms, n_fixed).
double fixed_chi2(const MixedSolve& ms, const Eigen::VectorXd& n_fixed);
// Real states with N marginalised (the float solution carried to the next epoch).
SrifState marginalize(const MixedSolve& ms);

}  // namespace ldrn::rtk
