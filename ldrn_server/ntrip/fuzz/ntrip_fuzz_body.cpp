#include "ldrn_server/ntrip/fuzz/ntrip_fuzz_body.hpp"

#include <cmath>
#include <numbers>
#include <string_view>

#include "ldrn_server/ntrip/protocol.hpp"
#include "ldrn_server/ntrip/upload.hpp"

namespace ldrn::server::ntrip {

std::optional<std::string> ntrip_fuzz_check(std::span<const uint8_t> data) {
  const std::string_view s(reinterpret_cast<const char*>(data.data()), data.size());
  std::size_t body_at = 0;
  auto end = find_head_end(s, 4096);
  if (end && *end) {
    body_at = **end;
    auto r = parse_request(s.substr(0, body_at));
    if (r) {
      if (r->mountpoint.size() > kMaxMountpointChars) return "mountpoint too long";
      for (char c : r->mountpoint)
        if (static_cast<unsigned char>(c) <= 0x20 || c == '/' || c == ';' || c == 0x7f) return "bad mountpoint character";
      if (r->kind == RequestKind::kUpload && r->mountpoint.empty()) return "upload without mountpoint";
      if (r->kind == RequestKind::kStream && r->mountpoint.empty()) return "stream of the sourcetable";
      if (r->kind == RequestKind::kSourcetable && !r->mountpoint.empty()) return "sourcetable with a mountpoint";
    } else if (r.error().message().empty()) {
      return "error without a message";
    }
  }
  const auto body = s.substr(body_at);
  ChunkedDecoder cd;
  std::vector<uint8_t> out;
  (void)cd.push(body, out);
  if (out.size() > body.size()) return "chunked decoder produced more bytes than it got";
  UploadDecoder up("FUZZ");
  const auto ref = gnss::GpsTime::from_week_tow(2320, 100000);
  (void)up.push(std::span<const uint8_t>(data).subspan(body_at), ref);
  (void)up.flush();
  std::size_t a = 0;
  while (a < s.size()) {
    std::size_t e = s.find('\n', a);
    if (e == std::string_view::npos) e = s.size();
    auto g = parse_gga(s.substr(a, e - a));
    if (g) {
      const double lat = g->lat_rad * 180 / std::numbers::pi, lon = g->lon_rad * 180 / std::numbers::pi;
      if (!(std::abs(lat) <= 90.0) || !(std::abs(lon) <= 180.0) || !std::isfinite(g->h_m)) return "GGA out of range";
    }
    a = e + 1;
  }
  return std::nullopt;
}

}  // namespace ldrn::server::ntrip
