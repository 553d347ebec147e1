#pragma once
// SBAS L1 messages (RTCA DO-229 A.4.3, A.4.4): 250 bits per second = 8-bit preamble part
// (0x53, 0x9A, 0xC6 in successive messages; the first part starts a 6 s GPS epoch), 6-bit message
// type, 212 data bits, CRC-24Q over the first 226 bits. Sent through the K=7 rate-1/2 encoder
// (fec.hpp, continuous across messages) as 500 symbols per second.
#include <array>

#include "common/gnss/result.hpp"
#include "common/nav/codecs/bits.hpp"
#include "common/nav/ephemeris.hpp"

namespace ldrn::nav::codecs {

inline constexpr std::array<uint8_t, 3> kSbasPreambles{0x53, 0x9A, 0xC6};

struct SbasMessage {
  int type = 63;             // 0..63
  Bits data = Bits(212, 0);  // 212 data bits
  int preamble_index = 0;    // 0, 1, 2 (which part of the 24-bit preamble)
};

// 250-bit frame with the CRC filled in.
Bits sbas_frame(const SbasMessage& m);
// Checks length, preamble part and CRC; error names the failing check.
gnss::Result<SbasMessage> sbas_parse(const Bits& frame, size_t off = 0);

// Type 9 GEO navigation message data (DO-229 A.4.4.11, Table A-18) for the ephemeris (t0 in
// 16 s units of the day). Fails when a value does not fit its field.
gnss::Result<SbasMessage> sbas_mt9(const SbasGeoEph& eph);
// Decodes type 9 (t0 resolved against reference; position/velocity/acceleration SI).
gnss::Result<SbasGeoEph> sbas_parse_mt9(const SbasMessage& m, const GpsTime& reference, int prn);
// Type 63 null message.
SbasMessage sbas_null_message();

}  // namespace ldrn::nav::codecs
