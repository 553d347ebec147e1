#include "common/gnss/time.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "common/gnss/constants.hpp"

using namespace ldrn::gnss;

namespace {

unsigned test_seed() {
  const unsigned s = std::random_device{}();
  std::printf("seed %u\n", s);
  return s;
}

void expect_calendar(const CalendarTime& c, int y, int mo, int d, int h, int mi, double s) {
  EXPECT_EQ(c.year, y);
  EXPECT_EQ(c.month, mo);
  EXPECT_EQ(c.day, d);
  EXPECT_EQ(c.hour, h);
  EXPECT_EQ(c.minute, mi);
  EXPECT_NEAR(c.second, s, 1e-9);
}

}  // namespace

TEST(GpsTime, KnownCalendarWeekTow) {
  EXPECT_EQ(GpsTime::from_calendar({1980, 1, 6, 0, 0, 0.0}).whole_s(), 0);
  const GpsTime t = GpsTime::from_calendar({2010, 7, 1, 0, 0, 0.0});  // Thursday
  EXPECT_EQ(t.week(), 1590);
  EXPECT_DOUBLE_EQ(t.tow_s(), 345600.0);
  const GpsTime u = GpsTime::from_calendar({2024, 6, 24, 8, 20, 0.0});  // Monday
  EXPECT_EQ(u.week(), 2320);
  EXPECT_DOUBLE_EQ(u.tow_s(), 86400.0 + 8 * 3600 + 20 * 60);
  // Week 1024 (first LNAV rollover) began 1999-08-22, week 2048 on 2019-04-07.
  expect_calendar(GpsTime::from_week_tow(1024, 0.0).to_calendar(), 1999, 8, 22, 0, 0, 0.0);
  expect_calendar(GpsTime::from_week_tow(2048, 0.0).to_calendar(), 2019, 4, 7, 0, 0, 0.0);
  expect_calendar(GpsTime::from_week_tow(2269, 540000.0).to_calendar(), 2023, 7, 8, 6, 0, 0.0);
  // Leap day.
  expect_calendar((GpsTime::from_calendar({2024, 2, 28, 12, 0, 0.0}) + 86400.0).to_calendar(), 2024, 2, 29, 12,
                  0, 0.0);
  EXPECT_EQ(GpsTime::from_calendar({2024, 3, 1, 0, 0, 0.0}) - GpsTime::from_calendar({2024, 2, 28, 0, 0, 0.0}),
            2 * 86400.0);
  EXPECT_EQ(t.to_string(), "2010/07/01 00:00:00.000");
}

TEST(GpsTime, GalileoSystemTimeWeek) {
  // GST week 0 starts at GPS week 1024 (1999-08-22 00:00 GPST); GST TOW equals GPS TOW.
  const GpsTime g = GpsTime::from_gst_week_tow(0, 0.0);
  EXPECT_EQ(g, GpsTime::from_week_tow(1024, 0.0));
  const GpsTime t = GpsTime::from_calendar({2023, 7, 8, 2, 50, 0.0});
  EXPECT_EQ(t.gst_week(), 2269 - 1024);
  EXPECT_EQ(GpsTime::from_gst_week_tow(t.gst_week(), t.tow_s()), t);
}

TEST(GpsTime, FractionNormalisationAndArithmetic) {
  const GpsTime a = GpsTime::from_seconds(100, 1.75);
  EXPECT_EQ(a.whole_s(), 101);
  EXPECT_DOUBLE_EQ(a.frac_s(), 0.75);
  const GpsTime b = GpsTime::from_seconds(100, -0.25);
  EXPECT_EQ(b.whole_s(), 99);
  EXPECT_DOUBLE_EQ(b.frac_s(), 0.75);
  EXPECT_DOUBLE_EQ(a - b, 2.0);
  EXPECT_EQ(a - 2.0, b);
  // Sub-nanosecond differences survive at 2020s epochs (a double of seconds would not).
  const GpsTime t = GpsTime::from_week_tow(2300, 1000.0);
  EXPECT_NEAR((t + 1e-10) - t, 1e-10, 1e-15);
  EXPECT_EQ(GpsTime::from_seconds(5, 0.9996).rounded(1e-3), GpsTime::from_seconds(6, 0.0));
  EXPECT_LT(b, a);
}

TEST(GpsTime, PropertyCalendarAndWeekTowRoundTrip) {
  const unsigned seed = test_seed();
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int64_t> whole(-86400LL * 365, 86400LL * 365 * 120);
  std::uniform_real_distribution<double> frac(0.0, 1.0);
  for (int i = 0; i < 20000; ++i) {
    const GpsTime t = GpsTime::from_seconds(whole(rng), frac(rng));
    const GpsTime c = GpsTime::from_calendar(t.to_calendar());
    ASSERT_EQ(c.whole_s(), t.whole_s()) << "seed " << seed;
    ASSERT_NEAR(c.frac_s(), t.frac_s(), 1e-9) << "seed " << seed;
    const GpsTime w = GpsTime::from_week_tow(t.week(), t.tow_s());
    ASSERT_EQ(w.whole_s(), t.whole_s()) << "seed " << seed;
    ASSERT_GE(t.tow_s(), 0.0);
    ASSERT_LT(t.tow_s(), kSecondsPerWeek);
    const CalendarTime k = t.to_calendar();
    ASSERT_TRUE(k.month >= 1 && k.month <= 12 && k.day >= 1 && k.day <= 31 && k.second < 60.0);
  }
}

TEST(Utc, LeapSecondsAround2017) {
  EXPECT_EQ(leap_seconds_at_utc({1980, 1, 6, 0, 0, 0.0}), 0);
  EXPECT_EQ(leap_seconds_at_utc({2010, 7, 1, 0, 0, 0.0}), 15);
  EXPECT_EQ(leap_seconds_at_utc({2016, 12, 31, 23, 59, 59.0}), 17);
  EXPECT_EQ(leap_seconds_at_utc({2017, 1, 1, 0, 0, 0.0}), 18);
  EXPECT_EQ(leap_seconds_at_utc({2024, 6, 24, 0, 0, 0.0}), 18);
  // UTC 2016-12-31 23:59:59 = GPST 2017-01-01 00:00:16; UTC 2017-01-01 00:00:00 = GPST 00:00:18.
  EXPECT_EQ(gps_from_utc({2016, 12, 31, 23, 59, 59.0}), GpsTime::from_calendar({2017, 1, 1, 0, 0, 16.0}));
  EXPECT_EQ(gps_from_utc({2017, 1, 1, 0, 0, 0.0}), GpsTime::from_calendar({2017, 1, 1, 0, 0, 18.0}));
  expect_calendar(utc_from_gps(GpsTime::from_calendar({2017, 1, 1, 0, 0, 18.0})), 2017, 1, 1, 0, 0, 0.0);
  expect_calendar(utc_from_gps(GpsTime::from_calendar({2017, 1, 1, 0, 0, 16.0})), 2016, 12, 31, 23, 59, 59.0);
  EXPECT_EQ(leap_seconds_at_gps(GpsTime::from_calendar({2017, 1, 1, 0, 0, 16.0})), 17);
  EXPECT_EQ(leap_seconds_at_gps(GpsTime::from_calendar({2017, 1, 1, 0, 0, 18.0})), 18);
}

TEST(Utc, PropertyRoundTripAwayFromLeapSecond) {
  const unsigned seed = test_seed();
  std::mt19937_64 rng(seed);
  // UTC instants from 1981 to 2030 (skipping the inserted second itself, which CalendarTime
  // cannot name).
  std::uniform_int_distribution<int64_t> whole(86400LL * 400, 86400LL * 365 * 50);
  for (int i = 0; i < 20000; ++i) {
    const CalendarTime u = GpsTime::from_seconds(whole(rng), 0.25).to_calendar();  // a UTC label
    const GpsTime g = gps_from_utc(u);
    const CalendarTime back = utc_from_gps(g);
    ASSERT_EQ(GpsTime::from_calendar(back), GpsTime::from_calendar(u)) << "seed " << seed;
    ASSERT_EQ(g - GpsTime::from_calendar(u), static_cast<double>(leap_seconds_at_utc(u)));
  }
}

TEST(Week, ResolveTruncatedLnavWeekAcross2019Rollover) {
  // 10-bit LNAV week 1023 is GPS week 2047 (2019-03-31 .. 04-06), week 0 after the rollover 2048.
  const GpsTime before = GpsTime::from_calendar({2019, 4, 3, 0, 0, 0.0});
  const GpsTime after = GpsTime::from_calendar({2019, 4, 9, 0, 0, 0.0});
  EXPECT_EQ(resolve_week(1023, 1024, before), 2047);
  EXPECT_EQ(resolve_week(1023, 1024, after), 2047);  // one week old, not 20 years ahead
  EXPECT_EQ(resolve_week(0, 1024, before), 2048);
  EXPECT_EQ(resolve_week(0, 1024, after), 2048);
  EXPECT_EQ(resolve_week(1590 % 1024, 1024, GpsTime::from_calendar({2010, 7, 1, 0, 0, 0.0})), 1590);
  // First rollover: week 1023 vs 1024 (1999-08-22).
  EXPECT_EQ(resolve_week(1023, 1024, GpsTime::from_week_tow(1024, 100.0)), 1023);
  // Galileo 12-bit week (GST): result is the full GST week.
  const GpsTime t = GpsTime::from_calendar({2023, 7, 8, 0, 0, 0.0});
  EXPECT_EQ(resolve_week(t.gst_week() % 4096, 4096, t), t.gst_week());
  EXPECT_EQ(resolve_week(5000 % 4096, 4096, GpsTime::from_week_tow(5000, 0.0)), 5000);
  EXPECT_EQ(resolve_week(4095, 4096, GpsTime::from_week_tow(4096, 0.0)), 4095);
}

TEST(Week, PropertyResolveWeekIsNearestWithSameResidue) {
  const unsigned seed = test_seed();
  std::mt19937 rng(seed);
  for (int modulus : {1024, 4096, 8192}) {
    std::uniform_int_distribution<int> wk(modulus, modulus + 6000), off(-modulus / 2 + 1, modulus / 2 - 1);
    for (int i = 0; i < 5000; ++i) {
      const int full = wk(rng);
      const GpsTime ref = GpsTime::from_week_tow(full + off(rng), 302400.0);
      const int w = resolve_week(full % modulus, modulus, ref);
      ASSERT_EQ(w, full) << "seed " << seed << " modulus " << modulus;
    }
  }
}

TEST(Week, WrapHalfWeek) {
  EXPECT_DOUBLE_EQ(wrap_half_week(0.0), 0.0);
  EXPECT_DOUBLE_EQ(wrap_half_week(604000.0), -800.0);
  EXPECT_DOUBLE_EQ(wrap_half_week(-604000.0), 800.0);
  EXPECT_DOUBLE_EQ(wrap_half_week(302399.0), 302399.0);
  EXPECT_DOUBLE_EQ(wrap_half_week(-302400.0), -302400.0);
  EXPECT_DOUBLE_EQ(wrap_half_week(302400.0), -302400.0);  // [-302400, 302400) as documented
}
