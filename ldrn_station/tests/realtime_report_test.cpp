#include "ldrn_station/pipeline/realtime_report.hpp"

#include <gtest/gtest.h>

namespace ldrn::station {
namespace {

TEST(RealtimeReport, SaysLatencyFactorOverrunsAndShedCounts) {
  source::RealtimeStatus s;
  s.epochs_measured = 3000;
  s.latency_ms_p50 = 2.14;
  s.latency_ms_p99 = 5.26;
  s.latency_ms_max = 9.81;
  s.processing_rtf = 6.23;
  s.overruns = 0;
  s.search_rounds_skipped = 12;
  s.channels_released = 1;
  EXPECT_EQ(realtime_detail(s), "rt: lat 2.1/5.3/9.8 ms, x6.2, ovr 0, shed 12s 1ch");
  s.channel_cap = 9;
  s.searches_paused = true;
  EXPECT_EQ(realtime_detail(s), "rt: lat 2.1/5.3/9.8 ms, x6.2, ovr 0, shed 12s 1ch, cap 9, paused");
}

TEST(RealtimeReport, NotYetMeasuredIsADashAndHugeFiguresStayShort) {
  source::RealtimeStatus s;
  EXPECT_EQ(realtime_detail(s), "rt: lat -/-/- ms, x-, ovr 0, shed 0s 0ch");
  s.latency_ms_p50 = s.latency_ms_p99 = s.latency_ms_max = 1e12;
  s.processing_rtf = 123456.0;
  s.overruns = s.search_rounds_skipped = s.channels_released = INT64_MAX;
  s.channel_cap = 12;
  s.searches_paused = true;
  const auto d = realtime_detail(s);
  EXPECT_LE(d.size(), 80u) << d;
  // with the node's "N epochs, M write errors; " prefix it fits the heartbeat's 127 characters
  EXPECT_LE(d.size() + std::string("4294967295 epochs, 4294967295 write errors; ").size(), 127u);
}

TEST(RealtimeReport, DegradedWhileCappedOrAfterNewOverruns) {
  source::RealtimeStatus s;
  s.overruns = 5;
  EXPECT_FALSE(realtime_degraded(s, 5));
  EXPECT_TRUE(realtime_degraded(s, 4));
  s.channel_cap = 8;
  EXPECT_TRUE(realtime_degraded(s, 5));
}

}  // namespace
}  // namespace ldrn::station
