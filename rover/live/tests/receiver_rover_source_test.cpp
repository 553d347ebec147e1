// ReceiverRoverSource (live/receiver_rover_source.hpp): what it refuses and what it names. The
// run on IF over DDS, end to end, is tests/dds/rover_receiver_test.cpp.
#include "rover/live/receiver_rover_source.hpp"

#include <gtest/gtest.h>

#include "rover/live/live_config.hpp"

namespace ldrn::rover {
namespace {

TEST(ReceiverRoverSource, TheRoverSolvesItsOwnPosition) {
  ReceiverRoverSourceOptions o;
  o.receiver.streams.push_back(sdr::sigmf_stream("/nonexistent.sigmf-meta"));
  o.receiver.receiver.position_ecef_m = gnss::Vec3(-3.9e6, 3.3e6, 3.7e6);
  auto s = ReceiverRoverSource::open(o);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message().find("solves its own"), std::string::npos) << s.error().message();
}

TEST(ReceiverRoverSource, NamesAMissingRecording) {
  ReceiverRoverSourceOptions o;
  o.receiver.streams.push_back(sdr::sigmf_stream("/nonexistent.sigmf-meta"));
  auto s = ReceiverRoverSource::open(o);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message().find("/nonexistent.sigmf-meta"), std::string::npos) << s.error().message();
}

TEST(ReceiverRoverSource, TheWipeoffCallSiteSaysWhetherTheReceiverTookTheSource) {
  // The receiver takes the source (Receiver::set_wipeoff_source); null detaches it.
  auto rx = sdr::Receiver::create({sdr::BandConfig{}}, sdr::ReceiverOptions{});
  ASSERT_TRUE(rx.ok()) << rx.error().message();
  EXPECT_TRUE(attach_wipeoff_source(**rx, nullptr));
}

TEST(LiveConfig, SourceTableForTheReceiver) {
  auto o = parse_live_options(R"(
[source]
kind = "pipe"
paths = ["rover_l1.fifo", "rover_l2.fifo"]
datatype = "ci8"
sample_rate_hz = 2.1e6
start_gpst = "2269:534560"
realtime = false
receiver_config = "receiver.toml"
)", "/cfg/r.toml");
  ASSERT_TRUE(o.ok()) << o.error().message();
  EXPECT_TRUE(o->receiver_source());
  EXPECT_EQ(o->streams.paths.at(0), "/cfg/rover_l1.fifo");
  EXPECT_EQ(o->receiver_config, "/cfg/receiver.toml");
  auto specs = source::stream_specs(o->streams);
  ASSERT_TRUE(specs.ok()) << specs.error().message();
  ASSERT_EQ(specs->size(), 2u);
  EXPECT_EQ((*specs)[0].kind, sdr::StreamKind::kPipe);
  EXPECT_DOUBLE_EQ((*specs)[0].center_frequency_hz, 1575.42e6);
  EXPECT_DOUBLE_EQ((*specs)[1].center_frequency_hz, 1227.60e6);
  EXPECT_EQ((*specs)[1].path, "/cfg/rover_l2.fifo");
  ASSERT_TRUE((*specs)[0].start_time);
  // RINEX replay stays the default.
  auto d = parse_live_options("", "r.toml");
  ASSERT_TRUE(d.ok());
  EXPECT_FALSE(d->receiver_source());
}

// The documented example (deploy/network/config/rover.toml) is a valid config: RINEX replay.
TEST(LiveConfig, TheExampleConfigIsValid) {
  auto o = load_live_options("deploy/network/config/rover.toml");
  ASSERT_TRUE(o.ok()) << o.error().message();
  EXPECT_FALSE(o->receiver_source());
  EXPECT_EQ(o->rover_id, "rover");
}

TEST(LiveConfig, SourceTableRejects) {
  const auto bad = [](const std::string& t) {
    auto o = parse_live_options(t, "r.toml");
    return o.ok() ? std::string() : o.error().message();
  };
  EXPECT_NE(bad("[source]\nkind = \"usb\"\n").find("source.kind"), std::string::npos);
  EXPECT_NE(bad("[source]\nkind = \"pipe\"\nsample_rate_hz = 2e6\n").find("source.paths"), std::string::npos);
  EXPECT_NE(bad("[source]\nkind = \"pipe\"\npaths = [\"a\"]\n").find("source.sample_rate_hz"), std::string::npos);
  EXPECT_NE(bad("[source]\nkind = \"tcp\"\nsample_rate_hz = 2e6\n").find("source.host"), std::string::npos);
  EXPECT_NE(bad("[source]\nkind = \"pipe\"\npaths = [\"a\"]\nsample_rate_hz = 2e6\ndatatype = \"u8\"\n").find("source.datatype"),
            std::string::npos);
  EXPECT_NE(bad("[source]\nkind = \"pipe\"\npaths = [\"a\"]\nsample_rate_hz = 2e6\nstart_gpst = \"x\"\n").find("source.start_gpst"),
            std::string::npos);
  EXPECT_NE(bad("[source]\nno_such_key = 1\n").find("no_such_key"), std::string::npos);
}

}  // namespace
}  // namespace ldrn::rover
