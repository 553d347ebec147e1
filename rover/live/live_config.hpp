#pragma once
// Configuration of the rover's live mode (TOML file shared with the RTK options):
//
//   [live]
//   rover_id          = "rover"   # 1-31 chars [A-Za-z0-9_.-]
//   approx_ecef_m     = [x, y, z] # approximate position for --nearest ("" = RINEX APPROX POSITION)
//   station_silent_s  = 1.0       # current station silent this long (wall) -> switch (0.1..10)
//   request_period_s  = 1.0       # StationRequest repeat period (0.1..60)
//   nearer_switch_ratio = 0.5     # switch to the server's nearest live station when it is nearer than
//                                 # this fraction of the current one's distance (0 = only on silence;
//                                 # 0..1; rover/live/station_choice.hpp)
//   start_timeout_s   = 10.0      # wait this long for assistance before starting without (0..600)
//   base_wait_ms      = 50        # per epoch, wait up to this long for the base epoch of the same time
//                                 # (data time: wall = base_wait_ms / speed, at least 1 ms) (0..5000)
//   max_base_age_s    = 2.0       # never difference against a base epoch older than this (data
//                                 # time): no stale fixes while a station is silent (0.05..30)
//   [dds]
//   domain_id         = 0         # 0..230
//   [rtk]                         # the RTK engine options: see `ldrn_rover config`
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "common/gnss/result.hpp"
#include "rover/rtk/options.hpp"

namespace ldrn::rover {

struct LiveOptions {
  std::string rover_id = "rover";
  std::optional<std::array<double, 3>> approx_ecef_m;
  double station_silent_s = 1.0;
  double request_period_s = 1.0;
  double nearer_switch_ratio = 0.5;
  double start_timeout_s = 10.0;
  int base_wait_ms = 50;
  double max_base_age_s = 2.0;
  uint32_t domain_id = 0;
  rtk::RtkOptions rtk;
};

// path "" = defaults. overrides: "rtk.key=value" as for `ldrn_rover rtk --set`.
gnss::Result<LiveOptions> load_live_options(const std::string& path, const std::vector<std::string>& overrides = {});
gnss::Result<LiveOptions> parse_live_options(const std::string& text, const std::string& name,
                                             const std::vector<std::string>& overrides = {});

}  // namespace ldrn::rover
