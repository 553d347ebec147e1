#include "common/nav/nav_store.hpp"

#include <gtest/gtest.h>

using namespace ldrn;
using namespace ldrn::nav;
using gnss::GpsTime;
using gnss::SatId;
using gnss::System;

namespace {

KeplerEph kep(SatId sat, GpsTime toe, int iode, double af0 = 0.0) {
  KeplerEph e;
  e.sat = sat;
  e.toe = e.toc = toe;
  e.week = toe.week();
  e.sqrt_a_sqrtm = 5153.6;
  e.e = 0.01;
  e.i0_rad = 0.95;
  e.iode = iode;
  e.af0_s = af0;
  e.accuracy_m = 2.0;
  return e;
}

const GpsTime kT0 = GpsTime::from_week_tow(2300, 86400.0);

}  // namespace

TEST(NavStore, SelectsNearestToeWithinWindow) {
  NavStore s;
  const SatId g5{System::Gps, 5};
  for (int h : {0, 2, 4}) EXPECT_TRUE(s.add(kep(g5, kT0 + h * 3600.0, h)));
  EXPECT_EQ(s.size(), 3u);
  auto iode_at = [&](double dt) {
    const Ephemeris* e = s.select(g5, kT0 + dt);
    return e ? std::get<KeplerEph>(*e).iode : -1;
  };
  EXPECT_EQ(iode_at(0.0), 0);
  EXPECT_EQ(iode_at(3599.0), 0);
  EXPECT_EQ(iode_at(3601.0), 2);
  EXPECT_EQ(iode_at(-7200.0), 0);
  EXPECT_EQ(iode_at(-7201.0), -1);       // outside 2 h before the first
  EXPECT_EQ(iode_at(4 * 3600.0 + 7200.0), 4);
  EXPECT_EQ(iode_at(4 * 3600.0 + 7201.0), -1);
  EXPECT_FALSE(s.select({System::Gps, 6}, kT0));
  EXPECT_FALSE(s.sat_state({System::Gps, 6}, kT0));
  EXPECT_TRUE(s.sat_state(g5, kT0 + 100.0));
}

TEST(NavStore, LongFitIntervalWidensWindow) {
  NavStore s;
  const SatId g5{System::Gps, 5};
  KeplerEph e = kep(g5, kT0, 1);
  e.fit_interval_h = 6.0;
  s.add(e);
  EXPECT_TRUE(s.select(g5, kT0 + 3 * 3600.0));
  EXPECT_FALSE(s.select(g5, kT0 + 3 * 3600.0 + 1.0));
}

TEST(NavStore, SkipsUnhealthyAndReplacesDuplicates) {
  NavStore s;
  const SatId g7{System::Gps, 7};
  KeplerEph bad = kep(g7, kT0, 10);
  bad.health = 1;
  s.add(bad);
  s.add(kep(g7, kT0 + 3600.0 * 2, 11));
  const Ephemeris* e = s.select(g7, kT0);
  ASSERT_TRUE(e);
  EXPECT_EQ(std::get<KeplerEph>(*e).iode, 11);  // unhealthy nearer one skipped
  EXPECT_EQ(std::get<KeplerEph>(*s.select(g7, kT0, true)).iode, 10);
  s.add(kep(g7, kT0 + 3600.0 * 2, 11, 1e-5));  // same data set again: replaces
  EXPECT_EQ(s.size(), 2u);
  EXPECT_EQ(std::get<KeplerEph>(*s.select(g7, kT0)).af0_s, 1e-5);
  // Out-of-range satellite number is rejected, not aliased.
  EXPECT_FALSE(s.add(kep({System::Gps, 99}, kT0, 1)));
  EXPECT_EQ(s.size(), 2u);
  EXPECT_EQ(s.satellites().size(), 1u);
}

TEST(NavStore, GalileoPrefersInavAndUsesFourHours) {
  NavStore s;
  const SatId e11{System::Galileo, 11};
  KeplerEph inav = kep(e11, kT0, 20);
  inav.data_sources = 517;
  KeplerEph fnav = kep(e11, kT0 + 3000.0, 21);
  fnav.data_sources = 258;
  s.add(inav);
  s.add(fnav);
  const Ephemeris* e = s.select(e11, kT0 + 3000.0);  // F/NAV is nearer, I/NAV preferred
  ASSERT_TRUE(e);
  EXPECT_EQ(std::get<KeplerEph>(*e).iode, 20);
  EXPECT_TRUE(s.select(e11, kT0 - 4 * 3600.0));
  EXPECT_EQ(std::get<KeplerEph>(*s.select(e11, kT0 + 4 * 3600.0 + 100.0)).iode, 21);  // only F/NAV left
  EXPECT_FALSE(s.select(e11, kT0 + 3000.0 + 4 * 3600.0 + 1.0));
  // Same toe and IODnav from I/NAV and F/NAV are distinct records.
  KeplerEph fnav2 = kep(e11, kT0, 20);
  fnav2.data_sources = 258;
  s.add(fnav2);
  EXPECT_EQ(s.size(), 3u);
  // NAPA SISA is unusable.
  KeplerEph napa = kep({System::Galileo, 12}, kT0, 1);
  napa.data_sources = 517;
  napa.accuracy_m = -1.0;
  s.add(napa);
  EXPECT_FALSE(s.select({System::Galileo, 12}, kT0));
}

TEST(NavStore, SbasWindowAndHealth) {
  NavStore s;
  SbasGeoEph g;
  g.sat = {System::Sbas, 123};
  g.t0 = kT0;
  g.r_ecef_m = {42164e3, 0, 0};
  s.add(g);
  EXPECT_TRUE(s.sat_state(g.sat, kT0 + 360.0));
  EXPECT_FALSE(s.sat_state(g.sat, kT0 + 361.0));
  g.t0 = kT0 + 1000.0;
  g.health = 63;  // MT17 bits set, URA index 15: do not use
  s.add(g);
  EXPECT_FALSE(s.sat_state(g.sat, kT0 + 1000.0));
  EXPECT_TRUE(s.select(g.sat, kT0 + 1000.0, true));
}

TEST(NavStore, InsertionOrderDoesNotMatter) {
  NavStore a, b;
  const SatId g1{System::Gps, 1};
  for (int h : {0, 2, 4, 6}) a.add(kep(g1, kT0 + h * 3600.0, h));
  for (int h : {6, 2, 0, 4}) b.add(kep(g1, kT0 + h * 3600.0, h));
  for (double dt = -7000; dt < 30000; dt += 500) {
    const Ephemeris* x = a.select(g1, kT0 + dt);
    const Ephemeris* y = b.select(g1, kT0 + dt);
    ASSERT_EQ(x == nullptr, y == nullptr);
    if (x) {
      EXPECT_EQ(std::get<KeplerEph>(*x).iode, std::get<KeplerEph>(*y).iode);
    }
  }
  const auto& r = b.records(g1);
  for (size_t i = 1; i < r.size(); ++i) EXPECT_LT(reference_time(r[i - 1]), reference_time(r[i]));
}
