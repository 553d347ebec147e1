#pragma once
// The vehicle route: a path along the street grid through the given intersections (east first,
// then north, between consecutive waypoints), driven on the right at lane_offset_m from the
// centreline, corners rounded with turn_radius_m arcs, and a speed profile with acceleration and
// deceleration limits, turn speed in the arcs and stops at traffic lights (drawn per
// intersection). The drive is bracketed by stationary intervals (start_static_s, end_static_s).
// Time t_s counts from the scenario start (0 = first epoch).
#include <random>
#include <vector>

#include "common/gnss/frames.hpp"
#include "common/gnss/result.hpp"
#include "sim/city/city.hpp"
#include "sim/scenario/scenario.hpp"

namespace ldrn::sim {

struct RouteState {
  gnss::Vec3 p_enu_m{0, 0, 0};   // antenna, local ENU
  gnss::Vec3 v_enu_mps{0, 0, 0};
  bool moving = false;
};

class Route {
 public:
  static gnss::Result<Route> build(const RouteOptions& r, const LengthOptions& l, const City& city,
                                   std::mt19937_64& rng);
  double duration_s() const { return duration_s_; }
  double drive_s() const { return drive_s_; }
  double length_m() const { return s_.empty() ? 0 : s_.back(); }
  RouteState at(double t_s) const;
  // Dense samples of the path (ENU, every ~0.5 m), for the farthest-point computations.
  const std::vector<gnss::Vec3>& path() const { return p_; }
  int light_stops() const { return light_stops_; }

 private:
  std::vector<double> s_;           // arc length at each dense sample
  std::vector<gnss::Vec3> p_;       // ENU position at each dense sample
  // time table: node k at time t_[k] is at arc length ts_[k] with speed tv_[k]
  std::vector<double> t_, ts_, tv_;
  double t_start_s_ = 0, drive_s_ = 0, duration_s_ = 0, height_m_ = 1.9;
  int light_stops_ = 0;
  gnss::Vec3 position_at_s(double s, gnss::Vec3* tangent) const;
};

}  // namespace ldrn::sim
