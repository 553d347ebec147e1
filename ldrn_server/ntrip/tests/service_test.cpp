// NtripService (the caster inside the server) on loopback: a DDS station's epochs come out of
// its mountpoint as RTCM our decoder reads back; an upload becomes StationInfo + epochs +
// ephemerides for the node (info first, epochs held until a position arrived); an upload under a
// DDS station's name or a malformed name is refused.
#include "ldrn_server/ntrip/ntrip_service.hpp"

#include <gtest/gtest.h>

#include <asio.hpp>
#include <chrono>
#include <thread>

#include "common/nav/rinex_nav.hpp"
#include "common/rinex/obs.hpp"

namespace ldrn::server::ntrip {
namespace {

using asio::ip::tcp;
using namespace std::chrono_literals;

struct Data {
  rinex::ObsHeader h;
  std::vector<gnss::ObsEpoch> epochs;
  std::vector<nav::Ephemeris> eph;
};
const Data& data() {
  static const Data d = [] {
    Data x;
    auto e = rinex::read_obs("tests/data/matrtklib_static/base.obs", &x.h);
    if (e) x.epochs.assign(e->begin(), e->begin() + 20);
    auto n = nav::read_nav("tests/data/matrtklib_static/base.nav");
    if (n) x.eph = n->ephemerides;
    return x;
  }();
  return d;
}

proto::StationInfoMsg info(const std::string& id) {
  proto::StationInfoMsg s;
  s.station_id = id;
  s.name = id;
  s.arp_ecef_m = *data().h.approx_position_ecef_m;
  s.antenna_type = "SEPCHOKE_B3E6   SPKE";
  s.receiver_type = "SEPT MOSAIC-X5";
  s.signals = {gnss::signals::kGpsL1CA, gnss::signals::kGalE1C};
  return s;
}

std::string read_n(tcp::socket& s, std::size_t n) {
  std::string out(n, '\0');
  asio::error_code ec;
  const std::size_t k = asio::read(s, asio::buffer(out), ec);
  out.resize(k);
  return out;
}

TEST(NtripService, StationStreamAndUploadBecomeNetworkStation) {
  ASSERT_EQ(data().epochs.size(), 20u);
  NtripConfig c;
  c.port = 0;
  auto svc = NtripService::start(c);
  ASSERT_TRUE(svc.ok()) << svc.error().message();
  auto& s = **svc;
  s.set_network_time(data().epochs.front().time);  // the reference for uploads (MSM carries only the TOW)
  s.on_info(info("base1"), false);
  for (const auto& e : data().eph) s.on_ephemeris(e);
  std::this_thread::sleep_for(50ms);  // set_mount is posted to the caster thread

  asio::io_context io;
  tcp::socket client(io);
  client.connect({asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(s.port())});
  asio::write(client, asio::buffer(std::string("GET /base1 HTTP/1.0\r\n\r\n")));
  ASSERT_EQ(read_n(client, 14), "ICY 200 OK\r\n\r\n");
  // What the client receives, uploaded back under another name, is the same station.
  std::string stream;
  for (std::size_t k = 0; k < data().epochs.size(); ++k) {
    proto::ObservationMsg m;
    m.source_id = "base1";
    m.seq = static_cast<uint32_t>(k);
    m.epoch = data().epochs[k];
    s.on_epoch(m);
  }
  std::this_thread::sleep_for(200ms);
  client.non_blocking(true);
  for (;;) {
    char buf[65536];
    asio::error_code ec;
    const auto n = client.read_some(asio::buffer(buf), ec);
    if (ec) break;
    stream.append(buf, n);
  }
  ASSERT_GT(stream.size(), 10000u);

  tcp::socket dds_name(io);  // an upload may not take a DDS station's name
  dds_name.connect({asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(s.port())});
  asio::write(dds_name, asio::buffer(std::string("SOURCE x /base1\r\n\r\n")));
  EXPECT_EQ(read_n(dds_name, 8), "ERROR - ");
  tcp::socket bad_name(io);  // nor a name that is not a station id
  bad_name.connect({asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(s.port())});
  asio::write(bad_name, asio::buffer(std::string("SOURCE x /a:b\r\n\r\n")));
  EXPECT_EQ(read_n(bad_name, 8), "ERROR - ");

  tcp::socket up(io);
  up.connect({asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(s.port())});
  asio::write(up, asio::buffer(std::string("SOURCE pw /NEW\r\n\r\n")));
  ASSERT_EQ(read_n(up, 14), "ICY 200 OK\r\n\r\n");
  asio::write(up, asio::buffer(stream));
  up.shutdown(tcp::socket::shutdown_send);
  Uploaded got;
  for (int i = 0; i < 200 && got.epochs.size() < data().epochs.size(); ++i) {
    std::this_thread::sleep_for(10ms);
    auto u = s.take_uploads();
    got.infos.insert(got.infos.end(), u.infos.begin(), u.infos.end());
    got.epochs.insert(got.epochs.end(), u.epochs.begin(), u.epochs.end());
    got.ephemerides.insert(got.ephemerides.end(), u.ephemerides.begin(), u.ephemerides.end());
    got.errors.insert(got.errors.end(), u.errors.begin(), u.errors.end());
  }
  EXPECT_TRUE(got.errors.empty()) << got.errors.front();
  ASSERT_FALSE(got.infos.empty());
  EXPECT_EQ(got.infos.front().station_id, "NEW");
  EXPECT_LT((got.infos.front().arp_ecef_m - *data().h.approx_position_ecef_m).norm(), 1e-3);
  EXPECT_EQ(got.infos.front().receiver_type, "SEPT MOSAIC-X5");
  ASSERT_EQ(got.epochs.size(), data().epochs.size());
  for (std::size_t k = 0; k < got.epochs.size(); ++k) {
    EXPECT_EQ(got.epochs[k].source_id, "NEW");
    EXPECT_EQ(got.epochs[k].seq, k);
    EXPECT_EQ(got.epochs[k].epoch.time, data().epochs[k].time);
  }
  EXPECT_GE(got.ephemerides.size(), data().eph.size() / 2);
  EXPECT_EQ(s.stats().uploads_accepted, 1u);
  EXPECT_EQ(s.stats().uploads_rejected, 2u);
}

}  // namespace
}  // namespace ldrn::server::ntrip

namespace ldrn::server::ntrip {
namespace {

std::string sourcetable(int port) {
  asio::io_context io;
  tcp::socket c(io);
  c.connect({asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)});
  asio::write(c, asio::buffer(std::string("GET / HTTP/1.0\r\n\r\n")));
  std::string out;
  asio::error_code ec;
  char buf[4096];
  for (;;) {
    const auto n = c.read_some(asio::buffer(buf), ec);
    if (ec) break;
    out.append(buf, n);
  }
  return out;
}

// An upload's mountpoint outlives its source by upload_mount_keep_s (a source coming back in
// time keeps it), then leaves the sourcetable and its clients are closed.
TEST(NtripService, FinishedUploadLeavesTheSourcetableAfterTheGracePeriod) {
  NtripConfig c;
  c.port = 0;
  c.upload_mount_keep_s = 0.4;
  auto svc = NtripService::start(c);
  ASSERT_TRUE(svc.ok()) << svc.error().message();
  auto& s = **svc;
  s.set_network_time(data().epochs.front().time);
  // The stream a station would upload: what MountStream sends.
  MountStream ms(StationDescription{"x", "x", *data().h.approx_position_ecef_m, "ANT", "REC", {gnss::signals::kGpsL1CA}}, 7, StreamRates{0, 10, 30, 60});
  EphemerisFrames eph;
  std::vector<uint8_t> bytes;
  for (const auto& e : data().epochs) {
    auto b = ms.on_epoch(e, eph);
    bytes.insert(bytes.end(), b.begin(), b.end());
  }
  asio::io_context io;
  auto upload = [&](tcp::socket& up) {
    up.connect({asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(s.port())});
    asio::write(up, asio::buffer(std::string("SOURCE pw /GONE\r\n\r\n")));
    ASSERT_EQ(read_n(up, 14), "ICY 200 OK\r\n\r\n");
    asio::write(up, asio::buffer(bytes));
  };
  tcp::socket up1(io);
  upload(up1);
  Uploaded got;
  for (int i = 0; i < 200 && got.infos.empty(); ++i) {
    std::this_thread::sleep_for(10ms);
    got = s.take_uploads();
  }
  ASSERT_FALSE(got.infos.empty());
  s.on_info(got.infos.front(), true);  // as the node does once validated
  std::this_thread::sleep_for(50ms);
  ASSERT_NE(sourcetable(s.port()).find("STR;GONE;"), std::string::npos);
  tcp::socket client(io);
  client.connect({asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(s.port())});
  asio::write(client, asio::buffer(std::string("GET /GONE HTTP/1.0\r\n\r\n")));
  ASSERT_EQ(read_n(client, 14), "ICY 200 OK\r\n\r\n");

  // The source leaves and comes back within the grace period: the mountpoint stays.
  up1.close();
  std::this_thread::sleep_for(100ms);
  EXPECT_TRUE(s.take_uploads().removed.empty());
  tcp::socket up2(io);
  upload(up2);
  std::this_thread::sleep_for(600ms);
  EXPECT_TRUE(s.take_uploads().removed.empty());
  EXPECT_NE(sourcetable(s.port()).find("STR;GONE;"), std::string::npos);

  // It leaves for good: gone after the grace period, its client closed.
  up2.close();
  std::this_thread::sleep_for(200ms);
  EXPECT_TRUE(s.take_uploads().removed.empty());
  std::this_thread::sleep_for(400ms);
  const auto r = s.take_uploads();
  ASSERT_EQ(r.removed.size(), 1u);
  EXPECT_EQ(r.removed.front(), "GONE");
  std::this_thread::sleep_for(50ms);
  EXPECT_EQ(sourcetable(s.port()).find("STR;GONE;"), std::string::npos);
  EXPECT_EQ(s.mountpoints(), 0u);
  client.non_blocking(true);
  asio::error_code ec;
  const auto end = std::chrono::steady_clock::now() + 3s;
  while (std::chrono::steady_clock::now() < end) {
    char buf[65536];
    client.read_some(asio::buffer(buf), ec);
    if (ec == asio::error::would_block) {
      std::this_thread::sleep_for(5ms);
      continue;
    }
    if (ec) break;
  }
  EXPECT_EQ(ec, asio::error::eof);  // closed by the caster
}

}  // namespace
}  // namespace ldrn::server::ntrip
