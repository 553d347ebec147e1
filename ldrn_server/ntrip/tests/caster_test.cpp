// The caster on loopback (127.0.0.1, any free port): v1 and v2 clients, sourcetable, auth,
// malformed requests, slow-client eviction, uploads (v1 SOURCE, v2 POST chunked), NEAR, TLS.
#include "ldrn_server/ntrip/caster.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <asio.hpp>
#include <asio/ssl.hpp>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <thread>

#include "common/rtcm/frame.hpp"
#include "common/rtcm/station.hpp"

namespace ldrn::server::ntrip {
namespace {

using asio::ip::tcp;
using namespace std::chrono_literals;

std::vector<uint8_t> position_frame(uint16_t id, const gnss::Vec3& r) {
  rtcm::StationPosition p;
  p.station_id = id;
  p.gps = true;
  p.r_arp_ecef_m = {r.x(), r.y(), r.z()};
  p.antenna_height_m = 0.0;
  return *rtcm::encode_frame(*rtcm::encode_station_position(p));
}

const gnss::Vec3 kPosA{-3817680.727, 3562839.522, 3650159.241};
const gnss::Vec3 kPosB{-3827680.727, 3552839.522, 3650159.241};  // ~14 km away

struct Fixture {
  explicit Fixture(CasterOptions o = {}) {
    o.port = 0;
    caster = std::make_unique<Caster>(
        std::move(o),
        [this](UploadEvent&& e) -> gnss::Status {
          std::lock_guard lk(mu);
          if (e.kind == UploadEvent::Kind::kStart && e.mountpoint == "BASE1") return gnss::Error{"upload", "BASE1 is a network station"};
          events.push_back(std::move(e));
          return {};
        },
        [] { return gnss::GpsTime::from_week_tow(2320, 100000); });
    auto p = caster->start();
    EXPECT_TRUE(p.ok()) << (p ? "" : p.error().message());
    port = p ? *p : 0;
    MountInfo a;
    a.name = "BASE1";
    a.str.identifier = "base one";
    a.str.format_details = "1006(10),1077(1)";
    a.arp_ecef_m = kPosA;
    a.header = position_frame(1, kPosA);
    caster->set_mount(a);
    MountInfo b = a;
    b.name = "BASE2";
    b.arp_ecef_m = kPosB;
    b.header = position_frame(2, kPosB);
    caster->set_mount(b);
  }
  std::vector<UploadEvent> take_events() {
    std::lock_guard lk(mu);
    return events;
  }
  std::unique_ptr<Caster> caster;
  int port = 0;
  std::mutex mu;
  std::vector<UploadEvent> events;
};

struct Client {
  asio::io_context io;
  tcp::socket sock{io};
  explicit Client(int port, int rcvbuf = 0) {
    sock.open(tcp::v4());
    if (rcvbuf) sock.set_option(asio::socket_base::receive_buffer_size(rcvbuf));
    sock.connect({asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)});
  }
  void send(const std::string& s) { asio::write(sock, asio::buffer(s)); }
  void send(const std::vector<uint8_t>& b) { asio::write(sock, asio::buffer(b)); }
  // Reads until `n` bytes arrived or the peer closed / timeout.
  std::string read_some(std::size_t n, std::chrono::milliseconds timeout = 3000ms) {
    std::string out;
    const auto end = std::chrono::steady_clock::now() + timeout;
    sock.non_blocking(true);
    while (out.size() < n && std::chrono::steady_clock::now() < end) {
      char buf[4096];
      asio::error_code ec;
      const std::size_t k = sock.read_some(asio::buffer(buf, std::min(sizeof buf, n - out.size())), ec);
      if (ec == asio::error::would_block) {
        std::this_thread::sleep_for(2ms);
        continue;
      }
      if (ec) break;
      out.append(buf, k);
    }
    return out;
  }
  std::string read_until(const std::string& marker, std::chrono::milliseconds timeout = 3000ms) {
    std::string out;
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (out.find(marker) == std::string::npos && std::chrono::steady_clock::now() < end) {
      auto s = read_some(1, 50ms);
      out += s;
    }
    return out;
  }
  bool closed_by_peer(std::chrono::milliseconds timeout = 3000ms) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    sock.non_blocking(true);
    while (std::chrono::steady_clock::now() < end) {
      char buf[4096];
      asio::error_code ec;
      sock.read_some(asio::buffer(buf), ec);
      if (ec == asio::error::would_block) {
        std::this_thread::sleep_for(2ms);
        continue;
      }
      if (ec) return true;
    }
    return false;
  }
};

std::string auth_header(const std::string& user, const std::string& pw) {
  return "Authorization: Basic " + base64_encode(user + ":" + pw) + "\r\n";
}

template <class F>
bool eventually(F f, std::chrono::milliseconds timeout = 3000ms) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (f()) return true;
    std::this_thread::sleep_for(5ms);
  }
  return f();
}

TEST(NtripCaster, SourcetableV1AndV2) {
  Fixture f;
  for (bool v2 : {false, true}) {
    Client c(f.port);
    c.send(std::string("GET / HTTP/1.1\r\nHost: x\r\n") + (v2 ? "Ntrip-Version: Ntrip/2.0\r\n" : "") + "\r\n");
    const auto r = c.read_until("ENDSOURCETABLE\r\n");
    EXPECT_EQ(r.rfind(v2 ? "HTTP/1.1 200 OK\r\n" : "SOURCETABLE 200 OK\r\n", 0), 0u) << r;
    EXPECT_NE(r.find("\r\nCAS;"), std::string::npos);
    EXPECT_NE(r.find("\r\nNET;LDRN"), std::string::npos);
    EXPECT_NE(r.find("\r\nSTR;BASE1;base one;RTCM 3.3;1006(10),1077(1);"), std::string::npos) << r;
    EXPECT_NE(r.find("\r\nSTR;BASE2;"), std::string::npos);
    EXPECT_NE(r.find("\r\nSTR;NEAR;"), std::string::npos);
    const auto body = r.substr(r.find("\r\n\r\n") + 4);
    for (std::size_t a = 0; a < body.size();) {
      const auto e = body.find("\r\n", a);
      const auto line = body.substr(a, e - a);
      if (line.rfind("STR;", 0) == 0) {
        auto s = parse_str(line);
        EXPECT_TRUE(s.ok()) << line;
      }
      a = e + 2;
    }
    if (v2) {
      EXPECT_NE(r.find("Content-Type: gnss/sourcetable"), std::string::npos);
    }
    EXPECT_TRUE(c.closed_by_peer());
  }
  EXPECT_EQ(f.caster->stats().sourcetables_served, 2u);
}

TEST(NtripCaster, V1StreamHeaderThenLive) {
  Fixture f;
  Client c(f.port);
  c.send("GET /BASE1 HTTP/1.0\r\nUser-Agent: NTRIP test\r\n\r\n");
  const auto head = c.read_some(14);
  ASSERT_EQ(head, "ICY 200 OK\r\n\r\n");
  const auto hdr = position_frame(1, kPosA);
  EXPECT_EQ(c.read_some(hdr.size()), std::string(hdr.begin(), hdr.end()));
  std::vector<uint8_t> live{0xD3, 0x00, 0x01, 0x02};
  f.caster->publish("BASE1", live);
  f.caster->publish("BASE2", {0x01, 0x02});  // another mountpoint: not for this client
  f.caster->publish("BASE1", live);
  EXPECT_EQ(c.read_some(8), std::string("\xD3\x00\x01\x02\xD3\x00\x01\x02", 8));
  EXPECT_EQ(f.caster->stats().clients_now, 1u);
}

TEST(NtripCaster, V2StreamIsChunked) {
  Fixture f;
  Client c(f.port);
  c.send("GET /BASE2 HTTP/1.1\r\nHost: 127.0.0.1\r\nNtrip-Version: Ntrip/2.0\r\n\r\n");
  auto head = c.read_until("\r\n\r\n");
  EXPECT_EQ(head.rfind("HTTP/1.1 200 OK\r\n", 0), 0u) << head;
  EXPECT_NE(head.find("Transfer-Encoding: chunked\r\n"), std::string::npos);
  const auto hdr = position_frame(2, kPosB);
  std::string want = chunk(hdr);
  std::vector<uint8_t> live(300, 0x5A);
  f.caster->publish("BASE2", live);
  want += chunk(live);
  std::string got = head.substr(head.find("\r\n\r\n") + 4);
  got += c.read_some(want.size() - got.size());
  EXPECT_EQ(got, want);
}

TEST(NtripCaster, UnknownMountpoint) {
  Fixture f;
  Client v2(f.port);
  v2.send("GET /NOPE HTTP/1.1\r\nNtrip-Version: Ntrip/2.0\r\n\r\n");
  EXPECT_EQ(v2.read_until("\r\n").rfind("HTTP/1.1 404 Not Found", 0), 0u);
  Client v1(f.port);
  v1.send("GET /NOPE HTTP/1.0\r\n\r\n");
  const auto r = v1.read_until("ENDSOURCETABLE");
  EXPECT_EQ(r.rfind("SOURCETABLE 200 OK", 0), 0u);  // NTRIP 1.0: the table instead
  EXPECT_EQ(f.caster->stats().not_found, 1u);
}

TEST(NtripCaster, BasicAuthPerMountpoint) {
  auto line = make_user_line("alice", "pw", "BASE1", "", 1000);
  ASSERT_TRUE(line.ok());
  CasterOptions o;
  o.users = *Users::parse(*line + "\n", "users");
  Fixture f(o);
  {
    Client c(f.port);
    c.send("GET /BASE1 HTTP/1.0\r\n\r\n");
    const auto r = c.read_until("\r\n\r\n");
    EXPECT_EQ(r.rfind("HTTP/1.0 401 Unauthorized", 0), 0u) << r;
    EXPECT_NE(r.find("WWW-Authenticate: Basic realm=\"BASE1\""), std::string::npos);
  }
  {
    Client c(f.port);
    c.send("GET /BASE1 HTTP/1.0\r\n" + auth_header("alice", "wrong") + "\r\n");
    EXPECT_EQ(c.read_until("\r\n").rfind("HTTP/1.0 401", 0), 0u);
  }
  {
    Client c(f.port);  // right password, mountpoint not granted
    c.send("GET /BASE2 HTTP/1.1\r\nNtrip-Version: Ntrip/2.0\r\n" + auth_header("alice", "pw") + "\r\n");
    EXPECT_EQ(c.read_until("\r\n").rfind("HTTP/1.1 401", 0), 0u);
  }
  Client ok(f.port);
  ok.send("GET /BASE1 HTTP/1.0\r\n" + auth_header("alice", "pw") + "\r\n");
  EXPECT_EQ(ok.read_some(14), "ICY 200 OK\r\n\r\n");
  EXPECT_EQ(f.caster->stats().auth_failures, 3u);
  Client t(f.port);
  t.send("GET / HTTP/1.0\r\n\r\n");
  EXPECT_NE(t.read_until("ENDSOURCETABLE").find("STR;BASE1;base one;RTCM 3.3;1006(10),1077(1);2;;LDRN;XXX;"), std::string::npos);
}

TEST(NtripCaster, MalformedRequestsAreRefusedCountedAndHarmless) {
  Fixture f;
  Client good(f.port);
  good.send("GET /BASE1 HTTP/1.0\r\n\r\n");
  ASSERT_EQ(good.read_some(14), "ICY 200 OK\r\n\r\n");
  good.read_some(position_frame(1, kPosA).size());
  const std::vector<std::string> bad = {"FOO / HTTP/1.0\r\n\r\n", "GET nopath HTTP/1.0\r\n\r\n",
                                        std::string("GET /A HTTP/1.0\r\nX: \x01\r\n\r\n"),
                                        "GET /BASE1 HTTP/1.0\r\nAuthorization: Basic ***\r\n\r\n"};
  for (const auto& b : bad) {
    Client c(f.port);
    c.send(b);
    const auto r = c.read_some(100000, 1000ms);  // everything until the caster closes
    EXPECT_EQ(r.rfind("HTTP/1.0 400 Bad Request", 0), 0u) << r;
    EXPECT_NE(r.find("ntrip request"), std::string::npos) << r;  // the reason, with its field
    EXPECT_TRUE(c.closed_by_peer());
  }
  {
    Client c(f.port);  // a head that never ends
    c.send(std::string(kMaxRequestHeadBytes + 10, 'A'));
    EXPECT_EQ(c.read_until("\r\n").rfind("HTTP/1.0 400", 0), 0u);
  }
  EXPECT_EQ(f.caster->stats().bad_requests, bad.size() + 1);
  f.caster->publish("BASE1", {1, 2, 3});
  EXPECT_EQ(good.read_some(3), "\x01\x02\x03");  // the good client lost nothing
}

TEST(NtripCaster, RequestTimeout) {
  CasterOptions o;
  o.request_timeout_s = 0.2;
  Fixture f(o);
  Client c(f.port);
  c.send("GET /BASE1 HTTP/1.0\r\n");  // never finished
  EXPECT_TRUE(c.closed_by_peer(2000ms));
  EXPECT_EQ(f.caster->stats().timeouts, 1u);
}

TEST(NtripCaster, ClientLimits) {
  CasterOptions o;
  o.max_clients = 2;
  Fixture f(o);
  std::vector<std::unique_ptr<Client>> cs;
  for (int i = 0; i < 2; ++i) {
    cs.push_back(std::make_unique<Client>(f.port));
    cs.back()->send("GET /BASE1 HTTP/1.0\r\n\r\n");
    ASSERT_EQ(cs.back()->read_some(14), "ICY 200 OK\r\n\r\n");
  }
  Client third(f.port);
  third.send("GET /BASE1 HTTP/1.0\r\n\r\n");
  EXPECT_EQ(third.read_until("\r\n").rfind("HTTP/1.0 503", 0), 0u);
  cs.pop_back();
  ASSERT_TRUE(eventually([&] { return f.caster->stats().clients_now == 1; }));
  Client fourth(f.port);
  fourth.send("GET /BASE1 HTTP/1.0\r\n\r\n");
  EXPECT_EQ(fourth.read_some(14), "ICY 200 OK\r\n\r\n");
}

// A client that stops reading is evicted once its queue is full; a client reading at the same
// time receives every byte, and publish() never waits.
TEST(NtripCaster, SlowClientEvictedOthersUndelayed) {
  CasterOptions o;
  o.client_queue_max_bytes = 256 * 1024;
  o.socket_send_buffer_bytes = 16 * 1024;  // so the slow client's backlog reaches the queue soon
  Fixture f(o);
  Client slow(f.port, 4096);
  slow.send("GET /BASE1 HTTP/1.0\r\n\r\n");
  ASSERT_EQ(slow.read_some(14), "ICY 200 OK\r\n\r\n");
  Client fast(f.port);
  fast.send("GET /BASE1 HTTP/1.1\r\nNtrip-Version: Ntrip/2.0\r\n\r\n");
  const auto head = fast.read_until("\r\n\r\n");
  ASSERT_EQ(head.rfind("HTTP/1.1 200", 0), 0u);
  const std::size_t n_msgs = 2000, msg_bytes = 1000;  // 2 MB: far beyond the slow client's buffers
  std::string expected = chunk(position_frame(1, kPosA));
  std::vector<uint8_t> msg(msg_bytes);
  std::string fast_got = head.substr(head.find("\r\n\r\n") + 4);
  const std::size_t want = expected.size() + n_msgs * chunk(msg).size();
  std::thread reader([&] {
    std::string buf(want - fast_got.size(), '\0');
    fast.sock.non_blocking(false);  // a client reading as fast as it can (blocking reads)
    asio::error_code ec;
    const std::size_t n = asio::read(fast.sock, asio::buffer(buf), ec);  // ends early only if evicted
    fast_got += buf.substr(0, n);
  });
  double max_publish_s = 0;
  for (std::size_t i = 0; i < n_msgs; ++i) {
    for (std::size_t k = 0; k < msg_bytes; ++k) msg[k] = static_cast<uint8_t>(i + k);
    expected += chunk(msg);
    const auto t0 = std::chrono::steady_clock::now();
    f.caster->publish("BASE1", msg);
    max_publish_s = std::max(max_publish_s, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    std::this_thread::sleep_for(500us);  // <= 2 MB/s: a reading client keeps up, with 100 ms of slack
  }
  reader.join();
  EXPECT_EQ(fast_got.size(), expected.size());
  EXPECT_TRUE(fast_got == expected);
  EXPECT_EQ(f.caster->stats().evicted_slow, 1u);
  EXPECT_TRUE(slow.closed_by_peer(5000ms));
  fmt::print("longest publish() call: {:.1f} us\n", max_publish_s * 1e6);
}

TEST(NtripCaster, UploadV1SourceAndGarbage) {
  Fixture f;
  {
    Client c(f.port);
    c.send("SOURCE pw /NEW\r\nSource-Agent: NTRIP test\r\n\r\n");
    EXPECT_EQ(c.read_some(14), "ICY 200 OK\r\n\r\n");
    c.send(position_frame(7, kPosB));
    ASSERT_TRUE(eventually([&] { return f.take_events().size() >= 2; }));
    auto ev = f.take_events();
    EXPECT_EQ(ev[0].kind, UploadEvent::Kind::kStart);
    EXPECT_EQ(ev[1].kind, UploadEvent::Kind::kData);
    ASSERT_TRUE(ev[1].data.position);
    EXPECT_EQ(ev[1].data.position->station_id, 7);
    c.send(std::string("garbage that is not RTCM at all"));
    EXPECT_TRUE(c.closed_by_peer());
    ASSERT_TRUE(eventually([&] { return f.take_events().size() >= 3; }));
    ev = f.take_events();
    EXPECT_EQ(ev[2].kind, UploadEvent::Kind::kError);
    EXPECT_NE(ev[2].error.find("not an RTCM 3 stream"), std::string::npos) << ev[2].error;
  }
  EXPECT_EQ(f.caster->stats().uploads_rejected, 1u);
  {
    Client c(f.port);  // refused by the node (the sink): BASE1 is a network station
    c.send("SOURCE pw /BASE1\r\n\r\n");
    const auto r = c.read_until("\r\n");
    EXPECT_EQ(r.rfind("ERROR - ", 0), 0u) << r;
  }
}

TEST(NtripCaster, UploadV2PostChunkedWithAuth) {
  auto line = make_user_line("stn", "up", "", "NEW", 1000);
  CasterOptions o;
  o.users = *Users::parse(*line + "\n", "users");
  Fixture f(o);
  {
    Client c(f.port);
    c.send("POST /NEW HTTP/1.1\r\nNtrip-Version: Ntrip/2.0\r\n" + auth_header("stn", "bad") + "\r\n");
    EXPECT_EQ(c.read_until("\r\n").rfind("HTTP/1.1 401", 0), 0u);
  }
  {
    Client c(f.port);
    c.send("SOURCE bad /NEW\r\n\r\n");
    EXPECT_EQ(c.read_until("\r\n"), "ERROR - Bad Password\r\n");
  }
  Client c(f.port);
  c.send("POST /NEW HTTP/1.1\r\nNtrip-Version: Ntrip/2.0\r\nTransfer-Encoding: chunked\r\n" + auth_header("stn", "up") + "\r\n");
  EXPECT_EQ(c.read_until("\r\n\r\n").rfind("HTTP/1.1 200 OK", 0), 0u);
  c.send(chunk(position_frame(9, kPosA)) + last_chunk());
  ASSERT_TRUE(eventually([&] {
    auto ev = f.take_events();
    return !ev.empty() && ev.back().kind == UploadEvent::Kind::kEnd;
  }));
  auto ev = f.take_events();
  ASSERT_EQ(ev.size(), 3u);
  ASSERT_TRUE(ev[1].data.position);
  EXPECT_EQ(ev[1].data.position->station_id, 9);
}

TEST(NtripCaster, NearFollowsTheRoversGga) {
  CasterOptions o;
  o.near_gga_timeout_s = 0.5;
  Fixture f(o);
  f.caster->publish("BASE1", {0xA1});  // both stations live
  f.caster->publish("BASE2", {0xB2});
  auto gga_at = [](const gnss::Vec3& r) {
    const auto g = gnss::geodetic_from_ecef(r);
    auto dm = [](double rad, int deg_digits) {
      double d = std::abs(rad) * 180.0 / M_PI;
      const int deg = static_cast<int>(d);
      return fmt::format("{:0{}d}{:07.4f}", deg, deg_digits, (d - deg) * 60.0);
    };
    std::string body = fmt::format("GPGGA,120000.00,{},{},{},{},1,10,1.0,{:.3f},M,0.000,M,,", dm(g.lat_rad, 2),
                                   g.lat_rad < 0 ? 'S' : 'N', dm(g.lon_rad, 3), g.lon_rad < 0 ? 'W' : 'E', g.h_m);
    unsigned cs = 0;
    for (char ch : body) cs ^= static_cast<unsigned char>(ch);
    return fmt::format("${}*{:02X}\r\n", body, cs);
  };
  Client c(f.port);
  c.send("GET /NEAR HTTP/1.0\r\n\r\n");
  ASSERT_EQ(c.read_some(14), "ICY 200 OK\r\n\r\n");
  c.send(gga_at(kPosA + gnss::Vec3(100, 0, 0)));
  const auto ha = position_frame(1, kPosA);
  EXPECT_EQ(c.read_some(ha.size()), std::string(ha.begin(), ha.end()));
  f.caster->publish("BASE1", {0x11});
  f.caster->publish("BASE2", {0x22});
  EXPECT_EQ(c.read_some(1), "\x11");
  c.send(gga_at(kPosB + gnss::Vec3(0, 100, 0)));  // the rover moved next to BASE2
  const auto hb = position_frame(2, kPosB);
  EXPECT_EQ(c.read_some(hb.size()), std::string(hb.begin(), hb.end()));
  f.caster->publish("BASE1", {0x11});
  f.caster->publish("BASE2", {0x22});
  EXPECT_EQ(c.read_some(1), "\x22");
  EXPECT_EQ(f.caster->stats().near_switches, 1u);
  // No more GGA: dropped after near_gga_timeout_s.
  EXPECT_TRUE(c.closed_by_peer(3000ms));
  EXPECT_EQ(f.caster->stats().near_no_gga, 1u);
}

TEST(NtripCaster, TlsWithSelfSignedCertificate) {
  const auto dir = std::filesystem::temp_directory_path() / ("ldrn_ntrip_tls_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto cert = (dir / "cert.pem").string(), key = (dir / "key.pem").string();
  const std::string cmd = "openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:P-256 -nodes -days 1 -subj /CN=127.0.0.1 "
                          "-keyout " + key + " -out " + cert + " >/dev/null 2>&1";
  if (std::system(cmd.c_str()) != 0) GTEST_SKIP() << "openssl command not available";
  CasterOptions o;
  o.tls_cert = cert;
  o.tls_key = key;
  Fixture f(o);
  ASSERT_TRUE(f.caster->tls());
  asio::io_context io;
  asio::ssl::context ctx(asio::ssl::context::tls_client);
  ctx.load_verify_file(cert);
  asio::ssl::stream<tcp::socket> s(io, ctx);
  s.set_verify_mode(asio::ssl::verify_peer);
  s.lowest_layer().connect({asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(f.port)});
  s.handshake(asio::ssl::stream_base::client);
  const std::string req = "GET /BASE1 HTTP/1.1\r\nNtrip-Version: Ntrip/2.0\r\n\r\n";
  asio::write(s, asio::buffer(req));
  std::string got;
  const auto hdr = position_frame(1, kPosA);
  const std::string body = chunk(hdr);
  while (got.find(body) == std::string::npos) {
    char buf[1024];
    asio::error_code ec;
    const auto n = s.read_some(asio::buffer(buf), ec);
    if (ec) break;
    got.append(buf, n);
  }
  EXPECT_EQ(got.rfind("HTTP/1.1 200 OK", 0), 0u);
  EXPECT_NE(got.find(body), std::string::npos);
  // A plain-text client gets nothing from a TLS port.
  Client plain(f.port);
  plain.send("GET /BASE1 HTTP/1.0\r\n\r\n");
  EXPECT_EQ(plain.read_some(10, 500ms).find("ICY"), std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace ldrn::server::ntrip
