#include "rover/config/rtk_config.hpp"

#include <gtest/gtest.h>

namespace ldrn::rover {
namespace {

TEST(RtkConfig, DefaultsAreThePapersValues) {
  auto o = parse_rtk_options("", "x", {});
  ASSERT_TRUE(o) << o.error().message();
  EXPECT_DOUBLE_EQ(o->cn0_min_dbhz, 37.5);
  EXPECT_DOUBLE_EQ(o->lock_stat_min, 0.5);
  EXPECT_DOUBLE_EQ(o->elevation_min_deg, 15.0);
  EXPECT_DOUBLE_EQ(o->sigma_code_m, 0.9);
  EXPECT_DOUBLE_EQ(o->sigma_phase_m, 0.004);
  EXPECT_DOUBLE_EQ(o->vel_noise_h_mps, 0.4);
  EXPECT_DOUBLE_EQ(o->vel_noise_v_mps, 0.06);
  EXPECT_DOUBLE_EQ(o->nis_threshold, 2.0);
  EXPECT_EQ(o->exclusion_depth, 8);
  EXPECT_DOUBLE_EQ(o->pf_bar, 0.001);
}

TEST(RtkConfig, ReadsTomlAndOverrides) {
  auto o = parse_rtk_options("[rtk]\nuse_sbas_l1 = false\nexclusion_depth = 0\nweighting = \"rtklib\"\n", "c.toml",
                             {"rtk.cn0_min_dbhz=40", "elevation_min_deg=10.5", "antex_file=/x/y.atx"});
  ASSERT_TRUE(o) << o.error().message();
  EXPECT_FALSE(o->use_sbas_l1);
  EXPECT_EQ(o->exclusion_depth, 0);
  EXPECT_EQ(o->weighting, rtk::ElevationWeighting::kRtklib);
  EXPECT_DOUBLE_EQ(o->cn0_min_dbhz, 40.0);
  EXPECT_DOUBLE_EQ(o->elevation_min_deg, 10.5);
  EXPECT_EQ(o->antex_file, "/x/y.atx");
}

TEST(RtkConfig, UnknownKeyNamesFileLineAndKey) {
  auto o = parse_rtk_options("[rtk]\ncn0_min_dbhz = 30\ncn0_mni = 3\n", "c.toml", {});
  ASSERT_FALSE(o);
  EXPECT_NE(o.error().message().find("c.toml:3"), std::string::npos) << o.error().message();
  EXPECT_NE(o.error().message().find("cn0_mni"), std::string::npos);
  EXPECT_FALSE(parse_rtk_options("[rkt]\n", "c.toml", {}));
  EXPECT_FALSE(parse_rtk_options("", "c.toml", {"nope=1"}));
}

TEST(RtkConfig, WrongTypeAndRangeAreErrorsNotClamped) {
  auto t = parse_rtk_options("[rtk]\nexclusion_depth = \"eight\"\n", "c.toml", {});
  ASSERT_FALSE(t);
  EXPECT_NE(t.error().message().find("exclusion_depth"), std::string::npos);
  auto r = parse_rtk_options("[rtk]\nelevation_min_deg = 95\n", "c.toml", {});
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message().find("elevation_min_deg"), std::string::npos);
  EXPECT_FALSE(parse_rtk_options("", "c", {"pf_bar=0"}));
  EXPECT_FALSE(parse_rtk_options("[rtk]\ncn0_min_dbhz = \n", "c.toml", {}));  // TOML syntax error
}

TEST(RtkConfig, DumpRoundTrips) {
  rtk::RtkOptions o;
  o.exclusion_depth = 3;
  o.use_galileo_e1 = false;
  o.weighting = rtk::ElevationWeighting::kNone;
  auto back = parse_rtk_options(dump_toml(o), "dump", {});
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_EQ(back->exclusion_depth, 3);
  EXPECT_FALSE(back->use_galileo_e1);
  EXPECT_EQ(back->weighting, rtk::ElevationWeighting::kNone);
}

// Beyond the paper: the float-level code w-test is off by default (the paper's engine) and
// set like every other key; negative thresholds are errors.
TEST(RtkConfig, FloatWTestDefaultAndConfigurable) {
  auto d = parse_rtk_options("", "x", {});
  ASSERT_TRUE(d) << d.error().message();
  EXPECT_DOUBLE_EQ(d->float_wtest_max, 4.0);
  EXPECT_EQ(d->float_wtest_exclusion_max, 3);
  auto t = parse_rtk_options("[rtk]\nfloat_wtest_max = 0\n", "c.toml", {});  // the paper's engine
  ASSERT_TRUE(t) << t.error().message();
  EXPECT_DOUBLE_EQ(t->float_wtest_max, 0.0);
  auto o = parse_rtk_options("", "x", {"float_wtest_max=3.5"});
  ASSERT_TRUE(o) << o.error().message();
  EXPECT_DOUBLE_EQ(o->float_wtest_max, 3.5);
  auto bad = parse_rtk_options("[rtk]\nfloat_wtest_max = -1.0\n", "c.toml", {});
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message().find("float_wtest_max"), std::string::npos) << bad.error().message();
  rtk::RtkOptions r;
  r.float_wtest_max = 4.5;
  auto back = parse_rtk_options(dump_toml(r), "dump", {});
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_DOUBLE_EQ(back->float_wtest_max, 4.5);
  EXPECT_NE(dump_toml(rtk::RtkOptions{}).find("float_wtest_max = 4"), std::string::npos);
}

}  // namespace
}  // namespace ldrn::rover
