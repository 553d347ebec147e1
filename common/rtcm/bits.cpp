#include "common/rtcm/bits.hpp"

#include <utility>

namespace ldrn::rtcm {

bool fits_unsigned(uint64_t v, unsigned n_bits) {
  return n_bits >= 64 || v < (uint64_t{1} << n_bits);
}

bool fits_signed(int64_t v, unsigned n_bits) {
  if (n_bits >= 64) return true;
  const int64_t half = int64_t{1} << (n_bits - 1);
  return v >= -half && v < half;
}

bool fits_sign_magnitude(int64_t v, unsigned n_bits) {
  if (n_bits < 2) return false;
  const int64_t max_mag = (int64_t{1} << (n_bits - 1)) - 1;
  return v >= -max_mag && v <= max_mag;
}

void BitWriter::put_bit(bool bit) {
  if (n_bits_ % 8 == 0) bytes_.push_back(0);
  if (bit) bytes_.back() |= static_cast<uint8_t>(0x80u >> (n_bits_ % 8));
  ++n_bits_;
}

void BitWriter::put_unsigned(uint64_t v, unsigned n_bits) {
  for (unsigned i = n_bits; i-- > 0;) put_bit(((v >> i) & 1u) != 0);
}

void BitWriter::put_signed(int64_t v, unsigned n_bits) {
  put_unsigned(static_cast<uint64_t>(v), n_bits);
}

void BitWriter::put_sign_magnitude(int64_t v, unsigned n_bits) {
  put_bit(v < 0);
  const uint64_t mag = v < 0 ? static_cast<uint64_t>(-v) : static_cast<uint64_t>(v);
  put_unsigned(mag, n_bits - 1);
}

BitReader::BitReader(std::span<const uint8_t> bytes, std::string context)
    : bytes_(bytes), context_(std::move(context)) {}

void BitReader::fail(std::string_view field, std::string what) {
  if (!error_) error_ = gnss::Error{context_ + ":" + std::string(field), std::move(what)};
}

bool BitReader::take(unsigned n_bits, std::string_view field, uint64_t& out) {
  out = 0;
  if (error_) return false;
  if (n_bits > remaining_bits()) {
    fail(field, "truncated payload: field needs " + std::to_string(n_bits) + " bits, " +
                    std::to_string(remaining_bits()) + " left");
    return false;
  }
  for (unsigned i = 0; i < n_bits; ++i, ++pos_bits_) {
    const bool bit = (bytes_[pos_bits_ / 8] >> (7 - pos_bits_ % 8)) & 1u;
    out = (out << 1) | (bit ? 1u : 0u);
  }
  return true;
}

uint64_t BitReader::get_unsigned(unsigned n_bits, std::string_view field) {
  uint64_t v = 0;
  take(n_bits, field, v);
  return v;
}

int64_t BitReader::get_signed(unsigned n_bits, std::string_view field) {
  uint64_t v = 0;
  if (!take(n_bits, field, v)) return 0;
  if (n_bits < 64 && ((v >> (n_bits - 1)) & 1u)) v |= ~uint64_t{0} << n_bits;  // sign-extend
  return static_cast<int64_t>(v);
}

int64_t BitReader::get_sign_magnitude(unsigned n_bits, std::string_view field) {
  uint64_t v = 0;
  if (!take(n_bits, field, v)) return 0;
  const uint64_t mag = v & ((uint64_t{1} << (n_bits - 1)) - 1);
  const bool negative = ((v >> (n_bits - 1)) & 1u) != 0;
  return negative ? -static_cast<int64_t>(mag) : static_cast<int64_t>(mag);
}

}  // namespace ldrn::rtcm
