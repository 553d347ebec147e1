#include "common/rtcm/crc24q.hpp"

#include <gtest/gtest.h>

#include <string_view>
#include <vector>

namespace ldrn::rtcm {
namespace {

std::vector<uint8_t> ascii(std::string_view s) { return {s.begin(), s.end()}; }

TEST(Crc24q, PublishedCheckValue) { EXPECT_EQ(crc24q(ascii("123456789")), 0xCDE703u); }

TEST(Crc24q, EmptyInputIsZero) { EXPECT_EQ(crc24q({}), 0u); }

TEST(Crc24q, AppendingTheCrcGivesZero) {
  auto b = ascii("station stream");
  const uint32_t c = crc24q(b);
  b.push_back(static_cast<uint8_t>(c >> 16));
  b.push_back(static_cast<uint8_t>(c >> 8));
  b.push_back(static_cast<uint8_t>(c));
  EXPECT_EQ(crc24q(b), 0u);
}

}  // namespace
}  // namespace ldrn::rtcm
