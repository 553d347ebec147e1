#include "rover/rtk/numerics/lambda.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace ldrn::rtk {
namespace {

constexpr double kRelPivotTol = 1e-14;   // smallest admissible pivot relative to the largest
constexpr double kMaxZEntry = 1099511627776.0;  // 2^40
constexpr double kSwapTol = 1e-12;       // relative decrease required for a permutation

bool all_finite(const Eigen::MatrixXd& m) { return m.allFinite(); }

Reduction failed(int n) {
  Reduction r;
  r.Z = Eigen::MatrixXd::Identity(n, n);
  r.Z_inv = r.Z;
  r.L = r.Z;
  r.D = Eigen::VectorXd::Zero(n);
  r.ok = false;
  return r;
}

// The decorrelation works on L (column-major, as Reduction holds it), Z and Zᵀ⁻¹ =: W (Z_inv
// transposed, so that its row operations are column operations on contiguous memory). Z and W are
// integer-valued (|entries| ≤ 2^40 < 2^53, else the reduction fails): their updates are exact.
//
// Integer Gauss transformation on column j with row i (i > j): makes |L(i,j)| ≤ 1/2.
//   Z ← Z G, G = I − μ e_i e_jᵀ;  L ← L G;  Z⁻¹ ← G⁻¹ Z⁻¹ (row i += μ row j, i.e. W col i += μ W col j).
// y ← y + a x over n entries (distinct columns), two at a time (one SSE2 operation each pair);
// every entry is y_k + a·x_k rounded once per operation, whatever the grouping.
void axpy(double* __restrict y, const double* __restrict x, double a, int n) {
  int k = 0;
  for (; k + 1 < n; k += 2) {
    y[k] += a * x[k];
    y[k + 1] += a * x[k + 1];
  }
  if (k < n) y[k] += a * x[k];
}
void axmy(double* __restrict y, const double* __restrict x, double a, int n) {  // y ← y − a x
  int k = 0;
  for (; k + 1 < n; k += 2) {
    y[k] -= a * x[k];
    y[k + 1] -= a * x[k + 1];
  }
  if (k < n) y[k] -= a * x[k];
}

void gauss(Reduction& r, Eigen::MatrixXd& W, int i, int j) {
  const int n = static_cast<int>(r.D.size());
  const double lij = r.L(i, j);
  if (std::abs(lij) < 0.5) return;  // round(lij) = 0 (half away from zero)
  const double mu = std::round(lij);
  axmy(r.L.col(j).data() + i, r.L.col(i).data() + i, mu, n - i);
  axmy(r.Z.col(j).data(), r.Z.col(i).data(), mu, n);
  axpy(W.col(i).data(), W.col(j).data(), mu, n);
}

// Swap of z_j and z_{j+1} with the LᵀDL factors updated (de Jonge & Tiberius 1996, §3.4).
void permute(Reduction& r, Eigen::MatrixXd& W, int j, double del) {
  const int n = static_cast<int>(r.D.size());
  const double l = r.L(j + 1, j);
  const double eta = r.D(j) / del;
  const double lam = r.D(j + 1) * l / del;
  r.D(j) = eta * r.D(j + 1);
  r.D(j + 1) = del;
  for (int k = 0; k < j; ++k) {
    const double a0 = r.L(j, k);
    const double a1 = r.L(j + 1, k);
    r.L(j, k) = -l * a0 + a1;
    r.L(j + 1, k) = eta * a0 + lam * a1;
  }
  r.L(j + 1, j) = lam;
  r.L.col(j).tail(n - j - 2).swap(r.L.col(j + 1).tail(n - j - 2));
  r.Z.col(j).swap(r.Z.col(j + 1));
  W.col(j).swap(W.col(j + 1));
}

}  // namespace

Reduction ltdl(const Eigen::MatrixXd& Q) {
  const int n = static_cast<int>(Q.rows());
  if (Q.cols() != n || !all_finite(Q)) return failed(n);
  Reduction r = failed(n);
  if (n == 0) {
    r.ok = true;
    return r;
  }
  Eigen::MatrixXd A = Q;
  const double scale = Q.diagonal().cwiseAbs().maxCoeff();
  if (!(scale > 0.0)) return failed(n);
  for (int i = n - 1; i >= 0; --i) {
    const double d = A(i, i);
    if (!(d > kRelPivotTol * scale) || !std::isfinite(d)) return failed(n);
    r.D(i) = d;
    for (int j = 0; j < i; ++j) r.L(i, j) = A(i, j) / d;
    // Subtract d l lᵀ from the leading i×i block (lower triangle).
    for (int j = 0; j < i; ++j) {
      const double lij = r.L(i, j) * d;
      for (int k = j; k < i; ++k) A(k, j) -= r.L(i, k) * lij;
    }
    // Keep the (unused) upper triangle consistent for clarity: not needed by the algorithm.
  }
  r.ok = true;
  return r;
}

Reduction ltdl_sqrt_info(const Eigen::MatrixXd& R_upper) {
  const int n = static_cast<int>(R_upper.rows());
  if (R_upper.cols() != n || !all_finite(R_upper)) return failed(n);
  Reduction r = failed(n);
  if (n == 0) {
    r.ok = true;
    return r;
  }
  const Eigen::VectorXd diag = R_upper.diagonal();
  const double scale = R_upper.triangularView<Eigen::Upper>().toDenseMatrix().cwiseAbs().maxCoeff();
  if (!(scale > 0.0)) return failed(n);
  // Pivots of Q are 1/R(i,i)²: require |R(i,i)| ≥ √tol · scale.
  for (int i = 0; i < n; ++i)
    if (!(std::abs(diag(i)) > std::sqrt(kRelPivotTol) * scale)) return failed(n);
  const Eigen::MatrixXd U = R_upper.triangularView<Eigen::Upper>().solve(
      Eigen::MatrixXd::Identity(n, n));          // U = R⁻¹, upper
  const Eigen::MatrixXd Lt = U * diag.asDiagonal();  // unit upper
  r.L = Lt.transpose().triangularView<Eigen::Lower>();
  for (int i = 0; i < n; ++i) {
    r.L(i, i) = 1.0;
    r.D(i) = 1.0 / (diag(i) * diag(i));
  }
  if (!r.L.allFinite() || !r.D.allFinite()) return failed(n);
  r.ok = true;
  return r;
}

void decorrelate(Reduction& r) {
  if (!r.ok) return;
  const int n = static_cast<int>(r.D.size());
  if (n < 2) return;
  int j = n - 2;
  int k = n - 2;
  long guard = 0;
  const long guard_max = 100L * n * n * n + 1000;
  Eigen::MatrixXd W = r.Z_inv.transpose();
  while (j >= 0) {
    if (++guard > guard_max) {
      r.Z_inv = W.transpose();
      r.ok = false;
      return;
    }
    if (j <= k)
      for (int i = j + 1; i < n; ++i) gauss(r, W, i, j);
    const double l = r.L(j + 1, j);
    const double del = r.D(j) + l * l * r.D(j + 1);
    if (del < r.D(j + 1) * (1.0 - kSwapTol)) {
      permute(r, W, j, del);
      k = j;
      j = n - 2;
    } else {
      --j;
    }
  }
  r.Z_inv = W.transpose();
  if (r.Z.cwiseAbs().maxCoeff() > kMaxZEntry || r.Z_inv.cwiseAbs().maxCoeff() > kMaxZEntry ||
      !r.D.allFinite() || r.D.minCoeff() <= 0.0)
    r.ok = false;
}

Reduction lambda_reduce(const Eigen::MatrixXd& Q) {
  Reduction r = ltdl(Q);
  decorrelate(r);
  return r;
}

Reduction lambda_reduce_sqrt_info(const Eigen::MatrixXd& R_upper) {
  Reduction r = ltdl_sqrt_info(R_upper);
  decorrelate(r);
  return r;
}

SearchResult ils_search(const Eigen::MatrixXd& L, const Eigen::VectorXd& D,
                        const Eigen::VectorXd& z_float, int m, SearchWorkspace* ws_in,
                        long max_nodes) {
  SearchResult res;
  const int n = static_cast<int>(D.size());
  if (m < 1 || n < 1 || L.rows() != n || L.cols() != n || z_float.size() != n ||
      !z_float.allFinite() || !(D.minCoeff() > 0.0))
    return res;
  SearchWorkspace local;
  SearchWorkspace& ws = ws_in ? *ws_in : local;
  const auto un = static_cast<std::size_t>(n);
  ws.dist.assign(un, 0.0);
  ws.zb.assign(un, 0.0);
  ws.z.assign(un, 0.0);
  ws.step.assign(un, 0.0);
  ws.S.resize(un * un);  // row k is rebuilt from row k+1 before use; only row n−1 must be 0
  std::fill(ws.S.end() - n, ws.S.end(), 0.0);
  ws.L_row.resize(un * un);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) ws.L_row[static_cast<std::size_t>(r * n + c)] = L(r, c);
  double* dist = ws.dist.data();
  double* zb = ws.zb.data();
  double* z = ws.z.data();
  double* step = ws.step.data();
  double* S = ws.S.data();
  const double* Lr = ws.L_row.data();
  auto sgn = [](double v) { return v <= 0.0 ? -1.0 : 1.0; };

  res.candidates.resize(n, m);
  res.q.resize(m);
  int found = 0;
  int imax = 0;
  double maxdist = std::numeric_limits<double>::infinity();

  int k = n - 1;
  dist[k] = 0.0;
  zb[k] = z_float(k);
  z[k] = std::round(zb[k]);
  double y = zb[k] - z[k];
  step[k] = sgn(y);
  long nodes = 0;
  bool exhausted = false;
  for (;;) {
    if (++nodes > max_nodes) {
      exhausted = true;
      break;
    }
    const double newdist = dist[k] + y * y / D(k);
    if (newdist < maxdist) {
      if (k != 0) {
        --k;
        dist[k] = newdist;
        const double dz = z[k + 1] - zb[k + 1];
        double* Sk = S + k * n;
        const double* Sk1 = S + (k + 1) * n;
        const double* Lk1 = Lr + (k + 1) * n;
        for (int i = 0; i <= k; ++i) Sk[i] = Sk1[i] + dz * Lk1[i];
        zb[k] = z_float(k) + Sk[k];
        z[k] = std::round(zb[k]);
        y = zb[k] - z[k];
        step[k] = sgn(y);
      } else {
        if (found < m) {
          for (int i = 0; i < n; ++i) res.candidates(i, found) = z[i];
          res.q(found) = newdist;
          ++found;
          if (found == m) {
            res.q.maxCoeff(&imax);
            maxdist = res.q(imax);
          }
        } else {
          for (int i = 0; i < n; ++i) res.candidates(i, imax) = z[i];
          res.q(imax) = newdist;
          res.q.maxCoeff(&imax);
          maxdist = res.q(imax);
        }
        z[0] += step[0];
        y = zb[0] - z[0];
        step[0] = -step[0] - sgn(step[0]);
      }
    } else {
      if (k == n - 1) break;
      ++k;
      z[k] += step[k];
      y = zb[k] - z[k];
      step[k] = -step[k] - sgn(step[k]);
    }
  }
  if (exhausted || found < m) return SearchResult{};
  // Sort the candidates by q (m is small: insertion sort on an index).
  std::vector<int> idx(static_cast<std::size_t>(m));
  for (int i = 0; i < m; ++i) idx[static_cast<std::size_t>(i)] = i;
  std::sort(idx.begin(), idx.end(), [&](int a, int b) { return res.q(a) < res.q(b); });
  Eigen::MatrixXd c(n, m);
  Eigen::VectorXd q(m);
  for (int i = 0; i < m; ++i) {
    c.col(i) = res.candidates.col(idx[static_cast<std::size_t>(i)]);
    q(i) = res.q(idx[static_cast<std::size_t>(i)]);
  }
  res.candidates = std::move(c);
  res.q = std::move(q);
  res.ok = true;
  return res;
}

IlsResult ils_with_reduction(const Eigen::VectorXd& a_float, const Reduction& red,
                             int n_candidates) {
  IlsResult out;
  out.reduction = red;
  const int n = static_cast<int>(a_float.size());
  if (!red.ok || n == 0 || red.D.size() != n || !a_float.allFinite()) return out;
  out.pf_bootstrap = ils_failure_rate_bound(red);
  const int m = std::max(2, n_candidates);
  // Integer shift first: exact, and keeps Zᵀ a small even for large raw ambiguities.
  const Eigen::VectorXd a_int = a_float.array().round().matrix();
  const Eigen::VectorXd z_float = red.Z.transpose() * (a_float - a_int);
  SearchResult s = ils_search(red.L, red.D, z_float, m);
  if (!s.ok) return out;
  for (int j = 0; j < m; ++j) {
    Eigen::VectorXd a = (red.Z_inv.transpose() * s.candidates.col(j)).array().round().matrix();
    out.candidates.push_back(a + a_int);
    out.q.push_back(s.q(j));
  }
  out.best = out.candidates[0];
  out.second = out.candidates[1];
  out.q_best = out.q[0];
  out.q_second = out.q[1];
  out.ok = true;
  return out;
}

IlsResult ils_lambda(const Eigen::VectorXd& a_float, const Eigen::MatrixXd& Q_a,
                     int n_candidates) {
  if (Q_a.rows() != a_float.size()) {
    IlsResult r;
    r.reduction = failed(static_cast<int>(a_float.size()));
    return r;
  }
  return ils_with_reduction(a_float, lambda_reduce(Q_a), n_candidates);
}

IlsResult ils_lambda_sqrt_info(const Eigen::VectorXd& a_float, const Eigen::MatrixXd& R_upper,
                               int n_candidates) {
  if (R_upper.rows() != a_float.size()) {
    IlsResult r;
    r.reduction = failed(static_cast<int>(a_float.size()));
    return r;
  }
  return ils_with_reduction(a_float, lambda_reduce_sqrt_info(R_upper), n_candidates);
}

double bootstrap_success_rate(const Eigen::VectorXd& D) {
  double p = 1.0;
  for (int i = 0; i < D.size(); ++i) p *= std::erf(1.0 / (2.0 * std::sqrt(2.0 * D(i))));
  return p;
}

double bootstrap_success_rate(const Reduction& red) {
  if (!red.ok) return 0.0;
  return bootstrap_success_rate(red.D);
}

double ils_failure_rate_bound(const Reduction& red) { return 1.0 - bootstrap_success_rate(red); }

}  // namespace ldrn::rtk
