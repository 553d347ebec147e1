#pragma once
// The header's ANTENNA: DELTA H/E/N (RINEX 3.04 §5.2, header record "ANTENNA: DELTA H/E/N"): the
// antenna reference point (ARP) relative to the marker, height up, eccentricity east and north,
// in metres, in the local frame at the marker. An RTK engine estimates where the antenna is (the
// ARP); positions in files (APPROX POSITION XYZ, solutions) are the marker's.
#include <optional>

#include "common/gnss/frames.hpp"
#include "common/rinex/obs.hpp"

namespace ldrn::rinex {

// ARP = marker + R_enu_from_ecef(marker)ᵀ [E, N, H].
gnss::Vec3 arp_from_marker(const gnss::Vec3& marker_ecef_m, const gnss::Vec3& delta_hen_m);
// The inverse: the marker whose arp_from_marker is arp_ecef_m (to < 1e-9 m for deltas of metres).
gnss::Vec3 marker_from_arp(const gnss::Vec3& arp_ecef_m, const gnss::Vec3& delta_hen_m);
// The ARP of the header: APPROX POSITION XYZ + the delta. nullopt without a plausible APPROX
// POSITION (absent, or |r| <= 6000 km as receivers write zeros).
std::optional<gnss::Vec3> header_arp_ecef_m(const ObsHeader& h);

}  // namespace ldrn::rinex
