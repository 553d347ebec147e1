#pragma once
// The RTK engine (DESIGN §4; paper "Precise positioning"): single-baseline RTK with one epoch of
// integer states at a time.
//
// Per epoch:
//  1. propagate the real state x = [r_ecef_m; v_ecef_mps] (nearly constant velocity, velocity
//     random walk with q_h = vel_noise_h², q_v = vel_noise_v² in local ENU); when that cannot be
//     done (time backwards, Q not positive definite) reset from the code solution, flagged
//     (EpochDiagnostics::time_update_failed);
//  2. screen signals and form code + carrier double differences against the base;
//  3. augment with one diffuse float ambiguity per carrier DD and triangularise
//     [R_x 0; H_x H_N] [x; N] = [z_x; y] by Householder QR (columns ordered [x, N], so the
//     lower-right block R_NN is the marginal square-root information of N);
//  4. float-level test: χ² of the whitened residual per degree of freedom (m − n_N) against
//     nis_threshold; on failure, scored N-choose-1 exclusion (then N-choose-m) to
//     exclusion_depth trials, reset past it;
//  5. LAMBDA ILS on (N̂, R_NN); difference test q₂ − q₁ ≥ μ(n, P_f,ILS) with the fixed-failure-
//     rate table for pf_bar; on failure N-choose-1 exclusion only;
//  6. fixed: condition x on N = ň (x̌ = R_xx⁻¹ (z_x − R_xN ň), information R_xx) and propagate
//     it; float: marginalise N and propagate the marginal of x. No integer state survives.
//
// Persistent ambiguities (RtkOptions::ambiguity_mode = kPersistent; beyond the paper, its future
// work). The state is then [x; N_c]: x as above and one float DD ambiguity per carried key
// (frequency, satellite, reference), kept as mean and joint covariance P between epochs
// (ambiguities nearly constant: P_xx ← F P_xx Fᵀ + Q, P_xN ← F P_xN, P_NN ← P_NN + q_N dt I with
// q_N = persist_amb_noise_cyc², for phase errors that are not white).
//  a. continuity: every candidate's phase at rover and base is checked against the previous epoch
//     (phase_continuity.hpp: LLI, Doppler-predicted phase change, geometry-free change, gap); the
//     lock/C/N0 screens apply through the candidate list (a screened signal is no candidate).
//     A key is carried when its satellite and its reference are continuous at both receivers.
//  a'. (RtkOptions::slip_innovation_test) a phase with neither Doppler nor a second carrier on
//     its satellite (an L1-only receiver without Doppler: nothing in one receiver's observations
//     can vouch for it) is carried on LLI and gap alone, and the carried ambiguity is tested
//     against this epoch instead: with the joint prior rows of step b beside the DD rows, the
//     hypothesis "N_j jumped by an unknown Δ since" is one extra real parameter on the prior rows
//     (column −A_prior[:, N_j]); its w² = χ²₀ − χ²_j (Baarda's w-test of the prior, the
//     time-differenced phase against the position change the filter predicts, jointly with every
//     other carried ambiguity). The largest |w| beyond z(slip_test_alpha) marks that phase not
//     continuous (its satellite's, or the reference's when the satellite is verified) and the
//     test repeats; a slip the geometry cannot separate (e.g. on the reference) fails the float
//     test of step c instead. Verified phases (Doppler, geometry-free) are not tested.
//  b. the DD system's ambiguity j takes its prior from the carried state: the same key directly, or
//     after a change of reference r₀ → r, N(j, r) = N(j, r₀) − N(r, r₀) (a linear map T of the
//     carried vector); otherwise it is diffuse (new). The joint prior over [x; T N_c] (mean
//     [0; T N̂_c], covariance [P_xx, P_xN Tᵀ; T P_Nx, T P_NN Tᵀ]) enters as whitened rows beside the DD
//     rows; the float test's dof become m + k − n_N (k carried ambiguities enter with a prior).
//  c. the float test fails with a carried prior → the carried state is dropped (every ambiguity
//     diffuse, the one-epoch solve) before the exclusion-then-reset path; a reset drops it too.
//  d. LAMBDA and the difference test (and the integer-fit test) run on the whole set every epoch
//     (re-validation); a fix whose integers differ from the last validated ones on a key carried
//     directly since is refused and the carried state dropped (two different integer sets on a
//     continuous phase: one was wrong).
//  d'. (RtkOptions::persist_epoch_fit_test) a fix trial whose float rests on carried ambiguities
//     takes its integer-fit test from this epoch alone: epoch_fit_chi2, the χ² of the epoch's DD
//     rows with N = ň and the position free, against fit_threshold(m − 3), instead of q(ň₁) of
//     the carried float (which integrates time-correlated errors as if they were white).
//  e. the float joint posterior [x̂; N̂] is what is carried (not the fixed solution): an accepted fix
//     is published, never held.
//  f. epoch-engine fallback (RtkOptions::persist_epoch_fallback): beside the carried state the
//     engine keeps the prior the one-epoch engine would have, (x̌_e, R_e): x conditioned on the
//     last fix (of either path), else the fallback's own float marginal, else the carried float's
//     marginal; propagated by the same F, Q. When the carried state gives no fix (steps b-d, with
//     aperture exclusion and partial fixing), the epoch is solved once more exactly as the epoch
//     mode solves it, from (x̌_e, R_e) with every ambiguity diffuse (the DD system moved to the
//     prior's centre, y ← y − H δ, δ = x̌_e − x̂), and its fix, through the same tests and the same
//     re-validation against the validated integers, is published. Without it persistent mode
//     loses the one thing the epoch mode carries: after a fix, an ambiguity that is not carried
//     (a phase the continuity checks cannot vouch for, e.g. a single-frequency track without
//     Doppler) starts from a float position prior, where the epoch mode starts from x | ň
//     (bench/realdata/README.md "Partial fixing and persistent mode").
//
// Confirmed carried fixes (RtkOptions::ambiguity_mode = kConfirmed; beyond the paper): the engine
// is the epoch mode, and owns a second engine, in persistent mode with the same options, that
// processes every epoch beside it. Where the epoch mode is fixed its solution is published; where
// it is not, the persistent engine's fix is, if an epoch fix confirmed its run
// (fix_confirmation.hpp: both fixed within confirm_tolerance_m since the persistent engine's run
// began, recently enough). Neither engine's state ever takes the other's solution: the epoch
// engine's prior is its own, so its fixes stay independent of the carried state they confirm.
//
// Partial fixing (RtkOptions::partial_fix ≠ kOff; beyond the paper; partial_fix.hpp has the
// algebra). After step 5 has failed on the full set and on every aperture exclusion trial, the
// float solve of the whole accepted set (fs, before any aperture exclusion) is searched for a
// nested subset of its ambiguities in a model-only order (kLambda: the decorrelated z = Zᵀ N, most
// precise last; kScore: the DD ambiguities, lowest score dropped first), each subset b_fix = A_fix N
// of dimension k tested as a full set is (difference test with μ(k, P_f,B(k)), integer-fit test at
// k, precision check of x | b_fix); the first that passes is the fix. The published state is then
// x conditioned on b_fix = b̌ with the other combinations marginalised (epoch mode propagates it, as
// it does a full fix); the residuals (.fixed_dd.csv, calibrate-noise/-pcv) are those of the DDs the
// subset determines on its own (N_j a function of b_fix alone: score subsets, the kept DDs). In
// persistent mode the re-validation of step d applies per fixed combination: a combination whose
// DDs all carry a validated integer must equal the same combination of those integers; a partial
// fix then validates only the DDs it determines.
#include <cstdint>
#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/gnss/observation.hpp"
#include "common/nav/nav_store.hpp"
#include "rover/rtk/cn0_reference.hpp"
#include "rover/rtk/double_difference.hpp"
#include "rover/rtk/fix_confirmation.hpp"
#include "rover/rtk/fix_track.hpp"
#include "rover/rtk/numerics/aperture.hpp"
#include "rover/rtk/numerics/srif.hpp"
#include "rover/rtk/options.hpp"
#include "rover/rtk/variance_factor.hpp"

namespace ldrn::rtk {

enum class FixStatus { kNone, kSingle, kFloat, kFixed };
std::string to_string(FixStatus s);

struct Exclusion {
  gnss::SatId sat;
  gnss::FreqId freq;
  std::string stage;  // "float", "float_w" (flagged by the code w-test), "aperture" or "aperture_w" (aperture_fit_guided)
};

// Post-fit carrier DD residual of a fixed epoch (metres): what the model leaves, e.g. antenna
// phase-centre variation differences between the satellites' elevations.
struct DdResidual {
  gnss::FreqId freq;
  gnss::SatId sat, ref;
  double el_sat_rad = 0, el_ref_rad = 0;
  double phase_m = 0;                             // at the fixed position
  Eigen::Vector3d h_pos = Eigen::Vector3d::Zero();  // ∂(DD range)/∂r_rover, m/m
  std::int64_t n_fixed_cyc = 0;  // the fixed DD integer: (rover − base) of (sat − ref), cycles
};

struct EpochDiagnostics {
  int n_candidates = 0;           // signals paired and passing screening
  int n_screened = 0;             // signals dropped by screening
  std::vector<ScreenedSignal> screened;
  int n_dd = 0;                   // DD combinations used in the final solution
  std::vector<Exclusion> excluded;
  double nis_per_dof = 0;         // float test statistic (accepted subset): χ²/dof
  int nis_dof = 0;                // its degrees of freedom (rows incl. carried priors − ambiguities)
  double wtest_max = 0;           // largest |w| of the DD code rows (accepted subset; w-test on)
  std::vector<double> wtest_w;    // every tested w of the accepted subset (~N(0,1) under the model)
  double wtest_threshold = 0;     // |w| threshold in force (0 = no w-test)
  int wtest_groups_skipped = 0;   // DD groups of the accepted subset whose code covariance did not factorise
                                  // (Cholesky failed): their signals were not w-tested
  double nis_threshold = 0;       // per dof, at nis_dof (test_thresholds: constant or from the rate)
  double fit_threshold = 0;       // integer-fit test: refuse when fit_stat > this (0 = off), at ils_dim (or the epoch fit's dof)
  double fit_stat = 0;            // its statistic: q1, or the current-epoch fit χ² (persist_epoch_fit_test, a carried trial)
  int float_trials = 0;           // subsets tried at the float level
  int aperture_trials = 0;
  int ils_dim = 0;
  double q1 = 0, q2 = 0, mu = 0;  // difference test: accept when q2 - q1 >= mu
  double pf_ils = 1.0;            // bootstrapped ILS failure-rate bound
  bool reset = false;
  bool time_update_failed = false;  // the prior could not be propagated (dt < 0, or Q not positive definite):
                                    // the state was reset from the code solution (reset = true) or, when that
                                    // failed too, dropped (status none; the next epoch starts afresh)
  bool float_test_failed = false;
  bool fit_rejected = false;      // a candidate fix failed the integer-fit test (last trial)
  bool geometry_rejected = false; // a candidate fix of this epoch (any trial) had a carrier geometry short of 3-D
                                  // (fix_phase_geometry_min)
  double phase_geometry_min = 0;  // smallest singular value of the last checked fix trial's carrier DD geometry
  bool precision_rejected = false;  // a candidate fix of this epoch (any trial) had its own position σ beyond
                                    // fix_radius_m / z (fix_radius_m, fix_radius_alpha)
  double fix_sigma_m = 0;         // sqrt(λ_max) of the last checked fix trial's conditioned position covariance, m
  int partial_trials = 0;         // partial_fix on: subsets tested after the full set failed (partial_fix.hpp)
  int n_amb_fixed = 0;            // ambiguity combinations fixed (= ils_dim of the fix; below n_dd on a partial fix), 0 = not fixed
  // Dynamics consistency (fix_dynamics_alpha, fix_track.hpp) of the accepted candidate fix:
  bool dynamics_tested = false;   // a recent track of published fixes existed and the candidate was tested
  double dynamics_d2 = 0;         // its νᵀ S⁻¹ ν (χ²(3) for a right fix)
  bool dynamics_rejected = false; // d² beyond χ²_α(3): published float
  bool start_rejected = false;    // no recent track, and P_f,B above fix_start_pf_ils_max: published float
  bool fix_probation = false;     // a fix on probation: its position carried no tighter than fix_probation_pos_sigma_m
  double age_s = 0;               // rover time - base time
  // ambiguity_mode = persistent only:
  int n_amb_carried = 0;          // ambiguities of the final solve with a prior from earlier epochs
  int n_phase_breaks = 0;         // candidates whose phase failed a continuity check (phase_continuity.hpp)
  bool carried_dropped = false;   // the carried state was dropped (float test failed with it, or a fix disagreed)
  bool fix_inconsistent = false;  // a fix was refused: integers differ from the last validated ones
  bool epoch_fallback = false;    // the epoch-engine fallback ran (no fix on the carried state; persist_epoch_fallback)
  // ambiguity_mode = confirmed: this solution is the persistent engine's (the epoch engine's was
  // not fixed; fix_confirmation.hpp), and the strength of the confirmation it rests on.
  bool carried_confirmed = false;
  int confirm_strength = 0;
  // variance_factor on (variance_factor.hpp): the factors the code and phase variances were
  // scaled by this epoch (1 = the configured model; also when off).
  double variance_factor_code = 1.0, variance_factor_phase = 1.0;
  std::vector<DdResidual> residuals;  // fixed epochs only
};

struct EpochSolution {
  gnss::GpsTime time;
  FixStatus status = FixStatus::kNone;
  gnss::Vec3 r_ecef_m{0, 0, 0};
  gnss::Vec3 v_ecef_mps{0, 0, 0};
  Eigen::Matrix3d cov_r_m2 = Eigen::Matrix3d::Zero();
  int n_sats = 0;
  double ratio = 0;  // q2/q1, as RTKLIB reports it
  EpochDiagnostics diag;
};

// Beyond the paper: Baarda w-test of the DD code rows of one float solve (data snooping).
// The system is the one the float test triangularises, whitened: rows [R_prior 0; H_x H_N],
// right-hand side [0; y] (the prior is centred). For each candidate k of the DD system the
// hypothesis "an outlier on k's code" is a direction c_k in the DD code rows: the unit vector of
// k's row, or −1 on every row of its group when k is the group's reference; whitened by the
// group's DD covariance factor L (C = diag(v_j) + v_ref 1 1ᵀ, as build_dd_system), c̃ = L⁻¹ c.
// With the residual ẽ = P⊥ b and P⊥ = I − A (AᵀA)⁻¹ Aᵀ (from the thin Q of A),
//   w_k = c̃ᵀ ẽ / sqrt(c̃ᵀ P⊥ c̃)  ~ N(0, 1) under the model,
// and w_k² equals the drop of χ² when k's code is removed. Carrier directions are not tested: each
// carrier DD has its own diffuse ambiguity, so c̃ᵀ P⊥ c̃ = 0 (no redundancy). Hypotheses with a
// local redundancy c̃ᵀ P⊥ c̃ / c̃ᵀ c̃ below 1e-6 are skipped.
// A group whose DD covariance C does not factorise (not positive definite: a zero or non-finite
// variance) cannot be whitened; its hypotheses are not tested and the group is counted.
struct CodeWTest {
  std::vector<double> w;  // per candidate (index into DdCandidates::list); 0 where not tested
  double w_max = 0;       // largest |w|
  int cand = -1;          // its candidate (ties: the lower-scored), -1 when nothing was testable
  int groups_skipped = 0; // DD groups whose covariance factorisation failed (not tested)
};
// R_prior: n_x × n_x square-root information of the real states, position first (n_x ≥ 3).
CodeWTest code_wtest(const Eigen::MatrixXd& R_prior, const DdSystem& sys, const DdCandidates& c);

// Strength of a carrier DD geometry in its weakest direction (RtkOptions::fix_phase_geometry_min):
// the smallest (third) singular value σ₃ of H (n_phase × 3, rows ∂(DD range)/∂r_rover, unit-free
// line-of-sight differences e^k − e^j). σ₃ = min over unit d of ‖H d‖: 0 when the rows span fewer
// than three directions (e.g. two GPS and one Galileo satellite pair, however many carriers), and
// the position error along that d is then unseen by the fixed carrier. 0 for fewer than three rows.
double phase_geometry_strength(const Eigen::MatrixXd& H_pos);

// The current-epoch integer fit (RtkOptions::persist_epoch_fit_test): the χ² of the whitened DD
// rows of sys with the ambiguities fixed to n_cyc and the position free (least squares on H_pos,
// no prior), χ²_e = ‖(I − H (HᵀH)⁻¹ Hᵀ)(y − H_N n)‖², and its degrees of freedom m − 3. dof ≤ 0
// (or H_pos of rank < 3): {0, 0}.
struct EpochFit {
  double chi2 = 0;
  int dof = 0;
};
EpochFit epoch_fit_chi2(const DdSystem& sys, const Eigen::VectorXd& n_cyc);

// Largest standard deviation of a position covariance, m: sqrt of its largest eigenvalue (the σ
// along the weakest direction; RtkOptions::fix_radius_m). 0 for a non-finite C, +inf when C has
// a negative eigenvalue (not a covariance).
double position_sigma_max_m(const Eigen::Matrix3d& C);

class RtkEngine {
 public:
  RtkEngine(RtkOptions opt, const nav::NavStore& nav, const gnss::Vec3& base_ecef_m, AntennaModels antennas,
            DifferenceTestTable table);
  // Process one rover epoch with the base epoch to difference against (same time or older).
  EpochSolution process(const gnss::ObsEpoch& rover, const gnss::ObsEpoch* base);
  const RtkOptions& options() const { return opt_; }

 private:
  EpochSolution process_own(const gnss::ObsEpoch& rover, const gnss::ObsEpoch* base);  // this engine alone
  struct FloatSolve;
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  using Mat6 = Eigen::Matrix<double, 6, 6>;

  bool reset_from_code(const gnss::ObsEpoch& rover, EpochDiagnostics& d);
  // Propagates x_, R_ over dt_s ≥ 0 (dt_s = 0: unchanged). False, state untouched, when dt_s < 0
  // or the SRIF update fails (Q not positive definite, e.g. zero velocity noise).
  bool time_update(double dt_s);
  FloatSolve solve_float(const DdCandidates& c, const std::vector<nav::SatGeometry>& geo, const std::vector<bool>& active) const;
  bool float_search(const DdCandidates& c, const std::vector<nav::SatGeometry>& geo, std::vector<bool>& active,
                    FloatSolve& out, EpochDiagnostics& d) const;
  // Persistent mode: whitened prior rows [A | b] over [δx (6); N (sys columns)] from the carried
  // state (engine header, step b); A has no rows when nothing is carried. from[j] = 1 when column
  // j's prior is the same key, 2 when mapped across a change of reference, 0 diffuse.
  struct PriorRows {
    Eigen::MatrixXd A;
    Eigen::VectorXd b;
    std::vector<int> from;
    int n_carried = 0;
  };
  PriorRows carried_prior(const DdSystem& sys, const DdCandidates& c) const;
  // Per candidate: continuous at rover and base; verified[i]: by a Doppler or geometry-free test
  // at both (not by LLI alone: slip_innovation_test).
  std::vector<bool> continuity(const DdCandidates& c, const gnss::ObsEpoch& rover, const gnss::ObsEpoch& base,
                               std::vector<bool>& verified) const;
  // Step a' (slip_innovation_test): the innovation w-test of every carried ambiguity that rests on
  // an unverified phase; marks the flagged candidates not continuous, largest |w| first, until
  // none exceeds z(slip_test_alpha). Returns how many were marked.
  int screen_carried_slips(const DdCandidates& c, const std::vector<nav::SatGeometry>& geo);
  void carry(const FloatSolve& f);
  // Thresholds in force (RtkOptions::test_thresholds), cached per dof / dimension.
  double nis_threshold_per_dof(int dof) const;
  double fit_threshold(int n) const;
  // C/N0 thresholds of this epoch (cn0_mask = relative: learnt references, cn0_reference.hpp).
  Cn0Thresholds cn0_thresholds() const;
  // The publish decision's dynamics check (fix_dynamics_alpha, fix_start_pf_ils_max) of a
  // candidate fix conditioned state c (about x_); updates the track when published. True: publish.
  // c: the state conditioned on the fix, as a correction about base_x (x_, or xe_ for the fallback's fix).
  bool dynamics_check(const gnss::GpsTime& t, const SrifState& c, const Vec6& base_x, EpochDiagnostics& d);

  RtkOptions opt_;
  const nav::NavStore& nav_;
  gnss::Vec3 base_ecef_m_;
  AntennaModels ant_;
  DifferenceTestTable table_;
  double wtest_threshold_ = 0;  // |w| threshold, 0 = no w-test
  double fix_sigma_max_m_ = 0;  // fix precision check: largest σ of a fixed position, 0 = off
  mutable std::vector<double> nis_thr_cache_, fit_thr_cache_;  // by dof / n, 0 = not yet computed
  Cn0Reference rover_cn0_, base_cn0_;  // cn0_mask = relative: learnt per receiver
  std::optional<gnss::GpsTime> base_cn0_time_;  // the base epoch last learnt from (a base epoch serves several rover epochs)
  FixTrack track_;                     // published fixes (fix_track.hpp)
  int fixes_in_run_ = 0;               // consecutive fixed epochs up to the last (fix_probation_epochs)
  StochasticScale vf_;                 // variance_factor: online code/phase variance factors
  bool initialized_ = false;
  gnss::GpsTime t_last_;
  Vec6 x_ = Vec6::Zero();   // state estimate
  Mat6 R_ = Mat6::Zero();   // its square-root information (upper triangular)
  // Persistent mode (engine header): the carried float ambiguities, their joint covariance with x,
  // this epoch's continuity per candidate, the previous epochs and the last validated integers.
  struct Carried {
    std::vector<DdId> ids;
    Eigen::VectorXd n_cyc;
    Eigen::MatrixXd P;  // (6 + k)², about (x_, n_cyc)
    // carried_prior's square-root prior of [x; T N_c] per map T already asked for at this (P, n_cyc):
    // the slip screen and the float solves of one epoch ask for the same T again and again (a
    // change of P, in time_update, clears it). A pure cache: the same inputs give the same bits.
    struct PriorMemo {
      Eigen::MatrixXd T;
      std::optional<SrifState> s;
    };
    mutable std::vector<PriorMemo> memo;
  };
  std::optional<Carried> carried_;
  std::vector<bool> continuous_, verified_;
  std::optional<gnss::ObsEpoch> prev_rover_, prev_base_;
  std::vector<std::pair<DdId, std::int64_t>> validated_;
  // Persistent mode's epoch-engine fallback (persist_epoch_fallback): the prior the one-epoch
  // engine would carry (x conditioned on the last fix, else the float marginal), propagated with
  // the same dynamics; epoch_prior_ switches solve_float to it (no carried rows) for the fallback.
  Vec6 xe_ = Vec6::Zero();
  Mat6 Re_ = Mat6::Zero();
  bool have_e_ = false;
  mutable bool epoch_prior_ = false;
  // ambiguity_mode = confirmed: the persistent engine beside this one, and the confirmation.
  std::unique_ptr<RtkEngine> carried_engine_;
  std::optional<FixConfirmation> confirm_;
};

}  // namespace ldrn::rtk
