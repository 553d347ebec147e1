#include "rover/live/station_choice.hpp"

namespace ldrn::rover {

void StationDistances::update(const std::vector<proto::StationCandidateMsg>& candidates) {
  for (const auto& c : candidates) d_[c.station_id] = c.distance_m;
}

std::optional<double> StationDistances::distance_m(const std::string& id) const {
  const auto it = d_.find(id);
  if (it == d_.end()) return std::nullopt;
  return it->second;
}

std::optional<StationSwitch> choose_station(const std::string& current, const StationDistances& distances,
                                            const std::function<StationFeedState(const std::string&)>& feed,
                                            double nearer_switch_ratio) {
  if (current.empty()) return std::nullopt;
  const StationFeedState cur = feed(current);
  // The nearest live station other than the current one (ties: the table's order, by id).
  const std::string* best = nullptr;
  double best_d = 0;
  StationFeedState best_feed;
  for (const auto& [id, d] : distances.all()) {
    if (id == current) continue;
    StationFeedState f = feed(id);
    if (!f.live) continue;
    if (!best || d < best_d) {
      best = &id;
      best_d = d;
      best_feed = f;
    }
  }
  if (!best) return std::nullopt;
  if (!cur.live) {
    // Silent: to the nearest live station, if it has data the current one lacks.
    if (cur.newest_epoch && (!best_feed.newest_epoch || !(*best_feed.newest_epoch > *cur.newest_epoch)))
      return std::nullopt;
    return StationSwitch{*best, SwitchReason::kSilent};
  }
  if (nearer_switch_ratio <= 0) return std::nullopt;
  const auto cur_d = distances.distance_m(current);
  if (!cur_d) return std::nullopt;
  if (best_d < nearer_switch_ratio * *cur_d) return StationSwitch{*best, SwitchReason::kNearer};
  return std::nullopt;
}

}  // namespace ldrn::rover
