// The NTRIP server-role request heads (v1 SOURCE, v2 POST) and the caster answers they expect.
#include "common/ntrip/push.hpp"

#include <gtest/gtest.h>

#include "common/ntrip/http_text.hpp"

namespace ldrn::ntrip {
namespace {

TEST(NtripPush, RequestHeads) {
  PushRequest r;
  r.version = PushVersion::kV1;
  r.mountpoint = "BASE1";
  r.password = "pw";
  EXPECT_EQ(*format_push_request(r), "SOURCE pw /BASE1\r\nSource-Agent: NTRIP LDRN-station/1\r\n\r\n");
  r.version = PushVersion::kV2;
  r.host = "caster.example";
  r.port = 2102;
  r.user = "st";
  const std::string h = *format_push_request(r);
  EXPECT_EQ(h.rfind("POST /BASE1 HTTP/1.1\r\nHost: caster.example:2102\r\nNtrip-Version: Ntrip/2.0\r\n", 0), 0u);
  EXPECT_NE(h.find("Authorization: Basic " + base64_encode("st:pw") + "\r\n"), std::string::npos);
  EXPECT_NE(h.find("Transfer-Encoding: chunked\r\n"), std::string::npos);
  EXPECT_EQ(h.substr(h.size() - 4), "\r\n\r\n");
  r.user.clear();
  r.password.clear();
  EXPECT_EQ(format_push_request(r)->find("Authorization"), std::string::npos);  // open caster
}

TEST(NtripPush, RequestErrors) {
  PushRequest r;
  r.mountpoint = "";
  EXPECT_FALSE(format_push_request(r).ok());
  r.mountpoint = "A B";
  EXPECT_FALSE(format_push_request(r).ok());
  r.mountpoint = "A";
  r.password = "x\r\nGET / HTTP/1.0";  // header injection
  EXPECT_FALSE(format_push_request(r).ok());
  r.password = "with space";
  r.version = PushVersion::kV1;
  EXPECT_FALSE(format_push_request(r).ok());
  r.version = PushVersion::kV2;
  EXPECT_TRUE(format_push_request(r).ok());
  r.user = "a:b";
  EXPECT_FALSE(format_push_request(r).ok());
}

TEST(NtripPush, Answers) {
  using K = PushAnswerKind;
  EXPECT_EQ(parse_push_answer(PushVersion::kV1, "ICY 200").kind, K::kIncomplete);
  EXPECT_EQ(parse_push_answer(PushVersion::kV1, "ICY 200 OK\r\n").kind, K::kAccepted);  // BKG: one line
  EXPECT_EQ(parse_push_answer(PushVersion::kV1, "ICY 200 OK\r\n\r\n").kind, K::kAccepted);
  const auto bad = parse_push_answer(PushVersion::kV1, "ERROR - Bad Password\r\n");
  EXPECT_EQ(bad.kind, K::kRefused);
  EXPECT_EQ(bad.status_line, "ERROR - Bad Password");
  EXPECT_EQ(parse_push_answer(PushVersion::kV2, "HTTP/1.1 200 OK\r\nServer: x\r\n").kind, K::kIncomplete);
  EXPECT_EQ(parse_push_answer(PushVersion::kV2, "HTTP/1.1 200 OK\r\nServer: x\r\n\r\n").kind, K::kAccepted);
  EXPECT_EQ(parse_push_answer(PushVersion::kV2, "ICY 200 OK\r\n").kind, K::kAccepted);  // a v1-only caster
  const auto e = parse_push_answer(PushVersion::kV2, "HTTP/1.1 401 Unauthorized\r\nWWW-Authenticate: Basic\r\n\r\n");
  EXPECT_EQ(e.kind, K::kRefused);
  EXPECT_EQ(e.status_line, "HTTP/1.1 401 Unauthorized");
  EXPECT_EQ(parse_push_answer(PushVersion::kV2, "SOURCETABLE 200 OK\r\n\r\n").kind, K::kRefused);
  EXPECT_EQ(parse_push_answer(PushVersion::kV2, std::string(kMaxPushAnswerBytes + 1, 'x')).kind, K::kRefused);
}

TEST(NtripHttpText, Base64AndChunks) {
  EXPECT_EQ(base64_encode("Aladdin:open sesame"), "QWxhZGRpbjpvcGVuIHNlc2FtZQ==");  // RFC 7617 §2
  EXPECT_EQ(*base64_decode("QWxhZGRpbjpvcGVuIHNlc2FtZQ=="), "Aladdin:open sesame");
  EXPECT_FALSE(base64_decode("QQ=A").ok());
  const uint8_t b[] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17};
  EXPECT_EQ(chunk(b).substr(0, 4), "11\r\n");
  EXPECT_EQ(chunk(b).size(), 4u + 17 + 2);
  EXPECT_EQ(last_chunk(), "0\r\n\r\n");
}

}  // namespace
}  // namespace ldrn::ntrip
