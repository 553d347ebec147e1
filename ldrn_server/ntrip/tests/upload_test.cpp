#include "ldrn_server/ntrip/upload.hpp"

#include <gtest/gtest.h>

#include <random>

#include "common/rtcm/frame.hpp"
#include "common/rtcm/station.hpp"
#include "common/rtcm/stream.hpp"

namespace ldrn::server::ntrip {
namespace {

std::vector<uint8_t> position_frame(uint16_t id) {
  rtcm::StationPosition p;
  p.station_id = id;
  p.gps = true;
  p.r_arp_ecef_m = {-3817680.727, 3562839.5216, 3650159.2407};
  auto pl = rtcm::encode_station_position(p);
  auto f = rtcm::encode_frame(*pl);
  return *f;
}

const gnss::GpsTime kRef = gnss::GpsTime::from_week_tow(2320, 100000);

TEST(NtripUpload, AcceptsFramesAndIgnoresUnknownMessages) {
  UploadDecoder d("NEW");
  auto bytes = position_frame(5);
  // A 1230 (GLONASS biases) frame: valid RTCM, not ours to decode -> counted and dropped.
  std::vector<uint8_t> p1230{0x4C, 0xE0, 0x05, 0x00};
  auto f = rtcm::encode_frame(p1230);
  bytes.insert(bytes.end(), f->begin(), f->end());
  auto out = d.push(bytes, kRef);
  ASSERT_TRUE(out.ok()) << out.error().message();
  ASSERT_TRUE(out->position);
  EXPECT_EQ(out->position->station_id, 5);
  EXPECT_EQ(d.stats().ignored_messages, 1u);
  EXPECT_EQ(d.stats().frames, 2u);
}

TEST(NtripUpload, LeadingGarbageToleratedUpToTheLimit) {
  UploadDecoder d("NEW", UploadOptions{64});
  std::vector<uint8_t> bytes(40, 'x');
  const auto f = position_frame(5);
  bytes.insert(bytes.end(), f.begin(), f.end());
  EXPECT_TRUE(d.push(bytes, kRef).ok());
  UploadDecoder e("NEW", UploadOptions{64});
  auto out = e.push(std::vector<uint8_t>(100, 'x'), kRef);
  ASSERT_FALSE(out.ok());
  EXPECT_NE(out.error().message().find("upload NEW"), std::string::npos);
}

TEST(NtripUpload, GarbageAfterFirstFrameIsFatal) {
  UploadDecoder d("NEW");
  auto bytes = position_frame(5);
  ASSERT_TRUE(d.push(bytes, kRef).ok());
  auto out = d.push(std::vector<uint8_t>{'G', 'E', 'T', ' '}, kRef);
  ASSERT_FALSE(out.ok());
  EXPECT_NE(out.error().message().find("not an RTCM 3 stream"), std::string::npos) << out.error().message();
}

TEST(NtripUpload, BitFlipIsFatal) {
  std::mt19937 rng(9);
  for (int trial = 0; trial < 50; ++trial) {
    UploadDecoder d("NEW");
    auto a = position_frame(5);
    ASSERT_TRUE(d.push(a, kRef).ok());
    auto b = position_frame(5);
    b[3 + rng() % (b.size() - 3)] ^= static_cast<uint8_t>(1u << (rng() % 8));
    auto c = position_frame(5);
    b.insert(b.end(), c.begin(), c.end());
    EXPECT_FALSE(d.push(b, kRef).ok()) << "trial " << trial;
  }
}

TEST(NtripUpload, UndecodableFrameAndForeignStationAreFatal) {
  UploadDecoder d("NEW");
  std::vector<uint8_t> short1005{0x3E, 0xD0, 0x05};  // 1005 truncated to 3 bytes
  auto f = rtcm::encode_frame(short1005);
  auto out = d.push(*f, kRef);
  ASSERT_FALSE(out.ok());
  EXPECT_NE(out.error().where.find("message 1005"), std::string::npos) << out.error().message();
  UploadDecoder e("NEW");
  ASSERT_TRUE(e.push(position_frame(5), kRef).ok());
  auto g = e.push(position_frame(6), kRef);
  ASSERT_FALSE(g.ok());
  EXPECT_NE(g.error().message().find("station ID 6"), std::string::npos);
}

// The week of an upload: the caller's reference places the first epoch; after it the stream
// follows itself -- a reference that jumps 4 days ahead (a replaying network looping, or the wall
// clock taking over) does not move the later epochs a week, and the stream crosses the week
// rollover as its data does.
TEST(NtripUpload, WeekFollowsTheStreamAfterItsFirstEpoch) {
  const gnss::GpsTime t0 = gnss::GpsTime::from_week_tow(2320, 604800 - 5);  // 5 s before the rollover
  rtcm::StreamStation st;
  st.arp_ecef_m = {-3817680.727, 3562839.5216, 3650159.2407};
  st.signals = {gnss::signals::kGpsL1CA};
  rtcm::StreamOptions so;
  so.station_id = 5;
  so.rates.msm_interval_s = 0;
  rtcm::StreamEncoder enc(st, so);
  rtcm::EphemerisFrames eph;
  UploadDecoder d("NEW");
  std::vector<gnss::ObsEpoch> got;
  for (int k = 0; k < 10; ++k) {
    gnss::ObsEpoch e;
    e.time = t0 + static_cast<double>(k);
    gnss::SatObs s;
    s.sat = gnss::SatId{gnss::System::Gps, 7};
    gnss::SignalObs o;
    o.sig = gnss::signals::kGpsL1CA;
    o.pseudorange_m = 21'000'000.0 + 100.0 * k;
    o.cn0_dbhz = 45;
    s.signals.push_back(o);
    e.sats.push_back(s);
    // The reference: right for the first epoch, then 4 days ahead (nearer the next week's TOW).
    const gnss::GpsTime ref = k == 0 ? t0 : t0 + 4 * 86400.0;
    auto out = d.push(enc.on_epoch(e, eph), ref);
    ASSERT_TRUE(out.ok()) << out.error().message();
    for (auto& x : out->epochs) got.push_back(x);
  }
  if (auto last = d.flush()) got.push_back(*last);
  ASSERT_EQ(got.size(), 10u);
  for (int k = 0; k < 10; ++k) EXPECT_EQ(got[static_cast<std::size_t>(k)].time, t0 + static_cast<double>(k)) << k;
  EXPECT_EQ(got.back().time.week(), 2321);
}

}  // namespace
}  // namespace ldrn::server::ntrip
