#include "rover/rtk/numerics/srif.hpp"

#include <algorithm>
#include <cmath>

namespace ldrn::rtk {
namespace {

constexpr double kRelSingularTol = 1e-13;  // |R(i,i)| below this × max|R| counts as zero

double max_abs(const Eigen::MatrixXd& m) { return m.size() == 0 ? 0.0 : m.cwiseAbs().maxCoeff(); }

// Upper-triangular R is invertible (numerically): every |R(i,i)| > tol · max|R|.
bool triangular_invertible(const Eigen::MatrixXd& R) {
  if (R.rows() == 0) return true;
  const double scale = max_abs(R);
  if (!(scale > 0.0) || !R.allFinite()) return false;
  for (int i = 0; i < R.rows(); ++i)
    if (!(std::abs(R(i, i)) > kRelSingularTol * scale)) return false;
  return true;
}

int triangular_rank(const Eigen::MatrixXd& R) {
  const double scale = max_abs(R);
  if (!(scale > 0.0)) return 0;
  int r = 0;
  for (int i = 0; i < R.rows(); ++i)
    if (std::abs(R(i, i)) > kRelSingularTol * scale) ++r;
  return r;
}

}  // namespace

std::optional<Eigen::VectorXd> SrifState::estimate() const {
  if (!triangular_invertible(R)) return std::nullopt;
  return Eigen::VectorXd(R.triangularView<Eigen::Upper>().solve(z));
}

std::optional<Eigen::MatrixXd> SrifState::covariance() const {
  if (!triangular_invertible(R)) return std::nullopt;
  const int n = dim();
  const Eigen::MatrixXd U =
      R.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(n, n));
  return Eigen::MatrixXd(U * U.transpose());
}

SrifState srif_diffuse(int n) {
  return SrifState{Eigen::MatrixXd::Zero(n, n), Eigen::VectorXd::Zero(n)};
}

std::optional<SrifState> srif_from_moments(const Eigen::VectorXd& x, const Eigen::MatrixXd& P) {
  const auto n = x.size();
  if (P.rows() != n || P.cols() != n || !P.allFinite() || !x.allFinite()) return std::nullopt;
  Eigen::LLT<Eigen::MatrixXd> llt(P);
  if (llt.info() != Eigen::Success) return std::nullopt;
  // L⁻¹ x = L⁻¹ x̂ − v with cov(v) = I; re-triangularise the lower-triangular L⁻¹.
  Eigen::MatrixXd A(n, n + 1);
  A.leftCols(n) = llt.matrixL().solve(Eigen::MatrixXd::Identity(n, n));
  A.col(n) = A.leftCols(n) * x;
  const Eigen::MatrixXd T = triangularize(A);
  return SrifState{T.topLeftCorner(n, n), T.col(n).head(n)};
}

SrifState augment_diffuse(const SrifState& s, int n_new) {
  const int n = s.dim();
  SrifState out = srif_diffuse(n + n_new);
  out.R.topLeftCorner(n, n) = s.R;
  out.z.head(n) = s.z;
  return out;
}

std::optional<WhitenedRows> whiten(const Eigen::MatrixXd& H, const Eigen::VectorXd& y,
                                   const Eigen::MatrixXd& C) {
  const auto m = y.size();
  if (H.rows() != m || C.rows() != m || C.cols() != m || !C.allFinite()) return std::nullopt;
  Eigen::LLT<Eigen::MatrixXd> llt(C);
  if (llt.info() != Eigen::Success) return std::nullopt;
  WhitenedRows w;
  w.H = llt.matrixL().solve(H);
  w.y = llt.matrixL().solve(y);
  return w;
}

Eigen::MatrixXd triangularize(const Eigen::MatrixXd& A) {
  const auto c = A.cols();
  Eigen::MatrixXd B(std::max(A.rows(), c), c);
  B.topRows(A.rows()) = A;
  if (A.rows() < c) B.bottomRows(c - A.rows()).setZero();
  if (c == 0) return Eigen::MatrixXd(0, 0);
  Eigen::HouseholderQR<Eigen::Ref<Eigen::MatrixXd>> qr(B);  // in place
  return B.topRows(c).triangularView<Eigen::Upper>();
}

std::optional<SrifState> time_update(const SrifState& s, const Eigen::MatrixXd& F,
                                     const Eigen::MatrixXd& Q) {
  return time_update(s, F, Eigen::MatrixXd::Identity(s.dim(), s.dim()), Q);
}

std::optional<SrifState> time_update(const SrifState& s, const Eigen::MatrixXd& F,
                                     const Eigen::MatrixXd& G, const Eigen::MatrixXd& Q_w) {
  const int n = s.dim();
  const auto k = Q_w.rows();
  if (F.rows() != n || F.cols() != n || G.rows() != n || G.cols() != k || Q_w.cols() != k)
    return std::nullopt;
  Eigen::FullPivLU<Eigen::MatrixXd> lu_t(F.transpose());
  if (!lu_t.isInvertible()) return std::nullopt;
  Eigen::LLT<Eigen::MatrixXd> llt(Q_w);
  if (llt.info() != Eigen::Success) return std::nullopt;
  // A = R F⁻¹ = (F⁻ᵀ Rᵀ)ᵀ.
  const Eigen::MatrixXd A = lu_t.solve(s.R.transpose()).transpose();
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(k + n, k + n + 1);
  M.topLeftCorner(k, k) = llt.matrixL().solve(Eigen::MatrixXd::Identity(k, k));  // R_w = S⁻¹
  M.block(k, 0, n, k) = -A * G;
  M.block(k, k, n, n) = A;
  M.block(k, k + n, n, 1) = s.z;
  const Eigen::MatrixXd T = triangularize(M);
  return SrifState{T.block(k, k, n, n), T.block(k, k + n, n, 1)};
}

MeasurementUpdate measurement_update(const SrifState& prior, const Eigen::MatrixXd& H_w,
                                     const Eigen::VectorXd& y_w) {
  const int n = prior.dim();
  const auto m = y_w.size();
  Eigen::MatrixXd M(n + m, n + 1);
  M.topLeftCorner(n, n) = prior.R;
  M.block(0, n, n, 1) = prior.z;
  M.bottomLeftCorner(m, n) = H_w;
  M.block(n, n, m, 1) = y_w;
  const Eigen::MatrixXd T = triangularize(M);
  MeasurementUpdate u;
  u.posterior = SrifState{T.topLeftCorner(n, n), T.col(n).head(n)};
  u.chi2 = T(n, n) * T(n, n);
  u.dof = static_cast<int>(m) + triangular_rank(prior.R) - triangular_rank(u.posterior.R);
  return u;
}

double innovation_nis(const SrifState& prior, const Eigen::MatrixXd& H_w,
                      const Eigen::VectorXd& y_w) {
  return measurement_update(prior, H_w, y_w).chi2;
}

double postfit_chi2(const Eigen::MatrixXd& H_w, const Eigen::VectorXd& y_w,
                    const Eigen::VectorXd& x) {
  return (H_w * x - y_w).squaredNorm();
}

MixedSolve solve_mixed(const SrifState& prior, const Eigen::MatrixXd& Hx,
                       const Eigen::MatrixXd& Hn, const Eigen::VectorXd& y) {
  MixedSolve ms;
  const int nx = prior.dim();
  const auto nn = Hn.cols();
  const auto m = y.size();
  ms.n_x = nx;
  ms.n_n = static_cast<int>(nn);
  if (Hx.rows() != m || Hn.rows() != m || Hx.cols() != nx) return ms;
  const auto nt = nx + nn;
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(nx + m, nt + 1);
  M.topLeftCorner(nx, nx) = prior.R;
  M.block(0, nt, nx, 1) = prior.z;
  M.block(nx, 0, m, nx) = Hx;
  M.block(nx, nx, m, nn) = Hn;
  M.block(nx, nt, m, 1) = y;
  ms.T = triangularize(M);
  ms.R_n = ms.T.block(nx, nx, nn, nn);
  ms.z_n = ms.T.block(nx, nt, nn, 1);
  ms.chi2 = ms.T(nt, nt) * ms.T(nt, nt);
  ms.dof = triangular_rank(prior.R) + static_cast<int>(m) - static_cast<int>(nt);
  const Eigen::MatrixXd Rt = ms.T.topLeftCorner(nt, nt);
  if (!triangular_invertible(Rt)) return ms;
  const Eigen::VectorXd sol = Rt.triangularView<Eigen::Upper>().solve(ms.T.col(nt).head(nt));
  ms.x_float = sol.head(nx);
  ms.n_float = sol.tail(nn);
  ms.ok = sol.allFinite();
  return ms;
}

double ambiguity_cost(const MixedSolve& ms, const Eigen::VectorXd& n_fixed) {
  return (ms.z_n - ms.R_n * n_fixed).squaredNorm();
}

std::optional<SrifState> condition_on(const MixedSolve& ms, const Eigen::VectorXd& n_fixed) {
  if (!ms.ok || n_fixed.size() != ms.n_n) return std::nullopt;
  const int nx = ms.n_x;
  const int nt = ms.n_x + ms.n_n;
  SrifState s;
  s.R = ms.T.topLeftCorner(nx, nx);
  s.z = ms.T.block(0, nt, nx, 1) - ms.T.block(0, nx, nx, ms.n_n) * n_fixed;
  return s;
}

double fixed_chi2(const MixedSolve& ms, const Eigen::VectorXd& n_fixed) {
  return ms.chi2 + ambiguity_cost(ms, n_fixed);
}

SrifState marginalize(const MixedSolve& ms) {
  const int nx = ms.n_x;
  const int nn = ms.n_n;
  const int nt = nx + nn;
  // Rows of the triangular system with columns reordered to [N, x | rhs].
  Eigen::MatrixXd M(nt, nt + 1);
  M.leftCols(nn) = ms.T.block(0, nx, nt, nn);
  M.middleCols(nn, nx) = ms.T.block(0, 0, nt, nx);
  M.col(nt) = ms.T.block(0, nt, nt, 1);
  const Eigen::MatrixXd T = triangularize(M);
  return SrifState{T.block(nn, nn, nx, nx), T.block(nn, nt, nx, 1)};
}

}  // namespace ldrn::rtk
