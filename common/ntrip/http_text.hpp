#pragma once
// Text pieces of NTRIP (RTCM 10410.0/10410.1) shared by the caster (ldrn_server/ntrip) and the
// station's push client (ldrn_station/push): Base64 for Basic credentials (RFC 4648, with
// padding; RFC 7617) and HTTP/1.1 chunked transfer coding (RFC 9112 §7.1). Pure.
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "common/gnss/result.hpp"

namespace ldrn::ntrip {

// decode: error on a character outside the alphabet, bad length or data after padding.
std::string base64_encode(std::string_view in);
gnss::Result<std::string> base64_decode(std::string_view in);

// One HTTP chunk: hex length CRLF data CRLF. The last chunk is "0\r\n\r\n" (last_chunk()).
std::string chunk(std::span<const uint8_t> data);
std::string last_chunk();

}  // namespace ldrn::ntrip
