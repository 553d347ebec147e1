#include "common/rtcm/station.hpp"

#include <cmath>
#include <string_view>

#include "common/rtcm/bits.hpp"
#include "common/rtcm/frame.hpp"

namespace ldrn::rtcm {
namespace {

constexpr unsigned kEcefBits = 38;
constexpr const char* kEcefFields[3] = {"DF025 arp_x_ecef_m", "DF026 arp_y_ecef_m",
                                        "DF027 arp_z_ecef_m"};

gnss::Error range_error(uint16_t msg, std::string_view field, const std::string& what) {
  return gnss::Error{"rtcm " + std::to_string(msg) + ":" + std::string(field), what};
}

// metres -> integer units of 0.1 mm, checked against a signed/unsigned field width.
std::optional<int64_t> to_units(double value_m) {
  if (!std::isfinite(value_m)) return std::nullopt;
  const double units = std::round(value_m / kArpResolution_m);
  if (std::fabs(units) > 9.0e15) return std::nullopt;
  return static_cast<int64_t>(units);
}

gnss::Status check_header(const StationPosition& p, uint16_t msg) {
  if (!fits_unsigned(p.station_id, 12))
    return range_error(msg, "DF003 station_id", std::to_string(p.station_id) + " > 4095");
  if (!fits_unsigned(p.itrf_year, 6))
    return range_error(msg, "DF021 itrf_year", std::to_string(p.itrf_year) + " > 63");
  if (!fits_unsigned(p.quarter_cycle_indicator, 2))
    return range_error(msg, "DF364 quarter_cycle_indicator",
                       std::to_string(p.quarter_cycle_indicator) + " > 3");
  return gnss::Status::success();
}

gnss::Result<std::array<int64_t, 3>> ecef_units(const StationPosition& p, uint16_t msg) {
  std::array<int64_t, 3> u{};
  for (int i = 0; i < 3; ++i) {
    const auto v = to_units(p.r_arp_ecef_m[i]);
    if (!v || !fits_signed(*v, kEcefBits))
      return range_error(msg, kEcefFields[i], std::to_string(p.r_arp_ecef_m[i]) +
                                                  " m outside the 38-bit field at 0.1 mm");
    u[i] = *v;
  }
  return u;
}

gnss::Result<uint64_t> height_units(double height_m) {
  const auto v = to_units(height_m);
  if (!v || *v < 0 || !fits_unsigned(static_cast<uint64_t>(*v), 16))
    return range_error(1006, "DF028 antenna_height_m",
                       std::to_string(height_m) + " m outside 0..6.5535");
  return static_cast<uint64_t>(*v);
}

void put_position(BitWriter& w, const StationPosition& p, const std::array<int64_t, 3>& u,
                  uint16_t msg) {
  w.put_unsigned(msg, 12);
  w.put_unsigned(p.station_id, 12);
  w.put_unsigned(p.itrf_year, 6);
  w.put_unsigned(p.gps, 1);
  w.put_unsigned(p.glonass, 1);
  w.put_unsigned(p.galileo, 1);
  w.put_unsigned(p.reference_station, 1);
  w.put_signed(u[0], kEcefBits);
  w.put_unsigned(p.single_receiver_oscillator, 1);
  w.put_unsigned(0, 1);  // DF001 reserved
  w.put_signed(u[1], kEcefBits);
  w.put_unsigned(p.quarter_cycle_indicator, 2);
  w.put_signed(u[2], kEcefBits);
}

StationPosition get_position(BitReader& r) {
  StationPosition p;
  p.station_id = static_cast<uint16_t>(r.get_unsigned(12, "DF003 station_id"));
  p.itrf_year = static_cast<uint8_t>(r.get_unsigned(6, "DF021 itrf_year"));
  p.gps = r.get_unsigned(1, "DF022 gps") != 0;
  p.glonass = r.get_unsigned(1, "DF023 glonass") != 0;
  p.galileo = r.get_unsigned(1, "DF024 galileo") != 0;
  p.reference_station = r.get_unsigned(1, "DF141 reference_station") != 0;
  p.r_arp_ecef_m[0] = static_cast<double>(r.get_signed(kEcefBits, kEcefFields[0])) * kArpResolution_m;
  p.single_receiver_oscillator = r.get_unsigned(1, "DF142 single_receiver_oscillator") != 0;
  r.get_unsigned(1, "DF001 reserved");
  p.r_arp_ecef_m[1] = static_cast<double>(r.get_signed(kEcefBits, kEcefFields[1])) * kArpResolution_m;
  p.quarter_cycle_indicator =
      static_cast<uint8_t>(r.get_unsigned(2, "DF364 quarter_cycle_indicator"));
  p.r_arp_ecef_m[2] = static_cast<double>(r.get_signed(kEcefBits, kEcefFields[2])) * kArpResolution_m;
  return p;
}

// Reads DF002 and checks it is one of the expected numbers.
std::optional<uint16_t> get_message_number(BitReader& r, std::initializer_list<uint16_t> allowed) {
  const auto msg = static_cast<uint16_t>(r.get_unsigned(12, "DF002 message_number"));
  if (r.error()) return std::nullopt;
  for (uint16_t a : allowed)
    if (a == msg) return msg;
  r.fail("DF002 message_number", "message " + std::to_string(msg) + " is not the one decoded here");
  return std::nullopt;
}

}  // namespace

gnss::Result<std::vector<uint8_t>> encode_station_position(const StationPosition& p) {
  const uint16_t msg = p.antenna_height_m ? 1006 : 1005;
  if (auto s = check_header(p, msg); !s) return s.error();
  const auto u = ecef_units(p, msg);
  if (!u) return u.error();
  BitWriter w;
  put_position(w, p, *u, msg);
  if (p.antenna_height_m) {
    const auto h = height_units(*p.antenna_height_m);
    if (!h) return h.error();
    w.put_unsigned(*h, 16);
  }
  return w.bytes();
}

gnss::Result<StationPosition> decode_station_position(std::span<const uint8_t> payload) {
  const auto number = message_number(payload);
  BitReader r(payload, "rtcm " + (number ? std::to_string(*number) : std::string("1005/1006")));
  const auto msg = get_message_number(r, {1005, 1006});
  if (!msg) return *r.error();
  StationPosition p = get_position(r);
  if (*msg == 1006) {
    const uint64_t h = r.get_unsigned(16, "DF028 antenna_height_m");
    p.antenna_height_m = static_cast<double>(h) * kArpResolution_m;
  }
  if (r.error()) return *r.error();
  return p;
}

namespace {

gnss::Status check_descriptor(std::string_view field, const std::string& s) {
  if (s.size() > kMaxDescriptorChars)
    return range_error(1033, field, std::to_string(s.size()) + " characters > 31");
  return gnss::Status::success();
}

void put_string(BitWriter& w, const std::string& s) {
  w.put_unsigned(s.size(), 8);
  for (char c : s) w.put_unsigned(static_cast<uint8_t>(c), 8);
}

std::string get_string(BitReader& r, std::string_view count_field, std::string_view chars_field) {
  const uint64_t n = r.get_unsigned(8, count_field);
  if (r.error()) return {};
  if (n > kMaxDescriptorChars) {
    r.fail(count_field, std::to_string(n) + " characters > 31");
    return {};
  }
  std::string s;
  for (uint64_t i = 0; i < n && !r.error(); ++i)
    s.push_back(static_cast<char>(r.get_unsigned(8, chars_field)));
  return s;
}

}  // namespace

gnss::Result<std::vector<uint8_t>> encode_station_descriptors(const StationDescriptors& d) {
  if (!fits_unsigned(d.station_id, 12))
    return range_error(1033, "DF003 station_id", std::to_string(d.station_id) + " > 4095");
  const std::pair<std::string_view, const std::string*> strings[] = {
      {"DF228 antenna_descriptor", &d.antenna_descriptor},
      {"DF231 antenna_serial", &d.antenna_serial},
      {"DF233 receiver_type", &d.receiver_type},
      {"DF235 receiver_firmware", &d.receiver_firmware},
      {"DF237 receiver_serial", &d.receiver_serial}};
  for (const auto& [field, s] : strings)
    if (auto st = check_descriptor(field, *s); !st) return st.error();
  BitWriter w;
  w.put_unsigned(1033, 12);
  w.put_unsigned(d.station_id, 12);
  put_string(w, d.antenna_descriptor);
  w.put_unsigned(d.antenna_setup_id, 8);
  put_string(w, d.antenna_serial);
  put_string(w, d.receiver_type);
  put_string(w, d.receiver_firmware);
  put_string(w, d.receiver_serial);
  return w.bytes();
}

gnss::Result<StationDescriptors> decode_station_descriptors(std::span<const uint8_t> payload) {
  BitReader r(payload, "rtcm 1033");
  if (!get_message_number(r, {1033})) return *r.error();
  StationDescriptors d;
  d.station_id = static_cast<uint16_t>(r.get_unsigned(12, "DF003 station_id"));
  d.antenna_descriptor = get_string(r, "DF227 antenna_descriptor_count", "DF228 antenna_descriptor");
  d.antenna_setup_id = static_cast<uint8_t>(r.get_unsigned(8, "DF229 antenna_setup_id"));
  d.antenna_serial = get_string(r, "DF230 antenna_serial_count", "DF231 antenna_serial");
  d.receiver_type = get_string(r, "DF232 receiver_type_count", "DF233 receiver_type");
  d.receiver_firmware = get_string(r, "DF234 receiver_firmware_count", "DF235 receiver_firmware");
  d.receiver_serial = get_string(r, "DF236 receiver_serial_count", "DF237 receiver_serial");
  if (r.error()) return *r.error();
  return d;
}

}  // namespace ldrn::rtcm
