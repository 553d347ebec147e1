#pragma once
// CRC-24Q (Qualcomm), the checksum of RTCM 3 transport frames: polynomial 0x1864CFB,
// initial value 0, no reflection, no final xor. Check value: "123456789" -> 0xCDE703.
// Byte-oriented (table-driven); common/nav/codecs/fec.hpp has a bit-vector variant.
#include <cstdint>
#include <span>

namespace ldrn::rtcm {

inline constexpr uint32_t kCrc24qPolynomial = 0x1864CFB;

// CRC-24Q of `bytes` (the low 24 bits of the result).
uint32_t crc24q(std::span<const uint8_t> bytes);

}  // namespace ldrn::rtcm
