// The DDS fuzzer's check (proto/fuzz/dds_fuzz_body.hpp) outside libFuzzer: every seed is a valid
// sample and a fixed point of from_wire/to_wire, cut or corrupted seeds are refused without a
// property failing, and the fuzzer's reproducers (tests/data/dds_fuzz_regressions/, if any) pass.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "proto/fuzz/dds_fuzz_body.hpp"

namespace ldrn::proto {
namespace {

TEST(DdsFuzz, SeedsCoverEveryTypeAndPass) {
  const auto seeds = dds_fuzz_seeds();
  std::vector<int> per_type(kNumDdsFuzzTypes, 0);
  for (const auto& s : seeds) {
    ASSERT_GE(s.bytes.size(), 2u);
    ++per_type[s.bytes[0]];
    const auto r = dds_fuzz_check(s.bytes);
    EXPECT_FALSE(r.has_value()) << s.name << ": " << *r;
  }
  for (size_t t = 0; t < kNumDdsFuzzTypes; ++t) EXPECT_GE(per_type[t], 2) << kDdsFuzzTypes[t];
}

TEST(DdsFuzz, TruncatedAndFlippedSamplesKeepTheProperties) {
  for (const auto& s : dds_fuzz_seeds()) {
    for (size_t n = 2; n < s.bytes.size(); n += 3) {
      const std::vector<uint8_t> cut(s.bytes.begin(), s.bytes.begin() + static_cast<std::ptrdiff_t>(n));
      const auto r = dds_fuzz_check(cut);
      ASSERT_FALSE(r.has_value()) << s.name << " cut to " << n << ": " << *r;
    }
    for (size_t i = 2; i < s.bytes.size(); ++i)
      for (int b = 0; b < 8; ++b) {
        auto f = s.bytes;
        f[i] ^= static_cast<uint8_t>(1u << b);
        const auto r = dds_fuzz_check(f);
        ASSERT_FALSE(r.has_value()) << s.name << " byte " << i << " bit " << b << ": " << *r;
      }
  }
}

TEST(DdsFuzz, Regressions) {
  const std::filesystem::path dir = "proto/tests/data/dds_fuzz_regressions";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "no reproducers in " << dir;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    std::ifstream f(e.path(), std::ios::binary);
    const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    const auto r = dds_fuzz_check(bytes);
    EXPECT_FALSE(r.has_value()) << e.path() << ": " << *r;
  }
}

}  // namespace
}  // namespace ldrn::proto
