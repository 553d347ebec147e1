#pragma once
// RTK engine options: a plain struct whose defaults are OUR engine. They take every value the
// paper states ("Baseline System Performance — Configuration", "System Description — Robust
// measurement update") and add four things of ours: N-choose-2 float exclusion
// (float_exclusion_max_m = 2; the paper's configuration is N-choose-1 only), the code w-test
// (float_wtest_max), the integer-fit test (fix_q1_per_dim_max) and min_ambiguities_to_fix = 4
// (the paper states no minimum), the fix precision and dynamics checks (fix_radius_m,
// fix_dynamics_alpha), and, for the receivers people own (issue 11), L2 P(Y) and E5b and a C/N0
// mask relative to the receiver's own level (cn0_mask) instead of the paper's receiver's 37.5 dB-Hz. Where the paper is silent (weighting form, troposphere, reset
// prior, score weights, …) the value is ours. The paper's engine exactly is the profile "paper"
// (rover/config/rtk_profiles.hpp: `ldrn_rover … --profile paper`); docs/binaries/ldrn_rover.md
// marks every default "paper" (with its section) or "ours" (with why and where measured).
// Every switch of the paper's Table 1 that concerns the engine is a field here and a TOML key in
// rover/config (same name).
#include <string>
#include <vector>

#include "rover/rtk/noise_model.hpp"

namespace ldrn::rtk {

enum class ElevationWeighting { kNone, kInvSin, kRtklib };  // sigma(el) = s0 | s0/sin(el) | s0*sqrt(1+1/sin^2 el)/sqrt(2)
std::string to_string(ElevationWeighting w);

// How DD ambiguities live (engine.hpp "Persistent ambiguities"): kEpoch = the paper's one epoch of
// integer states (every carrier DD gets a new diffuse float ambiguity each epoch); kPersistent =
// beyond the paper: float ambiguities carried across epochs while every continuity check passes;
// kConfirmed = kEpoch, plus a kPersistent engine's fixes where an epoch fix confirmed them
// (engine.hpp "Confirmed carried fixes").
enum class AmbiguityMode { kEpoch, kPersistent, kConfirmed };
std::string to_string(AmbiguityMode m);

// How the thresholds of the float NIS test, the code w-test and the integer-fit test are set
// (issue 11: thresholds from target rates, numerics/distributions.hpp):
//  kConstant: hand-set constants, nis_threshold (per dof), float_wtest_max, fix_q1_per_dim_max
//             (the paper's NIS threshold 2 per dof; the profile "paper");
//  kRates:    from false-alarm probabilities, per epoch with that epoch's degrees of freedom:
//             NIS: χ²/dof ≤ χ²_α(dof)/dof with α = float_nis_alpha;
//             w-test: |w| ≤ z with P(|N(0,1)| > z) = wtest_alpha (0 = no w-test);
//             integer fit: q(ň₁) ≤ χ²_α(n) with α = fix_fit_alpha (0 = no fit test);
//  kBMethod:  as kRates, but the NIS α per epoch from Baarda's B-method: the α at which the
//             dof-dimensional test detects the bias the w-test (wtest_alpha) detects with
//             missed-detection probability test_md_beta, with the same power.
enum class TestThresholds { kConstant, kRates, kBMethod };
std::string to_string(TestThresholds t);

// Partial ambiguity fixing (beyond the paper; partial_fix.hpp has the equations): when the full
// ambiguity set fails the difference test, the integer-fit test or the precision check, fix the
// largest nested subset that passes all three at its own dimension.
//  kOff:    the full set only (the paper's engine);
//  kLambda: subsets of the LAMBDA-decorrelated ambiguities z = Zᵀ N, the most precise last
//           (Teunissen's partial ambiguity resolution): z_{n−k..n−1} for k = n − 1, n − 2, …,
//           min_ambiguities_to_fix, skipping a k whose bootstrapped failure bound
//           P_f,B(k) = 1 − Π_{i ≥ n−k} erf(1/(2√(2 D_i))) is beyond the difference-test table and
//           stopping after the largest k with P_f,B(k) ≤ pf_bar;
//  kScore:  subsets of the DD ambiguities, dropping the lowest quality score (C/N0, lock,
//           elevation) first, down to min_ambiguities_to_fix.
enum class PartialFix { kOff, kLambda, kScore };
std::string to_string(PartialFix p);
// The C/N0 screening threshold (issue 11, rover/rtk/cn0_reference.hpp):
//  kAbsolute: a signal passes when its C/N0 ≥ cn0_min_dbhz at rover and base (the paper's 37.5
//             dB-Hz, for its own antenna and receiver; the profile "paper");
//  kRelative: a signal s at elevation el passes at a receiver when
//               C/N0 ≥ ref(s, el) − cn0_rel_margin_db,
//             ref = the cn0_rel_quantile-quantile of the C/N0 that receiver reported for s in the
//             elevation bins (cn0_rel_bin_deg wide, pooled up to ±3 bins until cn0_rel_min_samples)
//             about el, learnt online from the epochs seen so far (this one included); cn0_min_dbhz
//             applies while the reference has too few samples.
enum class Cn0Mask { kAbsolute, kRelative };
std::string to_string(Cn0Mask m);

struct RtkOptions {
  // --- systems and signals (Table 1: "without SBAS / L2C / Galileo") ---
  bool use_gps_l1 = true;       // GPS L1 C/A
  bool use_gps_l2c = true;      // GPS L2C (CM, CL or CM+CL: RINEX 2S/2L/2X)
  bool use_gps_l2w = true;      // GPS L2 P(Y) semi-codeless (not in the paper; real data has it)
  // With both L2C and L2W on, one L2 signal per satellite, by priority: L2W first ("WLXS": a
  // geodetic receiver records L2W on every GPS satellite, so they share one DD group) or L2C first
  // ("LXSW": L2C satellites in their group, the others in an L2W group). A receiver without L2W
  // (u-blox) uses L2C either way. Tracking modes never share a DD group (build_dd_system).
  bool gps_l2w_first = true;
  bool use_gps_l5 = false;
  bool use_galileo_e1 = true;   // Galileo E1 (B, C or B+C)
  bool use_galileo_e5a = false;
  bool use_galileo_e5b = true;   // not in the paper (no E5 band); real data has it
  bool use_sbas_l1 = true;
  bool sbas_with_gps_l1 = false;  // difference SBAS against the GPS L1 reference (else own group)

  // --- first-level screening ---
  Cn0Mask cn0_mask = Cn0Mask::kRelative;  // absolute | relative (Cn0Mask above; the paper: absolute)
  double cn0_min_dbhz = 37.5;       // kAbsolute: the mask; kRelative: until the reference is learnt
  double cn0_rel_margin_db = 8.0;   // kRelative: Δ below the receiver's own reference
  double cn0_rel_quantile = 0.9;    // kRelative: q of the reference (the open-sky level)
  double cn0_rel_bin_deg = 5.0;     // kRelative: elevation bin width
  int cn0_rel_min_samples = 5;      // kRelative: fewest samples behind a reference
  double lock_stat_min = 0.5;       // applied where the receiver provides s_theta
  double elevation_min_deg = 15.0;
  bool reject_half_cycle = true;    // LLI bit 1 (half-cycle ambiguity unresolved): no carrier DD
  // Beyond the paper (issue 11): a signal without carrier phase at rover or base (e.g. a u-blox
  // F9P in a street: code and Doppler, no phase) still enters the float solution with its code DD
  // (no ambiguity). false: such signals are dropped (the paper's engine: a signal is a code +
  // carrier pair). The default since 2026-12-18: on the simulator's F9P-class rover (ldrn_sim run
  // --rover-cn0-zenith 45 --rover-phase-min-cn0 40: 39 % of the signals without phase) the full
  // drive's P_V 56.7-57.2 → 60.9-63.8 % (tuning seeds 7, 8, 22) at P_F ≤ 0.06 %; every real file
  // and the geodetic simulator's runs are unchanged (none has a signal without phase):
  // bench/realdata/README.md "A u-blox F9P-class rover".
  bool code_without_phase = true;
  // The same for a signal whose half-cycle ambiguity is unresolved (LLI bit 1, reject_half_cycle):
  // its carrier is left out either way; true: its code DD still enters. (Until 2026-12-18
  // code_without_phase switched both.)
  bool code_with_half_cycle = false;

  // --- measurement model ---
  double sigma_code_m = 0.9;        // undifferenced, zenith
  double sigma_phase_m = 0.004;
  // RTKLIB's form σ₀·sqrt(1 + 1/sin²el)/sqrt(2): more weight on low satellites than σ₀/sin(el);
  // measured better on every real pair (clean, blockage tuning and held-back seeds; no wrong fix)
  // and on the simulator's full drive (bench/realdata/README.md "Why d95 on cssrlib_2021078 …").
  ElevationWeighting weighting = ElevationWeighting::kRtklib;
  bool troposphere_model = true;    // Saastamoinen + Niell at rover and base
  double troposphere_rel_humidity = 0.7;  // standard-atmosphere humidity (0 = hydrostatic only)
  bool ionosphere_model = false;    // broadcast Klobuchar difference (short baselines: off)
  // Beyond the paper: the ionosphere-weighted model for long baselines (Odijk 2002; Teunissen's
  // "ionosphere-weighted" GNSS model). The single-difference slant L1 ionosphere I_s of each
  // satellite s is a random parameter with E(I_s) = 0 and σ_I(s) = ionosphere_weight_ppm · 10⁻⁶ ·
  // b · M(el_s) (b: rover–base distance, M: thin-shell obliquity at 350 km), integrated out of
  // the DD system: the DD covariance gains G Σ_I Gᵀ, G the DD rows' ionosphere coefficients (code
  // +μ_f, carrier −μ_f, μ_f = (f_L1/f)², satellite +, reference −). It does not remove the
  // ionosphere; it stops the float, the w-test and the integer-fit test from treating an
  // ionospheric DD of a few cm (a 15 km baseline: double_difference.hpp) as a phase error of a
  // few mm, which made a wrong integer set that absorbs it into the position fit better than the
  // right one. 0 = off (the paper's engine). The value: docs/table1.md "Row 10".
  double ionosphere_weight_ppm = 0.0;
  double max_age_s = 30.0;          // base observations older than this are not used
  // Beyond the paper: the stochastic model from data (noise_model.hpp; `ldrn_rover calibrate-noise`
  // writes the file). For each (frequency, kind) the file has, its V(el, C/N0) replaces the
  // σ0-with-weighting variance above (for signals with a C/N0 at rover or base); "" = none.
  std::string noise_model_file;
  std::vector<NoiseModelEntry> noise_model;  // the file's entries: filled by rover/config's loader, not a key
  // Beyond the paper (issue 11): online variance factors of the stochastic model from the data's
  // own residuals (variance_factor.hpp has the estimator): the code (phase) variances above, or the
  // noise model's, are multiplied by k_code (k_phase), the forgetting weighted median of
  // (χ²/d)/median(χ²(d)/d) of the code-only position fits of the accepted float solves (the
  // carrier-only fits of the fixed epochs with their integers), once variance_factor_min_dof
  // degrees of freedom are behind it, clamped to [variance_factor_{code,phase}_min,
  // variance_factor_max]. false = the configured model (the paper).
  bool variance_factor = false;
  double variance_factor_tau_s = 600.0;     // forgetting time constant, s
  double variance_factor_min_dof = 30.0;    // forgotten Σ dof before a factor applies
  // Floors (bench/realdata/README.md "Online variance factors"): the code factor estimated on
  // the three real receiver pairs is 0.015-0.03, and believed that far it makes wrong fixes
  // (time-correlated code errors the white model does not carry); 0.05 (σ scale 0.22) made none
  // on the tuning seeds. Phase 0.1 (σ scale 0.32): the L1-only estimates 0.05 are below it.
  double variance_factor_code_min = 0.05;   // floor of k_code
  double variance_factor_phase_min = 0.1;   // floor of k_phase
  double variance_factor_max = 100.0;       // ceiling of both (σ scale 10)

  // --- dynamics: nearly constant velocity, velocity random walk per sqrt(s) ---
  double vel_noise_h_mps = 0.4;     // horizontal velocity deviation over 1 s
  double vel_noise_v_mps = 0.06;    // vertical velocity deviation over 1 s
  double reset_pos_sigma_m = 30.0;  // prior about the code solution after a reset
  double reset_vel_sigma_mps = 20.0;

  // --- float-level robust update ---
  double nis_threshold = 2.0;       // normalised innovation squared per degree of freedom
  int exclusion_depth = 8;          // 0 = no scored exclusion (reset on failure)
  int float_exclusion_max_m = 2;    // N-choose-m beyond N-choose-1 up to this m (1 = the paper's N-choose-1 only)
  // Beyond the paper: a per-measurement (Baarda w-) test of the DD code rows alongside the NIS.
  // The NIS per dof dilutes a single large code outlier among many DDs (a 25 m NLOS error on one
  // low satellite passes it); the w-test w_i = cᵢᵀ ê / sqrt(cᵢᵀ Q_ê cᵢ) of "an outlier on this
  // satellite-signal's code" does not. The epoch fails the float test when max |w| exceeds this,
  // and the flagged satellite-signal is excluded first (iteratively, within exclusion_depth),
  // before the score-ordered exclusion. Carrier rows are not tested: with diffuse ambiguities they
  // have no redundancy. 0 = off (the paper's engine); default 4 with at most 3 exclusions
  // (README: measured on four simulator seeds).
  double float_wtest_max = 4.0;
  // At most this many signals excluded by the w-test in one epoch. More flags than this point at a
  // wrong prior (e.g. after a wrong fix) rather than at outliers: the snooped exclusions are undone
  // and the paper's search (then a reset) takes over, instead of excluding the very measurements
  // that would correct the state.
  int float_wtest_exclusion_max = 3;
  // Thresholds from target rates (TestThresholds above); the constants above and
  // fix_q1_per_dim_max apply with kConstant only.
  TestThresholds test_thresholds = TestThresholds::kConstant;
  double float_nis_alpha = 0.001;  // false-alarm probability of the float NIS test (kRates)
  double wtest_alpha = 6.3e-5;     // two-sided false alarm of each code w-test (z = 4.0: float_wtest_max's)
  double test_md_beta = 0.2;       // missed-detection probability of the B-method (kBMethod)
  double fix_fit_alpha = 0.001;    // false rejection of the right integers by the fit test

  // --- integer aperture ---
  double pf_bar = 0.001;            // fixed failure rate of the difference test
  bool aperture_exclusion = true;   // N-choose-1 exclusion on aperture failure (depth as above)
  // Beyond the paper: the aperture exclusion first tries the satellite-signals the failed trial's
  // own integers point at, then the score order. For the ILS best ň of the failed full-set trial
  // and each candidate signal c, the ambiguity-domain w-statistic of "c's carrier is off by a
  // constant" (a half-cycle or a slip): w_c = uᵀ Q⁻¹ (N̂ − ň) / sqrt(uᵀ Q⁻¹ u), u = +1 on the DDs
  // of c, −1 on those c is the reference of. A good-C/N0 signal half a cycle off makes every
  // integer fit badly (q(ň₁) ≈ 0.25 (Q⁻¹)_jj) and ranks high in no quality score, so the scored
  // order never reaches it. This many of the largest |w_c| above the code w-test's z go first
  // (0 = off, the paper); they count against exclusion_depth. 1 by default: urban-core-drive full
  // seed 7 P_V 80.17 → 82.73 %, wrong fixes 18 → 17; held-back seed 21 75.69 → 78.11 %, 221 → 209
  // (longest wrong run 6.4 → 8.6 s); short seeds and the real bench unchanged (docs/binaries/ldrn_rover.md).
  int aperture_fit_guided = 1;
  int min_ambiguities_to_fix = 4;   // fewest DD ambiguities to attempt a fix (ours; the paper: 1, no minimum)
  // Beyond the paper: reject a fix whose best integer candidate fits badly, q(ň₁)/n > this
  // (q(ň₁) ~ χ²(n) for the right integers under the model). The difference test alone accepts
  // any clear winner, however poor its fit: with 15 km of unmodelled ionosphere it held a
  // 6 m wrong fix for an hour. 0 = off (the paper's engine); 2 by default (measured in README).
  double fix_q1_per_dim_max = 2.0;
  std::string aperture_table_file;  // "" = the built-in table (generated for pf_bar = 0.001)
  // Beyond the paper (ambiguity_mode = persistent): a fix that rests on carried ambiguities is
  // published only when its carrier DDs determine the position in all three directions: the
  // smallest singular value of the fixed DDs' geometry H (rows ∂(DD range)/∂r, unit-free
  // line-of-sight differences) at least this. Without it a fix on, e.g., one GPS and one Galileo
  // satellite pair (4 DDs on two carriers, but two directions) leaves the third direction to the
  // code and the prior while the carried floats make the difference test confident: measured on
  // the real bench (matrtklib_static blockage seed 1) a "fix" with σ_up 0.28 m, 0.48 m off for 8 s.
  // One-epoch fixes are not tested (their diffuse ambiguities already make the difference test
  // fail there; on the bench the test would only have removed correct fixes). 0.02 chosen on the
  // tuning seeds (0.1: also 0 wrong, 1-3 points fewer fixes). 0 = off (the paper's engine).
  double fix_phase_geometry_min = 0.02;
  // Beyond the paper (issue 11, integrity before availability): a fix is published only when its
  // own position covariance C (the real states conditioned on the integers) keeps it within
  // fix_radius_m of where it says it is with probability 1 − fix_radius_alpha in its weakest
  // direction: z·sqrt(λ_max(C)) ≤ fix_radius_m, z = Φ⁻¹(1 − α/2) (3.29 for 0.001: σ ≤ 9.1 cm).
  // A fix whose carrier does not determine the position (a weak or missing direction, filled by
  // code and prior) is not a carrier fix; it stays float. Both ambiguity modes, every fix trial.
  // The radius is the bench's and the wrong-fix radius (0.30 m), the rate the difference
  // test's P̄_F: nothing here is fitted to data (bench/realdata/README.md "Fix precision").
  // 0 = off (the paper's engine).
  double fix_radius_m = 0.30;
  double fix_radius_alpha = 0.001;
  // Partial fixing (PartialFix above; engine.hpp "Partial fixing"): tried on the float solve of
  // the whole accepted signal set once the full set, and every aperture exclusion trial, failed.
  // Every subset passes the difference test at its own dimension and P_f,B, the integer-fit test
  // at its dimension and the precision check (fix_radius_m); the carrier geometry check
  // (fix_phase_geometry_min) is defined on DD rows and applies to full-set fixes only (the
  // precision check sees a direction the fixed combinations leave open). The paper: off.
  PartialFix partial_fix = PartialFix::kOff;
  // Beyond the paper (issue 11, a fix must agree with the dynamics; rover/rtk/fix_track.hpp): a
  // track of the published fixes (NCV with vel_noise_h/v_mps) predicts the position; a candidate
  // fix (r, C) with d² = νᵀ (P⁻_rr + C)⁻¹ ν > χ²_α(3), ν = r − r⁻, α = fix_dynamics_alpha, is not
  // published as fixed (float, the state not conditioned on it). The track is dropped when not
  // updated for fix_dynamics_max_gap_s. 0 = off (the paper's engine).
  double fix_dynamics_alpha = 0.001;
  double fix_dynamics_max_gap_s = 5.0;
  // The stronger test where no recent track exists (at the start, after a reset, after a gap): a
  // candidate fix is then published only when the bootstrapped ILS failure-rate bound P_f,B of its
  // float solution is at most this (the model alone strong enough for that failure rate, on top of
  // the difference test). 0 = off (the paper's engine).
  double fix_start_pf_ils_max = 0.0;
  // Beyond the paper (issue 11, wrong-fix persistence; ambiguity_mode = epoch): fix probation.
  // Conditioned on its integers a fix carries a cm-tight position to the next epoch, so a wrong
  // fix is the next epoch's prior and the same wrong integer set passes again, epoch after epoch:
  // runs of 28-30 s on urban-core-drive full seeds 8 and 22, most of each with the car stopped,
  // the first fix braking into the stop at up to 10 m/s, so a speed gate misses them (measured:
  // with probation only below 0.3, 1 or 3 m/s seed 8's 29.6 s run stays; docs/table1.md "Fix
  // probation"). The first fix_probation_epochs fixes of a run of consecutive fixed epochs carry
  // their position with each ECEF axis' standard deviation raised to at least
  // fix_probation_pos_sigma_m (white noise added to the position block): the next epoch must find
  // the integers again from its own data, as after a reset (reset_pos_sigma_m); a run then earns
  // the fix's tight prior. The fix itself is published unchanged. Measured with 1 on the tuning
  // seeds 7, 8, 22: P_F 0.085/1.10/1.67 % → 0.046/0.068/0.194 %, longest wrong run 0.8/29.6/28.2 s
  // → 0.2/0.2/2.8 s, P_V −2.4 to −4.6 points; σ 1 and 2 m keep seed 22's 28.2 s run, 3 m is the
  // edge, 5-30 m alike (30 m: reset_pos_sigma_m's value); 2 epochs no better than 1. Real
  // recordings (bench/realdata/run.sh, ../shared/data): 0 wrong fixes either way, P_V under
  // blockage −3.5 points at most (cssrlib tuning seeds). Single-band fixes are left out
  // (fix_probation_min_bands): one-epoch L1-only fixing rests on the last fix's prior (the L1-only
  // network tests fixed 4 of 101 epochs with probation on every fix, 30+ without; the real
  // bench's L1-only rows lose 3.3-6.3 points with it, none with the rule). 0 = off (the paper).
  int fix_probation_epochs = 1;
  double fix_probation_pos_sigma_m = 30.0;
  // Fix probation applies to fixes that determine integers on at least this many carrier bands
  // (L1/E1 one band, L2 another, ...). One epoch of single-band integers rarely passes the tests
  // from a reset prior: a single-frequency fix needs the last fix's prior to be followed by another.
  // 1 = every fix.
  int fix_probation_min_bands = 2;

  // --- beyond the paper: ambiguities that survive epochs (engine.hpp "Persistent ambiguities") ---
  AmbiguityMode ambiguity_mode = AmbiguityMode::kEpoch;  // persistent: bench/realdata/README.md "Single-frequency RTK"
  // Doppler continuity test: the measured phase change over dt against −(D₀ + D₁)/2·dt, between
  // satellites of one receiver and frequency (clock terms cancel). σ of one receiver's Doppler:
  double slip_doppler_sigma_hz = 0.2;
  // Geometry-free continuity (two carriers on a satellite): the change of λ₁Φ₁ − λ₂Φ₂ allowed as
  // ionosphere drift, m per s (on top of the phase-noise term of the threshold).
  double slip_gf_rate_mps = 0.01;
  // Two-sided false-alarm probability of each continuity test (threshold z = Φ⁻¹(1 − α/2) σ).
  double slip_test_alpha = 1e-4;
  // A phase with neither Doppler nor a second carrier (L1-only receivers without Doppler, the
  // cssrlib and GSI files on L1) is carried on LLI and gap alone and its carried ambiguity is
  // w-tested against the epoch at slip_test_alpha (engine.hpp "Persistent ambiguities" step a').
  // false: such a phase is never carried ("no_doppler").
  bool slip_innovation_test = true;
  // Random walk of each carried ambiguity, cycles per √s: time-correlated phase errors (multipath,
  // antenna, residual troposphere) are not white, so without it the carried float ambiguities grow
  // confident beyond the data and q(ň)/n of the right integers grows with time (measured on
  // matrtklib_static: q₁ from 0.5 to 11 over 30 s, then the integer-fit test refuses).
  double persist_amb_noise_cyc = 0.01;
  // The variance persist_amb_noise_cyc² · dt is added per measurement update over at most this
  // much of the interval dt, s (0 = a random walk over the whole interval). The noise is not a
  // drift of the integer: it de-weights the carried information because the filter treats the
  // errors of consecutive updates as independent when they are not; that overconfidence comes
  // once per update, whatever the interval, so it is added per update at the rate it was
  // measured at (1 Hz: persist_amb_noise_cyc above). As a random walk over 30 s intervals (the
  // GSI data) it forgot what each update brought, and the L1-only floats never converged:
  // bench/realdata/README.md "Single-frequency RTK".
  double persist_amb_noise_dt_max_s = 1.0;
  // The integer-fit test of a fix resting on carried ambiguities judges the integers against this
  // epoch's measurements alone (engine.hpp "Persistent ambiguities" step d'): with N = ň the DD
  // code and carrier rows of the epoch, the position free (no prior), give
  //   χ²_e = ‖(I − H (HᵀH)⁻¹ Hᵀ)(y − H_N ň)‖²  ~ χ²(m − 3) for the right integers,
  // refused above fit_threshold(m − 3) (the same rule as the one-epoch fit test: 2 per dof with
  // constant thresholds, χ²_α with rates). The carried float's own q(ň₁) is χ²(n) only for white
  // errors: the carried floats average time-correlated errors (multipath, L1 ionosphere) as if
  // white, so q(ň₁) of the right integers grows with time and the test refused them on the real
  // GSI L1 file once the σ were realistic (bench/realdata/README.md "Single-frequency RTK, part
  // 2"). false: q(ň₁) of the carried float against fit_threshold(n), as before.
  bool persist_epoch_fit_test = true;
  // Longest gap over which an ambiguity is carried, s (longer: the phase tests lose power).
  double persist_max_gap_s = 31.0;
  // When the carried state gives no fix, solve the epoch once more as the epoch mode would, from
  // the epoch engine's own prior (x conditioned on the last fix; engine.hpp step f), and publish
  // its fix if it passes every test. false = the carried state only.
  bool persist_epoch_fallback = true;
  // ambiguity_mode = confirmed (engine.hpp "Confirmed carried fixes"): the epoch mode, with a
  // persistent-mode engine beside it on the same data whose fix is published at an epoch the epoch
  // mode leaves float, when it was confirmed: both fixed and within confirm_tolerance_m of each
  // other at an epoch since which the persistent engine has stayed fixed, no longer ago than
  // confirm_window_s when they agreed on at least two consecutive epochs, confirm_window_single_s
  // when on one (a first fix of the epoch mode's run, which fix probation has not yet borne out).
  // Measured on the simulator's full drive and the real bench: bench/realdata/README.md
  // "Confirmed carried fixes". Twice the engine's CPU per epoch.
  double confirm_tolerance_m = 0.05;
  double confirm_window_s = 30.0;
  double confirm_window_single_s = 1.0;

  // --- score weights for exclusion order (each score in [0,1]) ---
  double score_weight_cn0 = 1.0, score_cn0_lo_dbhz = 37.5, score_cn0_hi_dbhz = 50.0;
  double score_weight_lock = 1.0;
  double score_weight_el = 1.0, score_el_lo_deg = 15.0, score_el_hi_deg = 60.0;

  // --- antennas ---
  bool antenna_calibration = true;  // rover elevation PCV table and base ANTEX pattern
  std::string antex_file;           // ANTEX for the reference antenna ("" = none)
  std::string rover_pcv_file;       // CSV el_deg,l1_m,l2_m ("" = none)
  std::string base_antenna_type;    // override RINEX header ANT TYPE ("" = header)
};

}  // namespace ldrn::rtk
