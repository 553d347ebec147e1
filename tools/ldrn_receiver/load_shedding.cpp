#include "tools/ldrn_receiver/load_shedding.hpp"

#include <algorithm>

namespace ldrn::receiver_app {

sdr::Shedding LoadShedder::update(double now_s, double lag_s, double busy, int channels) {
  stats_.max_lag_s = std::max(stats_.max_lag_s, lag_s);
  // 1. searches: hysteresis between pause_lag_s and resume_lag_s
  if (!cur_.searches_paused && lag_s > opt_.pause_lag_s) {
    cur_.searches_paused = true;
    paused_since_s_ = now_s;
    ++stats_.pause_events;
  } else if (cur_.searches_paused && lag_s < opt_.resume_lag_s) {
    cur_.searches_paused = false;
    stats_.searches_paused_s += now_s - *paused_since_s_;
    paused_since_s_.reset();
  }
  // 2. channels: one step down per cap_step_s while far behind, one step up per calm hold
  if (lag_s > opt_.cap_lag_s && busy > opt_.cap_busy) {
    calm_since_s_.reset();
    // Only channels beyond min_channels are shed (a start-up backlog with few channels costs none).
    if (channels > opt_.min_channels && (!last_step_s_ || now_s - *last_step_s_ >= opt_.cap_step_s)) {
      const int cap = std::max(opt_.min_channels, std::min(cur_.channel_cap.value_or(channels), channels) - 1);
      if (!cur_.channel_cap || cap < *cur_.channel_cap) {
        cur_.channel_cap = cap;
        ++stats_.cap_steps;
        stats_.lowest_cap = std::min(stats_.lowest_cap.value_or(cap), cap);
      }
      last_step_s_ = now_s;
    }
  } else if (cur_.channel_cap && lag_s < opt_.recover_lag_s) {
    if (!calm_since_s_) calm_since_s_ = now_s;
    if (now_s - *calm_since_s_ >= opt_.recover_hold_s) {
      calm_since_s_ = now_s;  // the next step up after another hold
      if (*cur_.channel_cap + 1 >= opt_.max_channels)
        cur_.channel_cap.reset();
      else
        ++*cur_.channel_cap;
    }
  } else {
    calm_since_s_.reset();
  }
  return cur_;
}

double LoadShedder::searches_paused_s(double now_s) const {
  return stats_.searches_paused_s + (paused_since_s_ ? now_s - *paused_since_s_ : 0.0);
}

}  // namespace ldrn::receiver_app
