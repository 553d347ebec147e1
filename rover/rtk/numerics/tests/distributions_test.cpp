// Distributions behind the rate-derived test thresholds, against published table values.
#include "rover/rtk/numerics/distributions.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace ldrn::rtk {
namespace {

TEST(Distributions, Chi2QuantilesMatchTables) {
  // Abramowitz & Stegun table 26.8 / NIST e-handbook 1.3.6.7.4 upper critical values.
  EXPECT_NEAR(chi2_upper_quantile(0.05, 1), 3.841459, 1e-6);
  EXPECT_NEAR(chi2_upper_quantile(0.01, 10), 23.209251, 1e-6);
  EXPECT_NEAR(chi2_upper_quantile(0.001, 5), 20.515006, 1e-6);
  EXPECT_NEAR(chi2_upper_quantile(0.05, 30), 43.772972, 1e-6);
  EXPECT_NEAR(chi2_upper_quantile(0.5, 2), 2.0 * std::log(2.0), 1e-9);  // χ²(2) is exponential, mean 2
}

TEST(Distributions, Chi2CdfAndSfAreComplementaryAndInvertible) {
  for (int k : {1, 2, 3, 7, 20, 60})
    for (double x : {0.1, 1.0, 5.0, 30.0, 120.0}) {
      EXPECT_NEAR(chi2_cdf(x, k) + chi2_sf(x, k), 1.0, 1e-12) << k << " " << x;
      const double a = chi2_sf(x, k);
      if (a > 1e-300 && a < 0.999) {  // near 1 the survival function is flat: x is ill-determined
        EXPECT_NEAR(chi2_upper_quantile(a, k), x, 1e-8 * x) << k << " " << x;
      }
    }
  EXPECT_EQ(chi2_cdf(-1.0, 3), 0.0);
  EXPECT_NEAR(chi2_sf(20.0, 10), 0.029252688, 1e-9);
}

TEST(Distributions, NormalQuantiles) {
  EXPECT_NEAR(normal_two_sided_z(0.05), 1.959964, 1e-6);
  EXPECT_NEAR(normal_two_sided_z(1e-4), 3.890592, 1e-6);
  EXPECT_NEAR(normal_quantile(0.8), 0.841621, 1e-6);
  EXPECT_NEAR(normal_cdf(normal_quantile(0.123)), 0.123, 1e-12);
  // χ²(1) is the square of a normal: the two-sided z squared is its upper quantile.
  EXPECT_NEAR(std::pow(normal_two_sided_z(1e-3), 2), chi2_upper_quantile(1e-3, 1), 1e-7);
}

TEST(Distributions, NoncentralChi2ReducesToCentralAndMatchesOneDofClosedForm) {
  EXPECT_NEAR(noncentral_chi2_sf(7.0, 4, 0.0), chi2_sf(7.0, 4), 1e-15);
  // One dof: χ²(1, λ) = (Z + √λ)², so P(> x) = Φ(−√x − √λ) + Φ(−√x + √λ).
  for (double lam : {0.5, 4.0, 17.07, 40.0})
    for (double x : {1.0, 3.84, 10.83}) {
      const double exact = normal_cdf(-std::sqrt(x) - std::sqrt(lam)) + normal_cdf(-std::sqrt(x) + std::sqrt(lam));
      EXPECT_NEAR(noncentral_chi2_sf(x, 1, lam), exact, 1e-12) << lam << " " << x;
    }
}

TEST(Distributions, BMethodReproducesBaardasValues) {
  // Baarda's classic pair α₀ = 0.001, β₀ = 0.20 gives λ₀ = 17.07 (Teunissen 2006, table 4.1).
  EXPECT_NEAR(b_method_lambda(0.001, 0.20), 17.075, 5e-3);
  // One dof: the w-test itself.
  EXPECT_DOUBLE_EQ(b_method_alpha(0.001, 0.2, 1), 0.001);
  // More dof: α grows (a wider test needs a larger α to keep the power at λ₀), and the power at
  // the derived α is 1 − β₀ by construction.
  double prev = 0.001;
  for (int b : {2, 5, 10, 30}) {
    const double a = b_method_alpha(0.001, 0.2, b);
    EXPECT_GT(a, prev) << b;
    prev = a;
    EXPECT_NEAR(noncentral_chi2_sf(chi2_upper_quantile(a, b), b, b_method_lambda(0.001, 0.2)), 0.8, 1e-6) << b;
  }
}

}  // namespace
}  // namespace ldrn::rtk
