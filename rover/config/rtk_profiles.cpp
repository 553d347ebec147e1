#include "rover/config/rtk_profiles.hpp"

namespace ldrn::rover {

rtk::RtkOptions paper_rtk_options() {
  rtk::RtkOptions o;
  // Signals and screening as the paper's receiver (Configuration; Overview: L1 and L2 bands, no
  // L2 P(Y), no E5): explicit, whatever the defaults.
  o.use_gps_l2c = true;
  o.use_gps_l2w = false;
  o.use_galileo_e5b = false;
  o.cn0_mask = rtk::Cn0Mask::kAbsolute;
  o.cn0_min_dbhz = 37.5;
  // A signal is a code + carrier pair (no code-only rows).
  o.code_without_phase = false;
  o.code_with_half_cycle = false;
  // Configuration: "Scored N-choose-1 exclusion was applied for both failed float innovations
  // tests and failed aperture tests. A depth of 8 signals was allowed for the N-choose-1
  // exclusion, after which the estimator was either reset or integers marginalized."
  o.float_exclusion_max_m = 1;
  // No per-measurement test in the paper: the float level is the NIS test alone.
  o.float_wtest_max = 0.0;
  // No fit test in the paper: the difference (aperture) test alone validates a fix.
  o.fix_q1_per_dim_max = 0.0;
  // Nor a geometry condition on a fix (persistent mode only).
  o.fix_phase_geometry_min = 0.0;
  // Nor a precision condition on a fix's own position covariance.
  o.fix_radius_m = 0.0;
  // Nor an exclusion order from the failed trial's integers: the score order alone.
  o.aperture_fit_guided = 0;
  // Nor partial fixing: the whole set of one epoch's ambiguities or nothing.
  o.partial_fix = rtk::PartialFix::kOff;
  // Nor a dynamics-consistency check of a fix, nor a start-of-track test.
  o.fix_dynamics_alpha = 0.0;
  o.fix_start_pf_ils_max = 0.0;
  // The carried state after a fix is the fix's own (conditioned on the integers): no probation.
  o.fix_probation_epochs = 0;
  // The paper states no minimum: fixing is "invoked only if the integer estimates ... are
  // validated by an aperture test" with N_DD from 1 to 18 (Experimental Setup); the difference-
  // test table covers n = 1.
  o.min_ambiguities_to_fix = 1;
  // The configured stochastic model (Configuration: fixed σ), no variance factor from the data.
  o.variance_factor = false;
  // One epoch of integer states (Robust measurement update): explicit, whatever the default.
  o.ambiguity_mode = rtk::AmbiguityMode::kEpoch;
  return o;
}

const std::vector<RtkProfile>& rtk_profiles() {
  static const std::vector<RtkProfile> p = {
      {"default", "our engine (the paper's configuration plus N-choose-2, the code w-test, the integer-fit test, "
                  "at least 4 ambiguities to fix, the fix precision and dynamics checks; L2W and E5b, C/N0 mask "
                  "relative to the receiver)",
       rtk::RtkOptions{}},
      {"paper", "the paper's engine, as its Configuration section states: N-choose-1 only, no w-test, "
                "no integer-fit test, no minimum ambiguity count, no L2W/E5b, 37.5 dB-Hz absolute C/N0 mask",
       paper_rtk_options()},
  };
  return p;
}

std::string rtk_profile_names() {
  std::string s;
  for (const auto& p : rtk_profiles()) s += (s.empty() ? "" : ", ") + p.name;
  return s;
}

gnss::Result<RtkProfile> find_rtk_profile(std::string_view name) {
  for (const auto& p : rtk_profiles())
    if (p.name == name) return p;
  return gnss::Error{"profile", "unknown profile '" + std::string(name) + "' (known: " + rtk_profile_names() + ")"};
}

}  // namespace ldrn::rover
