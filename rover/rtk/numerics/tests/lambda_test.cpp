#include "rover/rtk/numerics/lambda.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <limits>
#include <random>

#include "rover/rtk/numerics/aperture_sim.hpp"

using namespace ldrn::rtk;

namespace {

std::uint64_t test_seed(std::uint64_t fallback) {
  if (const char* s = std::getenv("LDRN_TEST_SEED")) return std::strtoull(s, nullptr, 10);
  return fallback;
}

double qform(const Eigen::VectorXd& a, const Eigen::MatrixXd& Qinv, const Eigen::VectorXd& n) {
  const Eigen::VectorXd d = a - n;
  return d.dot(Qinv * d);
}

struct Brute {
  Eigen::VectorXd best, second;
  double q_best = std::numeric_limits<double>::infinity();
  double q_second = std::numeric_limits<double>::infinity();
  long visited = 0;
};

// All integer vectors n with q(n) ≤ chi2 lie in |n_i − â_i| ≤ √(chi2 Q_ii): enumerate that box.
Brute brute_force(const Eigen::VectorXd& a, const Eigen::MatrixXd& Q, double chi2) {
  const int n = static_cast<int>(a.size());
  const Eigen::MatrixXd Qinv = Q.inverse();
  Brute b;
  Eigen::VectorXd lo(n), hi(n), cur(n);
  for (int i = 0; i < n; ++i) {
    const double w = std::sqrt(chi2 * Q(i, i)) + 1e-9;
    lo(i) = std::ceil(a(i) - w);
    hi(i) = std::floor(a(i) + w);
  }
  std::function<void(int)> rec = [&](int i) {
    if (i == n) {
      ++b.visited;
      const double q = qform(a, Qinv, cur);
      if (q < b.q_best) {
        b.second = b.best;
        b.q_second = b.q_best;
        b.best = cur;
        b.q_best = q;
      } else if (q < b.q_second) {
        b.second = cur;
        b.q_second = q;
      }
      return;
    }
    for (double v = lo(i); v <= hi(i); v += 1.0) {
      cur(i) = v;
      rec(i + 1);
    }
  };
  rec(0);
  return b;
}

double box_volume(const Eigen::MatrixXd& Q, double chi2) {
  double v = 1.0;
  for (int i = 0; i < Q.rows(); ++i) v *= 2.0 * std::sqrt(chi2 * Q(i, i)) + 1.0;
  return v;
}

Eigen::MatrixXd random_spd(int n, std::mt19937_64& rng, bool ill) {
  std::normal_distribution<double> nd;
  std::uniform_real_distribution<double> ud(0.0, 1.0);
  Eigen::MatrixXd A(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) A(i, j) = nd(rng);
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(A);
  const Eigen::MatrixXd U = qr.householderQ();
  Eigen::VectorXd ev(n);
  for (int i = 0; i < n; ++i)
    ev(i) = ill ? std::pow(10.0, -4.0 + 4.5 * ud(rng)) : 0.05 + 0.5 * ud(rng);
  return U * ev.asDiagonal() * U.transpose();
}

}  // namespace

TEST(Lambda, MatchesBruteForceOnRandomProblems) {
  const std::uint64_t seed = test_seed(12345);
  std::cout << "seed " << seed << " (set LDRN_TEST_SEED to change)\n";
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ud(-30.0, 30.0);
  SimRng sim(seed + 1);
  int cases = 0;
  int direct = 0;
  for (int n = 1; n <= 5; ++n) {
    for (int kind = 0; kind < 3; ++kind) {
      for (int rep = 0; rep < 12; ++rep) {
        Eigen::MatrixXd Q;
        if (kind == 2) {
          Q = random_ambiguity_covariance(n, sim);
          Q *= 0.3 / Q.diagonal().maxCoeff();  // keep the brute-force box small
        } else {
          Q = random_spd(n, rng, kind == 1);
        }
        Eigen::VectorXd a(n);
        for (int i = 0; i < n; ++i) a(i) = ud(rng);
        const IlsResult r = ils_lambda(a, Q);
        ASSERT_TRUE(r.ok) << "n=" << n << " kind=" << kind << " rep=" << rep;
        // Exhaustive enumeration in the original domain when the box is small enough;
        // otherwise in the z = Zᵀa domain (a bijection of Zⁿ, Z checked unimodular), which is
        // still exhaustive over every integer vector with q ≤ q_second.
        const double chi2 = r.q_second * (1.0 + 1e-9) + 1e-12;
        const Eigen::MatrixXd& Z = r.reduction.Z;
        ASSERT_NEAR(std::abs(Z.determinant()), 1.0, 1e-9);
        Brute b;
        if (box_volume(Q, chi2) < 2e6) {
          b = brute_force(a, Q, chi2);
          ++direct;
        } else {
          const Eigen::MatrixXd Qz = Z.transpose() * Q * Z;
          b = brute_force(Z.transpose() * a, Qz, chi2);
          ASSERT_LT(b.visited, 20'000'000);
          b.best = Z.transpose().fullPivLu().solve(b.best).array().round().matrix();
          b.second = Z.transpose().fullPivLu().solve(b.second).array().round().matrix();
        }
        SCOPED_TRACE(testing::Message() << "n=" << n << " kind=" << kind << " rep=" << rep);
        EXPECT_EQ(r.best, b.best);
        EXPECT_EQ(r.second, b.second);
        EXPECT_NEAR(r.q_best, b.q_best, 1e-8 * (1.0 + b.q_best));
        EXPECT_NEAR(r.q_second, b.q_second, 1e-8 * (1.0 + b.q_second));
        ++cases;
      }
    }
  }
  EXPECT_EQ(cases, 5 * 3 * 12);
  std::cout << cases << " cases, " << direct << " enumerated in the original domain\n";
  EXPECT_GT(direct, cases / 2);
}

TEST(Lambda, MoreCandidatesAreOrderedAndConsistent) {
  std::mt19937_64 rng(7);
  const Eigen::MatrixXd Q = random_spd(4, rng, true);
  const Eigen::VectorXd a = Eigen::Vector4d(1.3, -2.7, 0.45, 10.1);
  const IlsResult r = ils_lambda(a, Q, 6);
  ASSERT_TRUE(r.ok);
  ASSERT_EQ(r.candidates.size(), 6u);
  const Eigen::MatrixXd Qinv = Q.inverse();
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_NEAR(r.q[i], qform(a, Qinv, r.candidates[i]), 1e-8 * (1 + r.q[i]));
    if (i > 0) {
      EXPECT_LE(r.q[i - 1], r.q[i]);
    }
  }
  const Brute b = brute_force(a, Q, r.q[5] * (1 + 1e-9));
  EXPECT_EQ(r.best, b.best);
}

TEST(Lambda, DiagonalCovarianceIsRounding) {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> ud(-100.0, 100.0);
  std::uniform_real_distribution<double> var(0.01, 2.0);
  for (int rep = 0; rep < 50; ++rep) {
    const int n = 1 + rep % 12;
    Eigen::VectorXd a(n), d(n);
    for (int i = 0; i < n; ++i) {
      a(i) = ud(rng);
      d(i) = var(rng);
    }
    const IlsResult r = ils_lambda(a, d.asDiagonal().toDenseMatrix());
    ASSERT_TRUE(r.ok);
    EXPECT_EQ(r.best, a.array().round().matrix());
    // Second best: flip the coordinate with the smallest cost increase.
    double best_inc = std::numeric_limits<double>::infinity();
    for (int i = 0; i < n; ++i) {
      const double f = a(i) - std::round(a(i));
      const double inc = ((1.0 - std::abs(f)) * (1.0 - std::abs(f)) - f * f) / d(i);
      best_inc = std::min(best_inc, inc);
    }
    EXPECT_NEAR(r.q_second - r.q_best, best_inc, 1e-9 * (1 + best_inc));
  }
}

TEST(Lambda, ZIsUnimodularAndDecorrelates) {
  SimRng sim(4242);
  for (int n : {2, 5, 10, 20, 35}) {
    const Eigen::MatrixXd Q = random_ambiguity_covariance(n, sim);
    const Reduction red = lambda_reduce(Q);
    ASSERT_TRUE(red.ok) << n;
    EXPECT_NEAR(std::abs(red.Z.determinant()), 1.0, 1e-6) << n;
    EXPECT_EQ(red.Z, red.Z.array().round().matrix()) << n;
    EXPECT_EQ(red.Z_inv, red.Z_inv.array().round().matrix()) << n;
    EXPECT_TRUE((red.Z * red.Z_inv).isIdentity(1e-9)) << n;
    const Eigen::MatrixXd Qz = red.Z.transpose() * Q * red.Z;
    const Eigen::MatrixXd Lt_D_L = red.L.transpose() * red.D.asDiagonal() * red.L;
    EXPECT_LT((Qz - Lt_D_L).norm(), 1e-8 * Qz.norm()) << n;
    // Reduced: |L(i,j)| ≤ 1/2 below the diagonal, and the swap condition holds.
    for (int j = 0; j < n; ++j)
      for (int i = j + 1; i < n; ++i) EXPECT_LE(std::abs(red.L(i, j)), 0.5 + 1e-9);
    for (int j = 0; j + 1 < n; ++j)
      EXPECT_GE(red.D(j) + red.L(j + 1, j) * red.L(j + 1, j) * red.D(j + 1),
                red.D(j + 1) * (1 - 1e-9));
    // Decorrelation improves the bootstrapped success rate.
    const Reduction plain = ltdl(Q);
    ASSERT_TRUE(plain.ok);
    EXPECT_GE(bootstrap_success_rate(red), bootstrap_success_rate(plain) - 1e-15) << n;
  }
}

TEST(Lambda, SqrtInfoVariantAgreesWithCovarianceVariant) {
  SimRng sim(77);
  std::mt19937_64 rng(78);
  std::uniform_real_distribution<double> ud(-5.0, 5.0);
  for (int n : {1, 3, 8, 15}) {
    const Eigen::MatrixXd Q = random_ambiguity_covariance(n, sim) * 0.05;
    // Upper-triangular R with Rᵀ R = Q⁻¹ (QR of the inverse Cholesky factor), sign mixed.
    const Eigen::MatrixXd Linv = Eigen::LLT<Eigen::MatrixXd>(Q).matrixL().solve(
        Eigen::MatrixXd::Identity(n, n));
    Eigen::HouseholderQR<Eigen::MatrixXd> qr(Linv);
    const Eigen::MatrixXd R = qr.matrixQR().triangularView<Eigen::Upper>();
    ASSERT_LT((R.transpose() * R - Q.inverse()).norm(), 1e-6 * Q.inverse().norm());
    Eigen::VectorXd a(n);
    for (int i = 0; i < n; ++i) a(i) = ud(rng);
    const IlsResult r1 = ils_lambda(a, Q);
    const IlsResult r2 = ils_lambda_sqrt_info(a, R);
    ASSERT_TRUE(r1.ok && r2.ok);
    EXPECT_EQ(r1.best, r2.best);
    EXPECT_EQ(r1.second, r2.second);
    EXPECT_NEAR(r1.q_best, r2.q_best, 1e-7 * (1 + r1.q_best));
    EXPECT_NEAR(r1.q_second, r2.q_second, 1e-7 * (1 + r1.q_second));
    EXPECT_NEAR(r1.pf_bootstrap, r2.pf_bootstrap, 1e-9);
  }
}

TEST(Lambda, EdgeCasesFailGracefully) {
  // n = 0: nothing to resolve.
  EXPECT_FALSE(ils_lambda(Eigen::VectorXd(0), Eigen::MatrixXd(0, 0)).ok);
  // n = 1: rounding; second best is the other neighbour.
  const IlsResult one = ils_lambda(Eigen::VectorXd::Constant(1, 2.3), Eigen::MatrixXd::Constant(1, 1, 0.04));
  ASSERT_TRUE(one.ok);
  EXPECT_EQ(one.best(0), 2.0);
  EXPECT_EQ(one.second(0), 3.0);
  EXPECT_NEAR(one.q_best, 0.09 / 0.04, 1e-12);
  EXPECT_NEAR(one.q_second, 0.49 / 0.04, 1e-12);
  // Not positive definite.
  Eigen::Matrix2d bad;
  bad << 1.0, 2.0, 2.0, 1.0;
  EXPECT_FALSE(ils_lambda(Eigen::Vector2d(0.1, 0.2), bad).ok);
  // Singular.
  Eigen::Matrix2d sing;
  sing << 1.0, 1.0, 1.0, 1.0;
  EXPECT_FALSE(ils_lambda(Eigen::Vector2d(0.1, 0.2), sing).ok);
  // Non-finite input.
  EXPECT_FALSE(ils_lambda(Eigen::Vector2d(std::nan(""), 0.2), Eigen::Matrix2d::Identity()).ok);
  // Shape mismatch.
  EXPECT_FALSE(ils_lambda(Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::Matrix2d::Identity()).ok);
  // Large raw ambiguities: the integer shift keeps the answer exact.
  const Eigen::Vector2d big(12345678.3, -9876543.6);
  Eigen::Matrix2d Q;
  Q << 0.09, 0.085, 0.085, 0.09;
  const IlsResult rb = ils_lambda(big, Q);
  const IlsResult rs = ils_lambda(Eigen::Vector2d(0.3, -0.6), Q);
  ASSERT_TRUE(rb.ok && rs.ok);
  EXPECT_EQ(rb.best - rs.best, Eigen::Vector2d(12345678.0, -9876543.0));
  EXPECT_NEAR(rb.q_best, rs.q_best, 1e-6);
}

TEST(Lambda, BootstrapSuccessRateKnownValues) {
  // One ambiguity with σ = 0.5 cycle: P = 2Φ(1) − 1.
  EXPECT_NEAR(bootstrap_success_rate(Eigen::VectorXd::Constant(1, 0.25)), 0.682689492137, 1e-11);
  // Two independent ones with σ = 0.25: (2Φ(2) − 1)².
  EXPECT_NEAR(bootstrap_success_rate(Eigen::VectorXd::Constant(2, 0.0625)),
              0.954499736104 * 0.954499736104, 1e-11);
  Reduction r = lambda_reduce(Eigen::MatrixXd::Identity(2, 2) * 0.0625);
  EXPECT_NEAR(ils_failure_rate_bound(r), 1 - 0.954499736104 * 0.954499736104, 1e-11);
}

TEST(Lambda, EmpiricalSuccessAtLeastBootstrapped) {
  // P_s,ILS ≥ P_s,B (Teunissen 1999): check on a simulated model with P_f,B = 0.2.
  CellOptions c;
  c.dim = 6;
  c.pf_ils = 0.2;
  c.n_geometries = 20;
  c.samples_per_geometry = 1000;
  c.seed = 555;
  const auto samples = simulate_difference_cell(c);
  ASSERT_EQ(samples.size(), 20000u);
  double ok = 0;
  for (const auto& s : samples) ok += s.correct ? 1.0 : 0.0;
  // Binomial σ at p = 0.8 with 20000 draws ≈ 0.003.
  EXPECT_GT(ok / 20000.0, 0.8 - 0.01);
}
