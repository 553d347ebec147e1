#include "common/sdr/receiver/rinex_output.hpp"

#include <algorithm>

#include "common/rinex/obs.hpp"

namespace ldrn::sdr {

gnss::Status write_receiver_rinex(const std::string& path, const ReceiverRinexHeader& in,
                                  const std::vector<gnss::ObsEpoch>& epochs) {
  rinex::ObsHeader h;
  h.program = in.program;
  h.run_by = "LDRN";
  h.marker_name = in.marker;
  h.receiver_type = "LDRN SDR";
  h.receiver_version = std::string("1");  // (move-assigned: GCC 12 -O3 -Wrestrict false positive on = "1")
  h.antenna_type = in.antenna_type;
  h.approx_position_ecef_m = in.position_ecef_m;
  h.interval_s = in.interval_s;
  if (!epochs.empty()) h.time_first_obs = epochs.front().time;
  // Every requested signal gets its C/L/D/S types, so files of one configuration share a header.
  for (const auto& s : in.signals) {
    auto& types = h.obs_types[s.sys];
    for (const char kind : {'C', 'L', 'D', 'S'}) {
      const std::string code{kind, s.band, s.attr};  // (not operator+: GCC 12 -O3 -Wrestrict false positive)
      if (std::find(types.begin(), types.end(), code) == types.end()) types.push_back(code);
    }
  }
  h.comments.push_back("LLI bit 1: half-cycle ambiguity not yet resolved by the navigation data");
  return rinex::write_obs(path, h, epochs);
}

}  // namespace ldrn::sdr
