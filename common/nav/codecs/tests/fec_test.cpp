#include <gtest/gtest.h>

#include <random>

#include "common/nav/codecs/fec.hpp"

namespace ldrn::nav::codecs {
namespace {

TEST(Crc24q, KnownValueAndZero) {
  Bits zero(100, 0);
  EXPECT_EQ(crc24q(zero, 0, 100), 0u);
  // "123456789" as bits: CRC-24Q check value 0xCDE703.
  Bits b;
  for (char ch : std::string("123456789"))
    for (int i = 7; i >= 0; --i) b.push_back(static_cast<uint8_t>((ch >> i) & 1));
  EXPECT_EQ(crc24q(b, 0, b.size()), 0xCDE703u);
}

TEST(ConvCode, KnownImpulseResponse) {
  ConvEncoder enc;
  Bits in(7, 0);
  in[0] = 1;
  Bits out = enc.encode(in);
  // G1 = 1111001, G2 = 1011011 read from the current input back to D6
  const uint8_t g1[7] = {1, 1, 1, 1, 0, 0, 1}, g2[7] = {1, 0, 1, 1, 0, 1, 1};
  for (int k = 0; k < 7; ++k) {
    EXPECT_EQ(out[2 * k], g1[k]) << k;
    EXPECT_EQ(out[2 * k + 1], g2[k]) << k;
  }
}

class ViterbiProperty : public ::testing::TestWithParam<bool> {};

TEST_P(ViterbiProperty, CorrectsScatteredErrors) {
  const uint64_t seed = 20261212;
  std::mt19937_64 rng(seed);
  SCOPED_TRACE(::testing::Message() << "seed " << seed);
  for (int trial = 0; trial < 20; ++trial) {
    Bits in(400);
    for (auto& b : in) b = static_cast<uint8_t>(rng() & 1);
    for (int i = 0; i < 6; ++i) in[in.size() - 1 - static_cast<size_t>(i)] = 0;
    ConvEncoder enc(GetParam());
    Bits sym = enc.encode(in);
    // flip one symbol in every 20 (scattered)
    for (size_t i = rng() % 20; i < sym.size(); i += 20) sym[i] ^= 1u;
    ViterbiOptions o;
    o.invert_g2 = GetParam();
    o.start_state_zero = true;
    o.end_state_zero = true;
    EXPECT_EQ(viterbi_decode(to_soft(sym), o), in) << "trial " << trial;
    o.start_state_zero = o.end_state_zero = false;
    Bits dec = viterbi_decode(to_soft(sym), o);
    // unknown start/end: everything except the last few bits must be right
    EXPECT_TRUE(std::equal(in.begin(), in.end() - 8, dec.begin())) << "trial " << trial;
  }
}
INSTANTIATE_TEST_SUITE_P(G2, ViterbiProperty, ::testing::Values(false, true));

TEST(Viterbi, BurstOfErrorsIsNotSilentlyCorrect) {
  Bits in(100, 0);
  in[50] = 1;
  ConvEncoder enc;
  Bits sym = enc.encode(in);
  for (size_t i = 90; i < 110; ++i) sym[i] ^= 1u;  // a 20-symbol burst defeats the code
  ViterbiOptions o;
  EXPECT_NE(viterbi_decode(to_soft(sym), o), in);
}

}  // namespace
}  // namespace ldrn::nav::codecs
