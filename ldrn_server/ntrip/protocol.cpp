#include "ldrn_server/ntrip/protocol.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <numbers>

namespace ldrn::server::ntrip {

namespace {

constexpr const char* kWhere = "ntrip request";

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::string lower(std::string_view s) {
  std::string o(s);
  std::transform(o.begin(), o.end(), o.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return o;
}

gnss::Error err(int line, const std::string& field, const std::string& what) {
  return {fmt::format("{}:{}:{}", kWhere, line, field), what};
}

// Mountpoint characters: printable ASCII without space, '/', ';' (the sourcetable separator).
bool mount_char_ok(char c) { return c > 0x20 && c < 0x7f && c != '/' && c != ';' && c != '\\'; }

gnss::Result<std::string> parse_path(std::string_view target, int line) {
  if (target.empty() || target.front() != '/') return err(line, "path", "must start with '/'");
  target.remove_prefix(1);
  if (auto q = target.find('?'); q != std::string_view::npos) target = target.substr(0, q);
  if (target.size() > kMaxMountpointChars) return err(line, "path", fmt::format("mountpoint longer than {} characters", kMaxMountpointChars));
  for (char c : target)
    if (!mount_char_ok(c)) return err(line, "path", fmt::format("character 0x{:02x} not allowed in a mountpoint", static_cast<unsigned char>(c)));
  return std::string(target);
}

std::vector<std::string_view> split(std::string_view s, char sep) {
  std::vector<std::string_view> out;
  std::size_t a = 0;
  for (std::size_t i = 0; i <= s.size(); ++i)
    if (i == s.size() || s[i] == sep) {
      out.push_back(s.substr(a, i - a));
      a = i + 1;
    }
  return out;
}

std::string field(std::string s) {
  std::replace(s.begin(), s.end(), ';', ',');
  std::replace(s.begin(), s.end(), '\r', ' ');
  std::replace(s.begin(), s.end(), '\n', ' ');
  return s;
}

const char* reason_phrase(int status) {
  switch (status) {
    case 200: return "OK";
    case 400: return "Bad Request";
    case 401: return "Unauthorized";
    case 404: return "Not Found";
    case 409: return "Conflict";
    case 413: return "Payload Too Large";
    case 503: return "Service Unavailable";
    default: return "Error";
  }
}

bool parse_double(std::string_view s, double& out) {
  if (s.empty()) return false;
  auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc{} && r.ptr == s.data() + s.size() && std::isfinite(out);
}

}  // namespace

std::string to_string(Version v) { return v == Version::kV1 ? "v1" : "v2"; }
std::string to_string(RequestKind k) {
  switch (k) {
    case RequestKind::kSourcetable: return "sourcetable";
    case RequestKind::kStream: return "stream";
    case RequestKind::kUpload: return "upload";
  }
  return "?";
}

gnss::Result<std::optional<std::size_t>> find_head_end(std::string_view buf, std::size_t max_bytes) {
  const std::size_t n = std::min(buf.size(), max_bytes);
  for (std::size_t i = 0; i < n; ++i) {
    if (buf[i] != '\n') continue;
    if (i >= 1 && buf[i - 1] == '\n') return std::optional<std::size_t>(i + 1);
    if (i >= 2 && buf[i - 1] == '\r' && buf[i - 2] == '\n') return std::optional<std::size_t>(i + 1);
  }
  if (buf.size() >= max_bytes)
    return gnss::Error{kWhere, fmt::format("request head longer than {} bytes", max_bytes)};
  return std::optional<std::size_t>{};
}

gnss::Result<Request> parse_request(std::string_view head) {
  Request r;
  auto lines = split(head, '\n');
  while (!lines.empty() && trim(lines.back()).empty()) lines.pop_back();
  if (lines.empty()) return err(1, "request line", "empty request");
  for (char c : head)
    if (static_cast<unsigned char>(c) < 0x20 && c != '\r' && c != '\n' && c != '\t')
      return gnss::Error{kWhere, fmt::format("control character 0x{:02x} in the request head", static_cast<unsigned char>(c))};
  // Request line.
  const auto rl = split(trim(lines[0]), ' ');
  std::vector<std::string_view> parts;
  for (auto p : rl)
    if (!p.empty()) parts.push_back(p);
  if (parts.empty()) return err(1, "method", "empty request line");
  const std::string_view method = parts[0];
  std::string_view target;
  std::string_view proto;
  if (method == "SOURCE") {
    // SOURCE <password> /<mount>  (some servers omit the password: SOURCE /<mount>)
    if (parts.size() == 3) {
      r.source_password = std::string(parts[1]);
      target = parts[2];
    } else if (parts.size() == 2) {
      r.source_password = std::string();
      target = parts[1];
    } else {
      return err(1, "request line", "expected 'SOURCE <password> /<mountpoint>'");
    }
    r.kind = RequestKind::kUpload;
    // RTKLIB (str2str -out ntrips://) and other NTRIP 1.0 servers send the mountpoint without '/'.
    if (parts.size() == 3 && !target.empty() && target.front() != '/') {
      auto path = parse_path("/" + std::string(target), 1);
      if (!path) return path.error();
      r.mountpoint = *path;
      target = {};
    }
  } else if (method == "GET" || method == "POST") {
    if (parts.size() != 3) return err(1, "request line", "expected '<method> /<path> HTTP/1.x'");
    target = parts[1];
    proto = parts[2];
    if (proto != "HTTP/1.0" && proto != "HTTP/1.1") return err(1, "protocol", fmt::format("'{}' is not HTTP/1.0 or HTTP/1.1", proto));
  } else {
    return err(1, "method", fmt::format("'{}' not supported (GET, POST, SOURCE)", method.substr(0, 16)));
  }
  if (!target.empty()) {
    auto path = parse_path(target, 1);
    if (!path) return path.error();
    r.mountpoint = *path;
  }
  // Headers.
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const auto l = trim(lines[i]);
    if (l.empty()) break;
    const auto c = l.find(':');
    if (c == std::string_view::npos || c == 0) return err(static_cast<int>(i + 1), "header", "expected 'Name: value'");
    const std::string name = lower(trim(l.substr(0, c)));
    for (char ch : name)
      if (ch == ' ' || ch == '\t') return err(static_cast<int>(i + 1), "header", "space in a header name");
    r.headers[name] = std::string(trim(l.substr(c + 1)));
  }
  auto hdr = [&](const char* n) -> const std::string* {
    auto it = r.headers.find(n);
    return it == r.headers.end() ? nullptr : &it->second;
  };
  if (const auto* v = hdr("ntrip-version")) {
    if (lower(*v) == "ntrip/2.0") r.version = Version::kV2;
    else if (lower(*v) != "ntrip/1.0") return err(0, "Ntrip-Version", fmt::format("'{}' unknown (Ntrip/1.0, Ntrip/2.0)", v->substr(0, 32)));
  }
  if (method == "POST") {
    if (r.version != Version::kV2) return err(0, "Ntrip-Version", "POST uploads are NTRIP 2.0: 'Ntrip-Version: Ntrip/2.0' missing");
    r.kind = RequestKind::kUpload;
  } else if (method == "SOURCE") {
    r.version = Version::kV1;
  } else {
    r.kind = r.mountpoint.empty() ? RequestKind::kSourcetable : RequestKind::kStream;
  }
  if (r.kind == RequestKind::kUpload && r.mountpoint.empty()) return err(1, "path", "an upload needs a mountpoint");
  if (const auto* v = hdr("authorization")) {
    const auto sp = v->find(' ');
    if (sp == std::string::npos || lower(v->substr(0, sp)) != "basic")
      return err(0, "Authorization", "only 'Basic' credentials are supported");
    auto dec = base64_decode(trim(std::string_view(*v).substr(sp + 1)));
    if (!dec) return err(0, "Authorization", dec.error().what);
    const auto colon = dec->find(':');
    if (colon == std::string::npos) return err(0, "Authorization", "credentials are not 'user:password'");
    r.credentials = Credentials{dec->substr(0, colon), dec->substr(colon + 1)};
  }
  if (const auto* v = hdr("transfer-encoding")) {
    if (lower(*v) == "chunked") r.chunked_body = true;
    else return err(0, "Transfer-Encoding", fmt::format("'{}' not supported (chunked)", v->substr(0, 32)));
  }
  if (const auto* v = hdr("ntrip-gga")) r.gga = *v;
  if (const auto* v = hdr("user-agent")) r.user_agent = *v;
  else if (const auto* s = hdr("source-agent")) r.user_agent = *s;
  return r;
}

std::string stream_ok(Version v, const std::string& server) {
  if (v == Version::kV1) return "ICY 200 OK\r\n\r\n";
  return fmt::format(
      "HTTP/1.1 200 OK\r\nNtrip-Version: Ntrip/2.0\r\nServer: {}\r\nCache-Control: no-store, no-cache, max-age=0\r\n"
      "Pragma: no-cache\r\nConnection: close\r\nContent-Type: gnss/data\r\nTransfer-Encoding: chunked\r\n\r\n",
      server);
}

std::string upload_ok(Version v, const std::string& server) {
  if (v == Version::kV1) return "ICY 200 OK\r\n\r\n";
  return fmt::format("HTTP/1.1 200 OK\r\nNtrip-Version: Ntrip/2.0\r\nServer: {}\r\nConnection: close\r\n\r\n", server);
}

std::string sourcetable_response(Version v, const std::string& server, const std::string& table) {
  if (v == Version::kV1)
    return fmt::format("SOURCETABLE 200 OK\r\nServer: {}\r\nContent-Type: text/plain\r\nContent-Length: {}\r\n\r\n{}",
                       server, table.size(), table);
  return fmt::format(
      "HTTP/1.1 200 OK\r\nNtrip-Version: Ntrip/2.0\r\nServer: {}\r\nConnection: close\r\n"
      "Content-Type: gnss/sourcetable\r\nContent-Length: {}\r\n\r\n{}",
      server, table.size(), table);
}

std::string error_response(Version v, int status, const std::string& server, const std::string& reason,
                           const std::string& realm, bool v1_source) {
  if (v1_source && status == 401) return "ERROR - Bad Password\r\n";
  if (v1_source) return fmt::format("ERROR - {}\r\n", field(reason));
  const std::string body = field(reason) + "\r\n";
  std::string h = fmt::format("{} {} {}\r\n", v == Version::kV1 ? "HTTP/1.0" : "HTTP/1.1", status, reason_phrase(status));
  if (v == Version::kV2) h += "Ntrip-Version: Ntrip/2.0\r\n";
  h += fmt::format("Server: {}\r\n", server);
  if (status == 401) h += fmt::format("WWW-Authenticate: Basic realm=\"{}\"\r\n", field(realm.empty() ? "/" : realm));
  h += fmt::format("Connection: close\r\nContent-Type: text/plain\r\nContent-Length: {}\r\n\r\n", body.size());
  return h + body;
}

gnss::Status ChunkedDecoder::push(std::string_view in, std::vector<uint8_t>& out) {
  std::size_t i = 0;
  while (i < in.size()) {
    switch (state_) {
      case State::kSize:
      case State::kTrailer: {
        const char c = in[i++];
        if (c != '\n') {
          if (line_.size() > 64) return gnss::Error{"chunked body", "chunk header longer than 64 bytes"};
          line_ += c;
          break;
        }
        std::string_view l = trim(line_);
        if (state_ == State::kTrailer) {
          if (!l.empty()) return gnss::Error{"chunked body", "trailers not supported"};
          state_ = State::kDone;
          line_.clear();
          break;
        }
        if (auto sc = l.find(';'); sc != std::string_view::npos) l = l.substr(0, sc);
        l = trim(l);
        std::size_t n = 0;
        auto r = std::from_chars(l.data(), l.data() + l.size(), n, 16);
        if (l.empty() || r.ec != std::errc{} || r.ptr != l.data() + l.size())
          return gnss::Error{"chunked body", fmt::format("chunk size '{}' is not hexadecimal", l.substr(0, 16))};
        if (n > max_chunk_bytes_) return gnss::Error{"chunked body", fmt::format("chunk of {} bytes (at most {})", n, max_chunk_bytes_)};
        line_.clear();
        remaining_ = n;
        state_ = n == 0 ? State::kTrailer : State::kData;
        break;
      }
      case State::kData: {
        const std::size_t k = std::min(remaining_, in.size() - i);
        out.insert(out.end(), in.begin() + static_cast<std::ptrdiff_t>(i), in.begin() + static_cast<std::ptrdiff_t>(i + k));
        i += k;
        remaining_ -= k;
        if (remaining_ == 0) state_ = State::kDataCrLf;
        break;
      }
      case State::kDataCrLf: {
        const char c = in[i++];
        if (c == '\r') break;
        if (c != '\n') return gnss::Error{"chunked body", "chunk data not followed by CRLF"};
        state_ = State::kSize;
        break;
      }
      case State::kDone:
        return gnss::Error{"chunked body", "data after the last chunk"};
    }
  }
  return {};
}

std::string format_str(const StrRecord& r) {
  return fmt::format("STR;{};{};{};{};{};{};{};{};{:.2f};{:.2f};{};{};{};{};{};{};{};{}", field(r.mountpoint),
                     field(r.identifier), field(r.format), field(r.format_details), r.carrier, field(r.nav_system),
                     field(r.network), field(r.country), r.lat_deg, r.lon_deg, r.nmea ? 1 : 0, r.network_solution ? 1 : 0,
                     field(r.generator), field(r.compression), r.authentication, r.fee, r.bitrate_bps, field(r.misc));
}

std::string format_cas(const CasRecord& r) {
  return fmt::format("CAS;{};{};{};{};{};{};{:.2f};{:.2f};{};{};{}", field(r.host), r.port, field(r.identifier),
                     field(r.operator_name), r.nmea ? 1 : 0, field(r.country), r.lat_deg, r.lon_deg,
                     field(r.fallback_host), r.fallback_port, field(r.misc));
}

std::string format_net(const NetRecord& r) {
  return fmt::format("NET;{};{};{};{};{};{};{};{}", field(r.identifier), field(r.operator_name), r.authentication, r.fee,
                     field(r.web_net), field(r.web_str), field(r.web_reg), field(r.misc));
}

std::string format_sourcetable(const std::vector<CasRecord>& cas, const std::vector<NetRecord>& net,
                               const std::vector<StrRecord>& str) {
  std::string t;
  for (const auto& c : cas) t += format_cas(c) + "\r\n";
  for (const auto& n : net) t += format_net(n) + "\r\n";
  for (const auto& s : str) t += format_str(s) + "\r\n";
  t += "ENDSOURCETABLE\r\n";
  return t;
}

gnss::Result<StrRecord> parse_str(std::string_view line) {
  const auto f = split(trim(line), ';');
  if (f.size() != 19 || f[0] != "STR") return gnss::Error{"sourcetable STR", fmt::format("{} fields (19 expected)", f.size())};
  StrRecord r;
  r.mountpoint = f[1];
  r.identifier = f[2];
  r.format = f[3];
  r.format_details = f[4];
  auto to_int = [](std::string_view s, int& o) {
    auto x = std::from_chars(s.data(), s.data() + s.size(), o);
    return x.ec == std::errc{} && x.ptr == s.data() + s.size();
  };
  if (!to_int(f[5], r.carrier)) return gnss::Error{"sourcetable STR:carrier", "not an integer"};
  r.nav_system = f[6];
  r.network = f[7];
  r.country = f[8];
  if (!parse_double(f[9], r.lat_deg) || !parse_double(f[10], r.lon_deg)) return gnss::Error{"sourcetable STR:position", "not a number"};
  if (f[11] != "0" && f[11] != "1") return gnss::Error{"sourcetable STR:nmea", "not 0 or 1"};
  r.nmea = f[11] == "1";
  r.network_solution = f[12] == "1";
  r.generator = f[13];
  r.compression = f[14];
  if (f[15].size() != 1 || f[16].size() != 1) return gnss::Error{"sourcetable STR:authentication", "not one character"};
  r.authentication = f[15][0];
  r.fee = f[16][0];
  if (!to_int(f[17], r.bitrate_bps)) return gnss::Error{"sourcetable STR:bitrate", "not an integer"};
  r.misc = f[18];
  return r;
}

gnss::Result<gnss::Geodetic> parse_gga(std::string_view s) {
  s = trim(s);
  const std::string where = "GGA";
  if (s.size() < 7 || s[0] != '$' || s.substr(3, 3) != "GGA") return gnss::Error{where, "not a $..GGA sentence"};
  if (auto star = s.find('*'); star != std::string_view::npos) {
    const auto cs = s.substr(star + 1);
    unsigned want = 0;
    auto r = std::from_chars(cs.data(), cs.data() + cs.size(), want, 16);
    if (cs.size() != 2 || r.ec != std::errc{} || r.ptr != cs.data() + cs.size()) return gnss::Error{where + ":checksum", "malformed"};
    unsigned got = 0;
    for (char c : s.substr(1, star - 1)) got ^= static_cast<unsigned char>(c);
    if (got != want) return gnss::Error{where + ":checksum", fmt::format("{:02X} computed, {:02X} sent", got, want)};
    s = s.substr(0, star);
  }
  const auto f = split(s, ',');
  if (f.size() < 12) return gnss::Error{where, fmt::format("{} fields (at least 12 expected)", f.size())};
  int quality = 0;
  if (auto r = std::from_chars(f[6].data(), f[6].data() + f[6].size(), quality); r.ec != std::errc{} || f[6].empty())
    return gnss::Error{where + ":quality", "not an integer"};
  if (quality == 0) return gnss::Error{where + ":quality", "0 (no fix)"};
  auto angle = [&](std::string_view v, std::string_view hemi, int deg_digits, const char* name,
                   double max_deg) -> gnss::Result<double> {
    double x = 0;
    if (v.size() < static_cast<std::size_t>(deg_digits) + 2 || !parse_double(v, x) || x < 0)
      return gnss::Error{where + ":" + name, "malformed"};
    const double deg = std::floor(x / 100.0);
    const double min = x - deg * 100.0;
    if (min >= 60.0) return gnss::Error{where + ":" + name, "minutes >= 60"};
    double a = deg + min / 60.0;
    if (a > max_deg) return gnss::Error{where + ":" + name, "out of range"};
    if (hemi == "S" || hemi == "W") a = -a;
    else if (hemi != "N" && hemi != "E") return gnss::Error{where + ":" + name, "hemisphere not N/S/E/W"};
    return a;
  };
  auto lat = angle(f[2], f[3], 2, "latitude", 90.0);
  if (!lat) return lat.error();
  auto lon = angle(f[4], f[5], 3, "longitude", 180.0);
  if (!lon) return lon.error();
  double alt = 0, sep = 0;
  if (!parse_double(f[9], alt)) return gnss::Error{where + ":altitude", "malformed"};
  if (!f[11].empty() && !parse_double(f[11], sep)) return gnss::Error{where + ":separation", "malformed"};
  constexpr double kDeg = std::numbers::pi / 180.0;
  return gnss::Geodetic{*lat * kDeg, *lon * kDeg, alt + sep};
}

}  // namespace ldrn::server::ntrip
