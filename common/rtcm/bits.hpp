#pragma once
// Big-endian (most significant bit first) bit fields as RTCM 3 packs them: unsigned,
// two's-complement signed and sign-magnitude (sign bit, then the magnitude in n-1 bits).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "common/gnss/result.hpp"

namespace ldrn::rtcm {

// Whether a value fits an n-bit field (1 <= n <= 64) of each kind.
bool fits_unsigned(uint64_t v, unsigned n_bits);
bool fits_signed(int64_t v, unsigned n_bits);
bool fits_sign_magnitude(int64_t v, unsigned n_bits);

// Appends fields; precondition: the value fits (check with fits_* at the boundary).
class BitWriter {
 public:
  void put_unsigned(uint64_t v, unsigned n_bits);
  void put_signed(int64_t v, unsigned n_bits);
  void put_sign_magnitude(int64_t v, unsigned n_bits);
  std::size_t size_bits() const { return n_bits_; }
  // The fields written, zero-padded to a whole byte.
  const std::vector<uint8_t>& bytes() const { return bytes_; }

 private:
  void put_bit(bool bit);
  std::vector<uint8_t> bytes_;
  std::size_t n_bits_ = 0;
};

// Reads fields in order. The first read past the end records an error naming
// `context` (e.g. "rtcm 1005") and the field; later reads return 0 and keep the
// first error. Callers check error() before using any value read.
class BitReader {
 public:
  BitReader(std::span<const uint8_t> bytes, std::string context);
  uint64_t get_unsigned(unsigned n_bits, std::string_view field);
  int64_t get_signed(unsigned n_bits, std::string_view field);
  int64_t get_sign_magnitude(unsigned n_bits, std::string_view field);
  std::size_t remaining_bits() const { return bytes_.size() * 8 - pos_bits_; }
  const std::optional<gnss::Error>& error() const { return error_; }
  // Records a field's error (e.g. a value outside the standard's range) unless one is set.
  void fail(std::string_view field, std::string what);
  const std::string& context() const { return context_; }

 private:
  bool take(unsigned n_bits, std::string_view field, uint64_t& out);
  std::span<const uint8_t> bytes_;
  std::string context_;
  std::size_t pos_bits_ = 0;
  std::optional<gnss::Error> error_;
};

}  // namespace ldrn::rtcm
