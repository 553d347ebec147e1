#pragma once
// Pacing of recorded data "as if live": data time t plays at wall time
//   wall(t) = wall_t0 + (t - data_t0) / speed.
// Processes started with the same (data_t0, wall_t0, speed) share one clock, so stations,
// server replay and rover replay line up (deploy/network.sh passes --sync-wall to all).
// Pure arithmetic on a time pair: data_now() is the only function that reads the wall clock.
#include <chrono>

#include "common/gnss/time.hpp"

namespace ldrn::gnss {

struct ReplayClock {
  GpsTime data_t0;
  std::chrono::system_clock::time_point wall_t0;
  double speed = 1.0;  // > 0

  std::chrono::system_clock::time_point wall_at(const GpsTime& t) const {
    const double dt_s = (t - data_t0) / speed;
    return wall_t0 + std::chrono::duration_cast<std::chrono::system_clock::duration>(std::chrono::duration<double>(dt_s));
  }
  GpsTime data_at(std::chrono::system_clock::time_point w) const {
    return data_t0 + std::chrono::duration<double>(w - wall_t0).count() * speed;
  }
  GpsTime data_now() const { return data_at(std::chrono::system_clock::now()); }
};

// Wall time from UNIX seconds (fractional) as given on the command line.
inline std::chrono::system_clock::time_point wall_from_unix_s(double s) {
  return std::chrono::system_clock::time_point(
      std::chrono::duration_cast<std::chrono::system_clock::duration>(std::chrono::duration<double>(s)));
}

}  // namespace ldrn::gnss
