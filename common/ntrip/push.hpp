#pragma once
// The NTRIP server role (a station sending its stream to a caster mountpoint), pure: the request
// head and the caster's answer. Sockets, reconnection and queueing are ldrn_station/push's.
//
//   v1 (NTRIP 1.0, RTCM 10410.0 §3):  "SOURCE <password> /<mount>" CRLF "Source-Agent: NTRIP <agent>"
//        CRLF CRLF; the caster answers "ICY 200 OK" CRLF (some casters add an empty line), or
//        "ERROR - Bad Password" / "ERROR - Mount Point Taken or Invalid"; then raw RTCM bytes.
//        No user name: casters keep one password per mountpoint.
//   v2 (NTRIP 2.0, RTCM 10410.1 §2.3): "POST /<mount> HTTP/1.1" with Host, "Ntrip-Version:
//        Ntrip/2.0", "Authorization: Basic <user:password>", "Transfer-Encoding: chunked"; the caster
//        answers an HTTP/1.1 status line and headers; 200 = accepted; then chunks of RTCM bytes.
// Errors (format_push_request): an empty mountpoint or one with characters outside
// [A-Za-z0-9_.-], credentials containing CR, LF (v1: also a space in the password), a user name
// with ':'.
#include <cstddef>
#include <string>
#include <string_view>

#include "common/gnss/result.hpp"

namespace ldrn::ntrip {

enum class PushVersion { kV1, kV2 };
std::string to_string(PushVersion v);  // "1" / "2"

struct PushRequest {
  PushVersion version = PushVersion::kV2;
  std::string host;  // the Host header (v2)
  int port = 2101;
  std::string mountpoint;  // without '/'
  std::string user;        // v2 only
  std::string password;
  std::string agent = "LDRN-station/1";
};

gnss::Result<std::string> format_push_request(const PushRequest& r);

enum class PushAnswerKind { kIncomplete, kAccepted, kRefused };
std::string to_string(PushAnswerKind k);

struct PushAnswer {
  PushAnswerKind kind = PushAnswerKind::kIncomplete;
  std::string status_line;  // the caster's first line (refused: the reason to log)
};

inline constexpr std::size_t kMaxPushAnswerBytes = 8192;

// The caster's answer from the bytes received so far: incomplete until its first line (v1) or
// its head (v2) has arrived; refused for anything but "ICY 200 OK" / a 200 status, or a head
// longer than kMaxPushAnswerBytes.
PushAnswer parse_push_answer(PushVersion v, std::string_view received);

}  // namespace ldrn::ntrip
