#pragma once
// Named starting points for the RTK engine options (`ldrn_rover … --profile NAME`).
//
//   default  our engine: RtkOptions{} as declared in rover/rtk/options.hpp
//   paper    exactly the paper's engine ("Baseline System Performance — Configuration" and
//            "System Description — Robust measurement update"): the defaults with every addition
//            of ours switched off — N-choose-1 float exclusion only (float_exclusion_max_m = 1),
//            no code w-test (float_wtest_max = 0), no integer-fit test (fix_q1_per_dim_max = 0),
//            and no minimum ambiguity count beyond the aperture test (min_ambiguities_to_fix = 1),
//            no precision or dynamics check of a fix (fix_radius_m = 0, fix_dynamics_alpha = 0), and
//            the paper's receiver: no L2 P(Y), no E5b, the absolute 37.5 dB-Hz C/N0 mask.
//
// Where the paper is silent (weighting form, troposphere, score weights, reset prior, …) both
// profiles keep our value; docs/binaries/ldrn_rover.md lists every option as "paper" or "ours".
// A profile is only the starting point: a config file's [rtk] keys and --set overrides apply on
// top of it (rover/config/rtk_config.hpp).
#include <string>
#include <string_view>
#include <vector>

#include "common/gnss/result.hpp"
#include "rover/rtk/options.hpp"

namespace ldrn::rover {

struct RtkProfile {
  std::string name;
  std::string summary;  // one line, printed by `ldrn_rover config --profile NAME`
  rtk::RtkOptions options;
};

// The known profiles, "default" first.
const std::vector<RtkProfile>& rtk_profiles();
// The profile called `name`; error (naming the known ones) for any other name.
gnss::Result<RtkProfile> find_rtk_profile(std::string_view name);
// "default, paper": the known names, for messages and --help.
std::string rtk_profile_names();
// The paper's engine (see above).
rtk::RtkOptions paper_rtk_options();

}  // namespace ldrn::rover
