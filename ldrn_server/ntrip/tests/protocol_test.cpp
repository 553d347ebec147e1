#include "ldrn_server/ntrip/protocol.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace ldrn::server::ntrip {
namespace {

TEST(NtripProtocol, HeadEndCrLfAndBareLf) {
  auto a = find_head_end("GET / HTTP/1.0\r\nUser-Agent: x\r\n\r\nrest");
  ASSERT_TRUE(a.ok());
  ASSERT_TRUE(a->has_value());
  EXPECT_EQ(**a, std::string("GET / HTTP/1.0\r\nUser-Agent: x\r\n\r\n").size());
  auto b = find_head_end("GET / HTTP/1.0\nUser-Agent: x\n\n");
  ASSERT_TRUE(b.ok() && b->has_value());
  auto c = find_head_end("GET / HTTP/1.0\r\nUser-Agent: x\r\n");
  ASSERT_TRUE(c.ok());
  EXPECT_FALSE(c->has_value());
  auto d = find_head_end(std::string(100, 'a'), 64);
  EXPECT_FALSE(d.ok());
}

TEST(NtripProtocol, V1StreamRequestWithBasicAuth) {
  const std::string cred = base64_encode("alice:s3cr:et");
  auto r = parse_request("GET /BASE1 HTTP/1.0\r\nUser-Agent: NTRIP RTKLIB/2.4.3\r\nAuthorization: Basic " + cred + "\r\n\r\n");
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_EQ(r->kind, RequestKind::kStream);
  EXPECT_EQ(r->version, Version::kV1);
  EXPECT_EQ(r->mountpoint, "BASE1");
  ASSERT_TRUE(r->credentials);
  EXPECT_EQ(r->credentials->user, "alice");
  EXPECT_EQ(r->credentials->password, "s3cr:et");  // the password may hold ':'
  EXPECT_EQ(r->user_agent, "NTRIP RTKLIB/2.4.3");
}

TEST(NtripProtocol, V2RequestsAndUploads) {
  auto st = parse_request("GET / HTTP/1.1\r\nHost: x\r\nNtrip-Version: Ntrip/2.0\r\n\r\n");
  ASSERT_TRUE(st.ok());
  EXPECT_EQ(st->kind, RequestKind::kSourcetable);
  EXPECT_EQ(st->version, Version::kV2);
  auto g = parse_request("GET /NEAR HTTP/1.1\r\nNtrip-Version: Ntrip/2.0\r\nNtrip-GGA: $GPGGA,1\r\n\r\n");
  ASSERT_TRUE(g.ok());
  EXPECT_EQ(*g->gga, "$GPGGA,1");
  auto p = parse_request("POST /NEW HTTP/1.1\r\nNtrip-Version: Ntrip/2.0\r\nTransfer-Encoding: chunked\r\n\r\n");
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(p->kind, RequestKind::kUpload);
  EXPECT_TRUE(p->chunked_body);
  auto s = parse_request("SOURCE letmein /NEW\r\nSource-Agent: NTRIP x\r\n\r\n");
  ASSERT_TRUE(s.ok()) << s.error().message();
  EXPECT_EQ(s->kind, RequestKind::kUpload);
  EXPECT_EQ(s->version, Version::kV1);
  EXPECT_EQ(*s->source_password, "letmein");
  EXPECT_EQ(s->user_agent, "NTRIP x");
  auto rtklib = parse_request("SOURCE pw NEW\r\nSource-Agent: NTRIP RTKLIB/2.4.3\r\nSTR: \r\n\r\n");  // str2str's form
  ASSERT_TRUE(rtklib.ok()) << rtklib.error().message();
  EXPECT_EQ(rtklib->mountpoint, "NEW");
  EXPECT_EQ(*rtklib->source_password, "pw");
}

TEST(NtripProtocol, MalformedRequestsNameTheField) {
  struct Case {
    std::string head, field;
  };
  const std::vector<Case> cases = {
      {"\r\n\r\n", "request line"},
      {"DELETE / HTTP/1.1\r\n\r\n", "method"},
      {"GET BASE1 HTTP/1.0\r\n\r\n", "path"},
      {"GET /BA SE HTTP/1.0\r\n\r\n", "request line"},
      {"GET /BASE1 HTTP/2\r\n\r\n", "protocol"},
      {"GET /a;b HTTP/1.0\r\n\r\n", "path"},
      {"GET /BASE1 HTTP/1.0\r\nNoColon\r\n\r\n", "header"},
      {"GET /BASE1 HTTP/1.0\r\nAuthorization: Digest abc\r\n\r\n", "Authorization"},
      {"GET /BASE1 HTTP/1.0\r\nAuthorization: Basic !!!!\r\n\r\n", "Authorization"},
      {"GET /BASE1 HTTP/1.0\r\nAuthorization: Basic " + base64_encode("nocolon") + "\r\n\r\n", "Authorization"},
      {"GET /BASE1 HTTP/1.1\r\nNtrip-Version: Ntrip/3.0\r\n\r\n", "Ntrip-Version"},
      {"POST /NEW HTTP/1.1\r\n\r\n", "Ntrip-Version"},
      {"POST / HTTP/1.1\r\nNtrip-Version: Ntrip/2.0\r\n\r\n", "path"},
      {"POST /X HTTP/1.1\r\nNtrip-Version: Ntrip/2.0\r\nTransfer-Encoding: gzip\r\n\r\n", "Transfer-Encoding"},
      {"SOURCE\r\n\r\n", "request line"},
      {"SOURCE pw\r\n\r\n", "path"},
      {std::string("GET /A HTTP/1.0\r\nX: a\x01\r\n\r\n"), ""},
  };
  for (const auto& c : cases) {
    auto r = parse_request(c.head);
    ASSERT_FALSE(r.ok()) << c.head;
    EXPECT_NE(r.error().message().find("ntrip request"), std::string::npos) << r.error().message();
    if (!c.field.empty()) {
      EXPECT_NE(r.error().where.find(c.field), std::string::npos) << c.head << " -> " << r.error().message();
    }
  }
}

TEST(NtripProtocol, Base64RoundTripAndErrors) {
  for (std::string s : {"", "a", "ab", "abc", "abcd", "user:pass word"}) {
    auto d = base64_decode(base64_encode(s));
    ASSERT_TRUE(d.ok());
    EXPECT_EQ(*d, s);
  }
  EXPECT_EQ(base64_encode("Aladdin:open sesame"), "QWxhZGRpbjpvcGVuIHNlc2FtZQ==");  // RFC 7617 §2
  EXPECT_FALSE(base64_decode("abc").ok());
  EXPECT_FALSE(base64_decode("a=bc").ok());
  EXPECT_FALSE(base64_decode("ab$c").ok());
}

TEST(NtripProtocol, ResponsesByVersion) {
  EXPECT_EQ(stream_ok(Version::kV1, "S"), "ICY 200 OK\r\n\r\n");
  const auto v2 = stream_ok(Version::kV2, "S");
  EXPECT_EQ(v2.rfind("HTTP/1.1 200 OK\r\n", 0), 0u);
  EXPECT_NE(v2.find("Transfer-Encoding: chunked\r\n"), std::string::npos);
  EXPECT_NE(v2.find("Ntrip-Version: Ntrip/2.0\r\n"), std::string::npos);
  const auto t1 = sourcetable_response(Version::kV1, "S", "ENDSOURCETABLE\r\n");
  EXPECT_EQ(t1.rfind("SOURCETABLE 200 OK\r\n", 0), 0u);
  EXPECT_NE(t1.find("Content-Length: 16\r\n"), std::string::npos);
  const auto e = error_response(Version::kV2, 401, "S", "no", "BASE1");
  EXPECT_EQ(e.rfind("HTTP/1.1 401 Unauthorized\r\n", 0), 0u);
  EXPECT_NE(e.find("WWW-Authenticate: Basic realm=\"BASE1\""), std::string::npos);
  EXPECT_EQ(error_response(Version::kV1, 404, "S", "x").rfind("HTTP/1.0 404 Not Found", 0), 0u);
  EXPECT_EQ(error_response(Version::kV1, 401, "S", "x", "", true), "ERROR - Bad Password\r\n");
}

TEST(NtripProtocol, ChunkedRoundTripAcrossSplits) {
  std::vector<uint8_t> a(300), b(5);
  for (std::size_t i = 0; i < a.size(); ++i) a[i] = static_cast<uint8_t>(i * 7);
  for (std::size_t i = 0; i < b.size(); ++i) b[i] = static_cast<uint8_t>(0xD3 + i);
  const std::string wire = chunk(a) + chunk(b) + last_chunk();
  EXPECT_EQ(chunk(b).substr(0, 3), "5\r\n");
  for (std::size_t split = 1; split < wire.size(); split += 37) {
    ChunkedDecoder d;
    std::vector<uint8_t> out;
    ASSERT_TRUE(d.push(std::string_view(wire).substr(0, split), out).ok());
    ASSERT_TRUE(d.push(std::string_view(wire).substr(split), out).ok());
    EXPECT_TRUE(d.finished());
    std::vector<uint8_t> want = a;
    want.insert(want.end(), b.begin(), b.end());
    EXPECT_EQ(out, want);
  }
  ChunkedDecoder bad;
  std::vector<uint8_t> out;
  EXPECT_FALSE(bad.push("zz\r\n", out).ok());
  ChunkedDecoder nocrlf;
  EXPECT_FALSE(nocrlf.push("2\r\nabX", out).ok());
}

TEST(NtripProtocol, SourcetableRecords) {
  StrRecord r;
  r.mountpoint = "BASE1";
  r.identifier = "Base one; roof";
  r.format_details = "1006(10),1077(1)";
  r.nav_system = "GPS+GAL";
  r.lat_deg = 35.6812;
  r.lon_deg = 139.7671;
  r.authentication = 'B';
  r.bitrate_bps = 4200;
  const auto line = format_str(r);
  EXPECT_EQ(line, "STR;BASE1;Base one, roof;RTCM 3.3;1006(10),1077(1);2;GPS+GAL;LDRN;XXX;35.68;139.77;0;0;ldrn_server;none;B;N;4200;");
  auto back = parse_str(line);
  ASSERT_TRUE(back.ok()) << back.error().message();
  EXPECT_EQ(back->mountpoint, "BASE1");
  EXPECT_EQ(back->authentication, 'B');
  EXPECT_EQ(back->bitrate_bps, 4200);
  EXPECT_NEAR(back->lat_deg, 35.68, 1e-9);
  CasRecord c;
  c.host = "127.0.0.1";
  EXPECT_EQ(format_cas(c), "CAS;127.0.0.1;2101;LDRN;LDRN;1;XXX;0.00;0.00;0.0.0.0;0;");
  EXPECT_EQ(format_net(NetRecord{}), "NET;LDRN;LDRN;N;N;;;;");
  const auto t = format_sourcetable({c}, {NetRecord{}}, {r});
  EXPECT_EQ(t.substr(t.size() - 16), "ENDSOURCETABLE\r\n");
  EXPECT_EQ(t.rfind("CAS;", 0), 0u);
  EXPECT_FALSE(parse_str("STR;a;b").ok());
}

TEST(NtripProtocol, GgaParsing) {
  // NMEA 0183 example sentence (checksum 47).
  auto g = parse_gga("$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47");
  ASSERT_TRUE(g.ok()) << g.error().message();
  EXPECT_NEAR(g->lat_rad * 180 / std::numbers::pi, 48.0 + 7.038 / 60, 1e-9);
  EXPECT_NEAR(g->lon_rad * 180 / std::numbers::pi, 11.0 + 31.0 / 60, 1e-9);
  EXPECT_NEAR(g->h_m, 545.4 + 46.9, 1e-9);
  auto s = parse_gga("$GNGGA,000000,3342.000,S,07033.000,W,4,12,0.5,10.0,M,0.0,M,1.0,0000");
  ASSERT_TRUE(s.ok()) << s.error().message();
  EXPECT_LT(s->lat_rad, 0);
  EXPECT_LT(s->lon_rad, 0);
  EXPECT_FALSE(parse_gga("$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*48").ok());  // checksum
  EXPECT_FALSE(parse_gga("$GPGGA,123519,4807.038,N,01131.000,E,0,08,0.9,545.4,M,46.9,M,,").ok());    // no fix
  EXPECT_FALSE(parse_gga("$GPRMC,123519,A").ok());
  EXPECT_FALSE(parse_gga("$GPGGA,123519,4867.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,").ok());  // minutes
}

}  // namespace
}  // namespace ldrn::server::ntrip
