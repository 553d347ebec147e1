#include "rover/config/rtk_config.hpp"

#include <toml++/toml.h>  // toml::value for dump_toml

#include <charconv>
#include <fstream>
#include <sstream>
#include <variant>

#include "rover/config/noise_model_file.hpp"
#include "rover/config/rtk_profiles.hpp"

namespace ldrn::rover {

using gnss::Error;
using rtk::ElevationWeighting;
using rtk::RtkOptions;

namespace {

using Field = std::variant<double RtkOptions::*, int RtkOptions::*, bool RtkOptions::*, std::string RtkOptions::*,
                           ElevationWeighting RtkOptions::*, rtk::AmbiguityMode RtkOptions::*,
                           rtk::TestThresholds RtkOptions::*, rtk::PartialFix RtkOptions::*, rtk::Cn0Mask RtkOptions::*>;
struct Key {
  const char* name;
  Field field;
  const char* doc;
};

const std::vector<Key>& keys() {
  static const std::vector<Key> k = {
      {"use_gps_l1", &RtkOptions::use_gps_l1, "GPS L1 C/A"},
      {"use_gps_l2c", &RtkOptions::use_gps_l2c, "GPS L2C (RINEX 2S/2L/2X)"},
      {"use_gps_l2w", &RtkOptions::use_gps_l2w, "GPS L2 P(Y) semi-codeless (not in the paper)"},
      {"gps_l2w_first", &RtkOptions::gps_l2w_first, "with L2C and L2W on: L2W first (one DD group on geodetic receivers), else L2C first"},
      {"use_gps_l5", &RtkOptions::use_gps_l5, "GPS L5"},
      {"use_galileo_e1", &RtkOptions::use_galileo_e1, "Galileo E1 (B, C or B+C)"},
      {"use_galileo_e5a", &RtkOptions::use_galileo_e5a, "Galileo E5a"},
      {"use_galileo_e5b", &RtkOptions::use_galileo_e5b, "Galileo E5b"},
      {"use_sbas_l1", &RtkOptions::use_sbas_l1, "SBAS L1"},
      {"sbas_with_gps_l1", &RtkOptions::sbas_with_gps_l1, "difference SBAS L1 with GPS L1 (one reference)"},
      {"cn0_mask", &RtkOptions::cn0_mask, "screening C/N0 threshold: absolute (cn0_min_dbhz, the paper) | relative (the receiver's own learnt level per signal and elevation minus cn0_rel_margin_db)"},
      {"cn0_min_dbhz", &RtkOptions::cn0_min_dbhz, "screening: minimum C/N0, dB-Hz (absolute; relative: until the reference is learnt)"},
      {"cn0_rel_margin_db", &RtkOptions::cn0_rel_margin_db, "relative C/N0 mask: dB below the receiver's learnt reference"},
      {"cn0_rel_quantile", &RtkOptions::cn0_rel_quantile, "relative C/N0 mask: quantile of the learnt C/N0 taken as the reference"},
      {"cn0_rel_bin_deg", &RtkOptions::cn0_rel_bin_deg, "relative C/N0 mask: elevation bin width of the reference, deg"},
      {"cn0_rel_min_samples", &RtkOptions::cn0_rel_min_samples, "relative C/N0 mask: fewest samples behind a reference (fewer: cn0_min_dbhz)"},
      {"lock_stat_min", &RtkOptions::lock_stat_min, "screening: minimum phase lock statistic s_theta"},
      {"elevation_min_deg", &RtkOptions::elevation_min_deg, "screening: elevation mask, degrees"},
      {"reject_half_cycle", &RtkOptions::reject_half_cycle, "screening: drop signals flagged half-cycle (LLI bit 1)"},
      {"code_without_phase", &RtkOptions::code_without_phase, "signals without carrier phase still give code DDs to the float solution"},
      {"code_with_half_cycle", &RtkOptions::code_with_half_cycle, "signals with an unresolved half cycle (LLI bit 1) still give code DDs to the float solution"},
      {"sigma_code_m", &RtkOptions::sigma_code_m, "undifferenced pseudorange sigma at zenith, m"},
      {"sigma_phase_m", &RtkOptions::sigma_phase_m, "undifferenced carrier sigma at zenith, m"},
      {"weighting", &RtkOptions::weighting, "elevation weighting: none | inv_sin | rtklib"},
      {"troposphere_model", &RtkOptions::troposphere_model, "Saastamoinen + Niell at both receivers"},
      {"troposphere_rel_humidity", &RtkOptions::troposphere_rel_humidity, "relative humidity of the standard atmosphere (0 = hydrostatic only)"},
      {"ionosphere_model", &RtkOptions::ionosphere_model, "broadcast Klobuchar difference"},
      {"ionosphere_weight_ppm", &RtkOptions::ionosphere_weight_ppm, "ionosphere-weighted model: sigma of each satellite's single-difference slant L1 ionosphere = this x 1e-6 x baseline x obliquity, integrated out of the DD covariance (0 = off, the paper)"},
      {"max_age_s", &RtkOptions::max_age_s, "oldest usable base observation, s"},
      {"noise_model_file", &RtkOptions::noise_model_file, "code/phase variance model from `ldrn_rover calibrate-noise` (\"\" = sigma_code_m/sigma_phase_m)"},
      {"variance_factor", &RtkOptions::variance_factor, "scale the code and phase variances by online variance factors estimated from the data's own residuals (variance_factor.hpp; false = the configured model, the paper)"},
      {"variance_factor_tau_s", &RtkOptions::variance_factor_tau_s, "variance factor: forgetting time constant, s"},
      {"variance_factor_min_dof", &RtkOptions::variance_factor_min_dof, "variance factor: degrees of freedom (forgotten) behind an estimate before it applies"},
      {"variance_factor_code_min", &RtkOptions::variance_factor_code_min, "variance factor: floor of the code factor (variance ratio)"},
      {"variance_factor_phase_min", &RtkOptions::variance_factor_phase_min, "variance factor: floor of the phase factor (variance ratio)"},
      {"variance_factor_max", &RtkOptions::variance_factor_max, "variance factor: ceiling of both factors (variance ratio)"},
      {"vel_noise_h_mps", &RtkOptions::vel_noise_h_mps, "horizontal velocity deviation over 1 s, m/s"},
      {"vel_noise_v_mps", &RtkOptions::vel_noise_v_mps, "vertical velocity deviation over 1 s, m/s"},
      {"reset_pos_sigma_m", &RtkOptions::reset_pos_sigma_m, "position prior about the code solution after reset, m"},
      {"reset_vel_sigma_mps", &RtkOptions::reset_vel_sigma_mps, "velocity prior after reset, m/s"},
      {"nis_threshold", &RtkOptions::nis_threshold, "float test: NIS per degree of freedom threshold"},
      {"exclusion_depth", &RtkOptions::exclusion_depth, "scored exclusion depth (0 = no scored exclusion)"},
      {"float_exclusion_max_m", &RtkOptions::float_exclusion_max_m, "float test: N-choose-m up to this m"},
      {"float_wtest_max", &RtkOptions::float_wtest_max, "float test: max |w| of a DD code row (Baarda w-test; flagged signal excluded first; 0 = off, the paper)"},
      {"float_wtest_exclusion_max", &RtkOptions::float_wtest_exclusion_max, "float test: most w-test exclusions per epoch (more flags: undone, search then reset)"},
      {"test_thresholds", &RtkOptions::test_thresholds, "thresholds of the NIS, w- and fit tests: constant (nis_threshold, float_wtest_max, fix_q1_per_dim_max) | rates (from float_nis_alpha, wtest_alpha, fix_fit_alpha per epoch's dof) | b_method (NIS alpha from wtest_alpha and test_md_beta)"},
      {"float_nis_alpha", &RtkOptions::float_nis_alpha, "float test: false-alarm probability of the NIS test (test_thresholds = rates)"},
      {"wtest_alpha", &RtkOptions::wtest_alpha, "w-test: two-sided false-alarm probability per code hypothesis (rates, b_method; 0 = no w-test)"},
      {"test_md_beta", &RtkOptions::test_md_beta, "B-method: missed-detection probability shared by the w-test and the NIS test (b_method)"},
      {"fix_fit_alpha", &RtkOptions::fix_fit_alpha, "integer-fit test: probability of refusing the right integers, q1 > chi2 quantile (rates, b_method; 0 = off)"},
      {"pf_bar", &RtkOptions::pf_bar, "difference test fixed failure rate"},
      {"aperture_exclusion", &RtkOptions::aperture_exclusion, "N-choose-1 exclusion on aperture failure"},
      {"aperture_fit_guided", &RtkOptions::aperture_fit_guided, "aperture exclusion: first try the signals with the largest ambiguity-domain w-statistic of the failed trial's integers (a half cycle, a slip), this many (0 = off, the paper)"},
      {"aperture_table_file", &RtkOptions::aperture_table_file, "difference-test table (ldrn_aperture_table output); \"\" = built-in"},
      {"fix_q1_per_dim_max", &RtkOptions::fix_q1_per_dim_max, "reject fixes with q(best)/n above this (0 = off, the paper)"},
      {"fix_phase_geometry_min", &RtkOptions::fix_phase_geometry_min, "persistent: a fix on carried ambiguities only when its carrier DD geometry spans 3-D: smallest singular value of the line-of-sight differences (0 = off, the paper)"},
      {"fix_radius_m", &RtkOptions::fix_radius_m, "a fix only when its own position covariance keeps it within this radius (m) with probability 1 - fix_radius_alpha in its weakest direction (0 = off, the paper)"},
      {"fix_radius_alpha", &RtkOptions::fix_radius_alpha, "fix precision check: probability of the fixed position outside fix_radius_m (z = two-sided normal quantile)"},
      {"partial_fix", &RtkOptions::partial_fix, "partial ambiguity fixing when the full set fails: off (the paper) | lambda (nested subsets of the decorrelated ambiguities, most precise kept) | score (drop the lowest-scored DD ambiguities first); every subset passes the difference, fit and precision tests at its own dimension"},
      {"fix_dynamics_alpha", &RtkOptions::fix_dynamics_alpha, "a fix only when it agrees with the NCV prediction of the recent published fixes: d2 <= chi2 quantile at this false-alarm rate, 3 dof (0 = off, the paper)"},
      {"fix_dynamics_max_gap_s", &RtkOptions::fix_dynamics_max_gap_s, "dynamics check: the track of published fixes is dropped after this long without one, s"},
      {"fix_start_pf_ils_max", &RtkOptions::fix_start_pf_ils_max, "with no recent track (start, reset, gap): a fix only when the bootstrapped ILS failure bound is at most this (0 = off, the paper)"},
      {"fix_probation_epochs", &RtkOptions::fix_probation_epochs, "epoch mode: the first this many fixes of a run of consecutive fixes carry their position no tighter than fix_probation_pos_sigma_m to the next epoch (0 = off, the paper)"},
      {"fix_probation_pos_sigma_m", &RtkOptions::fix_probation_pos_sigma_m, "fix probation: the least standard deviation per ECEF axis of the position carried from a fix on probation, m"},
      {"fix_probation_min_bands", &RtkOptions::fix_probation_min_bands, "fix probation applies to fixes that determine integers on at least this many carrier bands (1 = every fix)"},
      {"min_ambiguities_to_fix", &RtkOptions::min_ambiguities_to_fix, "fewest DD ambiguities to attempt a fix"},
      {"ambiguity_mode", &RtkOptions::ambiguity_mode, "ambiguities: epoch (one epoch, the paper) | persistent (float ambiguities carried while the phase is continuous) | confirmed (epoch, plus a persistent engine's fixes where an epoch fix confirmed them)"},
      {"slip_doppler_sigma_hz", &RtkOptions::slip_doppler_sigma_hz, "persistent: Doppler sigma of the phase-continuity test, Hz"},
      {"slip_gf_rate_mps", &RtkOptions::slip_gf_rate_mps, "persistent: geometry-free drift allowed, m/s"},
      {"slip_test_alpha", &RtkOptions::slip_test_alpha, "persistent: false-alarm probability of each continuity test"},
      {"slip_innovation_test", &RtkOptions::slip_innovation_test, "persistent: carry a phase with neither Doppler nor a second carrier on LLI alone and w-test its carried ambiguity against the epoch (false: never carried)"},
      {"persist_amb_noise_cyc", &RtkOptions::persist_amb_noise_cyc, "persistent: random walk of a carried ambiguity, cycles per sqrt(s)"},
      {"persist_amb_noise_dt_max_s", &RtkOptions::persist_amb_noise_dt_max_s, "persistent: the ambiguity noise is added per update over at most this much of the interval, s (0 = random walk over the whole interval)"},
      {"persist_epoch_fit_test", &RtkOptions::persist_epoch_fit_test, "persistent: the integer-fit test of a fix on carried ambiguities from this epoch's rows alone (χ² with N fixed, position free; false: q of the carried float)"},
      {"persist_epoch_fallback", &RtkOptions::persist_epoch_fallback, "persistent: when the carried state gives no fix, try the epoch as the one-epoch engine would (its own x prior conditioned on the last fix)"},
      {"persist_max_gap_s", &RtkOptions::persist_max_gap_s, "persistent: longest gap over which an ambiguity is carried, s"},
      {"confirm_tolerance_m", &RtkOptions::confirm_tolerance_m, "confirmed: an epoch fix confirms the persistent engine's fix within this distance, m"},
      {"confirm_window_s", &RtkOptions::confirm_window_s, "confirmed: the persistent engine's fix is published up to this long after a confirmation on two or more consecutive epochs, s"},
      {"confirm_window_single_s", &RtkOptions::confirm_window_single_s, "confirmed: the same, after a confirmation on one epoch alone (not yet borne out by the next), s"},
      {"score_weight_cn0", &RtkOptions::score_weight_cn0, "exclusion score weight of C/N0"},
      {"score_cn0_lo_dbhz", &RtkOptions::score_cn0_lo_dbhz, "C/N0 scoring 0 at or below, dB-Hz"},
      {"score_cn0_hi_dbhz", &RtkOptions::score_cn0_hi_dbhz, "C/N0 scoring 1 at or above, dB-Hz"},
      {"score_weight_lock", &RtkOptions::score_weight_lock, "exclusion score weight of s_theta"},
      {"score_weight_el", &RtkOptions::score_weight_el, "exclusion score weight of elevation"},
      {"score_el_lo_deg", &RtkOptions::score_el_lo_deg, "elevation scoring 0 at or below, deg"},
      {"score_el_hi_deg", &RtkOptions::score_el_hi_deg, "elevation scoring 1 at or above, deg"},
      {"antenna_calibration", &RtkOptions::antenna_calibration, "apply rover PCV table and base ANTEX"},
      {"antex_file", &RtkOptions::antex_file, "ANTEX file for the reference antenna"},
      {"rover_pcv_file", &RtkOptions::rover_pcv_file, "rover elevation PCV CSV (el_deg,l1_m,l2_m)"},
      {"base_antenna_type", &RtkOptions::base_antenna_type, "override the base RINEX ANT TYPE"},
  };
  return k;
}

std::optional<rtk::AmbiguityMode> ambiguity_mode_from(std::string_view s) {
  if (s == "epoch") return rtk::AmbiguityMode::kEpoch;
  if (s == "persistent") return rtk::AmbiguityMode::kPersistent;
  if (s == "confirmed") return rtk::AmbiguityMode::kConfirmed;
  return std::nullopt;
}

std::optional<rtk::PartialFix> partial_fix_from(std::string_view s) {
  if (s == "off") return rtk::PartialFix::kOff;
  if (s == "lambda") return rtk::PartialFix::kLambda;
  if (s == "score") return rtk::PartialFix::kScore;
  return std::nullopt;
}

std::optional<rtk::TestThresholds> test_thresholds_from(std::string_view s) {
  if (s == "constant") return rtk::TestThresholds::kConstant;
  if (s == "rates") return rtk::TestThresholds::kRates;
  if (s == "b_method") return rtk::TestThresholds::kBMethod;
  return std::nullopt;
}

std::optional<rtk::Cn0Mask> cn0_mask_from(std::string_view s) {
  if (s == "absolute") return rtk::Cn0Mask::kAbsolute;
  if (s == "relative") return rtk::Cn0Mask::kRelative;
  return std::nullopt;
}

std::optional<ElevationWeighting> weighting_from(std::string_view s) {
  if (s == "none") return ElevationWeighting::kNone;
  if (s == "inv_sin") return ElevationWeighting::kInvSin;
  if (s == "rtklib") return ElevationWeighting::kRtklib;
  return std::nullopt;
}

const Key* find_key(std::string_view name) {
  if (name.rfind("rtk.", 0) == 0) name.remove_prefix(4);
  for (const auto& k : keys())
    if (name == k.name) return &k;
  return nullptr;
}

// Reads every key of the [rtk] table into o (the profile key was read before); unknown keys
// are errors (the first one is kept in the document's status).
void read_keys(config::Table& t, RtkOptions& o) {
  for (const auto& k : keys()) {
    std::visit(
        [&](auto member) {
          using T = std::remove_reference_t<decltype(o.*member)>;
          if constexpr (std::is_same_v<T, ElevationWeighting>) {
            if (!t.has(k.name)) return (void)t.node(k.name);
            std::string s;
            t.get(k.name, s);
            if (auto w = weighting_from(s)) o.*member = *w;
            else t.fail(k.name, "expected one of none, inv_sin, rtklib");
          } else if constexpr (std::is_same_v<T, rtk::AmbiguityMode>) {
            if (!t.has(k.name)) return (void)t.node(k.name);
            std::string s;
            t.get(k.name, s);
            if (auto m = ambiguity_mode_from(s)) o.*member = *m;
            else t.fail(k.name, "expected one of epoch, persistent, confirmed");
          } else if constexpr (std::is_same_v<T, rtk::TestThresholds>) {
            if (!t.has(k.name)) return (void)t.node(k.name);
            std::string s;
            t.get(k.name, s);
            if (auto m = test_thresholds_from(s)) o.*member = *m;
            else t.fail(k.name, "expected one of constant, rates, b_method");
          } else if constexpr (std::is_same_v<T, rtk::PartialFix>) {
            if (!t.has(k.name)) return (void)t.node(k.name);
            std::string s;
            t.get(k.name, s);
            if (auto m = partial_fix_from(s)) o.*member = *m;
            else t.fail(k.name, "expected one of off, lambda, score");
          } else if constexpr (std::is_same_v<T, rtk::Cn0Mask>) {
            if (!t.has(k.name)) return (void)t.node(k.name);
            std::string s;
            t.get(k.name, s);
            if (auto m = cn0_mask_from(s)) o.*member = *m;
            else t.fail(k.name, "expected one of absolute, relative");
          } else {
            t.get(k.name, o.*member);
          }
        },
        k.field);
  }
  t.finish();
}

gnss::Status apply_override(RtkOptions& o, const std::string& kv) {
  const auto eq = kv.find('=');
  if (eq == std::string::npos) return Error{"--set " + kv, "expected key=value"};
  const std::string name = kv.substr(0, eq), value = kv.substr(eq + 1);
  const Key* k = find_key(name);
  if (!k) return Error{"--set " + name, "unknown key (see `ldrn_rover config`)"};
  // The value is read as a TOML value through the same key table, so types follow the file
  // syntax; a bare word that is no TOML value is taken as a string.
  const std::string doc = "--set " + name;
  for (const std::string& v : {value, "\"" + value + "\""}) {
    auto root = config::Table::parse(std::string("[rtk]\n") + k->name + " = " + v + "\n", doc);
    if (!root.status()) continue;
    auto t = root.sub("rtk");
    read_keys(t, o);
    if (auto st = root.status(); !st) return Error{doc, st.error().what};
    return {};
  }
  return Error{doc, "cannot parse value '" + value + "'"};
}

}  // namespace

gnss::Status validate(const RtkOptions& o) {
  auto range = [](const char* key, double v, double lo, double hi) -> gnss::Status {
    if (!(v >= lo && v <= hi))
      return Error{std::string("rtk.") + key, "value " + std::to_string(v) + " outside [" + std::to_string(lo) +
                                                  ", " + std::to_string(hi) + "]"};
    return {};
  };
  for (const auto& s : {range("cn0_min_dbhz", o.cn0_min_dbhz, 0, 80), range("lock_stat_min", o.lock_stat_min, -1, 1),
                        range("cn0_rel_margin_db", o.cn0_rel_margin_db, 0, 80),
                        range("cn0_rel_quantile", o.cn0_rel_quantile, 0, 1),
                        range("cn0_rel_bin_deg", o.cn0_rel_bin_deg, 0.5, 90),
                        range("cn0_rel_min_samples", o.cn0_rel_min_samples, 1, 1e9),
                        range("fix_dynamics_alpha", o.fix_dynamics_alpha, 0, 0.5),
                        range("fix_dynamics_max_gap_s", o.fix_dynamics_max_gap_s, 0, 3600),
                        range("fix_start_pf_ils_max", o.fix_start_pf_ils_max, 0, 1),
                        range("fix_probation_epochs", o.fix_probation_epochs, 0, 1e6),
                        range("fix_probation_pos_sigma_m", o.fix_probation_pos_sigma_m, 0, 1e4),
                        range("fix_probation_min_bands", o.fix_probation_min_bands, 1, 10),
                        range("elevation_min_deg", o.elevation_min_deg, 0, 90),
                        range("sigma_code_m", o.sigma_code_m, 1e-4, 100), range("sigma_phase_m", o.sigma_phase_m, 1e-5, 1),
                        range("max_age_s", o.max_age_s, 0, 3600),
                        range("variance_factor_tau_s", o.variance_factor_tau_s, 1, 1e7),
                        range("variance_factor_min_dof", o.variance_factor_min_dof, 1, 1e7),
                        range("variance_factor_code_min", o.variance_factor_code_min, 1e-4, 1e3),
                        range("variance_factor_phase_min", o.variance_factor_phase_min, 1e-4, 1e3),
                        range("variance_factor_max", o.variance_factor_max, 1e-4, 1e3),
                        range("troposphere_rel_humidity", o.troposphere_rel_humidity, 0, 1),
                        // > 0: the SRIF time update needs a positive-definite process noise
                        range("vel_noise_h_mps", o.vel_noise_h_mps, 1e-6, 100),
                        range("vel_noise_v_mps", o.vel_noise_v_mps, 1e-6, 100),
                        range("reset_pos_sigma_m", o.reset_pos_sigma_m, 1e-3, 1e6),
                        range("reset_vel_sigma_mps", o.reset_vel_sigma_mps, 1e-3, 1e4),
                        range("nis_threshold", o.nis_threshold, 0.01, 1e6),
                        range("exclusion_depth", o.exclusion_depth, 0, 64),
                        range("aperture_fit_guided", o.aperture_fit_guided, 0, 64),
                        range("float_exclusion_max_m", o.float_exclusion_max_m, 1, 4),
                        range("float_wtest_max", o.float_wtest_max, 0, 1e3),
                        range("float_wtest_exclusion_max", o.float_wtest_exclusion_max, 1, 64),
                        range("float_nis_alpha", o.float_nis_alpha, 1e-12, 0.5),
                        range("wtest_alpha", o.wtest_alpha, 0, 0.5),
                        range("test_md_beta", o.test_md_beta, 1e-6, 0.5),
                        range("fix_fit_alpha", o.fix_fit_alpha, 0, 0.5),
                        range("pf_bar", o.pf_bar, 1e-6, 0.5),
                        range("min_ambiguities_to_fix", o.min_ambiguities_to_fix, 1, 100),
                        range("fix_q1_per_dim_max", o.fix_q1_per_dim_max, 0, 1e6),
                        range("fix_phase_geometry_min", o.fix_phase_geometry_min, 0, 2),
                        range("fix_radius_m", o.fix_radius_m, 0, 1e3),
                        range("fix_radius_alpha", o.fix_radius_alpha, 1e-12, 0.5),
                        range("slip_doppler_sigma_hz", o.slip_doppler_sigma_hz, 1e-4, 100),
                        range("slip_gf_rate_mps", o.slip_gf_rate_mps, 0, 10),
                        range("slip_test_alpha", o.slip_test_alpha, 1e-12, 0.5),
                        range("persist_amb_noise_cyc", o.persist_amb_noise_cyc, 0, 10),
                        range("persist_amb_noise_dt_max_s", o.persist_amb_noise_dt_max_s, 0, 1e6),
                        range("persist_max_gap_s", o.persist_max_gap_s, 0, 3600),
                        range("confirm_tolerance_m", o.confirm_tolerance_m, 1e-4, 10),
                        range("confirm_window_s", o.confirm_window_s, 0, 3600),
                        range("confirm_window_single_s", o.confirm_window_single_s, 0, 3600),
                        range("score_cn0_hi_dbhz", o.score_cn0_hi_dbhz - o.score_cn0_lo_dbhz, 1e-3, 100),
                        range("score_el_hi_deg", o.score_el_hi_deg - o.score_el_lo_deg, 1e-3, 90)}) {
    if (!s) return s;
  }
  return {};
}

namespace {
bool is_profile_key(std::string_view k) {
  if (k.rfind("rtk.", 0) == 0) k.remove_prefix(4);
  return k == kProfileKey;
}
// The profile named by the file's [rtk] table or, later in precedence, by an override.
gnss::Result<RtkOptions> starting_options(config::Table& rtk, const std::vector<std::string>& overrides) {
  std::string profile = "default", where = rtk.where(kProfileKey);
  rtk.get(kProfileKey, profile);
  if (auto st = rtk.status(); !st) return Error{st.error().where, st.error().what + " (one of " + rtk_profile_names() + ")"};
  for (const auto& ov : overrides) {
    const auto eq = ov.find('=');
    if (eq == std::string::npos || !is_profile_key(ov.substr(0, eq))) continue;
    profile = ov.substr(eq + 1);
    if (profile.size() >= 2 && profile.front() == '"' && profile.back() == '"') profile = profile.substr(1, profile.size() - 2);
    where = "--set profile";
  }
  auto p = find_rtk_profile(profile);
  if (!p) return Error{where, p.error().what};
  return p->options;
}
}  // namespace

gnss::Result<RtkOptions> parse_rtk_options(const std::string& text, const std::string& name,
                                           const std::vector<std::string>& overrides) {
  auto root = config::Table::parse(text, name);
  if (auto st = root.status(); !st) return st.error();
  auto t = root.sub("rtk");
  auto o = parse_rtk_table(t, overrides);
  root.finish();  // tables other than [rtk]
  if (auto st = root.status(); !st) return st.error();
  return o;
}

gnss::Result<RtkOptions> parse_rtk_table(config::Table& t, const std::vector<std::string>& overrides) {
  auto start = starting_options(t, overrides);
  if (!start) return start.error();
  RtkOptions o = *start;
  read_keys(t, o);
  if (auto st = t.status(); !st) return st.error();
  for (const auto& ov : overrides) {
    if (const auto eq = ov.find('='); eq != std::string::npos && is_profile_key(ov.substr(0, eq))) continue;
    if (auto s = apply_override(o, ov); !s) return s.error();
  }
  if (auto s = validate(o); !s) return Error{t.where(s.error().where.substr(4)), s.error().what};
  o.noise_model.clear();
  if (!o.noise_model_file.empty()) {
    auto m = read_noise_model_file(o.noise_model_file);
    if (!m) return Error{t.where("noise_model_file") + ": " + m.error().where, m.error().what};
    o.noise_model = std::move(*m);
  }
  return o;
}

gnss::Result<RtkOptions> load_rtk_options(const std::string& path, const std::vector<std::string>& overrides) {
  std::string text;
  if (!path.empty()) {
    auto r = config::Table::read_file(path);
    if (!r) return r.error();
    text = std::move(*r);
  }
  return parse_rtk_options(text, path.empty() ? "defaults" : path, overrides);
}

std::string dump_toml(const RtkOptions& o) {
  std::ostringstream os;
  os << "[rtk]\n";
  for (const auto& k : keys()) {
    os << "# " << k.doc << "\n" << k.name << " = ";
    std::visit(
        [&](auto member) {
          using T = std::remove_cvref_t<decltype(o.*member)>;
          if constexpr (std::is_same_v<T, bool>) os << (o.*member ? "true" : "false");
          else if constexpr (std::is_same_v<T, std::string>) os << '"' << o.*member << '"';
          else if constexpr (std::is_same_v<T, ElevationWeighting>) os << '"' << rtk::to_string(o.*member) << '"';
          else if constexpr (std::is_same_v<T, rtk::AmbiguityMode>) os << '"' << rtk::to_string(o.*member) << '"';
          else if constexpr (std::is_same_v<T, rtk::TestThresholds>) os << '"' << rtk::to_string(o.*member) << '"';
          else if constexpr (std::is_same_v<T, rtk::PartialFix>) os << '"' << rtk::to_string(o.*member) << '"';
          else if constexpr (std::is_same_v<T, rtk::Cn0Mask>) os << '"' << rtk::to_string(o.*member) << '"';
          else if constexpr (std::is_same_v<T, double>) os << toml::value<double>(o.*member);
          else os << o.*member;
        },
        k.field);
    os << "\n";
  }
  return os.str();
}

}  // namespace ldrn::rover
