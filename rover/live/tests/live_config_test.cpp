#include <gtest/gtest.h>

#include "rover/live/live_config.hpp"

#include <filesystem>
#include <fstream>

#include "common/sdr/config/receiver_config.hpp"

namespace ldrn::rover {
namespace {

TEST(LiveConfig, LiveAndRtkTables) {
  auto o = parse_live_options(R"(
[live]
rover_id = "car7"
approx_ecef_m = [-3817680.0, 3562839.0, 3650159.0]
station_silent_s = 0.5
request_period_s = 2
start_timeout_s = 5
base_wait_ms = 20
assist_candidates = 3
[dds]
domain_id = 9
[rtk]
elevation_min_deg = 10.0
)", "r.toml");
  ASSERT_TRUE(o.ok()) << o.error().message();
  EXPECT_EQ(o->rover_id, "car7");
  EXPECT_EQ(o->domain_id, 9u);
  EXPECT_DOUBLE_EQ(o->rtk.elevation_min_deg, 10.0);
  EXPECT_EQ(o->base_wait_ms, 20);
  EXPECT_EQ(o->assist_candidates, 3);
  EXPECT_EQ(parse_live_options("", "r.toml")->assist_candidates, 2);
}

// `ldrn_rover live --profile paper` passes the profile as an override; a file may name it too.
// The rover's receiver: the paper's (wipeoff, vector, adaptive B_θ) with the assisted anchor and
// hot re-acquisition, unless its file says otherwise; the station's defaults (ReceiverOptions{})
// keep all of them off.
TEST(LiveConfig, RoverReceiverDefaults) {
  const sdr::ReceiverOptions station;
  EXPECT_FALSE(station.reacquisition.enabled);
  EXPECT_FALSE(station.assisted_anchor.enabled);
  EXPECT_FALSE(station.wipeoff.enabled);
  EXPECT_FALSE(station.vector);
  EXPECT_FALSE(station.channel.carrier_adaptive);
  auto d = sdr::receiver_options("", {}, rover_receiver_defaults());
  ASSERT_TRUE(d.ok()) << d.error().message();
  EXPECT_TRUE(d->reacquisition.enabled);
  EXPECT_TRUE(d->assisted_anchor.enabled);
  EXPECT_TRUE(d->wipeoff.enabled);
  EXPECT_TRUE(d->wipeoff.own_decisions);
  EXPECT_TRUE(d->vector);
  EXPECT_TRUE(d->channel.carrier_adaptive);
  const auto path = (std::filesystem::temp_directory_path() / "ldrn_rover_receiver_defaults_test.toml").string();
  std::ofstream(path) << "vector = false\n[reacquisition]\nenabled = false\n[wipeoff]\nenabled = false\n";
  auto f = sdr::receiver_options(path, {}, rover_receiver_defaults());
  std::filesystem::remove(path);
  ASSERT_TRUE(f.ok()) << f.error().message();
  EXPECT_FALSE(f->reacquisition.enabled);
  EXPECT_FALSE(f->wipeoff.enabled);
  EXPECT_FALSE(f->vector);
  EXPECT_TRUE(f->assisted_anchor.enabled);
  EXPECT_TRUE(f->channel.carrier_adaptive);
}

TEST(LiveConfig, RtkProfile) {
  auto o = parse_live_options("[rtk]\ncn0_min_dbhz = 35\n", "r.toml", {"profile=paper"});
  ASSERT_TRUE(o.ok()) << o.error().message();
  EXPECT_DOUBLE_EQ(o->rtk.float_wtest_max, 0.0);
  EXPECT_EQ(o->rtk.min_ambiguities_to_fix, 1);
  EXPECT_DOUBLE_EQ(o->rtk.cn0_min_dbhz, 35.0);
  auto f = parse_live_options("[rtk]\nprofile = \"paper\"\n", "r.toml");
  ASSERT_TRUE(f.ok()) << f.error().message();
  EXPECT_DOUBLE_EQ(f->rtk.fix_q1_per_dim_max, 0.0);
  EXPECT_FALSE(parse_live_options("", "r.toml", {"profile=nope"}).ok());
}

TEST(LiveConfig, Rejects) {
  EXPECT_FALSE(parse_live_options("[live]\nspeed = 3\n", "r.toml").ok());
  EXPECT_FALSE(parse_live_options("[rtk]\nno_such_key = 3\n", "r.toml").ok());
  EXPECT_FALSE(parse_live_options("[live]\nstation_silent_s = 100\n", "r.toml").ok());
  EXPECT_FALSE(parse_live_options("[live]\nrover_id = \"\"\n", "r.toml").ok());
  EXPECT_FALSE(parse_live_options("[live]\nassist_candidates = 9\n", "r.toml").ok());
  EXPECT_FALSE(parse_live_options("[live]\nassist_candidates = -1\n", "r.toml").ok());
}

}  // namespace
}  // namespace ldrn::rover
