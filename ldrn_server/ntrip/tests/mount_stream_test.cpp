// MountStream on the bundled real Septentrio base (tests/data/matrtklib_static): the frames it
// sends decode (with UploadDecoder, i.e. our own decoder) back to the observations within MSM7
// resolution, and the sourcetable record describes them (the rates: common/rtcm/tests/stream_test.cpp).
#include "ldrn_server/ntrip/mount_stream.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <variant>

#include "common/nav/rinex_nav.hpp"
#include "common/rinex/obs.hpp"
#include "common/rtcm/frame.hpp"
#include "ldrn_server/ntrip/upload.hpp"

namespace ldrn::server::ntrip {
namespace {

constexpr const char* kBase = "tests/data/matrtklib_static/base.obs";
constexpr const char* kNav = "tests/data/matrtklib_static/base.nav";

struct Data {
  rinex::ObsHeader header;
  std::vector<gnss::ObsEpoch> epochs;
  std::vector<nav::Ephemeris> eph;
};

const Data& data() {
  static const Data d = [] {
    Data x;
    auto e = rinex::read_obs(kBase, &x.header);
    EXPECT_TRUE(e.ok());
    if (e) x.epochs.assign(e->begin(), e->begin() + std::min<std::size_t>(e->size(), 40));
    auto n = nav::read_nav(kNav);
    EXPECT_TRUE(n.ok());
    if (n) x.eph = n->ephemerides;
    return x;
  }();
  return d;
}

StationDescription describe() {
  StationDescription d;
  d.mountpoint = "BASE1";
  d.name = "matrtklib base";
  d.arp_ecef_m = *data().header.approx_position_ecef_m;
  d.antenna_type = "SEPCHOKE_B3E6   SPKE";
  d.receiver_type = "SEPT MOSAIC-X5";
  for (const auto& e : data().epochs)
    for (const auto& s : e.sats)
      for (const auto& o : s.signals)
        if (std::find(d.signals.begin(), d.signals.end(), o.sig) == d.signals.end()) d.signals.push_back(o.sig);
  return d;
}

TEST(NtripMountStream, SourcetableRecordDescribesTheStream) {
  MountStream m(describe(), 1, StreamRates{});
  EphemerisFrames eph;
  for (std::size_t i = 0; i < 10; ++i) m.on_epoch(data().epochs[i], eph);
  const auto r = m.str_record('B');
  EXPECT_EQ(r.mountpoint, "BASE1");
  EXPECT_EQ(r.format, "RTCM 3.3");
  EXPECT_EQ(r.format_details, "1006(10),1033(30),1077(1),1097(1),1019(60),1045(60),1046(60)");
  EXPECT_EQ(r.carrier, 2);
  EXPECT_EQ(r.nav_system, "GPS+GAL");
  EXPECT_NEAR(r.lat_deg, 35.0, 1.5);  // the bundled base is near 35 N 137 E
  EXPECT_GT(r.bitrate_bps, 1000);
  EXPECT_EQ(r.authentication, 'B');
  EXPECT_FALSE(r.nmea);
  EXPECT_TRUE(parse_str(format_str(r)).ok());
}

// What a mountpoint sends, decoded by the upload path, is what went in (MSM7 resolution): a
// third-party station sending our stream becomes the same station.
TEST(NtripMountStream, UploadDecoderRoundTrip) {
  EphemerisFrames eph;
  for (const auto& e : data().eph) ASSERT_TRUE(eph.update(e).ok());
  StreamRates r;
  r.msm_interval_s = 0;
  MountStream m(describe(), 42, r);
  UploadDecoder up("BASE1");
  std::vector<gnss::ObsEpoch> got;
  std::size_t ephs = 0;
  std::optional<rtcm::StationPosition> pos;
  std::optional<rtcm::StationDescriptors> desc;
  for (const auto& e : data().epochs) {
    const auto bytes = m.on_epoch(e, eph);
    // Push in uneven pieces, as a socket would deliver them.
    for (std::size_t a = 0; a < bytes.size(); a += 97) {
      const std::size_t n = std::min<std::size_t>(97, bytes.size() - a);
      auto out = up.push(std::span<const uint8_t>(bytes).subspan(a, n), e.time);
      ASSERT_TRUE(out.ok()) << out.error().message();
      for (auto& x : out->epochs) got.push_back(x);
      ephs += out->ephemerides.size();
      if (out->position) pos = out->position;
      if (out->descriptors) desc = out->descriptors;
    }
  }
  if (auto last = up.flush()) got.push_back(*last);
  ASSERT_EQ(got.size(), data().epochs.size());
  ASSERT_TRUE(pos && desc);
  EXPECT_EQ(pos->station_id, 42);
  EXPECT_NEAR(pos->r_arp_ecef_m[0], data().header.approx_position_ecef_m->x(), 1e-4);
  EXPECT_EQ(desc->receiver_type, "SEPT MOSAIC-X5");
  EXPECT_EQ(ephs, eph.size());
  std::size_t compared = 0;
  for (std::size_t k = 0; k < got.size(); ++k) {
    EXPECT_EQ(got[k].time, data().epochs[k].time);
    for (const auto& s : data().epochs[k].sats) {
      const auto* gs = got[k].find(s.sat);
      if (!gs) continue;
      for (const auto& o : s.signals) {
        const auto* go = gs->find(o.sig);
        if (!go || !o.pseudorange_m || !go->pseudorange_m) continue;
        EXPECT_NEAR(*go->pseudorange_m, *o.pseudorange_m, 0.0003) << s.sat.to_string() << o.sig.to_string();
        if (o.cn0_dbhz && go->cn0_dbhz) {
          EXPECT_NEAR(*go->cn0_dbhz, *o.cn0_dbhz, 0.032);
        }
        ++compared;
      }
    }
  }
  EXPECT_GT(compared, 500u);
}

}  // namespace
}  // namespace ldrn::server::ntrip
