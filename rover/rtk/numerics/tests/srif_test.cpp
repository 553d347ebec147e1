#include "rover/rtk/numerics/srif.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <iostream>
#include <random>

using namespace ldrn::rtk;

namespace {

std::uint64_t test_seed(std::uint64_t fallback) {
  if (const char* s = std::getenv("LDRN_TEST_SEED")) return std::strtoull(s, nullptr, 10);
  return fallback;
}

Eigen::MatrixXd randn(int r, int c, std::mt19937_64& rng) {
  std::normal_distribution<double> nd;
  Eigen::MatrixXd m(r, c);
  for (int i = 0; i < r; ++i)
    for (int j = 0; j < c; ++j) m(i, j) = nd(rng);
  return m;
}

Eigen::MatrixXd rand_spd(int n, std::mt19937_64& rng, double floor = 0.1) {
  const Eigen::MatrixXd A = randn(n, n, rng);
  return A * A.transpose() / n + floor * Eigen::MatrixXd::Identity(n, n);
}

double rel_err(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).norm() / std::max(1e-300, b.norm());
}

struct Kf {
  Eigen::VectorXd x;
  Eigen::MatrixXd P;
  void predict(const Eigen::MatrixXd& F, const Eigen::MatrixXd& GQGt) {
    x = F * x;
    P = F * P * F.transpose() + GQGt;
  }
  // Joseph form; returns the NIS.
  double update(const Eigen::MatrixXd& H, const Eigen::VectorXd& y, const Eigen::MatrixXd& C) {
    const Eigen::VectorXd nu = y - H * x;
    const Eigen::MatrixXd S = H * P * H.transpose() + C;
    const Eigen::MatrixXd K = P * H.transpose() * S.inverse();
    const Eigen::MatrixXd IKH = Eigen::MatrixXd::Identity(x.size(), x.size()) - K * H;
    x += K * nu;
    P = IKH * P * IKH.transpose() + K * C * K.transpose();
    return nu.dot(S.ldlt().solve(nu));
  }
};

}  // namespace

TEST(Srif, MatchesJosephKalmanFilterOnRandomProblems) {
  const std::uint64_t seed = test_seed(2024);
  std::cout << "seed " << seed << " (set LDRN_TEST_SEED to change)\n";
  std::mt19937_64 rng(seed);
  for (int trial = 0; trial < 30; ++trial) {
    const int n = 2 + trial % 6;
    const bool use_g = trial % 3 == 0;
    const int k = use_g ? std::max(1, n / 2) : n;
    Kf kf{randn(n, 1, rng), rand_spd(n, rng)};
    auto s = srif_from_moments(kf.x, kf.P);
    ASSERT_TRUE(s);
    for (int step = 0; step < 8; ++step) {
      const Eigen::MatrixXd F = Eigen::MatrixXd::Identity(n, n) + 0.3 * randn(n, n, rng);
      const Eigen::MatrixXd Qw = rand_spd(k, rng, 0.05) * 0.1;
      if (use_g) {
        const Eigen::MatrixXd G = randn(n, k, rng);
        kf.predict(F, G * Qw * G.transpose());
        s = time_update(*s, F, G, Qw);
      } else {
        kf.predict(F, Qw);
        s = time_update(*s, F, Qw);
      }
      ASSERT_TRUE(s);
      const int m = 1 + (step + trial) % 4;
      const Eigen::MatrixXd H = randn(m, n, rng);
      const Eigen::MatrixXd C = rand_spd(m, rng, 0.2);
      const Eigen::VectorXd y = randn(m, 1, rng) * 3.0;
      const double nis_kf = kf.update(H, y, C);
      const auto w = whiten(H, y, C);
      ASSERT_TRUE(w);
      EXPECT_NEAR(innovation_nis(*s, w->H, w->y), nis_kf, 1e-8 * (1 + nis_kf));
      const MeasurementUpdate u = measurement_update(*s, w->H, w->y);
      EXPECT_NEAR(u.chi2, nis_kf, 1e-8 * (1 + nis_kf));
      EXPECT_EQ(u.dof, m);
      s = u.posterior;
      const auto x = s->estimate();
      const auto P = s->covariance();
      ASSERT_TRUE(x && P);
      EXPECT_LT(rel_err(*x, kf.x), 1e-8) << "trial " << trial << " step " << step;
      EXPECT_LT(rel_err(*P, kf.P), 1e-8) << "trial " << trial << " step " << step;
      // R stays upper triangular.
      EXPECT_TRUE(s->R.isUpperTriangular(0.0));
    }
  }
}

TEST(Srif, DiffusePriorAndFailureModes) {
  SrifState s = srif_diffuse(3);
  EXPECT_FALSE(s.estimate());
  EXPECT_FALSE(s.covariance());
  // Three independent unit measurements of each state determine it.
  const auto u = measurement_update(s, Eigen::MatrixXd::Identity(3, 3), Eigen::Vector3d(1, 2, 3));
  ASSERT_TRUE(u.posterior.estimate());
  EXPECT_TRUE(u.posterior.estimate()->isApprox(Eigen::Vector3d(1, 2, 3), 1e-12));
  EXPECT_EQ(u.dof, 0);
  EXPECT_NEAR(u.chi2, 0.0, 1e-20);
  // Singular F, non-SPD Q, non-SPD covariance.
  EXPECT_FALSE(time_update(u.posterior, Eigen::MatrixXd::Zero(3, 3), Eigen::MatrixXd::Identity(3, 3)));
  EXPECT_FALSE(time_update(u.posterior, Eigen::MatrixXd::Identity(3, 3), -Eigen::MatrixXd::Identity(3, 3)));
  EXPECT_FALSE(srif_from_moments(Eigen::Vector2d(0, 0), -Eigen::Matrix2d::Identity()));
  EXPECT_FALSE(whiten(Eigen::MatrixXd::Identity(2, 2), Eigen::Vector2d(0, 0), Eigen::Matrix2d::Zero()));
  // Augmentation keeps the old block and adds zero information.
  const SrifState a = augment_diffuse(u.posterior, 2);
  EXPECT_EQ(a.dim(), 5);
  EXPECT_TRUE(a.R.topLeftCorner(3, 3).isApprox(u.posterior.R));
  EXPECT_TRUE(a.R.bottomRows(2).isZero());
}

TEST(Srif, MixedSolveMatchesFullInformationAlgebra) {
  const std::uint64_t seed = test_seed(31337);
  std::cout << "seed " << seed << " (set LDRN_TEST_SEED to change)\n";
  std::mt19937_64 rng(seed);
  for (int trial = 0; trial < 25; ++trial) {
    const int nx = 2 + trial % 5;
    const int nn = 1 + trial % 7;
    const int m = nn + nx + 1 + trial % 4;  // enough rows to determine N with the prior
    auto prior = srif_from_moments(randn(nx, 1, rng), rand_spd(nx, rng));
    ASSERT_TRUE(prior);
    const Eigen::MatrixXd Hx = randn(m, nx, rng);
    const Eigen::MatrixXd Hn = randn(m, nn, rng);
    const Eigen::VectorXd y = randn(m, 1, rng) * 2.0;
    const MixedSolve ms = solve_mixed(*prior, Hx, Hn, y);
    ASSERT_TRUE(ms.ok) << trial;

    // Full normal equations in [x, N].
    const int nt = nx + nn;
    Eigen::MatrixXd A(nx + m, nt);
    A << prior->R, Eigen::MatrixXd::Zero(nx, nn), Hx, Hn;
    Eigen::VectorXd b(nx + m);
    b << prior->z, y;
    const Eigen::MatrixXd Lam = A.transpose() * A;
    const Eigen::MatrixXd Qf = Lam.inverse();
    const Eigen::VectorXd sol = Qf * (A.transpose() * b);
    EXPECT_LT(rel_err(ms.x_float, sol.head(nx)), 1e-9);
    EXPECT_LT(rel_err(ms.n_float, sol.tail(nn)), 1e-9);

    // Marginal information of N = Schur complement of the x block.
    const Eigen::MatrixXd schur = Lam.bottomRightCorner(nn, nn) -
                                  Lam.bottomLeftCorner(nn, nx) *
                                      Lam.topLeftCorner(nx, nx).inverse() *
                                      Lam.topRightCorner(nx, nn);
    EXPECT_LT(rel_err(ms.R_n.transpose() * ms.R_n, schur), 1e-9);
    EXPECT_LT(rel_err((ms.R_n.transpose() * ms.R_n).inverse(), Qf.bottomRightCorner(nn, nn)), 1e-8);
    EXPECT_TRUE(ms.R_n.isUpperTriangular(0.0));

    // χ²: residual of the float solution; equals the NIS with N projected out.
    const double chi2_direct = (A * sol - b).squaredNorm();
    EXPECT_NEAR(ms.chi2, chi2_direct, 1e-8 * (1 + chi2_direct));
    EXPECT_EQ(ms.dof, m - nn);
    {
      const Eigen::MatrixXd P = *prior->covariance();
      const Eigen::VectorXd nu = y - Hx * *prior->estimate();
      const Eigen::MatrixXd Si = (Hx * P * Hx.transpose() + Eigen::MatrixXd::Identity(m, m)).inverse();
      const Eigen::MatrixXd proj =
          Si - Si * Hn * (Hn.transpose() * Si * Hn).inverse() * Hn.transpose() * Si;
      const double nis = nu.dot(proj * nu);
      EXPECT_NEAR(ms.chi2, nis, 1e-8 * (1 + nis));
    }

    // Conditioning on an integer vector.
    Eigen::VectorXd nfix = ms.n_float.array().round().matrix();
    nfix(0) += 1.0;
    const auto cond = condition_on(ms, nfix);
    ASSERT_TRUE(cond);
    const Eigen::MatrixXd Qx = Qf.topLeftCorner(nx, nx);
    const Eigen::MatrixXd QxN = Qf.topRightCorner(nx, nn);
    const Eigen::MatrixXd QN = Qf.bottomRightCorner(nn, nn);
    const Eigen::VectorXd x_cond = ms.x_float - QxN * QN.inverse() * (ms.n_float - nfix);
    const Eigen::MatrixXd P_cond = Qx - QxN * QN.inverse() * QxN.transpose();
    EXPECT_LT(rel_err(*cond->estimate(), x_cond), 1e-8);
    EXPECT_LT(rel_err(*cond->covariance(), P_cond), 1e-8);
    const Eigen::VectorXd dn = ms.n_float - nfix;
    EXPECT_NEAR(ambiguity_cost(ms, nfix), dn.dot(QN.inverse() * dn), 1e-8 * (1 + dn.squaredNorm()));
    Eigen::VectorXd full_fix(nt);
    full_fix << *cond->estimate(), nfix;
    const double chi2_fixed = (A * full_fix - b).squaredNorm();
    EXPECT_NEAR(fixed_chi2(ms, nfix), chi2_fixed, 1e-8 * (1 + chi2_fixed));

    // Marginalising N.
    const SrifState marg = marginalize(ms);
    EXPECT_LT(rel_err(*marg.estimate(), ms.x_float), 1e-8);
    EXPECT_LT(rel_err(*marg.covariance(), Qx), 1e-8);
    EXPECT_TRUE(marg.R.isUpperTriangular(0.0));

    EXPECT_FALSE(condition_on(ms, Eigen::VectorXd::Zero(nn + 1)));
  }
}

TEST(Srif, MixedSolveReportsUndeterminedAmbiguities) {
  // Two ambiguities, one measurement: N not determined.
  const SrifState prior = *srif_from_moments(Eigen::Vector2d(0, 0), Eigen::Matrix2d::Identity());
  Eigen::MatrixXd Hx(1, 2), Hn(1, 2);
  Hx << 1, 0;
  Hn << 1, 1;
  const MixedSolve ms = solve_mixed(prior, Hx, Hn, Eigen::VectorXd::Ones(1));
  EXPECT_FALSE(ms.ok);
  EXPECT_FALSE(condition_on(ms, Eigen::Vector2d(0, 0)));
}
