#pragma once
// NTRIP protocol, pure (no sockets): request parsing, response and sourcetable formatting,
// HTTP chunked transfer both ways, Basic credentials, NMEA GGA for NEAR mountpoints.
//
// Versions (NTRIP 1.0, RTCM 10410.0; NTRIP 2.0, RTCM 10410.1):
//  * v1: a request without "Ntrip-Version: Ntrip/2.0". A client gets "ICY 200 OK" and raw bytes;
//    the sourcetable comes as "SOURCETABLE 200 OK" with Content-Length; an unknown mountpoint is
//    answered with the sourcetable. Uploads: "SOURCE <password> /<mount>" (no user name; the '/' is optional,
//    RTKLIB's str2str sends "SOURCE <password> <mount>").
//  * v2: "Ntrip-Version: Ntrip/2.0"; HTTP/1.1 status lines, data with
//    "Transfer-Encoding: chunked", 404 for an unknown mountpoint. Uploads: "POST /<mount>" with
//    Basic authorization, body raw or chunked.
// Request heads end at the first empty line (CRLF CRLF; bare LF accepted, as many devices send
// it). Errors name the line and field ("ntrip request:1:method").
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "common/gnss/frames.hpp"
#include "common/gnss/result.hpp"
#include "common/ntrip/http_text.hpp"

namespace ldrn::server::ntrip {

inline constexpr std::size_t kMaxRequestHeadBytes = 8192;  // default limit of a request head
inline constexpr std::size_t kMaxMountpointChars = 100;

enum class Version { kV1, kV2 };
std::string to_string(Version v);

enum class RequestKind {
  kSourcetable,  // GET / (or GET of an unknown mountpoint in v1: answered with the table)
  kStream,       // GET /<mount>
  kUpload,       // v1 SOURCE or v2 POST
};
std::string to_string(RequestKind k);

struct Credentials {
  std::string user;
  std::string password;
};

struct Request {
  RequestKind kind = RequestKind::kSourcetable;
  Version version = Version::kV1;
  std::string mountpoint;                  // without the leading '/', "" for the sourcetable
  std::optional<Credentials> credentials;  // Authorization: Basic
  std::optional<std::string> source_password;  // v1 SOURCE <password>
  std::map<std::string, std::string> headers;  // names lower-cased, values trimmed
  bool chunked_body = false;                   // v2 POST with Transfer-Encoding: chunked
  std::optional<std::string> gga;              // v2 "Ntrip-GGA" header
  std::string user_agent;                      // User-Agent or (v1 SOURCE) Source-Agent
};

// Where the head ends in `buf` (the index just past its empty line), nothing while incomplete.
// Error when no end is found within max_bytes.
gnss::Result<std::optional<std::size_t>> find_head_end(std::string_view buf, std::size_t max_bytes = kMaxRequestHeadBytes);
// Parses a complete request head (as delimited by find_head_end).
gnss::Result<Request> parse_request(std::string_view head);

// Base64 (RFC 4648) and HTTP chunks: common/ntrip/http_text.hpp (shared with ldrn_station's push).
using ldrn::ntrip::base64_decode;
using ldrn::ntrip::base64_encode;
using ldrn::ntrip::chunk;
using ldrn::ntrip::last_chunk;

// ---- Responses. `server` is the Server header ("LDRN-caster/1").
std::string stream_ok(Version v, const std::string& server);  // ICY 200 OK / HTTP/1.1 200 chunked
std::string upload_ok(Version v, const std::string& server);  // ICY 200 OK / HTTP/1.1 200
std::string sourcetable_response(Version v, const std::string& server, const std::string& table);
// An error status: 400, 401 (with WWW-Authenticate, realm = mountpoint), 404, 409, 503.
// v1 uses HTTP/1.0 status lines (and "ERROR - Bad Password" for a refused SOURCE upload).
std::string error_response(Version v, int status, const std::string& server, const std::string& reason,
                           const std::string& realm = "", bool v1_source = false);

// Decoder of a chunked body (uploads). Chunk extensions are ignored, trailers refused.
class ChunkedDecoder {
 public:
  // Appends the payload bytes in `in` to `out`. Error on a malformed chunk header or a chunk
  // larger than max_chunk_bytes; finished() after the last chunk.
  gnss::Status push(std::string_view in, std::vector<uint8_t>& out);
  bool finished() const { return state_ == State::kDone; }

 private:
  enum class State { kSize, kData, kDataCrLf, kTrailer, kDone };
  State state_ = State::kSize;
  std::string line_;
  std::size_t remaining_ = 0;
  std::size_t max_chunk_bytes_ = 1 << 20;
};

// ---- Sourcetable (NTRIP 2.0 §2.2, RTCM 10410.1 Tables 3-5). Fields are written as given,
// with ';' replaced by ',' (a field may not contain the separator); lat/lon with 2 decimals.
struct StrRecord {
  std::string mountpoint;
  std::string identifier;              // place name
  std::string format = "RTCM 3.3";
  std::string format_details;          // "1006(10),1077(1),..." message(period s)
  int carrier = 2;                     // 0 none, 1 L1, 2 L1+L2
  std::string nav_system;              // "GPS+GAL+SBAS"
  std::string network = "LDRN";
  std::string country = "XXX";         // ISO 3166 alpha-3
  double lat_deg = 0, lon_deg = 0;
  bool nmea = false;                   // the client must send GGA
  bool network_solution = false;       // 0 single base, 1 network
  std::string generator = "ldrn_server";
  std::string compression = "none";
  char authentication = 'N';           // N none, B basic, D digest
  char fee = 'N';
  int bitrate_bps = 0;
  std::string misc;
};
struct CasRecord {
  std::string host;
  int port = 2101;
  std::string identifier = "LDRN";
  std::string operator_name = "LDRN";
  bool nmea = true;  // the caster accepts GGA (NEAR)
  std::string country = "XXX";
  double lat_deg = 0, lon_deg = 0;
  std::string fallback_host = "0.0.0.0";
  int fallback_port = 0;
  std::string misc;
};
struct NetRecord {
  std::string identifier = "LDRN";
  std::string operator_name = "LDRN";
  char authentication = 'N';
  char fee = 'N';
  std::string web_net, web_str, web_reg, misc;
};
std::string format_str(const StrRecord& r);
std::string format_cas(const CasRecord& r);
std::string format_net(const NetRecord& r);
// CAS lines, NET lines, STR lines, then "ENDSOURCETABLE\r\n"; every line ends in CRLF.
std::string format_sourcetable(const std::vector<CasRecord>& cas, const std::vector<NetRecord>& net,
                               const std::vector<StrRecord>& str);

// Parsed sourcetable STR line (tests, clients): 19 fields, error otherwise.
gnss::Result<StrRecord> parse_str(std::string_view line);

// ---- NMEA GGA: "$xxGGA,hhmmss.ss,ddmm.mmm,N,dddmm.mmm,E,q,nn,hdop,alt,M,sep,M,age,ref*CS".
// The checksum is verified when present. Height = altitude + geoid separation (ellipsoidal).
// Error: not GGA, bad checksum, fix quality 0 (no position), malformed fields.
gnss::Result<gnss::Geodetic> parse_gga(std::string_view sentence);

}  // namespace ldrn::server::ntrip
