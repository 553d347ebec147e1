#pragma once
// CRC-24Q and the rate-1/2, constraint-length-7 convolutional code shared by SBAS (RTCA DO-229
// A.4.3), Galileo I/NAV (OS SIS ICD 4.1.4) and GPS CNAV (IS-GPS-200 3.3.3.1.1):
// generators G1 = 171, G2 = 133 (octal), MSB of the generator = current input bit; for each input
// bit the G1 symbol is sent first, then G2 (Galileo inverts G2: invert_g2).
// Soft symbols: a positive value means symbol bit 0 (level +1), negative bit 1; magnitude = confidence.
#include <cstdint>
#include <vector>

#include "common/nav/codecs/bits.hpp"

namespace ldrn::nav::codecs {

// CRC-24Q (polynomial 0x1864CFB, init 0, no final xor) over bits[off, off+n).
uint32_t crc24q(const Bits& bits, size_t off, size_t n);

class ConvEncoder {
 public:
  explicit ConvEncoder(bool invert_g2 = false) : invert_g2_(invert_g2) {}
  // Appends the two symbols of one input bit to out.
  void push(uint8_t bit, Bits& out);
  Bits encode(const Bits& in);  // continues from the current state
  void reset() { state_ = 0; }
  int state() const { return state_; }

 private:
  int state_ = 0;  // last six input bits, most recent in bit 5
  bool invert_g2_;
};

struct ViterbiOptions {
  bool invert_g2 = false;
  bool start_state_zero = false;  // encoder known to start in state 0 (else any state)
  bool end_state_zero = false;    // block terminated by six zero tail bits
};
// Maximum-likelihood decoding of soft symbols (pairs G1, G2) into soft.size()/2 bits.
Bits viterbi_decode(const std::vector<float>& soft, const ViterbiOptions& opt);
// Hard symbols (0/1) to soft (+1/-1).
std::vector<float> to_soft(const Bits& symbols);

}  // namespace ldrn::nav::codecs
