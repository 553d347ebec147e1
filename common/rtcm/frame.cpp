#include "common/rtcm/frame.hpp"

#include <algorithm>
#include <string>

#include "common/rtcm/crc24q.hpp"

namespace ldrn::rtcm {
namespace {

std::size_t payload_length(const uint8_t* header) {
  return (static_cast<std::size_t>(header[1] & 0x03) << 8) | header[2];
}

uint32_t stored_crc(const uint8_t* p) {
  return (uint32_t{p[0]} << 16) | (uint32_t{p[1]} << 8) | p[2];
}

}  // namespace

gnss::Result<std::vector<uint8_t>> encode_frame(std::span<const uint8_t> payload) {
  if (payload.size() > kMaxPayloadBytes)
    return gnss::Error{"rtcm frame:length", "payload of " + std::to_string(payload.size()) +
                                                " bytes exceeds 1023"};
  std::vector<uint8_t> f;
  f.reserve(kHeaderBytes + payload.size() + kCrcBytes);
  f.push_back(kPreamble);
  f.push_back(static_cast<uint8_t>(payload.size() >> 8));
  f.push_back(static_cast<uint8_t>(payload.size() & 0xFF));
  f.insert(f.end(), payload.begin(), payload.end());
  const uint32_t crc = crc24q(f);
  f.push_back(static_cast<uint8_t>(crc >> 16));
  f.push_back(static_cast<uint8_t>(crc >> 8));
  f.push_back(static_cast<uint8_t>(crc));
  return f;
}

gnss::Result<uint16_t> message_number(std::span<const uint8_t> payload) {
  if (payload.size() < 2)
    return gnss::Error{"rtcm:DF002 message_number", "truncated payload: " +
                                                         std::to_string(payload.size()) + " bytes"};
  return static_cast<uint16_t>((payload[0] << 4) | (payload[1] >> 4));
}

void Deframer::push(std::span<const uint8_t> bytes) {
  if (start_ > 0 && start_ == buf_.size()) {
    buf_.clear();
    start_ = 0;
  } else if (start_ > 4096 && start_ * 2 > buf_.size()) {
    buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(start_));
    start_ = 0;
  }
  buf_.insert(buf_.end(), bytes.begin(), bytes.end());
}

void Deframer::discard(std::size_t n_bytes) {
  start_ += n_bytes;
  diag_.bytes_discarded += n_bytes;
}

bool Deframer::seek_preamble() {
  const auto begin = buf_.begin() + static_cast<std::ptrdiff_t>(start_);
  const auto it = std::find(begin, buf_.end(), kPreamble);
  discard(static_cast<std::size_t>(it - begin));
  return it != buf_.end();
}

std::optional<std::vector<uint8_t>> Deframer::next() {
  while (seek_preamble()) {
    if (buffered_bytes() < kHeaderBytes) return std::nullopt;
    const uint8_t* h = buf_.data() + start_;
    if ((h[1] & 0xFC) != 0) {
      ++diag_.reserved_bits_nonzero;
      discard(1);
      continue;
    }
    const std::size_t len = payload_length(h);
    if (buffered_bytes() < kHeaderBytes + len + kCrcBytes) return std::nullopt;
    if (crc24q({h, kHeaderBytes + len}) != stored_crc(h + kHeaderBytes + len)) {
      ++diag_.crc_failures;
      discard(1);
      continue;
    }
    std::vector<uint8_t> payload(h + kHeaderBytes, h + kHeaderBytes + len);
    start_ += kHeaderBytes + len + kCrcBytes;
    ++diag_.frames_ok;
    return payload;
  }
  return std::nullopt;
}

}  // namespace ldrn::rtcm
