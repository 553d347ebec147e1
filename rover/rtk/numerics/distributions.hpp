#pragma once
// Test-statistic distributions for thresholds derived from target rates (issue 11: "every test
// threshold derived from a target rate rather than hand-set").
//
// Central χ²(k):  F(x; k) = P(k/2, x/2), the regularised lower incomplete gamma function
//   (Abramowitz & Stegun 26.4.19); survival 1 − F = Q(k/2, x/2). Both from Eigen's
//   SpecialFunctions module (numext::igamma / igammac, Cephes-derived), which the project already
//   links through Eigen.
// Upper quantile χ²_α(k): the x with Q(k/2, x/2) = α, found by bracketing and bisection on the
//   monotone survival function (relative tolerance 1e-12).
// Standard normal: Φ(z) = erfc(−z/√2)/2; Φ⁻¹ from numext::ndtri. Two-sided z_α: P(|N(0,1)| > z) = α.
// Non-central χ²(k, λ) (λ = ‖bias‖² in whitened units): the Poisson mixture
//   F(x; k, λ) = Σ_j e^{−λ/2} (λ/2)^j / j! · F(x; k + 2j)   (Johnson, Kotz & Balakrishnan, ch. 29)
//   summed until the remaining Poisson mass is below 1e-14.
// Baarda's B-method (Baarda 1968; Teunissen, "Testing theory", 2006, ch. 4): a one-dimensional test
//   (the w-test) at false-alarm α₀ and missed-detection β₀ detects a bias of non-centrality
//   λ₀ = (z_{α₀} + Φ⁻¹(1 − β₀))²  (z_{α₀} two-sided); the b-dimensional test of the same data gets the
//   α_b at which it detects that same λ₀ with the same power: P(χ²(b, λ₀) > χ²_{α_b}(b)) = 1 − β₀.
// Preconditions: k ≥ 1, x ≥ 0, 0 < α < 1, 0 < β < 1, λ ≥ 0 (asserted in debug; out of domain
// returns NaN-free clamped values: F(x < 0) = 0).
namespace ldrn::rtk {

double chi2_cdf(double x, int dof);
double chi2_sf(double x, int dof);               // 1 − F, accurate in the far tail
double chi2_upper_quantile(double alpha, int dof);  // x with chi2_sf(x, dof) = alpha
double noncentral_chi2_sf(double x, int dof, double lambda);
double normal_cdf(double z);
double normal_quantile(double p);               // Φ⁻¹(p), 0 < p < 1
double normal_two_sided_z(double alpha);        // P(|N(0,1)| > z) = alpha
// λ₀ of the B-method for a one-dimensional test at (alpha0 two-sided, beta0).
double b_method_lambda(double alpha0, double beta0);
// α_b of a dof-dimensional test with the same (λ₀, power 1 − beta0) as the one-dimensional test.
double b_method_alpha(double alpha0, double beta0, int dof);

}  // namespace ldrn::rtk
