#include "tools/ldrn_receiver/load_shedding.hpp"

#include <gtest/gtest.h>

namespace ldrn::receiver_app {
namespace {

TEST(LoadShedding, KeepingUpShedsNothing) {
  LoadShedder s({});
  for (int k = 0; k < 1000; ++k) {
    const auto r = s.update(k * 0.002, 0.001, 1.0, 12);
    EXPECT_FALSE(r.searches_paused);
    EXPECT_FALSE(r.channel_cap);
  }
  EXPECT_EQ(s.stats().pause_events, 0);
}

TEST(LoadShedding, SearchesPauseAboveThePauseLagAndResumeBelowTheResumeLag) {
  LoadSheddingOptions o;
  LoadShedder s(o);
  EXPECT_FALSE(s.update(0.0, 0.004, 1.0, 12).searches_paused);
  EXPECT_TRUE(s.update(0.1, 0.006, 1.0, 12).searches_paused);
  EXPECT_TRUE(s.update(0.2, 0.003, 1.0, 12).searches_paused);  // between the thresholds: still paused
  EXPECT_FALSE(s.update(0.3, 0.001, 1.0, 12).searches_paused);
  EXPECT_FALSE(s.current().channel_cap);  // a short backlog costs no channel
  EXPECT_EQ(s.stats().pause_events, 1);
  EXPECT_NEAR(s.stats().searches_paused_s, 0.2, 1e-12);
  s.update(1.0, 0.01, 1.0, 12);
  EXPECT_NEAR(s.searches_paused_s(1.5), 0.7, 1e-12);  // a running pause counts too
}

TEST(LoadShedding, FarBehindCapsChannelsOneStepAtATimeDownToTheMinimum) {
  LoadSheddingOptions o;
  LoadShedder s(o);
  auto r = s.update(0.0, 0.2, 1.0, 12);
  EXPECT_TRUE(r.searches_paused);
  ASSERT_TRUE(r.channel_cap);
  EXPECT_EQ(*r.channel_cap, 11);
  r = s.update(0.2, 0.3, 1.0, 11);  // within cap_step_s: no further step
  EXPECT_EQ(*r.channel_cap, 11);
  double t = 0.6;
  for (int k = 0; k < 20; ++k, t += o.cap_step_s) r = s.update(t, 0.5, 1.0, *r.channel_cap);
  EXPECT_EQ(*r.channel_cap, o.min_channels);
  EXPECT_EQ(s.stats().lowest_cap, o.min_channels);
  EXPECT_EQ(s.stats().cap_steps, 12 - o.min_channels);
  EXPECT_EQ(s.stats().pause_events, 1);
  EXPECT_DOUBLE_EQ(s.stats().max_lag_s, 0.5);
}

TEST(LoadShedding, ABacklogWithIdleTimeIsSchedulingAndShedsNoChannel) {
  LoadShedder s({});
  for (int k = 0; k < 100; ++k) s.update(k * 0.1, 0.3, 0.4, 12);  // behind, yet idle 60 % of the time
  EXPECT_FALSE(s.current().channel_cap);
  EXPECT_TRUE(s.current().searches_paused);
  s.update(10.0, 0.3, 0.95, 12);
  EXPECT_EQ(s.current().channel_cap, 11);
}

TEST(LoadShedding, NoChannelIsShedWithMinChannelsOrFewerRunning) {
  LoadSheddingOptions o;
  LoadShedder s(o);
  for (int k = 0; k < 10; ++k) s.update(k * 1.0, 0.5, 1.0, o.min_channels);  // e.g. a start-up backlog
  EXPECT_FALSE(s.current().channel_cap);
  EXPECT_TRUE(s.current().searches_paused);
  s.update(10.0, 0.5, 1.0, o.min_channels + 2);
  EXPECT_EQ(s.current().channel_cap, o.min_channels + 1);
}

TEST(LoadShedding, TheCapRisesOneStepPerCalmHoldAndIsLiftedAtTheConfiguredChannels) {
  LoadSheddingOptions o;
  o.max_channels = 12;
  LoadShedder s(o);
  s.update(0.0, 0.2, 1.0, 12);
  s.update(0.5, 0.2, 1.0, 11);
  ASSERT_EQ(s.current().channel_cap, 10);
  const double t = 1.0;
  s.update(t, 0.001, 1.0, 10);
  EXPECT_FALSE(s.current().searches_paused);
  s.update(t + o.recover_hold_s - 0.1, 0.001, 1.0, 10);
  EXPECT_EQ(s.current().channel_cap, 10);  // not calm long enough
  s.update(t + o.recover_hold_s, 0.001, 1.0, 10);
  EXPECT_EQ(s.current().channel_cap, 11);
  s.update(t + o.recover_hold_s + 1, 0.03, 1.0, 11);  // a lag above recover_lag_s restarts the hold
  s.update(t + o.recover_hold_s + 2, 0.001, 1.0, 11);
  s.update(t + 2 * o.recover_hold_s + 1, 0.001, 1.0, 11);
  EXPECT_EQ(s.current().channel_cap, 11);
  s.update(t + 2 * o.recover_hold_s + 2, 0.001, 1.0, 11);
  EXPECT_FALSE(s.current().channel_cap);  // 11 + 1 = the configured 12: lifted
}

}  // namespace
}  // namespace ldrn::receiver_app
