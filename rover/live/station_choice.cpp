#include "rover/live/station_choice.hpp"

#include <algorithm>

namespace ldrn::rover {

std::optional<std::string> nearer_station(const std::string& current,
                                          const std::vector<proto::StationCandidateMsg>& candidates,
                                          const std::function<bool(const std::string&)>& alive,
                                          double nearer_switch_ratio) {
  if (current.empty() || candidates.empty() || nearer_switch_ratio <= 0) return std::nullopt;
  const auto& front = candidates.front();
  if (front.station_id == current || !alive(front.station_id)) return std::nullopt;
  const auto cur = std::find_if(candidates.begin(), candidates.end(),
                                [&](const proto::StationCandidateMsg& c) { return c.station_id == current; });
  if (cur == candidates.end()) return std::nullopt;
  if (front.distance_m < nearer_switch_ratio * cur->distance_m) return front.station_id;
  return std::nullopt;
}

}  // namespace ldrn::rover
