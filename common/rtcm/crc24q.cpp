#include "common/rtcm/crc24q.hpp"

#include <array>

namespace ldrn::rtcm {
namespace {

constexpr uint32_t kMask24 = 0xFFFFFF;

constexpr uint32_t table_entry(uint32_t byte) {
  uint32_t crc = byte << 16;
  for (int bit = 0; bit < 8; ++bit) {
    crc <<= 1;
    if (crc & 0x1000000) crc ^= kCrc24qPolynomial;
  }
  return crc & kMask24;
}

constexpr std::array<uint32_t, 256> make_table() {
  std::array<uint32_t, 256> t{};
  for (uint32_t i = 0; i < 256; ++i) t[i] = table_entry(i);
  return t;
}

constexpr std::array<uint32_t, 256> kTable = make_table();

}  // namespace

uint32_t crc24q(std::span<const uint8_t> bytes) {
  uint32_t crc = 0;
  for (uint8_t b : bytes) crc = ((crc << 8) ^ kTable[((crc >> 16) ^ b) & 0xFF]) & kMask24;
  return crc;
}

}  // namespace ldrn::rtcm
