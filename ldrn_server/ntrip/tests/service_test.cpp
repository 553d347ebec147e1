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
