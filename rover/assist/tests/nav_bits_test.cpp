#include "rover/assist/nav_bits.hpp"

#include <gtest/gtest.h>

namespace ldrn::rover {
namespace {

const gnss::GpsTime kT0 = gnss::GpsTime::from_week_tow(2269, 534600);

proto::BitStreamMsg stream(double t_off, uint32_t period_ns, size_t n, uint8_t salt) {
  proto::BitStreamMsg m;
  m.source_id = "server";
  m.sat = *gnss::SatId::parse("S23");
  m.sig = gnss::signals::kSbasL1;
  m.t_first = kT0 + t_off;
  m.symbol_period_ns = period_ns;
  m.kind = proto::BitKind::kFused;
  for (size_t i = 0; i < n; ++i) m.symbols.push_back(static_cast<uint8_t>(((i * 5) ^ salt) & 1u));
  return m;
}

TEST(NavBitStore, SymbolAtFindsTheCoveringSpan) {
  NavBitStore s(10.0);
  s.add(stream(0, 2'000'000, 500, 0));
  s.add(stream(1, 2'000'000, 500, 1));
  const auto a = stream(0, 2'000'000, 500, 0), b = stream(1, 2'000'000, 500, 1);
  EXPECT_EQ(s.symbol_at(a.sat, a.sig, kT0 + 0.0011), a.symbols[0]);
  EXPECT_EQ(s.symbol_at(a.sat, a.sig, kT0 + 0.0031), a.symbols[1]);
  EXPECT_EQ(s.symbol_at(a.sat, a.sig, kT0 + 1.9991), b.symbols[499]);
  EXPECT_FALSE(s.symbol_at(a.sat, a.sig, kT0 + 2.0001));   // beyond the last span
  EXPECT_FALSE(s.symbol_at(a.sat, a.sig, kT0 - 0.0001));   // before the first
  EXPECT_FALSE(s.symbol_at(*gnss::SatId::parse("S30"), a.sig, kT0 + 0.5));
  // Replacing a span.
  s.add(stream(1, 2'000'000, 500, 0));
  EXPECT_EQ(s.streams(), 2u);
  EXPECT_EQ(s.symbol_at(a.sat, a.sig, kT0 + 1.0011), stream(1, 2'000'000, 500, 0).symbols[0]);
  s.prune(kT0 + 11.5);  // the first span ended at 1 s: 10.5 s ago
  EXPECT_EQ(s.streams(), 1u);
  EXPECT_FALSE(s.symbol_at(a.sat, a.sig, kT0 + 0.5));
}

TEST(NavBitStore, StreamsBecomeSymbolLogLines) {
  auto sub = stream(6, 20'000'000, 300, 0);  // an LNAV subframe: 6 lines of 50
  sub.sat = *gnss::SatId::parse("G05");
  sub.sig = gnss::signals::kGpsL1CA;
  auto l = symbol_log_lines(sub);
  ASSERT_TRUE(l.ok()) << l.error().message();
  ASSERT_EQ(l->size(), 6u);
  EXPECT_EQ((*l)[5].t, kT0 + 11.0);
  EXPECT_EQ((*l)[5].symbols.size(), 50u);
  EXPECT_EQ((*l)[5].symbols[49], sub.symbols[299]);
  EXPECT_FALSE(symbol_log_lines(stream(0.5, 2'000'000, 500, 0)).ok());   // not on a second
  EXPECT_FALSE(symbol_log_lines(stream(0, 2'000'000, 499, 0)).ok());     // not whole seconds
  EXPECT_FALSE(symbol_log_lines(stream(0, 3'000'000, 333, 0)).ok());     // not 1/N s
}

}  // namespace
}  // namespace ldrn::rover
