// Partial ambiguity fixing (partial_fix.hpp): the subset algebra against the covariance formulas,
// and the subset search on a linear model whose full ambiguity set cannot be fixed.
#include "rover/rtk/partial_fix.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "rover/rtk/engine.hpp"

namespace ldrn::rtk {
namespace {

// A whitened mixed model: 3 position unknowns (m), n ambiguities (cycles). Rows on the position
// alone with σ 2 mm (standing in for a precise prior: the float ambiguities are then as precise as
// their own carrier rows); one carrier row per ambiguity, y_j = h_jᵀ x / λ + N_j + e_j, σ_j cycles.
struct Model {
  Eigen::Vector3d x_true{0.41, -0.27, 0.93};
  Eigen::VectorXd n_true;
  std::vector<double> sigma_cyc;
  double bias_cyc_on = -1;  // index of an ambiguity whose float is biased (-1: none)
  double bias_cyc = 0;
};

MixedSolve solve(const Model& m, unsigned seed = 3) {
  const int n = static_cast<int>(m.sigma_cyc.size());
  const double lambda = 0.19;
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  auto unit = [&]() {
    Eigen::Vector3d v(n01(rng), n01(rng), std::abs(n01(rng)) + 0.3);
    return Eigen::Vector3d(v.normalized());
  };
  const int n_code = 8;
  Eigen::MatrixXd Hx = Eigen::MatrixXd::Zero(n_code + n, 3), Hn = Eigen::MatrixXd::Zero(n_code + n, n);
  Eigen::VectorXd y(n_code + n);
  for (int i = 0; i < n_code; ++i) {
    const Eigen::Vector3d h = unit();
    const double sc = 0.002;
    Hx.row(i) = h.transpose() / sc;
    y(i) = (h.dot(m.x_true) + sc * 0.5 * n01(rng)) / sc;
  }
  for (int j = 0; j < n; ++j) {
    const Eigen::Vector3d h = unit();
    const double s = m.sigma_cyc[static_cast<size_t>(j)];
    Hx.row(n_code + j) = h.transpose() / lambda / s;
    Hn(n_code + j, j) = 1.0 / s;
    double e = 0.3 * s * n01(rng);  // a small realisation: the floats are near the truth
    if (j == m.bias_cyc_on) e += m.bias_cyc;
    y(n_code + j) = (h.dot(m.x_true) / lambda + m.n_true(j) + e) / s;
  }
  return solve_mixed(srif_diffuse(3), Hx, Hn, y);
}

Model five_precise_three_weak() {
  Model m;
  m.n_true.resize(8);
  m.n_true << 12, -7, 3, 40, -15, 8, -2, 21;
  // Ambiguities 1, 4 and 6 weak (0.6 cycles: P_f,B of the set above the table, μ = ∞).
  m.sigma_cyc = {0.005, 0.6, 0.005, 0.005, 0.6, 0.005, 0.6, 0.005};
  return m;
}

FixTests tests_no_precision() {
  FixTests t;
  t.table = &default_difference_table();
  t.fit_threshold = [](int n) { return 2.0 * n; };
  t.min_dim = 4;
  t.pf_bar = 0.001;
  return t;
}

Eigen::MatrixXd covariance_of(const MixedSolve& ms) {
  const int nt = ms.n_x + ms.n_n;
  const Eigen::MatrixXd R = ms.T.topLeftCorner(nt, nt);
  const Eigen::MatrixXd Ri = R.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(nt, nt));
  return Ri * Ri.transpose();
}

TEST(SubsetSolve, IdentityFullSetIsTheFloatSolve) {
  const Model m = five_precise_three_weak();
  const MixedSolve ms = solve(m);
  ASSERT_TRUE(ms.ok);
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(8, 8);
  const auto s = subset_solve(ms, I, I, 8);
  ASSERT_TRUE(s);
  EXPECT_LT((s->ms.n_float - ms.n_float).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((s->ms.x_float - ms.x_float).cwiseAbs().maxCoeff(), 1e-9);
  const auto a = condition_on(ms, m.n_true), b = condition_on(s->ms, m.n_true);
  ASSERT_TRUE(a && b);
  EXPECT_LT((*a->estimate() - *b->estimate()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_FALSE(subset_solve(ms, I, I, 0));
  EXPECT_FALSE(subset_solve(ms, I, I, 9));
}

// For b = A N (a unimodular integer A, here the LAMBDA Z-transform) and the last k of b: the
// subset's float and marginal covariance are those of the full solve mapped by A, and x | b_fix = b
// is x̂ − Q_x,b Q_bb⁻¹ (b̂ − b).
TEST(SubsetSolve, MarginalAndConditionalMatchTheCovarianceFormulas) {
  const Model m = five_precise_three_weak();
  const MixedSolve ms = solve(m);
  ASSERT_TRUE(ms.ok);
  const Reduction red = lambda_reduce_sqrt_info(ms.R_n);
  ASSERT_TRUE(red.ok);
  const Eigen::MatrixXd A = red.Z.transpose(), Ai = red.Z_inv.transpose();
  EXPECT_LT((A * Ai - Eigen::MatrixXd::Identity(8, 8)).cwiseAbs().maxCoeff(), 1e-12);
  const int k = 5;
  const auto s = subset_solve(ms, A, Ai, k);
  ASSERT_TRUE(s);
  const Eigen::MatrixXd P = covariance_of(ms);  // [x; N]
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(3 + k, 11);  // [x; b_fix] = J [x; N]
  J.topLeftCorner(3, 3).setIdentity();
  J.bottomRightCorner(k, 8) = A.bottomRows(k);
  const Eigen::MatrixXd Pj = J * P * J.transpose();
  const Eigen::MatrixXd Ps = covariance_of(s->ms);
  EXPECT_LT((Ps - Pj).cwiseAbs().maxCoeff(), 1e-9 * Pj.cwiseAbs().maxCoeff());
  const Eigen::VectorXd b_hat = A.bottomRows(k) * ms.n_float;
  EXPECT_LT((s->ms.n_float - b_hat).cwiseAbs().maxCoeff(), 1e-7);
  const Eigen::VectorXd b = b_hat.array().round().matrix();
  const Eigen::MatrixXd Qxb = Pj.topRightCorner(3, k), Qbb = Pj.bottomRightCorner(k, k);
  const Eigen::VectorXd x_expected = ms.x_float - Qxb * Qbb.ldlt().solve(b_hat - b);
  const auto c = condition_on(s->ms, b);
  ASSERT_TRUE(c);
  EXPECT_LT((*c->estimate() - x_expected).cwiseAbs().maxCoeff(), 1e-7);
  const Eigen::MatrixXd C_expected = Pj.topLeftCorner(3, 3) - Qxb * Qbb.ldlt().solve(Qxb.transpose());
  EXPECT_LT((*c->covariance() - C_expected).cwiseAbs().maxCoeff(), 1e-9 * C_expected.cwiseAbs().maxCoeff());
}

// The full set (three weak ambiguities) fails the difference test; the lambda search fixes the
// five precise combinations, and they are the true integers' combinations; the position
// conditioned on them is at the truth.
TEST(PartialFix, LambdaFixesTheSubsetTheFullSetCannotAndItsIntegersAreTrue) {
  const Model m = five_precise_three_weak();
  const MixedSolve ms = solve(m);
  ASSERT_TRUE(ms.ok);
  const FixTests t = tests_no_precision();
  const FixTrial full = test_fix(ms, t);
  ASSERT_TRUE(full.ils_ran);
  EXPECT_FALSE(full.accepted);
  EXPECT_GT(full.pf_ils, 0.3);
  const PartialFixResult r = partial_fix(ms, PartialFix::kLambda, {}, t);
  ASSERT_TRUE(r.accepted);
  ASSERT_TRUE(r.sub);
  EXPECT_EQ(r.trial.dim, 5);
  EXPECT_LE(r.trial.pf_ils, t.pf_bar);
  const Eigen::VectorXd b_true = r.sub->A_fix * m.n_true;
  EXPECT_LT((r.trial.n - b_true).cwiseAbs().maxCoeff(), 1e-9);
  const auto c = condition_on(r.sub->ms, r.trial.n);
  ASSERT_TRUE(c);
  EXPECT_LT((*c->estimate() - m.x_true).norm(), 0.005);
  // The DDs it determines on its own are the precise ones, with their true integers.
  const DeterminedAmbiguities d = determined_ambiguities(*r.sub, r.trial.n);
  for (int j = 0; j < 8; ++j) {
    if (!d.determined[static_cast<size_t>(j)]) continue;
    EXPECT_LT(m.sigma_cyc[static_cast<size_t>(j)], 0.1) << j;
    EXPECT_EQ(d.n_cyc(j), m.n_true(j)) << j;
  }
  EXPECT_FALSE(partial_fix(ms, PartialFix::kOff, {}, t).accepted);
}

TEST(PartialFix, ScoreDropsTheLowestScoredAndFixesTheRestToTheTrueIntegers) {
  const Model m = five_precise_three_weak();
  const MixedSolve ms = solve(m);
  const FixTests t = tests_no_precision();
  const std::vector<double> score = {0.9, 0.1, 0.8, 0.7, 0.2, 0.95, 0.15, 0.6};  // the weak ones lowest
  const PartialFixResult r = partial_fix(ms, PartialFix::kScore, score, t);
  ASSERT_TRUE(r.accepted);
  EXPECT_EQ(r.trial.dim, 5);
  EXPECT_EQ(r.trials, 3);  // 7, 6 refused; 5 accepted
  const DeterminedAmbiguities d = determined_ambiguities(*r.sub, r.trial.n);
  for (int j = 0; j < 8; ++j) {
    const bool precise = m.sigma_cyc[static_cast<size_t>(j)] < 0.1;
    EXPECT_EQ(d.determined[static_cast<size_t>(j)], precise) << j;
    if (precise) {
      EXPECT_EQ(d.n_cyc(j), m.n_true(j)) << j;
    }
  }
  // Scores that put a precise one first: the subsets keep a weak one until too few are left.
  const std::vector<double> wrong_order = {0.1, 0.9, 0.8, 0.7, 0.9, 0.95, 0.9, 0.6};
  const PartialFixResult w = partial_fix(ms, PartialFix::kScore, wrong_order, t);
  EXPECT_FALSE(w.accepted);
}

// A precise ambiguity's float 0.7 cycles off (a slip or multipath the float test let through):
// the subset's bootstrapped failure bound is below P̄_F, so the difference test (μ = 0) accepts
// whatever ILS gives; the fit test refuses it, and with the fit test off the wrong integers would
// be published. The search stops at that subset (Teunissen's) instead of looking further.
TEST(PartialFix, WrongSubsetIsRefusedByTheFitTest) {
  Model m = five_precise_three_weak();
  m.bias_cyc_on = 3;
  m.bias_cyc = 0.7;
  const MixedSolve ms = solve(m);
  FixTests t = tests_no_precision();
  for (PartialFix mode : {PartialFix::kLambda, PartialFix::kScore}) {
    const std::vector<double> score = {0.9, 0.1, 0.8, 0.7, 0.2, 0.95, 0.15, 0.6};
    const PartialFixResult r = partial_fix(ms, mode, score, t);
    EXPECT_FALSE(r.accepted) << to_string(mode);
    EXPECT_TRUE(r.trial.fit_rejected) << to_string(mode);
    FixTests off = t;
    off.fit_threshold = {};
    const PartialFixResult r_off = partial_fix(ms, mode, score, off);
    ASSERT_TRUE(r_off.accepted) << to_string(mode);
    EXPECT_GT((r_off.trial.n - r_off.sub->A_fix * m.n_true).cwiseAbs().maxCoeff(), 0.5) << to_string(mode);
  }
}

// The precision check applies to a subset: with the limit below the conditioned σ, nothing is fixed.
TEST(PartialFix, SubsetFixBeyondThePrecisionLimitIsRefused) {
  const Model m = five_precise_three_weak();
  const MixedSolve ms = solve(m);
  FixTests t = tests_no_precision();
  t.sigma_max_m = 1e-5;
  const PartialFixResult r = partial_fix(ms, PartialFix::kLambda, {}, t);
  ASSERT_TRUE(r.trial.precision_checked);
  EXPECT_FALSE(r.accepted);
  EXPECT_TRUE(r.trial.precision_rejected);
  EXPECT_GT(r.trial.sigma_m, 1e-5);
  t.sigma_max_m = 0.05;
  EXPECT_TRUE(partial_fix(ms, PartialFix::kLambda, {}, t).accepted);
}

// Too few ambiguities left: min_dim bounds the subsets.
TEST(PartialFix, NoSubsetBelowTheMinimumDimension) {
  const Model m = five_precise_three_weak();
  const MixedSolve ms = solve(m);
  FixTests t = tests_no_precision();
  t.min_dim = 6;
  EXPECT_FALSE(partial_fix(ms, PartialFix::kLambda, {}, t).accepted);
  EXPECT_FALSE(partial_fix(ms, PartialFix::kScore, {0.9, 0.1, 0.8, 0.7, 0.2, 0.95, 0.15, 0.6}, t).accepted);
}

}  // namespace
}  // namespace ldrn::rtk
