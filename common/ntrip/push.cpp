#include "common/ntrip/push.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "common/ntrip/http_text.hpp"

namespace ldrn::ntrip {

namespace {
bool mount_char(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '.' || c == '-';
}
bool has_control(std::string_view s) {
  return std::any_of(s.begin(), s.end(), [](char c) { return c == '\r' || c == '\n' || c == '\0'; });
}
std::string_view first_line(std::string_view s) {
  const auto e = s.find('\n');
  std::string_view l = s.substr(0, e);
  if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
  return l;
}
}  // namespace

std::string to_string(PushVersion v) { return v == PushVersion::kV1 ? "1" : "2"; }

std::string to_string(PushAnswerKind k) {
  switch (k) {
    case PushAnswerKind::kIncomplete: return "incomplete";
    case PushAnswerKind::kAccepted: return "accepted";
    case PushAnswerKind::kRefused: return "refused";
  }
  return "?";
}

gnss::Result<std::string> format_push_request(const PushRequest& r) {
  const std::string where = "ntrip push /" + r.mountpoint;
  if (r.mountpoint.empty() || !std::all_of(r.mountpoint.begin(), r.mountpoint.end(), mount_char))
    return gnss::Error{where, "mountpoint: empty or a character outside [A-Za-z0-9_.-]"};
  if (has_control(r.password) || has_control(r.user) || has_control(r.agent) || has_control(r.host))
    return gnss::Error{where, "user, password, agent and host may not contain CR, LF or NUL"};
  if (r.version == PushVersion::kV1) {
    if (r.password.find(' ') != std::string::npos) return gnss::Error{where, "password: a v1 SOURCE password cannot contain a space"};
    return fmt::format("SOURCE {} /{}\r\nSource-Agent: NTRIP {}\r\n\r\n", r.password, r.mountpoint, r.agent);
  }
  if (r.user.find(':') != std::string::npos) return gnss::Error{where, "user: may not contain ':'"};
  std::string h = fmt::format("POST /{} HTTP/1.1\r\nHost: {}:{}\r\nNtrip-Version: Ntrip/2.0\r\nUser-Agent: NTRIP {}\r\n",
                              r.mountpoint, r.host, r.port, r.agent);
  if (!r.user.empty() || !r.password.empty()) h += "Authorization: Basic " + base64_encode(r.user + ":" + r.password) + "\r\n";
  h += "Content-Type: gnss/data\r\nTransfer-Encoding: chunked\r\nConnection: close\r\n\r\n";
  return h;
}

PushAnswer parse_push_answer(PushVersion v, std::string_view in) {
  PushAnswer a;
  const bool line_done = in.find('\n') != std::string_view::npos;
  if (!line_done) {
    if (in.size() > kMaxPushAnswerBytes) a.kind = PushAnswerKind::kRefused, a.status_line = "answer line too long";
    return a;
  }
  a.status_line = std::string(first_line(in));
  if (v == PushVersion::kV1 || a.status_line.rfind("ICY", 0) == 0 || a.status_line.rfind("ERROR", 0) == 0) {
    // A v2 caster may still answer a v2 request the v1 way (RTKLIB's does): accept that too.
    a.kind = a.status_line.rfind("ICY 200 OK", 0) == 0 ? PushAnswerKind::kAccepted : PushAnswerKind::kRefused;
    if (v == PushVersion::kV1 || a.kind == PushAnswerKind::kRefused) return a;
  }
  // v2: the whole head, then the status code.
  const bool head_done = in.find("\r\n\r\n") != std::string_view::npos || in.find("\n\n") != std::string_view::npos;
  if (a.kind == PushAnswerKind::kAccepted) return a;
  if (!head_done) {
    if (in.size() > kMaxPushAnswerBytes) a.kind = PushAnswerKind::kRefused, a.status_line = "answer head too long";
    return a;
  }
  const bool http = a.status_line.rfind("HTTP/1.", 0) == 0 && a.status_line.size() >= 12;
  a.kind = http && a.status_line.substr(9, 3) == "200" ? PushAnswerKind::kAccepted : PushAnswerKind::kRefused;
  return a;
}

}  // namespace ldrn::ntrip
