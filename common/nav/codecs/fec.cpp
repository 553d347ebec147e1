#include "common/nav/codecs/fec.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <limits>

namespace ldrn::nav::codecs {

uint32_t crc24q(const Bits& bits, size_t off, size_t n) {
  uint32_t crc = 0;
  for (size_t i = 0; i < n; ++i) {
    uint32_t in = bits[off + i] & 1u;
    uint32_t top = (crc >> 23) & 1u;
    crc = (crc << 1) & 0xFFFFFFu;
    if (top ^ in) crc ^= 0x864CFBu;
  }
  return crc;
}

namespace {
constexpr int kG1 = 0171, kG2 = 0133;
inline uint8_t parity(int x) { return static_cast<uint8_t>(std::popcount(static_cast<unsigned>(x)) & 1); }
}  // namespace

void ConvEncoder::push(uint8_t bit, Bits& out) {
  int reg = ((bit & 1) << 6) | state_;
  out.push_back(parity(reg & kG1));
  out.push_back(static_cast<uint8_t>(parity(reg & kG2) ^ (invert_g2_ ? 1 : 0)));
  state_ = reg >> 1;
}
Bits ConvEncoder::encode(const Bits& in) {
  Bits out;
  out.reserve(in.size() * 2);
  for (uint8_t b : in) push(b, out);
  return out;
}

std::vector<float> to_soft(const Bits& symbols) {
  std::vector<float> s(symbols.size());
  for (size_t i = 0; i < symbols.size(); ++i) s[i] = symbols[i] ? -1.0f : 1.0f;
  return s;
}

Bits viterbi_decode(const std::vector<float>& soft, const ViterbiOptions& opt) {
  const size_t n = soft.size() / 2;
  constexpr float kNeg = -std::numeric_limits<float>::infinity();
  std::array<float, 64> metric{}, next{};
  metric.fill(opt.start_state_zero ? kNeg : 0.0f);
  metric[0] = 0.0f;
  std::vector<std::array<uint8_t, 64>> from(n);  // predecessor's dropped bit (bit 0 of old state)
  // Branch outputs for (state, input).
  std::array<std::array<uint8_t, 2>, 128> out{};
  for (int reg = 0; reg < 128; ++reg) out[reg] = {parity(reg & kG1), static_cast<uint8_t>(parity(reg & kG2) ^ (opt.invert_g2 ? 1 : 0))};
  for (size_t k = 0; k < n; ++k) {
    next.fill(kNeg);
    const float s1 = soft[2 * k], s2 = soft[2 * k + 1];
    for (int st = 0; st < 64; ++st) {
      if (metric[st] == kNeg) continue;
      for (int b = 0; b < 2; ++b) {
        int reg = (b << 6) | st;
        int ns = reg >> 1;
        float m = metric[st] + (out[reg][0] ? -s1 : s1) + (out[reg][1] ? -s2 : s2);
        if (m > next[ns]) {
          next[ns] = m;
          from[k][ns] = static_cast<uint8_t>(st & 1);
        }
      }
    }
    metric = next;
  }
  int st = opt.end_state_zero ? 0 : static_cast<int>(std::max_element(metric.begin(), metric.end()) - metric.begin());
  Bits bits(n);
  for (size_t k = n; k-- > 0;) {
    bits[k] = static_cast<uint8_t>((st >> 5) & 1);  // input bit that led into st
    st = ((st << 1) & 63) | from[k][st];
  }
  return bits;
}

}  // namespace ldrn::nav::codecs
