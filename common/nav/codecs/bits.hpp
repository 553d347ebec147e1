#pragma once
// Bit vectors for navigation-message codecs: one bit per element (0/1), first transmitted bit
// first. Fields are big-endian (MSB first) as in every GNSS ICD. Scaled fields: value =
// integer * scale; encoding rounds to nearest and fails when the integer does not fit.
#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

namespace ldrn::nav::codecs {

using Bits = std::vector<uint8_t>;

inline void put_u(Bits& b, size_t off, int n, uint64_t v) {
  if (b.size() < off + static_cast<size_t>(n)) b.resize(off + static_cast<size_t>(n), 0);
  for (int i = 0; i < n; ++i) b[off + static_cast<size_t>(i)] = static_cast<uint8_t>((v >> (n - 1 - i)) & 1u);
}
inline uint64_t get_u(const Bits& b, size_t off, int n) {
  uint64_t v = 0;
  for (int i = 0; i < n; ++i) v = (v << 1) | (b[off + static_cast<size_t>(i)] & 1u);
  return v;
}
inline int64_t get_s(const Bits& b, size_t off, int n) {
  uint64_t v = get_u(b, off, n);
  if (n < 64 && (v >> (n - 1)) & 1u) return static_cast<int64_t>(v) - (int64_t{1} << n);
  return static_cast<int64_t>(v);
}
// Integer for x/scale when it fits n bits (signed: two's complement range), else nullopt.
inline std::optional<uint64_t> quantise(double x, double scale, int n, bool is_signed) {
  double q = std::round(x / scale);
  double lo = is_signed ? -std::ldexp(1.0, n - 1) : 0.0;
  double hi = is_signed ? std::ldexp(1.0, n - 1) - 1 : std::ldexp(1.0, n) - 1;
  if (!(q >= lo && q <= hi)) return std::nullopt;
  auto i = static_cast<int64_t>(q);
  return static_cast<uint64_t>(i) & ((n == 64) ? ~uint64_t{0} : ((uint64_t{1} << n) - 1));
}

// Field writer that remembers the first field that did not fit.
class FieldWriter {
 public:
  explicit FieldWriter(Bits& b, size_t off = 0) : b_(b), off_(off) {}
  void u(int n, uint64_t v) { put_u(b_, off_, n, v), off_ += static_cast<size_t>(n); }
  void scaled(int n, double x, double scale, bool is_signed, const char* name) {
    auto q = quantise(x, scale, n, is_signed);
    if (!q && !bad_field_) bad_field_ = name;
    u(n, q.value_or(0));
  }
  void fail(const char* name) { if (!bad_field_) bad_field_ = name; }
  size_t offset() const { return off_; }
  void seek(size_t off) { off_ = off; }
  const char* bad_field() const { return bad_field_; }

 private:
  Bits& b_;
  size_t off_;
  const char* bad_field_ = nullptr;
};

// Field reader.
class FieldReader {
 public:
  explicit FieldReader(const Bits& b, size_t off = 0) : b_(b), off_(off) {}
  uint64_t u(int n) { auto v = get_u(b_, off_, n); off_ += static_cast<size_t>(n); return v; }
  int64_t s(int n) { auto v = get_s(b_, off_, n); off_ += static_cast<size_t>(n); return v; }
  double su(int n, double scale) { return static_cast<double>(u(n)) * scale; }
  double ss(int n, double scale) { return static_cast<double>(s(n)) * scale; }
  void skip(int n) { off_ += static_cast<size_t>(n); }
  size_t offset() const { return off_; }
  void seek(size_t off) { off_ = off; }

 private:
  const Bits& b_;
  size_t off_;
};

}  // namespace ldrn::nav::codecs
