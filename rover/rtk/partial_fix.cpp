#include "rover/rtk/partial_fix.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <tuple>

#include "rover/rtk/engine.hpp"  // position_sigma_max_m

namespace ldrn::rtk {

std::string to_string(PartialFix p) {
  switch (p) {
    case PartialFix::kOff: return "off";
    case PartialFix::kLambda: return "lambda";
    case PartialFix::kScore: return "score";
  }
  return "?";
}

namespace {
bool upper_invertible(const Eigen::MatrixXd& R) {
  if (R.rows() == 0) return true;
  if (!R.allFinite()) return false;
  const double scale = R.cwiseAbs().maxCoeff();
  if (!(scale > 0.0)) return false;
  for (long i = 0; i < R.rows(); ++i)
    if (!(std::abs(R(i, i)) > 1e-13 * scale)) return false;
  return true;
}
}  // namespace

std::optional<SubsetSolve> subset_solve(const MixedSolve& ms, const Eigen::MatrixXd& A, const Eigen::MatrixXd& A_inv,
                                        int k) {
  const int nx = ms.n_x, n = ms.n_n, nt = nx + n;
  if (!ms.ok || n < 1 || k < 1 || k > n || A.rows() != n || A.cols() != n || A_inv.rows() != n || A_inv.cols() != n ||
      ms.T.rows() < nt + 1 || ms.T.cols() < nt + 1)
    return std::nullopt;
  const int nf = n - k;
  // Rows of the float factor over [b_free, x, b_fix | rhs], N = A⁻¹ b.
  const Eigen::MatrixXd TB = ms.T.block(0, nx, nt, n) * A_inv;
  Eigen::MatrixXd M(nt, nt + 1);
  M.leftCols(nf) = TB.leftCols(nf);
  M.middleCols(nf, nx) = ms.T.block(0, 0, nt, nx);
  M.middleCols(nf + nx, k) = TB.rightCols(k);
  M.col(nt) = ms.T.block(0, nt, nt, 1);
  const Eigen::MatrixXd T = triangularize(M);
  // Drop the b_free rows (marginalise b_free); keep the χ² of the float solve.
  const int m = nx + k;
  SubsetSolve s;
  s.A_fix = A.bottomRows(k);
  s.A_inv = A_inv;
  MixedSolve& o = s.ms;
  o.n_x = nx;
  o.n_n = k;
  o.T = Eigen::MatrixXd::Zero(m + 1, m + 1);
  o.T.topLeftCorner(m, m + 1) = T.block(nf, nf, m, m + 1);
  o.T(m, m) = ms.T(nt, nt);
  o.R_n = o.T.block(nx, nx, k, k);
  o.z_n = o.T.block(nx, m, k, 1);
  o.chi2 = ms.chi2;
  o.dof = ms.dof;
  const Eigen::MatrixXd Rt = o.T.topLeftCorner(m, m);
  if (!upper_invertible(Rt)) return std::nullopt;
  const Eigen::VectorXd sol = Rt.triangularView<Eigen::Upper>().solve(o.T.col(m).head(m));
  if (!sol.allFinite()) return std::nullopt;
  o.x_float = sol.head(nx);
  o.n_float = sol.tail(k);
  o.ok = true;
  return s;
}

FixTrial test_fix(const MixedSolve& ms, const FixTests& t, const std::function<bool()>& extra) {
  FixTrial r;
  const int n = ms.n_n;
  r.dim = n;
  if (!ms.ok || n < 1 || n < t.min_dim || !t.table) return r;
  const IlsResult ils = ils_lambda_sqrt_info(ms.n_float, ms.R_n, 2);
  if (!ils.ok) return r;
  r.ils_ran = true;
  r.best = ils.best;
  r.q1 = ils.q_best;
  r.q2 = ils.q_second;
  r.pf_ils = ils.pf_bootstrap;
  r.mu = difference_threshold(*t.table, n, ils.pf_bootstrap);
  r.fit_threshold = t.fit_threshold ? t.fit_threshold(n) : 0.0;
  r.fit_stat = ils.q_best;
  if (t.fit_override) std::tie(r.fit_stat, r.fit_threshold) = t.fit_override(ils.best);
  if (r.fit_threshold > 0 && r.fit_stat > r.fit_threshold) {
    r.fit_rejected = true;
    return r;
  }
  if (!difference_test_accepts(ils.q_best, ils.q_second, r.mu)) return r;
  if (extra && !extra()) {
    r.extra_rejected = true;
    return r;
  }
  if (t.sigma_max_m > 0) {
    const auto c = condition_on(ms, ils.best);
    const auto P = c ? c->covariance() : std::nullopt;
    r.precision_checked = true;
    r.sigma_m = P && P->rows() >= 3 ? position_sigma_max_m(P->topLeftCorner<3, 3>())
                                    : std::numeric_limits<double>::infinity();
    if (!(r.sigma_m <= t.sigma_max_m)) {
      r.precision_rejected = true;
      return r;
    }
  }
  r.n = ils.best;
  r.accepted = true;
  return r;
}

PartialFixResult partial_fix(const MixedSolve& ms, PartialFix mode, const std::vector<double>& score,
                             const FixTests& t) {
  PartialFixResult out;
  const int n = ms.n_n;
  const int kmin = std::max(1, t.min_dim);
  if (mode == PartialFix::kOff || !ms.ok || n <= kmin || !t.table) return out;
  auto trial = [&](const Eigen::MatrixXd& A, const Eigen::MatrixXd& A_inv, int k) {
    auto sub = subset_solve(ms, A, A_inv, k);
    if (!sub) return false;
    ++out.trials;
    out.trial = test_fix(sub->ms, t);
    if (!out.trial.accepted) return false;
    out.accepted = true;
    out.sub = std::move(sub);
    return true;
  };
  if (mode == PartialFix::kLambda) {
    const Reduction red = lambda_reduce_sqrt_info(ms.R_n);
    if (!red.ok) return out;
    const Eigen::MatrixXd A = red.Z.transpose(), A_inv = red.Z_inv.transpose();  // z = Zᵀ N, N = Z⁻ᵀ z
    for (int k = n - 1; k >= kmin; --k) {
      const double pf = 1.0 - bootstrap_success_rate(Eigen::VectorXd(red.D.tail(k)));
      if (!std::isfinite(difference_threshold(*t.table, k, pf))) continue;  // the test cannot accept
      if (trial(A, A_inv, k)) return out;
      if (pf <= t.pf_bar) break;  // Teunissen's subset: smaller ones only fix less
    }
    return out;
  }
  // kScore: drop the lowest-scored DD ambiguities first.
  if (static_cast<int>(score.size()) != n) return out;
  std::vector<int> order(static_cast<size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return score[static_cast<size_t>(a)] < score[static_cast<size_t>(b)]; });
  for (int drop = 1; n - drop >= kmin; ++drop) {
    std::vector<bool> dropped(static_cast<size_t>(n), false);
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
    int r = 0;
    for (int i = 0; i < drop; ++i) {
      dropped[static_cast<size_t>(order[static_cast<size_t>(i)])] = true;
      A(r++, order[static_cast<size_t>(i)]) = 1.0;
    }
    for (int j = 0; j < n; ++j)
      if (!dropped[static_cast<size_t>(j)]) A(r++, j) = 1.0;
    if (trial(A, A.transpose(), n - drop)) return out;
    if (out.trial.ils_ran && out.trial.pf_ils <= t.pf_bar) break;
  }
  return out;
}

DeterminedAmbiguities determined_ambiguities(const SubsetSolve& s, const Eigen::VectorXd& b_fix) {
  DeterminedAmbiguities d;
  const long n = s.A_inv.rows(), k = b_fix.size(), nf = n - k;
  d.determined.assign(static_cast<size_t>(n), false);
  d.n_cyc = Eigen::VectorXd::Zero(n);
  if (k < 1 || nf < 0 || s.A_inv.cols() != n) return d;
  for (long j = 0; j < n; ++j) {
    if (nf > 0 && !s.A_inv.row(j).head(nf).isZero(0.0)) continue;
    d.determined[static_cast<size_t>(j)] = true;
    d.n_cyc(j) = std::round(s.A_inv.row(j).tail(k).dot(b_fix));
  }
  return d;
}

}  // namespace ldrn::rtk
