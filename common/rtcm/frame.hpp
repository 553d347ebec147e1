#pragma once
// RTCM 3 transport frames: preamble 0xD3, 6 reserved zero bits, a 10-bit payload length
// (0..1023 bytes), the payload, then CRC-24Q over header and payload (3 bytes, big-endian).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "common/gnss/result.hpp"

namespace ldrn::rtcm {

inline constexpr uint8_t kPreamble = 0xD3;
inline constexpr std::size_t kHeaderBytes = 3;
inline constexpr std::size_t kCrcBytes = 3;
inline constexpr std::size_t kMaxPayloadBytes = 1023;

// payload -> whole frame; an error when the payload is longer than 1023 bytes.
gnss::Result<std::vector<uint8_t>> encode_frame(std::span<const uint8_t> payload);

// The message number (DF002, the first 12 bits) of a payload.
gnss::Result<uint16_t> message_number(std::span<const uint8_t> payload);

struct DeframerDiagnostics {
  std::size_t frames_ok = 0;
  std::size_t bytes_discarded = 0;      // skipped while searching for a valid frame
  std::size_t crc_failures = 0;         // candidate frames whose CRC did not match
  std::size_t reserved_bits_nonzero = 0;  // false preambles rejected by the header check
};

// Streaming deframer: push arbitrary chunks (as read from a socket), pull whole frames whose
// CRC matched. After garbage or a bad CRC it skips one byte past the false preamble and
// searches again, so a valid frame is never lost to an earlier false start.
class Deframer {
 public:
  void push(std::span<const uint8_t> bytes);
  // The next valid frame's payload, or nothing until more bytes arrive.
  std::optional<std::vector<uint8_t>> next();
  const DeframerDiagnostics& diagnostics() const { return diag_; }
  std::size_t buffered_bytes() const { return buf_.size() - start_; }

 private:
  void discard(std::size_t n_bytes);
  bool seek_preamble();
  std::vector<uint8_t> buf_;
  std::size_t start_ = 0;
  DeframerDiagnostics diag_;
};

}  // namespace ldrn::rtcm
