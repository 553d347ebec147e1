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

// Types 2-5 fast corrections (DO-229 A.4.4.3, Table A-7): IODF (2 bits), IODP (2 bits), 13 fast
// corrections (12-bit two's complement, 0.125 m: −256 … +255.875 m) and 13 UDREIs (4 bits) of
// the satellites 13·(type−2)+1 … 13·(type−2)+13 of the PRN mask IODP names.
struct SbasFastCorrections {
  int type = 2;                    // 2..5
  int iodf = 0;                    // 0..3
  int iodp = 0;                    // 0..3
  std::array<double, 13> prc_m{};  // pseudorange corrections, m
  std::array<int, 13> udrei{};     // 0..15
};
// Fails when the type, an IOD or a UDREI is out of range or a correction does not fit.
gnss::Result<SbasMessage> sbas_fast_corrections(const SbasFastCorrections& fc);
gnss::Result<SbasFastCorrections> sbas_parse_fast_corrections(const SbasMessage& m);

}  // namespace ldrn::nav::codecs
