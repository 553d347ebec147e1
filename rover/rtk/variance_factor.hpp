#pragma once
// Online variance factors of the stochastic model (issue 11: "the float NIS, the w-test and the
// integer-fit statistic χ²-consistent on real data"; RtkOptions::variance_factor).
//
// The model: the true variance of every DD code (phase) observation is k_code (k_phase) times the
// configured one (σ0-with-weighting, or the noise model file's V(el, C/N0)). The engine scales the
// candidates' single-difference variances by the current estimates before it forms the DD system,
// so every statistic downstream (float NIS, code w-test, q(ň₁), P_f,B and the difference test, the
// fixed position covariance of the precision check) sees the scaled model.
//
// The samples (per epoch, from the engine's own solves; no truth):
//   code:  χ²_c = ‖P⊥ ỹ_c‖² of the least-squares fit of the whitened DD code rows of the accepted
//          float solve to the three position unknowns alone (no prior, no carrier rows), with
//          d = n_code − 3 degrees of freedom. It does not depend on the prior, the carrier or the
//          carried ambiguities, and it is not truncated by the float test (a different statistic).
//   phase: on fixed epochs (full fixes), χ²_φ = ‖P⊥ (ỹ_φ − Ã ň)‖² of the whitened carrier rows
//          with the fixed integers removed, fitted to the three position unknowns alone, with
//          d = n_phase − 3.
// Both are computed with the variances in force at that epoch (factor k_used), so the sample in
// units of the configured model is χ²·k_used; under the model χ²/k_true ~ χ²(d).
//
// The estimate (robust, median-unbiased): each sample gives r = (χ² · k_used / d) / m_d with m_d
// the median of χ²(d)/d, so P(r ≤ k_true) = ½ for every d; k̂ is the weighted median of the r's,
// weights d · exp(−(t_now − t_i)/τ) (τ = variance_factor_tau_s: exponential forgetting in time,
// the same memory at 1 Hz and at 30 s). A median, not a mean: an epoch with an undetected outlier,
// a wrong fix (phase), or an exclusion by data snooping moves it by at most its weight. The r's
// are kept in a histogram over ln r (bins of kBinLn = 0.02 from ln 1e-4 to ln 1e3; outside:
// clamped into the end bins), so an update and a median are O(bins).
// Applied: k = clamp(k̂, factor_min, factor_max) once the forgotten weight Σ d·e^(−Δt/τ) reaches
// min_dof, else 1 (the configured model). factor_min is the floor: the engine never believes its
// observations better than σ0·√factor_min (RtkOptions::variance_factor_code_min / _phase_min).
#include <Eigen/Core>
#include <optional>
#include <vector>

#include "common/gnss/time.hpp"
#include "rover/rtk/double_difference.hpp"

namespace ldrn::rtk {

struct VarianceFactorOptions {
  double tau_s = 600.0;      // forgetting time constant, s
  double min_dof = 30.0;     // forgotten Σ dof before the estimate applies
  double factor_min = 0.0;   // floor of the applied factor (> 0)
  double factor_max = 1e3;   // ceiling
};

// One robust running variance factor (the weighted median above).
class VarianceFactorEstimate {
 public:
  explicit VarianceFactorEstimate(VarianceFactorOptions o);
  // A sample χ² with dof degrees of freedom, computed with the variances scaled by k_used, at t.
  // Ignored when dof < 1 or chi2 is not finite and ≥ 0.
  void add(const gnss::GpsTime& t, double chi2, int dof, double k_used);
  // The forgotten weight Σ d e^(−Δt/τ) as of the last sample.
  double weight() const { return weight_; }
  // The weighted median k̂ (nullopt before any sample).
  std::optional<double> median() const;
  // The factor to apply: clamp(k̂) once weight() ≥ min_dof, else 1.
  double factor() const;

  static constexpr double kLnMin = -9.210340371976184;  // ln 1e-4
  static constexpr double kLnMax = 6.907755278982137;   // ln 1e3
  static constexpr double kBinLn = 0.02;

 private:
  VarianceFactorOptions o_;
  std::vector<double> hist_;
  double weight_ = 0;
  std::optional<gnss::GpsTime> t_;
  mutable std::vector<double> med_;  // m_d by d (0 = not yet computed)
  double median_of(int dof) const;
};

// χ² and dof of a least-squares fit of whitened rows y = H δr + e to δr (3 unknowns) alone:
// χ² = ‖y − H δr̂‖², dof = rows − 3 (0 and dof 0 when rows ≤ 3 or H is rank-deficient).
struct FitChi2 {
  double chi2 = 0;
  int dof = 0;
};
FitChi2 position_fit_chi2(const Eigen::MatrixXd& H, const Eigen::VectorXd& y);
// The code rows of a DD system (sys.n_code first rows).
FitChi2 code_fit_chi2(const DdSystem& sys);
// The carrier rows with the integers n_cyc (one per ambiguity column) removed.
FitChi2 phase_fit_chi2(const DdSystem& sys, const Eigen::VectorXd& n_cyc);

// The engine's pair of factors (code, phase): scales candidates, takes the samples.
class StochasticScale {
 public:
  StochasticScale(VarianceFactorOptions code, VarianceFactorOptions phase) : code_(code), phase_(phase) {}
  // Fixes the factors in force for this epoch from the samples of the earlier ones.
  void begin_epoch();
  double code_factor() const { return k_code_; }
  double phase_factor() const { return k_phase_; }
  // Multiplies every candidate's code (phase) variance by the factors in force this epoch.
  void scale(DdCandidates& c) const;
  // Samples from this epoch's accepted float solve and (fixed) its integers, computed with the
  // factors in force (they apply from the next begin_epoch on).
  void observe_float(const gnss::GpsTime& t, const DdSystem& sys);
  void observe_fixed(const gnss::GpsTime& t, const DdSystem& sys, const Eigen::VectorXd& n_cyc);
  const VarianceFactorEstimate& code() const { return code_; }
  const VarianceFactorEstimate& phase() const { return phase_; }

 private:
  VarianceFactorEstimate code_, phase_;
  double k_code_ = 1.0, k_phase_ = 1.0;  // in force this epoch (what scale() applies)
};

}  // namespace ldrn::rtk
