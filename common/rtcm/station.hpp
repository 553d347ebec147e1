#pragma once
// RTCM 3.3 station messages: 1005/1006 (stationary antenna reference point, 1006 with the
// antenna height) and 1033 (receiver and antenna descriptors). Payloads only (no frame).
// Errors name the message and the data field, e.g. "rtcm 1005:DF025 arp_x_ecef_m".
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "common/gnss/result.hpp"

namespace ldrn::rtcm {

inline constexpr double kArpResolution_m = 0.0001;  // DF025-DF028
inline constexpr std::size_t kMaxDescriptorChars = 31;  // DF227/DF230/DF232/DF234/DF236

struct StationPosition {
  uint16_t station_id = 0;     // DF003, 0..4095
  uint8_t itrf_year = 0;       // DF021, 0..63 (realisation year, 0 = not specified)
  bool gps = false;            // DF022
  bool glonass = false;        // DF023
  bool galileo = false;        // DF024
  bool reference_station = true;  // DF141: false = physical, true = non-physical/computed
  std::array<double, 3> r_arp_ecef_m{};  // DF025-DF027
  bool single_receiver_oscillator = false;  // DF142
  uint8_t quarter_cycle_indicator = 0;      // DF364, 0..3
  std::optional<double> antenna_height_m;   // DF028, present in 1006 only
};

struct StationDescriptors {
  uint16_t station_id = 0;          // DF003
  std::string antenna_descriptor;   // DF228 (at most 31 characters, each field)
  uint8_t antenna_setup_id = 0;     // DF229
  std::string antenna_serial;       // DF231
  std::string receiver_type;        // DF233
  std::string receiver_firmware;    // DF235
  std::string receiver_serial;      // DF237
};

// 1005 without an antenna height, 1006 with one.
gnss::Result<std::vector<uint8_t>> encode_station_position(const StationPosition& p);
// Decodes a 1005 or 1006 payload.
gnss::Result<StationPosition> decode_station_position(std::span<const uint8_t> payload);

gnss::Result<std::vector<uint8_t>> encode_station_descriptors(const StationDescriptors& d);
gnss::Result<StationDescriptors> decode_station_descriptors(std::span<const uint8_t> payload);

}  // namespace ldrn::rtcm
