// The station's receiver source (ldrn_station/frontend/receiver_source.hpp): its errors and its
// strict-real-time counters on a paced source. The run on simulated IF through a pipe, and a
// paced run long enough for epochs (latency to publication), are in receiver_ephemeris_test.cpp
// (slow).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "ldrn_station/frontend/receiver_source.hpp"
#include "tests/receiver/receiver_sim_util.hpp"

namespace ldrn::receiver_test {
namespace {

TEST(StationReceiverSource, NeedsTheStationPosition) {
  station::ReceiverSourceOptions o;
  o.streams.push_back(sdr::sigmf_stream("/nonexistent.sigmf-meta"));
  auto s = station::ReceiverSource::open(o);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message().find("position"), std::string::npos) << s.error().message();
}

TEST(StationReceiverSource, NamesAMissingRecording) {
  station::ReceiverSourceOptions o;
  o.receiver.position_ecef_m = station();
  o.streams.push_back(sdr::sigmf_stream("/nonexistent.sigmf-meta"));
  auto s = station::ReceiverSource::open(o);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message().find("/nonexistent.sigmf-meta"), std::string::npos) << s.error().message();
}

// duration_s of the default sky's IF (ci8, kFs) in a headerless file; its stream spec.
sdr::StreamSpec write_if(const std::string& name, double duration_s) {
  const auto path = std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()) + ".ci8");
  StationIf sky(bundled_nav_cached(), duration_s, 3);
  std::ofstream f(path, std::ios::binary);
  std::vector<int8_t> iq;
  for (int ms = 0; ms < static_cast<int>(duration_s * 1000); ++ms) {
    sky.gen.next_block(iq);
    f.write(reinterpret_cast<const char*>(iq.data()), static_cast<std::streamsize>(iq.size()));
  }
  sdr::StreamSpec sp;
  sp.kind = sdr::StreamKind::kRawFile;
  sp.path = path.string();
  sp.type = sdr::io::SampleType::kCi8;
  sp.sample_rate_hz = kFs;
  sp.center_frequency_hz = gnss::kFreqL1_hz;
  sp.start_time = kStart;
  return sp;
}

TEST(StationReceiverSource, AnUnpacedSourceHasNoRealtimeStatus) {
  station::ReceiverSourceOptions o;
  o.receiver.position_ecef_m = station();
  o.streams.push_back(write_if("ldrn_rs_unpaced", 0.1));
  auto src = station::ReceiverSource::open(o);
  ASSERT_TRUE(src.ok()) << src.error().message();
  while (true) {
    auto e = (*src)->next();
    ASSERT_TRUE(e.ok());
    if (!*e) break;
  }
  EXPECT_FALSE((*src)->realtime_status());
  std::filesystem::remove(o.streams.front().path);
}

// Paced 100 times faster than the samples arrive, the receiver cannot keep up: the source counts
// the overruns, sheds (searches paused: search rounds skipped) and says its processing factor.
// Each figure comes from the source's own monitor: zero or absent if it were not wired.
TEST(StationReceiverSource, PacedBeyondItsSpeedCountsOverrunsShedWorkAndItsFactor) {
  station::ReceiverSourceOptions o;
  o.receiver.position_ecef_m = station();
  o.realtime = true;
  o.realtime_speed = 100.0;
  o.streams.push_back(write_if("ldrn_rs_paced", 0.5));
  auto src = station::ReceiverSource::open(o);
  ASSERT_TRUE(src.ok()) << src.error().message();
  while (true) {
    auto e = (*src)->next();
    ASSERT_TRUE(e.ok());
    if (!*e) break;
  }
  const auto rt = (*src)->realtime_status();
  ASSERT_TRUE(rt);
  EXPECT_GT(rt->overruns, 0);
  EXPECT_GT(rt->search_rounds_skipped, 0);
  ASSERT_TRUE(rt->processing_rtf);
  EXPECT_GT(*rt->processing_rtf, 0.0);
  EXPECT_LT(*rt->processing_rtf, 100.0);  // it fell behind a source at 100x
  EXPECT_EQ(rt->epochs_measured, 0);      // 0.5 s: no epoch yet (no transmit time)
  // Behind by its own processing (10x too slow for the pace): the overruns are ours, and the
  // causes add up (the steady clock knows the thread's CPU time).
  ASSERT_TRUE(rt->overrun_causes);
  EXPECT_EQ(rt->overrun_causes->ours + rt->overrun_causes->source + rt->overrun_causes->platform, rt->overruns);
  EXPECT_GT(rt->overrun_causes->ours, rt->overruns / 2);
  const auto lines = (*src)->summary_lines(0);
  EXPECT_TRUE(std::any_of(lines.begin(), lines.end(), [](const std::string& l) { return l.find("rt: lat") != std::string::npos; }));
  EXPECT_TRUE(std::any_of(lines.begin(), lines.end(), [](const std::string& l) { return l.find("overruns by cause") != std::string::npos; }));
  std::filesystem::remove(o.streams.front().path);
}

}  // namespace
}  // namespace ldrn::receiver_test
