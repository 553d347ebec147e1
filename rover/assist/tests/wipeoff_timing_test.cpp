// WipeoffTiming (assist/wipeoff_timing.hpp): a stream asked for before it came is late by the
// earliest ask; one there first is early by its first ask after arrival; misses are classified.
#include "rover/assist/wipeoff_timing.hpp"

#include <gtest/gtest.h>

namespace ldrn::rover {
namespace {

const gnss::GpsTime kT0 = gnss::GpsTime::from_week_tow(2269, 534600);
constexpr int64_t kMs = 1'000'000;

nav::SymbolStream sbas(double t_off, size_t n) {
  nav::SymbolStreamFields f;
  f.sat = *gnss::SatId::parse("S22");
  f.sig = gnss::signals::kSbasL1;
  f.t_first = kT0 + t_off;
  f.symbol_period_ns = 2'000'000;
  f.kind = nav::SymbolKind::kFused;
  f.symbols.assign(n, 0);
  return *nav::SymbolStream::make(std::move(f));
}

TEST(WipeoffTiming, LateByTheEarliestAskEarlyByTheFirstAskAfterArrival) {
  WipeoffTiming w;
  const auto sat = *gnss::SatId::parse("S22");
  const auto& sig = gnss::signals::kSbasL1;
  // Batch [0, 50 ms): its symbols at 0 and 2 ms asked at wall 100 and 90 ms, before it arrives at 130 ms.
  w.asked(sat, sig, kT0 + 0.002, false, 90 * kMs);
  w.asked(sat, sig, kT0, false, 100 * kMs);
  w.arrived(sbas(0, 25), 130 * kMs);
  // Batch [50, 100 ms) arrives at 140 ms, first asked at 165 ms (then again: not counted twice).
  w.arrived(sbas(0.05, 25), 140 * kMs);
  w.asked(sat, sig, kT0 + 0.05, true, 165 * kMs);
  w.asked(sat, sig, kT0 + 0.052, true, 170 * kMs);
  // A repeat of the first span: not a new stream.
  w.arrived(sbas(0, 25), 200 * kMs);
  // A batch never asked for; a miss ahead of everything held, one in a gap (before a later stream).
  w.arrived(sbas(0.2, 25), 210 * kMs);
  w.asked(sat, sig, kT0 + 0.3, false, 220 * kMs);
  w.asked(sat, sig, kT0 + 0.12, false, 230 * kMs);
  // Another system is not timed.
  w.asked(*gnss::SatId::parse("G05"), gnss::signals::kGpsL1CA, kT0, false, 100 * kMs);
  const auto& s = w.summary();
  EXPECT_EQ(s.streams, 3);
  EXPECT_EQ(s.streams_late, 1);
  EXPECT_EQ(s.streams_early, 1);
  EXPECT_EQ(s.streams_unused(), 1);
  ASSERT_EQ(s.margins_s.size(), 2u);
  EXPECT_NEAR(s.margins_s[0], -0.040, 1e-9);  // asked at 90 ms, arrived at 130 ms
  EXPECT_NEAR(s.margins_s[1], 0.025, 1e-9);
  EXPECT_EQ(s.misses_ahead, 3);  // the first two (nothing held yet) and the one at 300 ms
  EXPECT_EQ(s.misses_gap, 1);
  EXPECT_NEAR(*s.margin_quantile_s(0.5), -0.040, 1e-9);
  EXPECT_NEAR(*s.margin_quantile_s(1.0), 0.025, 1e-9);
  EXPECT_NE(w.summary_line(0.5).find("1 before the receiver first asked"), std::string::npos) << w.summary_line(0.5);
}

}  // namespace
}  // namespace ldrn::rover
