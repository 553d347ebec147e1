#include "common/rtcm/bits.hpp"

#include <gtest/gtest.h>

#include <iostream>
#include <random>

namespace ldrn::rtcm {
namespace {

TEST(RtcmBits, BigEndianLayout) {
  BitWriter w;
  w.put_unsigned(0xD, 4);
  w.put_unsigned(0x3, 4);
  w.put_unsigned(0x1, 3);
  EXPECT_EQ(w.size_bits(), 11u);
  ASSERT_EQ(w.bytes().size(), 2u);
  EXPECT_EQ(w.bytes()[0], 0xD3);
  EXPECT_EQ(w.bytes()[1], 0x20);
}

TEST(RtcmBits, SignedAndSignMagnitudeEncodings) {
  BitWriter w;
  w.put_signed(-1, 8);
  w.put_sign_magnitude(-1, 8);
  w.put_sign_magnitude(5, 8);
  EXPECT_EQ(w.bytes()[0], 0xFF);
  EXPECT_EQ(w.bytes()[1], 0x81);
  EXPECT_EQ(w.bytes()[2], 0x05);
  BitReader r(w.bytes(), "test");
  EXPECT_EQ(r.get_signed(8, "a"), -1);
  EXPECT_EQ(r.get_sign_magnitude(8, "b"), -1);
  EXPECT_EQ(r.get_sign_magnitude(8, "c"), 5);
  EXPECT_FALSE(r.error());
}

TEST(RtcmBits, FitChecks) {
  EXPECT_TRUE(fits_unsigned(4095, 12));
  EXPECT_FALSE(fits_unsigned(4096, 12));
  EXPECT_TRUE(fits_signed(-(int64_t{1} << 37), 38));
  EXPECT_FALSE(fits_signed(int64_t{1} << 37, 38));
  EXPECT_TRUE(fits_sign_magnitude(127, 8));
  EXPECT_FALSE(fits_sign_magnitude(-128, 8));
}

TEST(RtcmBits, ReadPastEndNamesContextAndField) {
  const std::vector<uint8_t> b{0xAB};
  BitReader r(b, "rtcm 9999");
  EXPECT_EQ(r.get_unsigned(4, "first"), 0xAu);
  r.get_unsigned(8, "second");
  ASSERT_TRUE(r.error());
  EXPECT_EQ(r.error()->where, "rtcm 9999:second");
  r.get_unsigned(1, "third");
  EXPECT_EQ(r.error()->where, "rtcm 9999:second");  // the first error is kept
}

TEST(RtcmBits, RandomFieldsRoundTrip) {
  const unsigned seed = std::random_device{}();
  std::cout << "seed " << seed << "\n";
  std::mt19937_64 rng(seed);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<std::pair<unsigned, int64_t>> fields;
    BitWriter w;
    for (int i = 0; i < 20; ++i) {
      const unsigned n = 2 + static_cast<unsigned>(rng() % 62);
      const int64_t max_mag = (int64_t{1} << (n - 1)) - 1;
      const int64_t v = static_cast<int64_t>(rng() % static_cast<uint64_t>(max_mag + 1)) *
                        ((rng() & 1) ? -1 : 1);
      fields.emplace_back(n, v);
      if (i % 2) w.put_signed(v, n); else w.put_sign_magnitude(v, n);
    }
    BitReader r(w.bytes(), "test");
    for (std::size_t i = 0; i < fields.size(); ++i) {
      const auto [n, v] = fields[i];
      const int64_t got = (i % 2) ? r.get_signed(n, "f") : r.get_sign_magnitude(n, "f");
      ASSERT_EQ(got, v) << "seed " << seed << " trial " << trial << " field " << i;
    }
    EXPECT_FALSE(r.error());
  }
}

}  // namespace
}  // namespace ldrn::rtcm
