#include "common/gnss/frames.hpp"

#include <cmath>

#include "common/gnss/constants.hpp"

namespace ldrn::gnss {

namespace {
constexpr double kE2 = kWgs84F * (2.0 - kWgs84F);
}

Vec3 ecef_from_geodetic(const Geodetic& g) {
  const double sl = std::sin(g.lat_rad), cl = std::cos(g.lat_rad);
  const double n = kWgs84A_m / std::sqrt(1.0 - kE2 * sl * sl);
  return {(n + g.h_m) * cl * std::cos(g.lon_rad), (n + g.h_m) * cl * std::sin(g.lon_rad),
          (n * (1.0 - kE2) + g.h_m) * sl};
}

Geodetic geodetic_from_ecef(const Vec3& r) {
  const double p = std::hypot(r.x(), r.y());
  Geodetic g;
  g.lon_rad = (p > 0.0) ? std::atan2(r.y(), r.x()) : 0.0;
  if (p < 1e-9) {  // on the polar axis
    g.lat_rad = r.z() >= 0 ? kPi / 2 : -kPi / 2;
    const double b = kWgs84A_m * (1.0 - kWgs84F);
    g.h_m = std::abs(r.z()) - b;
    return g;
  }
  double lat = std::atan2(r.z(), p * (1.0 - kE2));
  double h = 0.0;
  for (int i = 0; i < 10; ++i) {
    const double sl = std::sin(lat);
    const double n = kWgs84A_m / std::sqrt(1.0 - kE2 * sl * sl);
    h = p / std::cos(lat) - n;
    const double nl = std::atan2(r.z(), p * (1.0 - kE2 * n / (n + h)));
    if (std::abs(nl - lat) < 1e-14) {
      lat = nl;
      break;
    }
    lat = nl;
  }
  const double sl = std::sin(lat);
  const double n = kWgs84A_m / std::sqrt(1.0 - kE2 * sl * sl);
  g.lat_rad = lat;
  // Height formula stable near the poles as well as the equator.
  g.h_m = p * std::cos(lat) + r.z() * sl - n * (1.0 - kE2 * sl * sl);
  (void)h;
  return g;
}

Mat3 R_enu_from_ecef(const Geodetic& g) {
  const double sl = std::sin(g.lat_rad), cl = std::cos(g.lat_rad);
  const double so = std::sin(g.lon_rad), co = std::cos(g.lon_rad);
  Mat3 R;
  R << -so, co, 0.0, -sl * co, -sl * so, cl, cl * co, cl * so, sl;
  return R;
}

Vec3 enu_from_ecef(const Vec3& r_ecef_m, const Vec3& ref_ecef_m) {
  return R_enu_from_ecef(geodetic_from_ecef(ref_ecef_m)) * (r_ecef_m - ref_ecef_m);
}

AzEl az_el(const Vec3& rx, const Vec3& sat) {
  const Vec3 e = enu_from_ecef(sat, rx);
  const double hz = std::hypot(e.x(), e.y());
  AzEl a;
  a.az_rad = std::atan2(e.x(), e.y());
  if (a.az_rad < 0) a.az_rad += 2.0 * kPi;
  if (a.az_rad >= 2.0 * kPi) a.az_rad = 0.0;  // -tiny + 2pi rounds to 2pi
  a.el_rad = std::atan2(e.z(), hz);
  return a;
}

Vec3 rotate_earth(const Vec3& s, double tau_s) {
  const double th = kOmegaEarth_radps * tau_s;
  const double c = std::cos(th), sn = std::sin(th);
  return {c * s.x() + sn * s.y(), -sn * s.x() + c * s.y(), s.z()};
}

double range_sagnac_m(const Vec3& rx, const Vec3& sat) {
  return (sat - rx).norm() + kOmegaEarth_radps * (sat.x() * rx.y() - sat.y() * rx.x()) / kSpeedOfLight_mps;
}

}  // namespace ldrn::gnss
