#pragma once
// Frames: ECEF (WGS-84), geodetic (lat, lon in radians, ellipsoidal height in metres), local ENU.
#include <Eigen/Core>

namespace ldrn::gnss {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

struct Geodetic {
  double lat_rad = 0.0;
  double lon_rad = 0.0;
  double h_m = 0.0;
};

Vec3 ecef_from_geodetic(const Geodetic& g);
Geodetic geodetic_from_ecef(const Vec3& r_ecef_m);  // iterative (Bowring start), < 1e-9 m
// Rotation taking an ECEF vector into local east/north/up at geodetic point g.
Mat3 R_enu_from_ecef(const Geodetic& g);
Vec3 enu_from_ecef(const Vec3& r_ecef_m, const Vec3& ref_ecef_m);

struct AzEl {
  double az_rad = 0.0;  // from north, clockwise, [0, 2pi)
  double el_rad = 0.0;
};
// Azimuth/elevation of the line of sight from receiver to satellite.
AzEl az_el(const Vec3& rx_ecef_m, const Vec3& sat_ecef_m);

// Earth rotation during signal flight (Sagnac): rotate the satellite position given at
// transmit time into the ECEF frame at receive time, for flight time tau_s.
Vec3 rotate_earth(const Vec3& sat_ecef_m, double tau_s);
// Geometric range including the Sagnac correction term (IS-GPS-200 20.3.3.4.3.2 approximated
// to first order: rho + omega_e (x_s y_r - y_s x_r) / c).
double range_sagnac_m(const Vec3& rx_ecef_m, const Vec3& sat_ecef_m);

}  // namespace ldrn::gnss
