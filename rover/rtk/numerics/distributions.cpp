#include "rover/rtk/numerics/distributions.hpp"

#include <unsupported/Eigen/SpecialFunctions>

#include <cassert>
#include <cmath>

namespace ldrn::rtk {

double chi2_cdf(double x, int dof) {
  assert(dof >= 1);
  if (!(x > 0)) return 0.0;
  return Eigen::numext::igamma(0.5 * dof, 0.5 * x);
}

double chi2_sf(double x, int dof) {
  assert(dof >= 1);
  if (!(x > 0)) return 1.0;
  return Eigen::numext::igammac(0.5 * dof, 0.5 * x);
}

double chi2_upper_quantile(double alpha, int dof) {
  assert(dof >= 1 && alpha > 0 && alpha < 1);
  double lo = 0.0, hi = std::max(1.0, static_cast<double>(dof));
  while (chi2_sf(hi, dof) > alpha) {
    lo = hi;
    hi *= 2.0;
  }
  for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (chi2_sf(mid, dof) > alpha ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double noncentral_chi2_sf(double x, int dof, double lambda) {
  assert(dof >= 1 && lambda >= 0);
  if (lambda == 0) return chi2_sf(x, dof);
  // Poisson weights w_j = e^{-h} h^j / j!, h = λ/2, summed from j = 0 upward until past the mode
  // the remaining mass 1 − Σ w_j (which bounds the rest of the sum: each sf ≤ 1) is below 1e-14.
  const double h = 0.5 * lambda;
  double w = std::exp(-h), mass = 0, sum = 0;
  for (int j = 0; j < 100000; ++j) {
    if (j > 0) w *= h / j;
    mass += w;
    sum += w * chi2_sf(x, dof + 2 * j);
    if (j > h && 1.0 - mass < 1e-14) break;
  }
  return std::min(1.0, sum);
}

double normal_cdf(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

double normal_quantile(double p) {
  assert(p > 0 && p < 1);
  return Eigen::numext::ndtri(p);
}

double normal_two_sided_z(double alpha) { return -normal_quantile(0.5 * alpha); }

double b_method_lambda(double alpha0, double beta0) {
  const double s = normal_two_sided_z(alpha0) + normal_quantile(1.0 - beta0);
  return s * s;
}

double b_method_alpha(double alpha0, double beta0, int dof) {
  assert(dof >= 1 && alpha0 > 0 && alpha0 < 1 && beta0 > 0 && beta0 < 1);
  if (dof == 1) return alpha0;
  const double lambda = b_method_lambda(alpha0, beta0), power = 1.0 - beta0;
  // Power at λ₀ rises with α: bisection on log α in (1e-300, 1).
  double lo = -300.0, hi = 0.0;  // ln α
  for (int i = 0; i < 200 && hi - lo > 1e-10; ++i) {
    const double mid = 0.5 * (lo + hi);
    const double a = std::exp(mid);
    if (a >= 1.0) { hi = mid; continue; }
    (noncentral_chi2_sf(chi2_upper_quantile(a, dof), dof, lambda) < power ? lo : hi) = mid;
  }
  return std::exp(0.5 * (lo + hi));
}

}  // namespace ldrn::rtk
