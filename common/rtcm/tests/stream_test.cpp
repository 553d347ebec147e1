// StreamEncoder on the bundled real Septentrio base (tests/data/matrtklib_static): the messages
// it sends at the configured rates in data time, its header, the MSM4 variant, and a decode of
// its frames back to the observations within MSM resolution.
#include "common/rtcm/stream.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "common/nav/rinex_nav.hpp"
#include "common/rinex/obs.hpp"
#include "common/rtcm/frame.hpp"

namespace ldrn::rtcm {
namespace {

struct Data {
  rinex::ObsHeader header;
  std::vector<gnss::ObsEpoch> epochs;
  std::vector<nav::Ephemeris> eph;
};

const Data& data() {
  static const Data d = [] {
    Data x;
    auto e = rinex::read_obs("tests/data/matrtklib_static/base.obs", &x.header);
    EXPECT_TRUE(e.ok());
    if (e) x.epochs.assign(e->begin(), e->begin() + std::min<std::size_t>(e->size(), 40));
    auto n = nav::read_nav("tests/data/matrtklib_static/base.nav");
    EXPECT_TRUE(n.ok());
    if (n) x.eph = n->ephemerides;
    return x;
  }();
  return d;
}

StreamStation station() {
  StreamStation s;
  s.arp_ecef_m = *data().header.approx_position_ecef_m;
  s.antenna_type = "SEPCHOKE_B3E6   SPKE";
  s.receiver_type = "SEPT MOSAIC-X5";
  for (const auto& e : data().epochs)
    for (const auto& sat : e.sats)
      for (const auto& o : sat.signals)
        if (std::find(s.signals.begin(), s.signals.end(), o.sig) == s.signals.end()) s.signals.push_back(o.sig);
  return s;
}

std::multiset<int> message_numbers(const std::vector<uint8_t>& bytes) {
  Deframer d;
  d.push(bytes);
  std::multiset<int> out;
  while (auto p = d.next()) out.insert(*message_number(*p));
  EXPECT_EQ(d.diagnostics().bytes_discarded, 0u);
  return out;
}

TEST(RtcmStream, RatesInDataTime) {
  ASSERT_GE(data().epochs.size(), 31u);
  EphemerisFrames eph;
  for (const auto& e : data().eph) ASSERT_TRUE(eph.update(e).ok());
  ASSERT_GT(eph.size(), 5u);
  StreamOptions o;
  o.station_id = 17;
  o.rates.msm_interval_s = 2;
  o.rates.arp_interval_s = 10;
  o.rates.descriptor_interval_s = 30;
  o.rates.ephemeris_interval_s = 20;
  StreamEncoder m(station(), o);
  std::multiset<int> all;
  for (std::size_t i = 0; i < 31; ++i) {  // 1 Hz data: 0..30 s
    const auto n = message_numbers(m.on_epoch(data().epochs[i], eph));
    all.insert(n.begin(), n.end());
  }
  EXPECT_EQ(all.count(1077), 16u);  // 0, 2, ..., 30 s
  EXPECT_EQ(all.count(1097), 16u);
  EXPECT_EQ(all.count(1006), 4u);   // 0, 10, 20, 30 s
  EXPECT_EQ(all.count(1033), 2u);   // 0, 30 s
  EXPECT_EQ(all.count(1005), 0u);
  // Ephemerides at 0 and 20 s: every current record each time.
  std::size_t eph_msgs = all.count(1019) + all.count(1045) + all.count(1046);
  EXPECT_EQ(eph_msgs, 2 * eph.size());
  EXPECT_EQ(m.stats().encode_errors, 0u);
  EXPECT_EQ(m.stats().epochs_sent, 16u);
  // A new ephemeris record yields its frame once; the same again yields nothing.
  EphemerisFrames fresh;
  auto first = fresh.update(data().eph.front());
  ASSERT_TRUE(first.ok() && first->has_value());
  auto again = fresh.update(data().eph.front());
  ASSERT_TRUE(again.ok());
  EXPECT_FALSE(again->has_value());
  // Header for new clients: 1006, 1033 and the ephemerides.
  const auto h = message_numbers(m.header(eph));
  EXPECT_EQ(h.count(1006), 1u);
  EXPECT_EQ(h.count(1033), 1u);
  EXPECT_EQ(h.size(), 2 + eph.size());
  EXPECT_EQ(m.format_details(), "1006(10),1033(30),1077(2),1097(2),1019(20),1045(20),1046(20)");
}

// MSM4 on request, and what it sends decodes back within MSM4 resolution (8.9 mm code).
TEST(RtcmStream, Msm4DecodesBackWithinResolution) {
  StreamOptions o;
  o.station_id = 5;
  o.msm = MsmType::Msm4;
  o.rates.msm_interval_s = 0;
  StreamEncoder m(station(), o);
  EXPECT_EQ(m.format_details(), "1006(10),1033(30),1074(0),1094(0),1019(60),1045(60),1046(60)");
  EphemerisFrames eph;
  Deframer d;
  MsmDecoder dec;
  std::vector<gnss::ObsEpoch> got;
  std::multiset<int> nums;
  for (const auto& e : data().epochs) {
    d.push(m.on_epoch(e, eph));
    while (auto p = d.next()) {
      const int n = *message_number(*p);
      nums.insert(n);
      if (n != 1074 && n != 1094) continue;
      auto msg = decode_msm(*p);
      ASSERT_TRUE(msg.ok()) << msg.error().message();
      for (auto& x : dec.push(*msg, e.time)) got.push_back(std::move(x));
    }
  }
  if (auto last = dec.flush()) got.push_back(*last);
  EXPECT_EQ(nums.count(1077), 0u);
  ASSERT_EQ(got.size(), data().epochs.size());
  std::size_t compared = 0;
  for (std::size_t k = 0; k < got.size(); ++k) {
    EXPECT_EQ(got[k].time, data().epochs[k].time);
    for (const auto& s : data().epochs[k].sats) {
      const auto* gs = got[k].find(s.sat);
      if (!gs) continue;
      for (const auto& ob : s.signals) {
        const auto* go = gs->find(ob.sig);
        if (!go || !ob.pseudorange_m || !go->pseudorange_m) continue;
        EXPECT_NEAR(*go->pseudorange_m, *ob.pseudorange_m, 0.009) << s.sat.to_string() << ob.sig.to_string();
        ++compared;
      }
    }
  }
  EXPECT_GT(compared, 500u);
}

}  // namespace
}  // namespace ldrn::rtcm
