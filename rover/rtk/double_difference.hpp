#pragma once
// Screening and double differences (DESIGN §4 steps 1-2; paper "Robust measurement update").
//
// For every satellite seen by rover and base on a frequency group (system, band) the builder
// chooses one signal per receiver (priority list below), screens it (C/N0, s_theta,
// elevation, half-cycle flag: SignalObs::half_cycle_resolved() of rover and base, RINEX LLI bit 1
// or the receiver's own flag over ldrn_v2), and keeps a DdCandidate. `build_dd_system` then forms, for a
// chosen subset, code and carrier double differences against the best-scored satellite of
// each group, linearised about the rover position of the geometry, whitened by the Cholesky
// factor of the DD covariance D Σ Dᵀ (Σ diagonal: undifferenced σ(el)² of rover and base).
//
// Measurement equations (per DD combination j-k, metres):
//   code:    ∇ΔP   = ∇Δρ + ∇ΔT + ∇ΔI + ε_P
//   carrier: λ∇ΔΦ  = ∇Δρ + ∇ΔT − ∇ΔI + λ N + ε_φ
// with ∇Δ(·) = (·_r^j − ·_r^k) − (·_b^j − ·_b^k); ∂∇Δρ/∂r_rover = −(e_r^j − e_r^k)ᵀ.
#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "common/gnss/observation.hpp"
#include "common/nav/geometry.hpp"
#include "rover/rtk/options.hpp"

namespace ldrn::rtk {

// Antenna phase-centre correction along the line of sight, metres, added to the modelled range.
using AntennaCorrectionFn = std::function<double(const gnss::Signal& sig, double el_rad, double az_rad)>;

struct AntennaModels {
  AntennaCorrectionFn rover;  // empty = none
  AntennaCorrectionFn base;
};

struct DdCandidate {
  gnss::SatId sat;
  gnss::FreqId freq;
  gnss::Signal rover_sig, base_sig;
  double wavelength_m = 0;
  double code_sd_m = 0;     // single difference rover − base of the observed pseudoranges minus base model
  double phase_sd_m = 0;    // same for λΦ
  double model_base_m = 0;  // modelled base range terms (subtracted above)
  double el_rad = 0, az_rad = 0;  // at the rover
  double var_code_sd_m2 = 0, var_phase_sd_m2 = 0;
  double cn0_dbhz = 0;      // lower of rover and base
  std::optional<double> lock_stat;
  // Both receivers' code measurements came from a coherent DLL discriminator (both sent tracking
  // flags: ldrn_v2, a software receiver); nullopt when either did not say (RINEX, ldrn_v1).
  // Carried for the weighting, not used by it: the code noise follows the DLL bandwidth, and the
  // coherent discriminator also runs in the wider post-lock transients (1 and 0.5 Hz against
  // 0.2 Hz steady), so the flag alone does not give the variance (docs/receiver.md
  // "Observation flags").
  std::optional<bool> coherent_code;
  // Carrier phase usable at both receivers (RtkOptions::code_without_phase: a candidate without
  // enters the code rows only: no carrier, or its half-cycle ambiguity unresolved).
  bool has_phase = true;
  double score = 0;         // quality score in [0,1] (higher is better)
  int geo_index = -1;       // index into the rover geometry
};

struct ScreenedSignal {
  gnss::SatId sat;
  gnss::Signal sig;
  std::string reason;  // "cn0", "lock", "elevation", "half_cycle", "no_base", "no_ephemeris", "no_phase"
};

struct DdCandidates {
  std::vector<DdCandidate> list;
  std::vector<ScreenedSignal> screened;
  // Rover–base distance, m, for the ionosphere-weighted model (RtkOptions::ionosphere_weight_ppm;
  // set by the engine; 0: that model contributes nothing).
  double baseline_m = 0;
};

// The C/N0 a signal must reach at one receiver (dB-Hz), from its signal and elevation there
// (RtkOptions::cn0_mask = relative: rover/rtk/cn0_reference.hpp). Empty: cn0_min_dbhz.
using Cn0ThresholdFn = std::function<double(const gnss::Signal& sig, double el_rad)>;
struct Cn0Thresholds {
  Cn0ThresholdFn rover;
  Cn0ThresholdFn base;
};

// Screen and pair the rover and base observations.
DdCandidates make_candidates(const gnss::ObsEpoch& rover, const std::vector<nav::SatGeometry>& rover_geo,
                             const gnss::ObsEpoch& base, const std::vector<nav::SatGeometry>& base_geo,
                             const RtkOptions& opt, const AntennaModels& ant, const Cn0Thresholds& cn0 = {});

// Identity of one DD combination (and of its ambiguity).
struct DdId {
  gnss::FreqId freq;
  gnss::SatId sat, ref;
  int cand = -1;      // index into the candidate list
  int ref_cand = -1;
};

// A whitened linear DD system in the rover position correction δr (about the geometry's
// linearisation point) and one ambiguity (cycles) per carrier DD: y = H_pos δr + H_amb N + e,
// e ~ N(0, I). Rows: n_code code DDs (code_ids, in row order), then n_phase carrier DDs (ids, one
// per ambiguity column). Without code-only candidates code_ids == ids.
struct DdSystem {
  Eigen::MatrixXd H_pos;  // m × 3
  Eigen::MatrixXd H_amb;  // m × n_amb
  Eigen::VectorXd y;      // m
  std::vector<DdId> ids;  // one per ambiguity, in column order
  std::vector<DdId> code_ids;  // one per code row, in row order
  int n_code = 0;
  int n_phase = 0;
  // Before whitening, for residuals in metres: carrier DD rows only (n_phase), y = Hg δr + λ N.
  Eigen::MatrixXd phase_H_pos_m;  // n_phase × 3
  Eigen::VectorXd phase_y_m;      // n_phase
  Eigen::VectorXd wavelength_m;   // n_phase
  // Lower Cholesky factor of the covariance of the code DD rows (n_code × n_code, metres²) when
  // those rows are correlated across groups (the ionosphere-weighted model): the code rows were
  // whitened by it. Empty: each group's code rows were whitened by their own group covariance.
  Eigen::MatrixXd code_chol_m;
};

// The ionosphere-weighted model (RtkOptions::ionosphere_weight_ppm): σ of the single-difference
// slant L1 ionosphere of a satellite at elevation el for a rover–base distance b, metres:
//   σ_I = ppm · 10⁻⁶ · b · M(el),  M(el) = 1 / sqrt(1 − (R_e cos el / (R_e + h))²),
// R_e = 6371 km, h = 350 km (thin-shell obliquity).
double ionosphere_weight_sigma_m(double ppm, double baseline_m, double el_rad);

// Forms the DD system for candidates whose `active[i]` is true. A group is one frequency and one
// (rover, base) tracking-mode pair, so inter-mode phase offsets cancel. The reference of each group is
// its best-scored active candidate with phase (ties: highest elevation; none with phase: the
// best-scored); code-only candidates give code rows only. Groups with fewer than two active candidates are
// skipped. `sbas_with_gps_l1` merges SBAS L1 into the GPS L1 group.
DdSystem build_dd_system(const DdCandidates& c, const std::vector<nav::SatGeometry>& rover_geo,
                         const std::vector<bool>& active, const RtkOptions& opt);

// σ of an undifferenced observation at elevation el for zenith σ0 (RtkOptions::weighting).
double elevation_sigma_m(double sigma0_m, double el_rad, ElevationWeighting w);
// Quality score of a signal in [0,1] (paper: linear combination of C/N0, s_theta, elevation).
double quality_score(double cn0_dbhz, std::optional<double> lock, double el_rad, const RtkOptions& opt);

}  // namespace ldrn::rtk
