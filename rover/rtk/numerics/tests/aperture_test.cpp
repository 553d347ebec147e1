#include "rover/rtk/numerics/aperture.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>

#include "rover/rtk/numerics/aperture_sim.hpp"

using namespace ldrn::rtk;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

DifferenceTestTable small_table() {
  DifferenceTestTable t;
  t.target_pf = 0.001;
  t.dims = {2, 4};
  t.pf_ils_bins = {0.01, 0.1};
  t.mu = {{2.0, 4.0}, {6.0, 8.0}};
  return t;
}

std::string source_dir() {
  const char* s = std::getenv("LDRN_SOURCE_DIR");
  return s ? s : ".";
}

std::uint64_t test_seed(std::uint64_t fallback) {
  if (const char* s = std::getenv("LDRN_TEST_SEED")) return std::strtoull(s, nullptr, 10);
  return fallback;
}

}  // namespace

TEST(DifferenceTable, LookupSemantics) {
  const DifferenceTestTable t = small_table();
  // At or below the target: always accept.
  EXPECT_EQ(difference_threshold(t, 2, 0.0005), 0.0);
  EXPECT_EQ(difference_threshold(t, 2, 0.001), 0.0);
  // On the bins, and log-linear in between.
  EXPECT_DOUBLE_EQ(difference_threshold(t, 2, 0.01), 2.0);
  EXPECT_DOUBLE_EQ(difference_threshold(t, 2, 0.1), 4.0);
  EXPECT_NEAR(difference_threshold(t, 2, std::sqrt(0.01 * 0.1)), 3.0, 1e-12);
  // Between the target (μ = 0) and the first bin.
  EXPECT_NEAR(difference_threshold(t, 2, std::sqrt(0.001 * 0.01)), 1.0, 1e-12);
  // Above the last bin: never accept.
  EXPECT_EQ(difference_threshold(t, 2, 0.2), kInf);
  // Linear in dimension between rows; clamped outside.
  EXPECT_NEAR(difference_threshold(t, 3, 0.01), 4.0, 1e-12);
  EXPECT_NEAR(difference_threshold(t, 3, std::sqrt(0.01 * 0.1)), 5.0, 1e-12);
  EXPECT_DOUBLE_EQ(difference_threshold(t, 1, 0.01), 2.0);
  EXPECT_DOUBLE_EQ(difference_threshold(t, 40, 0.1), 8.0);
  // Degenerate inputs.
  EXPECT_EQ(difference_threshold(t, 0, 0.01), kInf);
  EXPECT_EQ(difference_threshold(t, 2, std::nan("")), kInf);
  EXPECT_EQ(difference_threshold(DifferenceTestTable{}, 2, 0.01), kInf);
  EXPECT_TRUE(difference_test_accepts(1.0, 3.5, 2.5));
  EXPECT_FALSE(difference_test_accepts(1.0, 3.4, 2.5));
}

TEST(DifferenceTable, FormatParseRoundTrip) {
  DifferenceTestTable t = small_table();
  t.mu[1][0] = 1.0 / 3.0;
  const std::string text = format_difference_table(t, "a comment\nover two lines");
  const auto p = parse_difference_table(text, "mem");
  ASSERT_TRUE(p) << p.error().message();
  EXPECT_EQ(p->target_pf, t.target_pf);
  EXPECT_EQ(p->dims, t.dims);
  EXPECT_EQ(p->pf_ils_bins, t.pf_ils_bins);
  EXPECT_EQ(p->mu, t.mu);
}

TEST(DifferenceTable, ParseErrorsNameLineAndField) {
  auto where = [](const std::string& text) {
    const auto p = parse_difference_table(text, "t.csv");
    return p ? std::string("ok") : p.error().where;
  };
  EXPECT_EQ(where("target_pf,0.001\npf_bins,0.01,0.1\n2,1,2\n"), "ok");
  EXPECT_EQ(where("target_pf,0.001\npf_bins,0.01,0.1\n# c\n2,1,x\n"), "t.csv:4:mu");
  EXPECT_EQ(where("target_pf,0.001\npf_bins,0.01,0.1\n2,1\n"), "t.csv:3:mu");
  EXPECT_EQ(where("target_pf,0.001\npf_bins,0.1,0.01\n"), "t.csv:2:pf_bins");
  EXPECT_EQ(where("target_pf,2\n"), "t.csv:1:target_pf");
  EXPECT_EQ(where("target_pf,0.001\npf_bins,0.01\n3,1\n2,1\n"), "t.csv:4:dim");
  EXPECT_EQ(where("target_pf,0.001\npf_bins,0.01\n3,-1\n"), "t.csv:3:mu");
  EXPECT_EQ(where("target_pf,0.001\n2,1\n"), "t.csv:2:dim");
  EXPECT_EQ(where("pf_bins,0.01\n2,1\n"), "t.csv:0:target_pf");
}

TEST(DifferenceTable, DefaultTableMatchesCommittedCsv) {
  const std::string path = source_dir() + "/rover/rtk/numerics/aperture_table_default.csv";
  std::ifstream f(path);
  ASSERT_TRUE(f) << "cannot open " << path;
  std::stringstream ss;
  ss << f.rdbuf();
  const auto p = parse_difference_table(ss.str(), path);
  ASSERT_TRUE(p) << p.error().message();
  const DifferenceTestTable& d = default_difference_table();
  EXPECT_EQ(p->target_pf, d.target_pf);
  EXPECT_EQ(p->dims, d.dims);
  EXPECT_EQ(p->pf_ils_bins, d.pf_ils_bins);
  EXPECT_EQ(p->mu, d.mu);
}

TEST(DifferenceTable, DefaultTableIsSane) {
  const DifferenceTestTable& t = default_difference_table();
  EXPECT_EQ(t.target_pf, 0.001);
  ASSERT_EQ(t.dims.size(), 40u);
  EXPECT_EQ(t.dims.front(), 1);
  EXPECT_EQ(t.dims.back(), 40);
  ASSERT_GE(t.pf_ils_bins.size(), 5u);
  for (std::size_t i = 0; i < t.dims.size(); ++i) {
    ASSERT_EQ(t.mu[i].size(), t.pf_ils_bins.size());
    for (std::size_t b = 0; b < t.pf_ils_bins.size(); ++b) {
      EXPECT_TRUE(std::isfinite(t.mu[i][b]) && t.mu[i][b] >= 0.0);
      if (t.pf_ils_bins[b] <= t.target_pf) {
        EXPECT_EQ(t.mu[i][b], 0.0);
      }
      if (b > 0) {
        EXPECT_GE(t.mu[i][b], t.mu[i][b - 1]) << "dim " << t.dims[i];
      }
    }
    // A weak model needs a real threshold: μ at the last bin is clearly positive.
    EXPECT_GT(t.mu[i].back(), 1.0) << "dim " << t.dims[i];
    EXPECT_LT(t.mu[i].back(), 50.0) << "dim " << t.dims[i];
  }
  // The lookup is non-decreasing in P_f,B for every dimension (fine grid).
  for (int dim = 1; dim <= 45; ++dim) {
    double prev = 0.0;
    for (double lp = -4.0; lp <= std::log10(t.pf_ils_bins.back()); lp += 0.05) {
      const double mu = difference_threshold(t, dim, std::pow(10.0, lp));
      EXPECT_GE(mu, prev) << "dim " << dim << " pf 1e" << lp;
      prev = mu;
    }
  }
}

TEST(DifferenceTable, GeneratorReproducesDefaultRows) {
  const DifferenceTestTable& d = default_difference_table();
  const DefaultTableProvenance prov = default_difference_table_provenance();
  TableOptions o;
  o.target_pf = d.target_pf;
  o.pf_bins = d.pf_ils_bins;
  o.dims = {3, 7};
  o.n_geometries = prov.n_geometries;
  o.samples_per_geometry = prov.samples_per_geometry;
  o.seed = prov.seed;
  o.confidence_z = prov.confidence_z;
  const DifferenceTestTable t = build_difference_table(o);
  EXPECT_EQ(t.mu[0], d.mu[2]);
  EXPECT_EQ(t.mu[1], d.mu[6]);
}

TEST(DifferenceTable, FreshSimulationMeetsTargetWithoutGrossConservatism) {
  const std::uint64_t seed = test_seed(987654321);
  std::cout << "seed " << seed << " (set LDRN_TEST_SEED to change)\n";
  const DifferenceTestTable& t = default_difference_table();
  struct Cell {
    int dim;
    double pf;
  };
  for (const Cell cell : {Cell{4, 0.02}, Cell{10, 0.05}, Cell{16, 0.1}}) {
    CellOptions c;
    c.dim = cell.dim;
    c.pf_ils = cell.pf;
    c.n_geometries = 200;
    c.samples_per_geometry = 500;
    c.seed = seed + static_cast<std::uint64_t>(cell.dim);
    const auto samples = simulate_difference_cell(c);
    ASSERT_EQ(samples.size(), 100000u);
    const double mu = difference_threshold(t, cell.dim, cell.pf);
    ASSERT_GT(mu, 0.0);
    const ApertureRates at = evaluate_difference_threshold(samples, mu);
    const ApertureRates strict = evaluate_difference_threshold(samples, 1.5 * mu);
    const ApertureRates lax = evaluate_difference_threshold(samples, 0.5 * mu);
    std::cout << "dim " << cell.dim << " P_f,B " << cell.pf << ": mu " << mu << "  P_F(mu) "
              << at.p_fail << " P_S(mu) " << at.p_success << "  P_F(mu/2) " << lax.p_fail
              << "  P_S(1.5mu) " << strict.p_success << "\n";
    // Meets the fixed failure rate (2× allows for Monte Carlo noise of table and check).
    EXPECT_LE(at.p_fail, 2.0 * t.target_pf) << "dim " << cell.dim;
    // Not grossly conservative: halving μ breaks the target, and 1.5 μ costs real success.
    EXPECT_GT(lax.p_fail, t.target_pf) << "dim " << cell.dim;
    EXPECT_GT(at.p_success - strict.p_success, 0.02) << "dim " << cell.dim;
    // The ILS failure rate alone exceeds the target, so the test is doing work.
    EXPECT_GT(evaluate_difference_threshold(samples, 0.0).p_fail, 2.0 * t.target_pf);
  }
}

TEST(DifferenceTable, FixedFailureRateMuOnSyntheticSamples) {
  // 1000 samples, 10 wrong with diffs 1..10: P̄_F = 0.003 allows 3 wrong accepts → μ just
  // above 7 (accepting 8, 9, 10).
  std::vector<DifferenceSample> s(990, DifferenceSample{20.0, true});
  for (int i = 1; i <= 10; ++i) s.push_back({static_cast<double>(i), false});
  const double mu = fixed_failure_rate_mu(s, 0.003, 0.0);
  EXPECT_GT(mu, 7.0);
  EXPECT_LT(mu, 7.0 + 1e-12);
  const ApertureRates r = evaluate_difference_threshold(s, mu);
  EXPECT_DOUBLE_EQ(r.p_fail, 0.003);
  EXPECT_DOUBLE_EQ(r.p_success, 0.99);
  EXPECT_EQ(fixed_failure_rate_mu(s, 0.02, 0.0), 0.0);  // 10 ≤ 20 allowed: accept all
  // With a confidence margin of z = 1: allowed = ⌊3 − √3⌋ = 1 → μ just above 9.
  const double mu_z = fixed_failure_rate_mu(s, 0.003, 1.0);
  EXPECT_GT(mu_z, 9.0);
  EXPECT_LT(mu_z, 9.0 + 1e-12);
}
