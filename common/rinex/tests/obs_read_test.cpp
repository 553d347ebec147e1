// Reading real RINEX 3 and RINEX 2 observation files from the shared data directory.
// Expected values were read off the files by eye.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "common/rinex/obs.hpp"

namespace ldrn::rinex {
namespace {

using gnss::SatId;
using gnss::Signal;
using gnss::System;

std::string shared(const std::string& rel) {
  const char* env = std::getenv("LDRN_SHARED_DATA");
  const std::string root = env != nullptr ? env : "/work/shared/data";
  return root + "/" + rel;
}

#define REQUIRE_FILE(path) \
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared data absent: " << (path)

const gnss::SignalObs& sig_of(const gnss::ObsEpoch& ep, SatId id, Signal s) {
  const gnss::SatObs* so = ep.find(id);
  if (so == nullptr) throw std::runtime_error("satellite missing: " + id.to_string());
  const gnss::SignalObs* o = so->find(s);
  if (o == nullptr) throw std::runtime_error("signal missing: " + s.to_string());
  return *o;
}

TEST(ObsRead, MatrtklibRoverHeaderAndFirstEpoch) {
  const std::string path = shared("matrtklib_static/rover.obs");
  REQUIRE_FILE(path);
  ObsHeader h;
  ReadStats st;
  auto r = read_obs(path, &h, &st);
  ASSERT_TRUE(r.ok()) << r.error().message();
  const auto& eps = *r;
  EXPECT_EQ(eps.size(), 301u);
  EXPECT_EQ(st.epochs, 301u);
  EXPECT_EQ(st.skipped_epochs, 0u);
  EXPECT_EQ(st.skipped_values, 0u);
  EXPECT_EQ(st.error_count, 0u) << (st.errors.empty() ? "" : st.errors[0].message());

  EXPECT_DOUBLE_EQ(h.version, 3.04);
  EXPECT_EQ(h.sat_system, 'M');
  EXPECT_EQ(h.program, "sbf2rin-15.9.0");
  EXPECT_EQ(h.marker_name, "SEPT");
  EXPECT_EQ(h.marker_number, "Unknown");
  EXPECT_EQ(h.receiver_number, "3604480");
  EXPECT_EQ(h.receiver_type, "SEPT MOSAIC-X5");
  EXPECT_EQ(h.receiver_version, "4.14.4");
  EXPECT_EQ(h.antenna_type, "Unknown");
  ASSERT_TRUE(h.approx_position_ecef_m.has_value());
  EXPECT_NEAR(h.approx_position_ecef_m->x(), -3817680.9841, 1e-9);
  EXPECT_NEAR(h.approx_position_ecef_m->z(), 3650158.4543, 1e-9);
  ASSERT_TRUE(h.interval_s.has_value());
  EXPECT_DOUBLE_EQ(*h.interval_s, 1.0);
  ASSERT_TRUE(h.leap_seconds.has_value());
  EXPECT_EQ(*h.leap_seconds, 18);
  ASSERT_EQ(h.obs_types.at(System::Gps).size(), 17u);
  EXPECT_EQ(h.obs_types.at(System::Gps)[0], "X1");
  EXPECT_EQ(h.obs_types.at(System::Gps)[16], "S5Q");  // from the continuation line
  EXPECT_EQ(h.obs_types.at(System::Glonass).size(), 9u);
  EXPECT_EQ(h.comments.size(), 2u);

  const auto t0 = gnss::GpsTime::from_calendar({2024, 6, 24, 8, 20, 0.0});
  ASSERT_TRUE(h.time_first_obs.has_value());
  EXPECT_EQ(*h.time_first_obs, t0);
  EXPECT_EQ(eps.front().time, t0);
  EXPECT_EQ(eps.back().time, t0 + 300.0);
  EXPECT_EQ(eps.front().sats.size(), 57u);

  const auto& g05l1 = sig_of(eps.front(), {System::Gps, 5}, gnss::signals::kGpsL1CA);
  EXPECT_DOUBLE_EQ(*g05l1.pseudorange_m, 20590792.555);
  EXPECT_DOUBLE_EQ(*g05l1.carrier_cyc, 108205345.409);
  EXPECT_DOUBLE_EQ(*g05l1.doppler_hz, -105.331);
  EXPECT_DOUBLE_EQ(*g05l1.cn0_dbhz, 46.938);
  EXPECT_EQ(g05l1.lli, 0);
  const auto& g05l2 = sig_of(eps.front(), {System::Gps, 5}, {System::Gps, '2', 'W'});
  EXPECT_DOUBLE_EQ(*g05l2.pseudorange_m, 20590787.352);
  EXPECT_DOUBLE_EQ(*g05l2.carrier_cyc, 84315832.845);
  // The unknown "X1" column (channel number) produced no signal.
  for (const auto& s : eps.front().find({System::Gps, 5})->signals) EXPECT_NE(s.sig.band, 'X');
  // BeiDou C2I (B1I) is band 2.
  const auto& c01 = sig_of(eps.front(), {System::Beidou, 1}, {System::Beidou, '2', 'I'});
  EXPECT_DOUBLE_EQ(*c01.pseudorange_m, 36842422.530);
}

TEST(ObsRead, MatrtklibBase) {
  const std::string path = shared("matrtklib_static/base.obs");
  REQUIRE_FILE(path);
  ObsHeader h;
  ReadStats st;
  auto r = read_obs(path, &h, &st);
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_EQ(r->size(), 301u);
  EXPECT_EQ(st.error_count, 0u);
  EXPECT_EQ(h.receiver_number, "3605054");
  EXPECT_EQ(r->front().time, gnss::GpsTime::from_calendar({2024, 6, 24, 8, 20, 0.0}));
  const auto& g05 = sig_of(r->front(), {System::Gps, 5}, gnss::signals::kGpsL1CA);
  EXPECT_DOUBLE_EQ(*g05.pseudorange_m, 20437584.735);
  EXPECT_DOUBLE_EQ(*g05.carrier_cyc, 107400233.901);
}

TEST(ObsRead, StreamingReaderMatchesWholeFile) {
  const std::string path = shared("matrtklib_static/rover.obs");
  REQUIRE_FILE(path);
  auto rd = ObsReader::open(path);
  ASSERT_TRUE(rd.ok()) << rd.error().message();
  std::size_t n = 0, sats = 0;
  while (auto ep = rd->next()) {
    ++n;
    sats += ep->sats.size();
  }
  EXPECT_FALSE(rd->fatal_error().has_value());
  EXPECT_EQ(n, 301u);
  EXPECT_EQ(rd->stats().epochs, 301u);
  EXPECT_GT(sats, 301u * 50);
}

TEST(ObsRead, CssrlibSeptentrioRover) {
  const std::string path = shared("cssrlib_2021078/SEPT078M1.21O");
  REQUIRE_FILE(path);
  ObsHeader h;
  ReadStats st;
  auto r = read_obs(path, &h, &st);
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_EQ(r->size(), 60u);
  EXPECT_EQ(st.error_count, 0u);
  EXPECT_EQ(h.obs_types.at(System::Gps).size(), 14u);
  EXPECT_EQ(r->front().time, gnss::GpsTime::from_calendar({2021, 3, 19, 12, 0, 0.0}));
  EXPECT_EQ(r->back().time, gnss::GpsTime::from_calendar({2021, 3, 19, 12, 0, 59.0}));
  EXPECT_EQ(r->front().sats.size(), 23u);
  const auto& g01 = sig_of(r->front(), {System::Gps, 1}, gnss::signals::kGpsL1CA);
  EXPECT_DOUBLE_EQ(*g01.pseudorange_m, 23733056.453);
  EXPECT_DOUBLE_EQ(*g01.carrier_cyc, 124718238.442);
  EXPECT_DOUBLE_EQ(*g01.cn0_dbhz, 36.125);
  EXPECT_FALSE(g01.doppler_hz.has_value());
  const auto& g01w = sig_of(r->front(), {System::Gps, 1}, {System::Gps, '1', 'W'});
  EXPECT_DOUBLE_EQ(*g01w.pseudorange_m, 23733056.096);
  EXPECT_FALSE(g01w.carrier_cyc.has_value());
}

TEST(ObsRead, CssrlibTrimbleBase) {
  const std::string path = shared("cssrlib_2021078/3034078M1.21O");
  REQUIRE_FILE(path);
  ObsHeader h;
  ReadStats st;
  auto r = read_obs(path, &h, &st);
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_EQ(r->size(), 60u);
  EXPECT_EQ(st.error_count, 0u);
  EXPECT_EQ(h.receiver_type, "TRIMBLE NetR9");
  EXPECT_EQ(h.receiver_version, "5.37,21/SEP/2018");
  EXPECT_EQ(h.obs_types.at(System::Qzss).size(), 15u);
  EXPECT_EQ(r->front().sats.size(), 24u);
  const auto* g17 = r->front().find({System::Gps, 17});
  ASSERT_NE(g17, nullptr);
  const auto& l1 = sig_of(r->front(), {System::Gps, 17}, gnss::signals::kGpsL1CA);
  EXPECT_DOUBLE_EQ(*l1.pseudorange_m, 20347196.273);
  EXPECT_DOUBLE_EQ(*l1.carrier_cyc, 106925326.951);
  EXPECT_DOUBLE_EQ(*l1.cn0_dbhz, 50.0);
  // G17 has blank L5 fields: no 5X signal at all.
  EXPECT_EQ(g17->find({System::Gps, '5', 'X'}), nullptr);
  EXPECT_NE(g17->find({System::Gps, '2', 'X'}), nullptr);
}

TEST(ObsRead, Rinex2GsiFiles) {
  for (const char* name : {"rtklib_gsi_2005092/07590920.05o", "rtklib_gsi_2005092/30400920.05o"}) {
    const std::string path = shared(name);
    REQUIRE_FILE(path);
    ObsHeader h;
    ReadStats st;
    auto r = read_obs(path, &h, &st);
    ASSERT_TRUE(r.ok()) << r.error().message();
    EXPECT_EQ(r->size(), 120u) << name;
    EXPECT_EQ(st.error_count, 0u) << name << (st.errors.empty() ? "" : st.errors[0].message());
    EXPECT_NEAR(h.version, 2.10, 1e-12);
    EXPECT_EQ(h.sat_system, 'G');
    EXPECT_EQ(h.receiver_type, "TRIMBLE 5700");
    EXPECT_EQ(h.antenna_type, "TRM29659.00");
    const std::vector<std::string> want{"L1C", "C1C", "L2W", "C2W"};
    EXPECT_EQ(h.obs_types.at(System::Gps), want);
    EXPECT_EQ(r->front().time, gnss::GpsTime::from_calendar({2005, 4, 2, 0, 0, 0.0}));
    ASSERT_TRUE(h.interval_s.has_value());
    EXPECT_DOUBLE_EQ(*h.interval_s, 30.0);
  }
  ObsHeader h;
  auto r = read_obs(shared("rtklib_gsi_2005092/07590920.05o"), &h);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(h.marker_name, "0759");
  const auto& ep0 = r->front();
  EXPECT_EQ(ep0.sats.size(), 8u);
  const auto& l1 = sig_of(ep0, {System::Gps, 3}, gnss::signals::kGpsL1CA);
  EXPECT_DOUBLE_EQ(*l1.carrier_cyc, 55923622.160);
  EXPECT_DOUBLE_EQ(*l1.pseudorange_m, 24767686.375);
  const auto& l2 = sig_of(ep0, {System::Gps, 3}, {System::Gps, '2', 'W'});
  EXPECT_DOUBLE_EQ(*l2.carrier_cyc, 43647388.242);
  EXPECT_DOUBLE_EQ(*l2.pseudorange_m, 24767684.822);
  // Last epoch: 00:59:30.005 with 9 satellites; its G28 is the last line of the file.
  const auto& last = r->back();
  EXPECT_NEAR(last.time - gnss::GpsTime::from_calendar({2005, 4, 2, 0, 59, 30.0}), 0.005, 1e-9);
  EXPECT_EQ(last.sats.size(), 9u);
  EXPECT_DOUBLE_EQ(*sig_of(last, {System::Gps, 1}, gnss::signals::kGpsL1CA).carrier_cyc, 2597714.844);
}

TEST(ObsRead, Rinex2LongSatelliteListAndMixedSystems) {
  // 14 satellites: the list continues on a second line; R and E map per the RINEX 2 table.
  std::string s =
      "     2.11           OBSERVATION DATA    M (MIXED)           RINEX VERSION / TYPE\n"
      "     6    C1    L1    P2    L2    S1    D1                  # / TYPES OF OBSERV\n"
      "  2020     1     1     0     0    0.0000000     GPS         TIME OF FIRST OBS\n"
      "                                                            END OF HEADER\n"
      " 20  1  1  0  0  0.0000000  0 14G01G02G03G04G05G06G07G08G09G10R01E11\n"
      + std::string(32, ' ') + "G12M05\n";
  for (int k = 0; k < 14; ++k) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "%14.3f  %14.3f6 %14.3f  %14.3f  %14.3f  \n%14.3f  \n", 2e7 + k, 1e8 + k,
                  2e7 + 1 + k, 8e7 + k, 40.0 + k, -100.0 - k);
    s += buf;
  }
  ReadStats st;
  ObsHeader h;
  auto r = read_obs_string(s, "mixed.11o", &h, &st);
  ASSERT_TRUE(r.ok()) << r.error().message();
  ASSERT_EQ(r->size(), 1u);
  EXPECT_EQ(st.error_count, 0u) << (st.errors.empty() ? "" : st.errors[0].message());
  const auto& ep = r->front();
  EXPECT_EQ(ep.sats.size(), 13u);  // M05 (Transit) skipped
  const auto& g12 = sig_of(ep, {System::Gps, 12}, gnss::signals::kGpsL1CA);
  EXPECT_DOUBLE_EQ(*g12.pseudorange_m, 2e7 + 12);
  EXPECT_DOUBLE_EQ(*g12.carrier_cyc, 1e8 + 12);
  EXPECT_EQ(g12.lli, 6);
  EXPECT_DOUBLE_EQ(*g12.cn0_dbhz, 52.0);
  EXPECT_DOUBLE_EQ(*g12.doppler_hz, -112.0);
  EXPECT_DOUBLE_EQ(*sig_of(ep, {System::Gps, 12}, {System::Gps, '2', 'W'}).carrier_cyc, 8e7 + 12);
  EXPECT_DOUBLE_EQ(*sig_of(ep, {System::Glonass, 1}, {System::Glonass, '2', 'P'}).pseudorange_m, 2e7 + 11);
  EXPECT_DOUBLE_EQ(*sig_of(ep, {System::Galileo, 11}, gnss::signals::kGalE1BC).carrier_cyc, 1e8 + 11);
  EXPECT_EQ(h.obs_types.at(System::Galileo), (std::vector<std::string>{"C1X", "L1X", "S1X", "D1X"}));
}

TEST(ObsRead, Rinex2MappingRules) {
  // Only C2 on L2 (no P2): L2 joins 2X; only P1 on L1 (no C1): L1 joins 1W.
  const std::string s =
      "     2.11           OBSERVATION DATA    G (GPS)             RINEX VERSION / TYPE\n"
      "     4    P1    L1    C2    L2                              # / TYPES OF OBSERV\n"
      "                                                            END OF HEADER\n"
      " 20  1  1  0  0  0.0000000  0  1G01\n"
      "  20000000.000   100000000.000    20000001.000    80000000.000\n";
  ObsHeader h;
  auto r = read_obs_string(s, "rules.11o", &h);
  ASSERT_TRUE(r.ok()) << r.error().message();
  ASSERT_EQ(r->size(), 1u);
  EXPECT_EQ(h.obs_types.at(System::Gps), (std::vector<std::string>{"C1W", "L1W", "C2X", "L2X"}));
  const auto& ep = r->front();
  EXPECT_DOUBLE_EQ(*sig_of(ep, {System::Gps, 1}, {System::Gps, '1', 'W'}).carrier_cyc, 1e8);
  EXPECT_DOUBLE_EQ(*sig_of(ep, {System::Gps, 1}, {System::Gps, '2', 'X'}).carrier_cyc, 8e7);
}

TEST(ObsRead, TimeSystemsConvertToGpst) {
  auto make = [](const char* sys_char, const char* tsys) {
    std::string s = std::string("     3.04           OBSERVATION DATA    ") + sys_char +
                    "                   RINEX VERSION / TYPE\n"
                    "R    1 C1C                                                  SYS / # / OBS TYPES\n"
                    "C    1 C2I                                                  SYS / # / OBS TYPES\n"
                    "  2020     1     1     0     0    0.0000000     " +
                    tsys +
                    "         TIME OF FIRST OBS\n"
                    "                                                            END OF HEADER\n"
                    "> 2020 01 01 00 00  0.0000000  0  1\n"
                    "R01  20000000.000\n";
    return s;
  };
  const auto gps = gnss::GpsTime::from_calendar({2020, 1, 1, 0, 0, 0.0});
  auto glo = read_obs_string(make("R", "GLO"), "glo");
  ASSERT_TRUE(glo.ok()) << glo.error().message();
  EXPECT_DOUBLE_EQ(glo->front().time - gps, 18.0);
  auto bdt = read_obs_string(make("C", "BDT"), "bdt");
  ASSERT_TRUE(bdt.ok());
  EXPECT_DOUBLE_EQ(bdt->front().time - gps, 14.0);
  auto gpst = read_obs_string(make("M", "GPS"), "gps");
  ASSERT_TRUE(gpst.ok());
  EXPECT_EQ(gpst->front().time, gps);
}

TEST(ObsRead, EventRecordsAreConsumed) {
  const std::string s =
      "     3.04           OBSERVATION DATA    G                   RINEX VERSION / TYPE\n"
      "G    2 C1C L1C                                              SYS / # / OBS TYPES\n"
      "                                                            END OF HEADER\n"
      "> 2020 01 01 00 00  0.0000000  0  1\n"
      "G01  20000000.000 7 100000000.000 7\n"
      ">                              4  2\n"
      "ANTENNA MOVED                                               COMMENT\n"
      "        1.0000        0.0000        0.0000                  ANTENNA: DELTA H/E/N\n"
      "> 2020 01 01 00 00  1.0000000  5  0\n"
      "> 2020 01 01 00 00  2.0000000  1  1      0.000123456789\n"
      "G01  20000001.000   100000001.000 1\n";
  ReadStats st;
  auto r = read_obs_string(s, "events", nullptr, &st);
  ASSERT_TRUE(r.ok()) << r.error().message();
  ASSERT_EQ(r->size(), 2u);
  EXPECT_EQ(st.error_count, 0u) << (st.errors.empty() ? "" : st.errors[0].message());
  EXPECT_EQ((*r)[1].flag, 1);
  ASSERT_TRUE((*r)[1].rx_clock_offset_s.has_value());
  EXPECT_DOUBLE_EQ(*(*r)[1].rx_clock_offset_s, 0.000123456789);
  EXPECT_EQ((*r)[1].sats[0].signals[0].lli, 0);  // LLI digit comes from the L field only
  EXPECT_FALSE((*r)[0].rx_clock_offset_s.has_value());
}

TEST(ObsRead, Beidou302BandRename) {
  const std::string s =
      "     3.02           OBSERVATION DATA    C                   RINEX VERSION / TYPE\n"
      "C    2 C1I L1I                                              SYS / # / OBS TYPES\n"
      "                                                            END OF HEADER\n"
      "> 2020 01 01 00 00  0.0000000  0  1\n"
      "C06  38000000.000   200000000.000\n";
  auto r = read_obs_string(s, "bds302");
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_NE(r->front().sats[0].find({System::Beidou, '2', 'I'}), nullptr);
}

}  // namespace
}  // namespace ldrn::rinex
