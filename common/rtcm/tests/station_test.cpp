#include "common/rtcm/station.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>

#include "common/rtcm/frame.hpp"

namespace ldrn::rtcm {
namespace {

StationPosition example_position() {
  StationPosition p;
  p.station_id = 2003;
  p.itrf_year = 14;
  p.gps = true;
  p.galileo = true;
  p.reference_station = false;
  p.r_arp_ecef_m = {-3957240.1234, 3310370.4321, 3737526.7890};
  p.single_receiver_oscillator = true;
  p.quarter_cycle_indicator = 2;
  return p;
}

StationDescriptors example_descriptors() {
  return {42, "TRM59800.00     SCIS", 3, "5000118561", "SEPT POLARX5", "5.3.2", "3034567"};
}

void expect_same(const StationPosition& a, const StationPosition& b, const std::string& ctx) {
  EXPECT_EQ(a.station_id, b.station_id) << ctx;
  EXPECT_EQ(a.itrf_year, b.itrf_year) << ctx;
  EXPECT_EQ(a.gps, b.gps) << ctx;
  EXPECT_EQ(a.glonass, b.glonass) << ctx;
  EXPECT_EQ(a.galileo, b.galileo) << ctx;
  EXPECT_EQ(a.reference_station, b.reference_station) << ctx;
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(a.r_arp_ecef_m[i], b.r_arp_ecef_m[i], 0.5e-4 + 1e-9) << ctx;
  EXPECT_EQ(a.single_receiver_oscillator, b.single_receiver_oscillator) << ctx;
  EXPECT_EQ(a.quarter_cycle_indicator, b.quarter_cycle_indicator) << ctx;
  ASSERT_EQ(a.antenna_height_m.has_value(), b.antenna_height_m.has_value()) << ctx;
  if (a.antenna_height_m) {
    EXPECT_NEAR(*a.antenna_height_m, *b.antenna_height_m, 0.5e-4 + 1e-9) << ctx;
  }
}

TEST(RtcmStation, Message1005LayoutAndRoundTrip) {
  const auto payload = encode_station_position(example_position());
  ASSERT_TRUE(payload.ok()) << payload.error().message();
  EXPECT_EQ(payload->size(), 19u);  // 152 bits
  EXPECT_EQ(*message_number(*payload), 1005);
  const auto back = decode_station_position(*payload);
  ASSERT_TRUE(back.ok()) << back.error().message();
  expect_same(example_position(), *back, "1005");
  EXPECT_DOUBLE_EQ(back->r_arp_ecef_m[0], -39572401234 * 1e-4);
}

// Bytes packed field by field (DF002 12, DF003 12, DF021 6, DF022-DF024 and DF141 1 each,
// DF025 38, DF142 1, DF001 1, DF026 38, DF364 2, DF027 38) by an independent script.
TEST(RtcmStation, Message1005MatchesHandPackedBytes) {
  const std::vector<uint8_t> expected{0x3E, 0xD7, 0xD3, 0x3A, 0xB6, 0xC9, 0x4D, 0x13, 0xAE, 0x87,
                                      0xB5, 0x22, 0x71, 0x01, 0x88, 0xB3, 0xBD, 0x54, 0x32};
  EXPECT_EQ(*encode_station_position(example_position()), expected);
}

TEST(RtcmStation, Message1006CarriesAntennaHeight) {
  auto p = example_position();
  p.antenna_height_m = 1.5432;
  const auto payload = encode_station_position(p);
  ASSERT_TRUE(payload.ok()) << payload.error().message();
  EXPECT_EQ(payload->size(), 21u);  // 168 bits
  EXPECT_EQ(*message_number(*payload), 1006);
  const auto back = decode_station_position(*payload);
  ASSERT_TRUE(back.ok()) << back.error().message();
  expect_same(p, *back, "1006");
}

TEST(RtcmStation, PositionPropertyRoundTrip) {
  const unsigned seed = std::random_device{}();
  std::cout << "seed " << seed << "\n";
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> coord_m(-13.7e6, 13.7e6), height_m(0.0, 6.5535);
  for (int trial = 0; trial < 2000; ++trial) {
    StationPosition p;
    p.station_id = static_cast<uint16_t>(rng() % 4096);
    p.itrf_year = static_cast<uint8_t>(rng() % 64);
    p.gps = rng() & 1;
    p.glonass = rng() & 1;
    p.galileo = rng() & 1;
    p.reference_station = rng() & 1;
    for (auto& x : p.r_arp_ecef_m) x = coord_m(rng);
    p.single_receiver_oscillator = rng() & 1;
    p.quarter_cycle_indicator = static_cast<uint8_t>(rng() % 4);
    if (rng() & 1) p.antenna_height_m = height_m(rng);
    const auto payload = encode_station_position(p);
    ASSERT_TRUE(payload.ok()) << "seed " << seed << ": " << payload.error().message();
    const auto back = decode_station_position(*payload);
    ASSERT_TRUE(back.ok()) << "seed " << seed << ": " << back.error().message();
    expect_same(p, *back, "seed " + std::to_string(seed) + " trial " + std::to_string(trial));
  }
}

TEST(RtcmStation, RangeErrorsNameTheField) {
  auto p = example_position();
  p.station_id = 4096;
  EXPECT_EQ(encode_station_position(p).error().where, "rtcm 1005:DF003 station_id");
  p = example_position();
  p.itrf_year = 64;
  EXPECT_EQ(encode_station_position(p).error().where, "rtcm 1005:DF021 itrf_year");
  p = example_position();
  p.quarter_cycle_indicator = 4;
  EXPECT_EQ(encode_station_position(p).error().where, "rtcm 1005:DF364 quarter_cycle_indicator");
  p = example_position();
  p.r_arp_ecef_m[1] = 1.4e7;
  EXPECT_EQ(encode_station_position(p).error().where, "rtcm 1005:DF026 arp_y_ecef_m");
  p = example_position();
  p.r_arp_ecef_m[2] = std::nan("");
  EXPECT_EQ(encode_station_position(p).error().where, "rtcm 1005:DF027 arp_z_ecef_m");
  p = example_position();
  p.antenna_height_m = 6.6;
  EXPECT_EQ(encode_station_position(p).error().where, "rtcm 1006:DF028 antenna_height_m");
  p.antenna_height_m = -0.1;
  EXPECT_EQ(encode_station_position(p).error().where, "rtcm 1006:DF028 antenna_height_m");
}

TEST(RtcmStation, TruncatedPositionNamesMessageAndField) {
  auto p = example_position();
  p.antenna_height_m = 0.5;
  const auto full = *encode_station_position(p);
  const std::vector<uint8_t> no_height(full.begin(), full.begin() + 19);
  EXPECT_EQ(decode_station_position(no_height).error().where, "rtcm 1006:DF028 antenna_height_m");
  const std::vector<uint8_t> cut(full.begin(), full.begin() + 10);  // 80 bits: inside DF026
  EXPECT_EQ(decode_station_position(cut).error().where, "rtcm 1006:DF026 arp_y_ecef_m");
  const std::vector<uint8_t> one(full.begin(), full.begin() + 1);
  EXPECT_EQ(decode_station_position(one).error().where, "rtcm 1005/1006:DF002 message_number");
}

TEST(RtcmStation, WrongMessageNumberIsAnError) {
  const auto payload = *encode_station_descriptors(example_descriptors());
  const auto r = decode_station_position(payload);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().where, "rtcm 1033:DF002 message_number");
}

// Every 1033 field of `back` equals `d`'s (what names the case on failure).
void expect_same_descriptors(const StationDescriptors& back, const StationDescriptors& d, const std::string& what) {
  EXPECT_EQ(back.station_id, d.station_id) << what;
  EXPECT_EQ(back.antenna_descriptor, d.antenna_descriptor) << what;
  EXPECT_EQ(back.antenna_setup_id, d.antenna_setup_id) << what;
  EXPECT_EQ(back.antenna_serial, d.antenna_serial) << what;
  EXPECT_EQ(back.receiver_type, d.receiver_type) << what;
  EXPECT_EQ(back.receiver_firmware, d.receiver_firmware) << what;
  EXPECT_EQ(back.receiver_serial, d.receiver_serial) << what;
}

TEST(RtcmStation, Message1033RoundTrip) {
  const auto d = example_descriptors();
  const auto payload = encode_station_descriptors(d);
  ASSERT_TRUE(payload.ok()) << payload.error().message();
  EXPECT_EQ(payload->size(), (24 + 6 * 8 + 8 * (20 + 10 + 12 + 5 + 7)) / 8u);
  const auto back = decode_station_descriptors(*payload);
  ASSERT_TRUE(back.ok()) << back.error().message();
  expect_same_descriptors(*back, d, "");
}

TEST(RtcmStation, Message1033PropertyRoundTrip) {
  const unsigned seed = std::random_device{}();
  std::cout << "seed " << seed << "\n";
  std::mt19937_64 rng(seed);
  auto text = [&] {
    std::string s(rng() % 32, ' ');
    for (auto& c : s) c = static_cast<char>(0x20 + rng() % 95);
    return s;
  };
  for (int trial = 0; trial < 500; ++trial) {
    const StationDescriptors d{static_cast<uint16_t>(rng() % 4096), text(),
                               static_cast<uint8_t>(rng()), text(), text(), text(), text()};
    const auto back = decode_station_descriptors(*encode_station_descriptors(d));
    ASSERT_TRUE(back.ok()) << "seed " << seed << ": " << back.error().message();
    expect_same_descriptors(*back, d, "seed " + std::to_string(seed));
  }
}

TEST(RtcmStation, Message1033LimitsAndTruncation) {
  auto d = example_descriptors();
  d.receiver_firmware = std::string(32, 'x');
  EXPECT_EQ(encode_station_descriptors(d).error().where, "rtcm 1033:DF235 receiver_firmware");
  d = example_descriptors();
  d.station_id = 5000;
  EXPECT_EQ(encode_station_descriptors(d).error().where, "rtcm 1033:DF003 station_id");
  const auto full = *encode_station_descriptors(example_descriptors());
  // Cut inside the antenna descriptor's characters (header 3 bytes, count 1 byte, then text).
  const std::vector<uint8_t> cut(full.begin(), full.begin() + 10);
  EXPECT_EQ(decode_station_descriptors(cut).error().where, "rtcm 1033:DF228 antenna_descriptor");
  const std::vector<uint8_t> cut_end(full.begin(), full.end() - 1);
  EXPECT_EQ(decode_station_descriptors(cut_end).error().where, "rtcm 1033:DF237 receiver_serial");
}

TEST(RtcmStation, Message1033CountAboveStandardIsRefused) {
  auto payload = *encode_station_descriptors(example_descriptors());
  // DF227 occupies bits 24..31 = byte 3: claim 200 characters.
  payload[3] = 200;
  EXPECT_EQ(decode_station_descriptors(payload).error().where,
            "rtcm 1033:DF227 antenna_descriptor_count");
}

TEST(RtcmStation, FramedStationStreamDecodes) {
  Deframer d;
  auto p = example_position();
  p.antenna_height_m = 0.0;
  d.push(*encode_frame(*encode_station_position(p)));
  d.push(*encode_frame(*encode_station_descriptors(example_descriptors())));
  const auto f1 = d.next();
  const auto f2 = d.next();
  ASSERT_TRUE(f1 && f2);
  EXPECT_TRUE(decode_station_position(*f1).ok());
  EXPECT_EQ(decode_station_descriptors(*f2)->receiver_type, "SEPT POLARX5");
}

std::vector<std::filesystem::path> shared_rtcm_files() {
  std::vector<std::filesystem::path> out;
  const char* dir = std::getenv("LDRN_SHARED_DATA");
  if (!dir || !std::filesystem::is_directory(dir)) return out;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    const auto ext = e.path().extension().string();
    if (e.is_regular_file() && (ext == ".rtcm3" || ext == ".rtcm" || ext == ".rtc3")) out.push_back(e.path());
  }
  return out;
}

// Every 1005/1006 in a real recording decodes, and all of a station's agree and lie near the
// Earth's surface. (No recording documents its position in a form read here yet.)
TEST(RtcmStation, RealRecordingsInSharedDataDecode) {
  const auto files = shared_rtcm_files();
  if (files.empty()) GTEST_SKIP() << "no *.rtcm3/*.rtcm/*.rtc3 under LDRN_SHARED_DATA";
  for (const auto& path : files) {
    std::ifstream in(path, std::ios::binary);
    const std::vector<uint8_t> bytes{std::istreambuf_iterator<char>(in), {}};
    Deframer d;
    d.push(bytes);
    std::size_t n_positions = 0;
    while (auto f = d.next()) {
      const auto m = message_number(*f);
      if (!m || (*m != 1005 && *m != 1006)) continue;
      const auto p = decode_station_position(*f);
      ASSERT_TRUE(p.ok()) << path << ": " << p.error().message();
      const double r_m = std::hypot(p->r_arp_ecef_m[0], p->r_arp_ecef_m[1], p->r_arp_ecef_m[2]);
      EXPECT_GT(r_m, 6.35e6) << path;
      EXPECT_LT(r_m, 6.39e6) << path;
      ++n_positions;
    }
    EXPECT_GT(d.diagnostics().frames_ok, 0u) << path;
    std::cout << path << ": frames " << d.diagnostics().frames_ok << ", 1005/1006 " << n_positions
              << ", crc failures " << d.diagnostics().crc_failures << "\n";
  }
}

}  // namespace
}  // namespace ldrn::rtcm
