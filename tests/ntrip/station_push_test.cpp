// ldrn_station's push (ldrn_station/push) into our caster (ldrn_server/ntrip's NtripService) on
// loopback, with the bundled real Septentrio base (tests/data/matrtklib_static): the upload the
// caster decodes is the station's epochs within MSM7 resolution, and a client pulling the
// uploaded mountpoint -- after the server path re-encodes it -- decodes the same epochs again
// (two MSM7 roundings: code 2 x 0.28 mm, phase 2 x 0.07 mm modulo whole cycles, C/N0 2 x 0.031
// dB-Hz). The node's part (validation, archive, DDS) is replaced by handing the service's
// uploads straight back to it, as ServerNode does after validating them. v2 POST (chunked) and
// v1 SOURCE; a refused push reconnects and counts the refusal.
#include <gtest/gtest.h>

#include <asio.hpp>
#include <chrono>
#include <cmath>
#include <thread>

#include "common/nav/rinex_nav.hpp"
#include "common/rinex/obs.hpp"
#include "ldrn_server/ntrip/ntrip_service.hpp"
#include "ldrn_server/ntrip/upload.hpp"
#include "ldrn_station/push/rtcm_push.hpp"

namespace ldrn {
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
    EXPECT_TRUE(e.ok());
    if (e) x.epochs.assign(e->begin(), e->begin() + std::min<std::size_t>(e->size(), 30));
    auto n = nav::read_nav("tests/data/matrtklib_static/base.nav");
    EXPECT_TRUE(n.ok());
    if (n) x.eph = n->ephemerides;
    return x;
  }();
  return d;
}

rtcm::StreamStation station() {
  rtcm::StreamStation s;
  s.arp_ecef_m = *data().h.approx_position_ecef_m;
  s.antenna_type = "SEPCHOKE_B3E6   SPKE";
  s.receiver_type = "SEPT MOSAIC-X5";
  for (const auto& e : data().epochs)
    for (const auto& sat : e.sats)
      for (const auto& o : sat.signals)
        if (std::find(s.signals.begin(), s.signals.end(), o.sig) == s.signals.end()) s.signals.push_back(o.sig);
  return s;
}

template <class F>
bool eventually(F f, std::chrono::milliseconds timeout = 5000ms) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (f()) return true;
    std::this_thread::sleep_for(5ms);
  }
  return f();
}

struct Compared {
  std::size_t code = 0, phase = 0, cn0 = 0;
};

// got vs want, epoch by epoch: every signal of `want` with a value is in `got` within the bounds.
Compared compare(const std::vector<gnss::ObsEpoch>& got, const std::vector<gnss::ObsEpoch>& want, double code_m, double phase_cyc,
                 double cn0_dbhz) {
  Compared n;
  EXPECT_EQ(got.size(), want.size());
  for (std::size_t k = 0; k < std::min(got.size(), want.size()); ++k) {
    EXPECT_EQ(got[k].time, want[k].time) << k;
    for (const auto& s : want[k].sats) {
      const auto sys = s.sat.sys;
      if (sys != gnss::System::Gps && sys != gnss::System::Galileo && sys != gnss::System::Sbas) continue;  // not encoded
      const auto* gs = got[k].find(s.sat);
      if (!gs) {
        ADD_FAILURE() << "epoch " << k << ": " << s.sat.to_string() << " missing";
        continue;
      }
      for (const auto& o : s.signals) {
        const auto* go = gs->find(o.sig);
        if (!go) continue;  // a signal without an MSM signal ID (counted by the encoder)
        if (o.pseudorange_m && go->pseudorange_m) {
          EXPECT_NEAR(*go->pseudorange_m, *o.pseudorange_m, code_m) << k << " " << s.sat.to_string() << o.sig.to_string();
          ++n.code;
        }
        if (o.carrier_cyc && go->carrier_cyc) {
          const double d = *go->carrier_cyc - *o.carrier_cyc;
          EXPECT_NEAR(d - std::round(d), 0.0, phase_cyc) << k << " " << s.sat.to_string() << o.sig.to_string();
          ++n.phase;
        }
        if (o.cn0_dbhz && go->cn0_dbhz) {
          EXPECT_NEAR(*go->cn0_dbhz, *o.cn0_dbhz, cn0_dbhz);
          ++n.cn0;
        }
      }
    }
  }
  return n;
}

// Reads what has arrived until the line has been quiet for `quiet`.
std::string drain(tcp::socket& s, std::chrono::milliseconds quiet = 300ms) {
  std::string out;
  s.non_blocking(true);
  auto last = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - last < quiet) {
    char buf[65536];
    asio::error_code ec;
    const auto n = s.read_some(asio::buffer(buf), ec);
    if (ec == asio::error::would_block) {
      std::this_thread::sleep_for(5ms);
      continue;
    }
    if (ec) break;
    out.append(buf, n);
    last = std::chrono::steady_clock::now();
  }
  return out;
}

void push_and_pull(ntrip::PushVersion version, const std::string& mount) {
  ASSERT_EQ(data().epochs.size(), 30u);
  server::NtripConfig c;
  c.port = 0;
  c.msm_interval_s = 0;  // the server re-sends every epoch
  auto svc = server::ntrip::NtripService::start(c);
  ASSERT_TRUE(svc.ok()) << svc.error().message();
  auto& s = **svc;
  s.set_network_time(data().epochs.front().time);

  station::RtcmPushOptions o;
  o.caster.request.version = version;
  o.caster.request.host = "127.0.0.1";
  o.caster.request.port = s.port();
  o.caster.request.mountpoint = mount;
  o.caster.request.password = "pw";
  o.stream.station_id = 321;
  o.stream.rates.msm_interval_s = 0;  // every epoch
  station::RtcmPush push(o);
  ASSERT_TRUE(push.start().ok());
  push.on_station(station());
  for (const auto& e : data().eph) push.on_ephemeris(e);
  ASSERT_TRUE(eventually([&] { return push.push_stats().connected.load(); })) << push.last_error();

  // The station's first epoch: the upload becomes a station (StationInfo from 1006 + 1033).
  push.on_epoch(data().epochs[0]);
  server::ntrip::Uploaded got;
  auto pump = [&] {
    auto u = s.take_uploads();
    got.infos.insert(got.infos.end(), u.infos.begin(), u.infos.end());
    got.epochs.insert(got.epochs.end(), u.epochs.begin(), u.epochs.end());
    got.ephemerides.insert(got.ephemerides.end(), u.ephemerides.begin(), u.ephemerides.end());
    got.errors.insert(got.errors.end(), u.errors.begin(), u.errors.end());
  };
  ASSERT_TRUE(eventually([&] {
    pump();
    return !got.infos.empty() && !got.epochs.empty();
  }));
  EXPECT_EQ(got.infos.front().station_id, mount);
  EXPECT_LT((got.infos.front().arp_ecef_m - *data().h.approx_position_ecef_m).norm(), 1e-3);
  EXPECT_EQ(got.infos.front().receiver_type, "SEPT MOSAIC-X5");
  for (const auto& i : got.infos) s.on_info(i, true);  // as the node does once validated
  for (const auto& e : got.ephemerides) s.on_ephemeris(e.eph);
  std::this_thread::sleep_for(50ms);  // set_mount is posted to the caster thread

  // A client on the uploaded mountpoint.
  asio::io_context io;
  tcp::socket client(io);
  client.connect({asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(s.port())});
  asio::write(client, asio::buffer("GET /" + mount + " HTTP/1.0\r\n\r\n"));
  std::string head(14, '\0');
  asio::read(client, asio::buffer(head));
  ASSERT_EQ(head, "ICY 200 OK\r\n\r\n");

  for (std::size_t k = 1; k < data().epochs.size(); ++k) push.on_epoch(data().epochs[k]);
  ASSERT_TRUE(eventually([&] {
    pump();
    return got.epochs.size() >= data().epochs.size() - 1;  // the last is pending until the next MSM
  }));
  push.stop();  // end of the upload: the caster flushes the pending epoch
  ASSERT_TRUE(eventually([&] {
    pump();
    return got.epochs.size() == data().epochs.size();
  }));
  EXPECT_TRUE(got.errors.empty()) << got.errors.front();
  EXPECT_EQ(push.push_stats().bytes_dropped, 0u);
  EXPECT_EQ(push.push_stats().connects, 1u);
  EXPECT_GE(got.ephemerides.size(), 5u);  // the current records of the epochs' satellites

  // 1. What the caster decoded from the push: the station's epochs (one MSM7 rounding).
  std::vector<gnss::ObsEpoch> uploaded;
  for (const auto& m : got.epochs) uploaded.push_back(m.epoch);
  const auto a = compare(uploaded, data().epochs, 0.0003, 0.0004, 0.032);
  EXPECT_GT(a.code, 500u);
  EXPECT_GT(a.phase, 500u);

  // 2. Served back on the mountpoint and decoded by the client (two roundings).
  for (const auto& m : got.epochs) s.on_epoch(m);
  const std::string stream = drain(client);
  server::ntrip::UploadDecoder dec(mount);
  auto out = dec.push(std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(stream.data()), stream.size()), data().epochs.front().time);
  ASSERT_TRUE(out.ok()) << out.error().message();
  std::vector<gnss::ObsEpoch> pulled = out->epochs;
  if (auto last = dec.flush()) pulled.push_back(*last);
  ASSERT_TRUE(out->position.has_value());
  EXPECT_LT(std::abs(out->position->r_arp_ecef_m[0] - data().h.approx_position_ecef_m->x()), 1e-3);
  const auto b = compare(pulled, data().epochs, 0.0006, 0.0008, 0.063);
  EXPECT_GT(b.code, 500u);
  EXPECT_GT(b.phase, 500u);
  EXPECT_EQ(s.stats().uploads_accepted, 1u);
  EXPECT_EQ(s.stats().uploads_rejected, 0u);
}

TEST(StationPush, V2PostIntoOurCasterAndPulledBack) { push_and_pull(ntrip::PushVersion::kV2, "PUSH2"); }
TEST(StationPush, V1SourceIntoOurCasterAndPulledBack) { push_and_pull(ntrip::PushVersion::kV1, "PUSH1"); }

// A caster that refuses (the mountpoint is a DDS station's): refusals counted, the epochs offered
// meanwhile dropped (never queued without bound), and the client keeps retrying.
TEST(StationPush, RefusedPushRetriesAndDropsWhileDisconnected) {
  server::NtripConfig c;
  c.port = 0;
  auto svc = server::ntrip::NtripService::start(c);
  ASSERT_TRUE(svc.ok()) << svc.error().message();
  auto& s = **svc;
  proto::StationInfoMsg dds;
  dds.station_id = "base1";
  dds.arp_ecef_m = *data().h.approx_position_ecef_m;
  s.on_info(dds, false);
  station::RtcmPushOptions o;
  o.caster.request.host = "127.0.0.1";
  o.caster.request.port = s.port();
  o.caster.request.mountpoint = "base1";
  o.caster.reconnect_interval_s = 0.1;
  station::RtcmPush push(o);
  ASSERT_TRUE(push.start().ok());
  push.on_station(station());
  ASSERT_TRUE(eventually([&] { return push.push_stats().refusals >= 3; })) << push.last_error();
  EXPECT_NE(push.last_error().find("409"), std::string::npos) << push.last_error();
  for (const auto& e : data().epochs) push.on_epoch(e);
  EXPECT_TRUE(eventually([&] { return push.push_stats().sends_dropped == data().epochs.size(); }));
  EXPECT_EQ(push.push_stats().connects, 0u);
  EXPECT_EQ(push.push_stats().bytes_sent, 0u);
  push.stop();
}

}  // namespace
}  // namespace ldrn
