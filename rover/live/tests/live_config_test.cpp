#include <gtest/gtest.h>

#include "rover/live/live_config.hpp"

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
