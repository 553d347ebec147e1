#include "sim/route/route.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace ldrn::sim {
namespace {

using gnss::Vec3;
constexpr double kDs = 0.5;  // dense sampling step, m
constexpr double kHalfPi = 1.5707963267948966;

struct Poly {
  std::vector<Vec3> p;       // dense points
  std::vector<double> vlim;  // speed limit at each point
  std::vector<bool> crossing;  // a grid line is crossed at this point (candidate light stop)
};

void append_line(Poly& out, const Vec3& a, const Vec3& b, double v) {
  const double L = (b - a).norm();
  const int n = std::max(1, static_cast<int>(std::ceil(L / kDs)));
  for (int k = (out.p.empty() ? 0 : 1); k <= n; ++k) {
    out.p.push_back(a + (b - a) * (static_cast<double>(k) / n));
    out.vlim.push_back(v);
    out.crossing.push_back(false);
  }
}

}  // namespace

gnss::Result<Route> Route::build(const RouteOptions& r, const LengthOptions& l, const City& city, std::mt19937_64& rng) {
  Route out;
  out.height_m_ = r.antenna_height_m;
  // 1. corner points of the centreline
  std::vector<std::pair<int, int>> wp;
  for (int k = 0; k < std::max(l.loops, 0); ++k)
    for (const auto& w : r.waypoints_ij) wp.push_back(w);
  if (wp.empty()) wp.emplace_back(0, 0);
  std::vector<Vec3> corners;
  auto pt = [&](int i, int j) { return Vec3(city.street_e_m(i), city.street_n_m(j), 0); };
  corners.push_back(pt(wp[0].first, wp[0].second));
  for (size_t k = 1; k < wp.size(); ++k) {
    const auto [i0, j0] = wp[k - 1];
    const auto [i1, j1] = wp[k];
    if (i1 != i0) corners.push_back(pt(i1, j0));
    if (j1 != j0) corners.push_back(pt(i1, j1));
  }
  // drop duplicates and collinear interior points
  std::vector<Vec3> c2;
  for (const auto& c : corners)
    if (c2.empty() || (c - c2.back()).norm() > 1e-6) c2.push_back(c);
  std::vector<Vec3> cs;
  for (size_t k = 0; k < c2.size(); ++k) {
    if (k > 0 && k + 1 < c2.size()) {
      const Vec3 d1 = (c2[k] - c2[k - 1]).normalized(), d2 = (c2[k + 1] - c2[k]).normalized();
      if (d1.dot(d2) > 0.999) continue;
    }
    cs.push_back(c2[k]);
  }
  // 2. lane offset (to the right of travel) and rounded corners
  Poly poly;
  if (cs.size() == 1) {
    poly.p.push_back(cs[0]);
    poly.vlim.push_back(0);
    poly.crossing.push_back(false);
  } else {
    auto right = [](const Vec3& d) { return Vec3(d.y(), -d.x(), 0); };
    std::vector<Vec3> dir(cs.size() - 1);
    for (size_t k = 0; k + 1 < cs.size(); ++k) dir[k] = (cs[k + 1] - cs[k]).normalized();
    Vec3 cur = cs[0] + right(dir[0]) * r.lane_offset_m;
    for (size_t k = 0; k + 1 < cs.size(); ++k) {
      const Vec3 off = right(dir[k]) * r.lane_offset_m;
      Vec3 seg_end = cs[k + 1] + off;
      if (k + 2 < cs.size()) {
        const Vec3 off2 = right(dir[k + 1]) * r.lane_offset_m;
        const double cosang = dir[k].dot(dir[k + 1]);
        if (cosang < -0.9) {  // U-turn: straight across at the end point
          append_line(poly, cur, seg_end, r.cruise_speed_mps);
          cur = cs[k + 1] + off2;
          append_line(poly, seg_end, cur, r.turn_speed_mps);
          continue;
        }
        // perpendicular turn: corner of the offset lines, fillet of radius R
        const Vec3 corner = cs[k + 1] + off + off2;
        const double len1 = (corner - cur).norm(), len2 = (cs[k + 2] + off2 - corner).norm();
        const double R = std::min({r.turn_radius_m, 0.45 * len1, 0.45 * len2});
        const Vec3 a = corner - dir[k] * R, b = corner + dir[k + 1] * R;
        append_line(poly, cur, a, r.cruise_speed_mps);
        // quarter arc from a to b about centre a + (b - corner)
        const Vec3 centre = a + (b - corner);
        const int n = std::max(2, static_cast<int>(std::ceil(0.5 * kHalfPi * R / kDs)));
        for (int m = 1; m <= n; ++m) {
          const double f = static_cast<double>(m) / n;
          const Vec3 va = a - centre, vb = b - centre;
          const double ang = f * kHalfPi;
          const Vec3 q = centre + va * std::cos(ang) + vb * std::sin(ang);
          poly.p.push_back(q);
          poly.vlim.push_back(r.turn_speed_mps);
          poly.crossing.push_back(false);
        }
        cur = b;
      } else {
        append_line(poly, cur, seg_end, r.cruise_speed_mps);
        cur = seg_end;
      }
    }
  }
  // 3. light-stop candidates: the stop line before each grid crossing on straight parts
  const double pitch = city.pitch_m();
  for (size_t k = 1; k < poly.p.size(); ++k) {
    for (int ax = 0; ax < 2; ++ax) {
      const double o = ax == 0 ? city.street_e_m(0) : city.street_n_m(0);
      const double a = (poly.p[k - 1][ax] - o) / pitch, b = (poly.p[k][ax] - o) / pitch;
      if (std::floor(a) != std::floor(b) && poly.vlim[k] > r.turn_speed_mps) {
        // mark the point ~(street half width + 2 m) before the crossing
        const size_t back = static_cast<size_t>(std::max(0.0, (r.lane_offset_m * 2 + 8.0) / kDs));
        if (k > back + 2) poly.crossing[k - back] = true;
      }
    }
  }
  // 4. arc length, stops, speed profile
  const size_t N = poly.p.size();
  out.p_ = poly.p;
  out.s_.assign(N, 0);
  for (size_t k = 1; k < N; ++k) out.s_[k] = out.s_[k - 1] + (poly.p[k] - poly.p[k - 1]).norm();
  std::vector<double> dwell(N, 0);
  for (size_t k = 0; k < N; ++k) {
    const double u = std::uniform_real_distribution<double>(0, 1)(rng);
    const double d = std::uniform_real_distribution<double>(r.light_stop_min_s, r.light_stop_max_s)(rng);
    if (poly.crossing[k] && u < r.light_stop_prob) {
      dwell[k] = d;
      poly.vlim[k] = 0;
      ++out.light_stops_;
    }
  }
  auto profile = [&](size_t n_end) {
    std::vector<double> v(n_end, 0);
    for (size_t k = 0; k < n_end; ++k) v[k] = poly.vlim[k];
    v[0] = 0;
    v[n_end - 1] = 0;
    for (size_t k = 1; k < n_end; ++k) {
      const double ds = out.s_[k] - out.s_[k - 1];
      v[k] = std::min(v[k], std::sqrt(v[k - 1] * v[k - 1] + 2 * r.accel_mps2 * ds));
    }
    for (size_t k = n_end - 1; k-- > 0;) {
      const double ds = out.s_[k + 1] - out.s_[k];
      v[k] = std::min(v[k], std::sqrt(v[k + 1] * v[k + 1] + 2 * r.decel_mps2 * ds));
    }
    return v;
  };
  auto timeline = [&](const std::vector<double>& v, size_t n_end) {
    out.t_.clear();
    out.ts_.clear();
    out.tv_.clear();
    double t = l.start_static_s;
    out.t_.push_back(0);
    out.ts_.push_back(0);
    out.tv_.push_back(0);
    for (size_t k = 0; k < n_end; ++k) {
      if (k > 0) {
        const double ds = out.s_[k] - out.s_[k - 1];
        const double vm = v[k] + v[k - 1];
        t += vm > 1e-9 ? 2 * ds / vm : 0;
      }
      out.t_.push_back(t);
      out.ts_.push_back(out.s_[k]);
      out.tv_.push_back(v[k]);
      if (dwell[k] > 0 && k + 1 < n_end) {
        t += dwell[k];
        out.t_.push_back(t);
        out.ts_.push_back(out.s_[k]);
        out.tv_.push_back(0);
      }
    }
    return t;
  };
  size_t n_end = N;
  std::vector<double> v = profile(n_end);
  double t_end = timeline(v, n_end);
  if (l.drive_max_s && t_end - l.start_static_s > *l.drive_max_s && N > 2) {
    // cut the path where the drive reaches drive_max_s, then brake to a stop there
    size_t k = 0;
    while (k + 1 < out.t_.size() && out.t_[k] - l.start_static_s < *l.drive_max_s) ++k;
    const double s_cut = out.ts_[k];
    n_end = static_cast<size_t>(std::lower_bound(out.s_.begin(), out.s_.end(), s_cut) - out.s_.begin()) + 1;
    n_end = std::clamp<size_t>(n_end, 2, N);
    v = profile(n_end);
    t_end = timeline(v, n_end);
    out.p_.resize(n_end);
    out.s_.resize(n_end);
  }
  out.t_start_s_ = l.start_static_s;
  out.drive_s_ = t_end - l.start_static_s;
  out.duration_s_ = t_end + l.end_static_s;
  if (out.duration_s_ <= 0) return gnss::Error{"length", "the scenario has zero duration"};
  return out;
}

Vec3 Route::position_at_s(double s, Vec3* tangent) const {
  if (p_.size() == 1) {
    if (tangent) *tangent = Vec3(1, 0, 0);
    return p_[0] + Vec3(0, 0, height_m_);
  }
  size_t k = static_cast<size_t>(std::upper_bound(s_.begin(), s_.end(), s) - s_.begin());
  k = std::clamp<size_t>(k, 1, s_.size() - 1);
  const double L = s_[k] - s_[k - 1];
  const double f = L > 0 ? std::clamp((s - s_[k - 1]) / L, 0.0, 1.0) : 0.0;
  if (tangent) *tangent = L > 0 ? Vec3((p_[k] - p_[k - 1]) / L) : Vec3(1, 0, 0);
  return p_[k - 1] + (p_[k] - p_[k - 1]) * f + Vec3(0, 0, height_m_);
}

RouteState Route::at(double t_s) const {
  RouteState st;
  // find the time node interval
  size_t k = static_cast<size_t>(std::upper_bound(t_.begin(), t_.end(), t_s) - t_.begin());
  double s = 0, v = 0;
  if (k == 0) {
    s = 0;
  } else if (k >= t_.size()) {
    s = ts_.back();
  } else {
    const double dt = t_[k] - t_[k - 1];
    const double tau = t_s - t_[k - 1];
    const double v0 = tv_[k - 1], v1 = tv_[k];
    const double a = dt > 0 ? (v1 - v0) / dt : 0;
    s = ts_[k - 1] + v0 * tau + 0.5 * a * tau * tau;
    s = std::min(s, ts_[k]);
    v = v0 + a * tau;
  }
  Vec3 tan;
  st.p_enu_m = position_at_s(s, &tan);
  st.v_enu_mps = tan * v;
  st.moving = v > 1e-6;
  return st;
}

}  // namespace ldrn::sim
