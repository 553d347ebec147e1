// `ldrn_rover consistency`: are the engine's test statistics distributed as the model says, on
// real data? (issue 11: "the float NIS, the w-test and the integer-fit statistic χ²-consistent on
// real data: their empirical distributions on fixed-correct real epochs against the nominal ones").
//
//   ldrn_rover consistency --rover R.obs --base B.obs --nav N [--nav N2 …]
//       (--rover-ecef X,Y,Z | --rover-llh LAT,LON,H) [--base-ecef … | --base-llh …]
//       [--profile P] [--config c.toml] [--set k=v …] [--max-fix-error-m 0.05] [--open-tests]
//       --out PREFIX
//
// Runs the engine over a session with a known (static) rover position and keeps the epochs whose
// fix is within --max-fix-error-m of it ("fixed-correct"). From each, three statistics and their
// nominal distribution under the engine's stochastic model:
//   nis: χ² of the float solve's whitened residual (prior + DD rows), ~ χ²(dof), dof = EpochDiagnostics::nis_dof;
//   w:   every tested code w-test value, ~ N(0, 1), taken as |w| (two-sided, the test's use);
//   q1:  the integer-fit statistic q(ň₁) of the accepted integers, ~ χ²(n) for the right integers.
// Each sample becomes u = F₀(stat) with its nominal CDF F₀ (χ²(dof), χ²(n), or 2Φ(|w|) − 1), so
// samples of different dof pool: under the model u ~ U(0, 1), and the exceedance rate of the
// nominal (1 − α) quantile is α.
// --open-tests: NIS and w thresholds set out of reach and the fit test off, so the three tests do
// not truncate what they measure (the fixed-correct selection uses the truth instead); the
// difference test still decides what is fixed. Without it the statistics are those of the
// configured engine (truncated at its thresholds).
// Writes PREFIX.samples.csv (stat,value,dof,u,z with z = Φ⁻¹(u), the normal score of the Q-Q
// plot), PREFIX.quantiles.csv and prints the same quantile table: per statistic n, the mean of
// stat/dof (nominal 1; for w the mean of w², nominal 1), and for α ∈ {0.5, 0.1, 0.05, 0.01, 0.001}
// the measured exceedance rate of the nominal (1 − α) quantile.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fmt/format.h>

#include "common/gnss/constants.hpp"
#include "rover/app/known_position_session.hpp"
#include "rover/app/rtk_postprocess.hpp"
#include "rover/config/rtk_config.hpp"
#include "rover/config/rtk_profiles.hpp"
#include "rover/rtk/numerics/distributions.hpp"

namespace ldrn::rover {

namespace {
struct ConsistencyArgs : KnownPositionSession {
  double max_fix_error_m = 0.05;
  bool open_tests = false;
} g;

struct Sample {
  const char* stat;
  double value;
  int dof;  // 0 for w
  double u;
};

constexpr double kAlphas[] = {0.5, 0.1, 0.05, 0.01, 0.001};
}  // namespace

CLI::App* add_consistency_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("consistency",
                                 "empirical distributions of the float NIS, the code w-test and the integer-fit "
                                 "statistic on fixed-correct epochs of a session with a known rover position, "
                                 "against their nominal chi-square / normal distributions");
  add_known_position_options(*cmd, g);
  cmd->add_option("--max-fix-error-m", g.max_fix_error_m, "fixed-correct: within this distance of the known position (m)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--open-tests", g.open_tests,
                "NIS and w-test thresholds out of reach, fit test off: the statistics untruncated by their own tests");
  cmd->add_option("--out", g.out, "output prefix: PREFIX.samples.csv, PREFIX.quantiles.csv")->required();
  return cmd;
}

int run_consistency_command() {
  std::vector<std::string> open;
  if (g.open_tests)
    for (const char* s : {"test_thresholds=constant", "nis_threshold=1e6", "float_wtest_max=1e3", "fix_q1_per_dim_max=0"})
      open.emplace_back(s);
  const auto known = prepare_known_position_session(g, "consistency", open);
  if (!known) {
    fmt::print(stderr, "error: {}\n", known.error().message());
    return 2;
  }
  std::vector<Sample> samples;
  size_t fixed = 0, correct = 0;
  g.pp.on_epoch = [&](const rtk::EpochSolution& s) {
    if (s.status != rtk::FixStatus::kFixed) return;
    ++fixed;
    if ((s.r_ecef_m - *known).norm() > g.max_fix_error_m) return;
    ++correct;
    const auto& d = s.diag;
    if (d.nis_dof > 0) {
      const double chi2 = d.nis_per_dof * d.nis_dof;
      samples.push_back({"nis", chi2, d.nis_dof, rtk::chi2_cdf(chi2, d.nis_dof)});
    }
    for (double w : d.wtest_w) samples.push_back({"w", std::abs(w), 0, 2.0 * rtk::normal_cdf(std::abs(w)) - 1.0});
    if (d.ils_dim > 0) samples.push_back({"q1", d.q1, d.ils_dim, rtk::chi2_cdf(d.q1, d.ils_dim)});
  };
  if (const int rc = run_rtk_postprocess(g.pp); rc != 0) return rc;
  std::FILE* fs = std::fopen((g.out + ".samples.csv").c_str(), "w");
  std::FILE* fq = std::fopen((g.out + ".quantiles.csv").c_str(), "w");
  if (!fs || !fq) {
    fmt::print(stderr, "error: {}: cannot open for writing\n", g.out);
    if (fs) std::fclose(fs);
    if (fq) std::fclose(fq);
    return 2;
  }
  fmt::print(fs, "stat,value,dof,u,z\n");
  for (const auto& s : samples) {
    const double u = std::clamp(s.u, 1e-15, 1.0 - 1e-15);
    fmt::print(fs, "{},{:.6g},{},{:.6g},{:.4f}\n", s.stat, s.value, s.dof, s.u, rtk::normal_quantile(u));
  }
  std::fclose(fs);
  fmt::print(fq, "stat,n,mean_per_dof");
  for (double a : kAlphas) fmt::print(fq, ",rate_at_{}", a);
  fmt::print(fq, "\n");
  fmt::print("{} fixed epochs, {} within {} m of the known position (fixed-correct){}\n", fixed, correct,
             g.max_fix_error_m, g.open_tests ? "; tests open" : "");
  fmt::print("| stat | n | mean stat/dof (nominal 1) |");
  for (double a : kAlphas) fmt::print(" > q({}) (nominal {}) |", 1 - a, a);
  fmt::print("\n|---|---|---|");
  for (size_t i = 0; i < std::size(kAlphas); ++i) fmt::print("---|");
  fmt::print("\n");
  for (const char* stat : {"nis", "w", "q1"}) {
    size_t n = 0;
    double sum = 0;
    std::vector<size_t> over(std::size(kAlphas), 0);
    for (const auto& s : samples) {
      if (std::string_view(s.stat) != stat) continue;
      ++n;
      sum += s.dof > 0 ? s.value / s.dof : s.value * s.value;
      for (size_t i = 0; i < std::size(kAlphas); ++i) over[i] += s.u > 1.0 - kAlphas[i];
    }
    const double mean = n ? sum / static_cast<double>(n) : 0.0;
    fmt::print(fq, "{},{},{:.4f}", stat, n, mean);
    fmt::print("| {} | {} | {:.3f} |", stat, n, mean);
    for (size_t i = 0; i < std::size(kAlphas); ++i) {
      const double r = n ? static_cast<double>(over[i]) / static_cast<double>(n) : 0.0;
      fmt::print(fq, ",{:.5f}", r);
      fmt::print(" {:.4f} |", r);
    }
    fmt::print(fq, "\n");
    fmt::print("\n");
  }
  std::fclose(fq);
  fmt::print(stderr, "-> {}.samples.csv, {}.quantiles.csv\n", g.out, g.out);
  return correct > 0 ? 0 : 3;
}

}  // namespace ldrn::rover
