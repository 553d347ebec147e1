#include "rover/app/known_position_session.hpp"

#include <cmath>
#include <cstdio>
#include <optional>

#include "common/gnss/constants.hpp"
#include "rover/config/rtk_config.hpp"
#include "rover/config/rtk_profiles.hpp"

namespace ldrn::rover {
namespace {

// "X,Y,Z" (ECEF, m) when ecef is given, else "LAT,LON,H" (deg, deg, m); nothing when neither
// parses as exactly three numbers or the latitude/longitude are out of range.
std::optional<gnss::Vec3> position(const std::string& ecef, const std::string& llh) {
  double a = 0, b = 0, c = 0;
  char tail = 0;
  const std::string& s = ecef.empty() ? llh : ecef;
  if (s.empty() || std::sscanf(s.c_str(), "%lf,%lf,%lf%c", &a, &b, &c, &tail) != 3) return std::nullopt;
  if (!ecef.empty()) return gnss::Vec3(a, b, c);
  if (std::abs(a) > 90 || std::abs(b) > 360) return std::nullopt;
  return gnss::ecef_from_geodetic({a * gnss::kDegToRad, b * gnss::kDegToRad, c});
}

}  // namespace

void add_known_position_options(CLI::App& cmd, KnownPositionSession& s) {
  cmd.add_option("--rover", s.pp.rover_obs, "rover RINEX observation file")->required()->check(CLI::ExistingFile);
  cmd.add_option("--base", s.pp.base_obs, "base RINEX observation file")->required()->check(CLI::ExistingFile);
  cmd.add_option("--nav", s.pp.nav_files, "RINEX navigation file(s)")->required()->check(CLI::ExistingFile);
  auto* be = cmd.add_option("--base-ecef", s.base_ecef, "base position X,Y,Z (m)");
  cmd.add_option("--base-llh", s.base_llh, "base position LAT,LON,H")->excludes(be);
  auto* re = cmd.add_option("--rover-ecef", s.rover_ecef, "known rover antenna position X,Y,Z (m)");
  cmd.add_option("--rover-llh", s.rover_llh, "known rover antenna position LAT,LON,H")->excludes(re);
  cmd.add_option("--config", s.config, "TOML configuration ([rtk] table)")->check(CLI::ExistingFile);
  cmd.add_option("--set", s.sets, "override one option: key=value");
  std::vector<std::string> names;
  for (const auto& p : rtk_profiles()) names.push_back(p.name);
  cmd.add_option("--profile", s.profile, "starting options: " + rtk_profile_names())->check(CLI::IsMember(names));
}

gnss::Result<gnss::Vec3> prepare_known_position_session(KnownPositionSession& s, const std::string& command,
                                                        const std::vector<std::string>& extra_sets) {
  std::vector<std::string> sets = s.sets;
  if (!s.profile.empty()) sets.insert(sets.begin(), std::string(kProfileKey) + "=" + s.profile);
  sets.insert(sets.end(), extra_sets.begin(), extra_sets.end());
  auto o = load_rtk_options(s.config, sets);
  if (!o) return o.error();
  s.pp.options = *o;
  const auto known = position(s.rover_ecef, s.rover_llh);
  if (!known)
    return gnss::Error{command, "needs the known rover position (--rover-ecef X,Y,Z or --rover-llh LAT,LON,H)"};
  if (!s.base_ecef.empty() || !s.base_llh.empty()) {
    s.pp.base_ecef_m = position(s.base_ecef, s.base_llh);
    if (!s.pp.base_ecef_m) return gnss::Error{"--base-ecef/--base-llh", "expected three comma-separated numbers"};
  }
  s.pp.out_pos = s.out + ".pos";
  s.pp.progress = false;
  s.pp.quiet = true;
  return *known;
}

}  // namespace ldrn::rover
