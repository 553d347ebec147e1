#include "common/rinex/antenna_delta.hpp"

namespace ldrn::rinex {

namespace {
gnss::Vec3 ecef_offset(const gnss::Vec3& at_ecef_m, const gnss::Vec3& hen) {
  const gnss::Mat3 R = gnss::R_enu_from_ecef(gnss::geodetic_from_ecef(at_ecef_m));
  return R.transpose() * gnss::Vec3(hen.y(), hen.z(), hen.x());
}
}  // namespace

gnss::Vec3 arp_from_marker(const gnss::Vec3& marker_ecef_m, const gnss::Vec3& delta_hen_m) {
  if (delta_hen_m.isZero()) return marker_ecef_m;
  return marker_ecef_m + ecef_offset(marker_ecef_m, delta_hen_m);
}

gnss::Vec3 marker_from_arp(const gnss::Vec3& arp_ecef_m, const gnss::Vec3& delta_hen_m) {
  if (delta_hen_m.isZero()) return arp_ecef_m;
  // The local frame is the marker's: one fixed-point step from the ARP's frame (the frames of
  // points metres apart differ by ~1e-7 rad, the step leaves ~1e-14 rad).
  const gnss::Vec3 m0 = arp_ecef_m - ecef_offset(arp_ecef_m, delta_hen_m);
  return arp_ecef_m - ecef_offset(m0, delta_hen_m);
}

std::optional<gnss::Vec3> header_arp_ecef_m(const ObsHeader& h) {
  if (!h.approx_position_ecef_m || !(h.approx_position_ecef_m->norm() > 6e6)) return std::nullopt;
  return arp_from_marker(*h.approx_position_ecef_m, h.antenna_delta_hen_m);
}

}  // namespace ldrn::rinex
