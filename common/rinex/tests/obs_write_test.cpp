// RINEX 3.04 writing: format details and write -> read round trips.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <sstream>

#include "common/rinex/obs.hpp"

namespace ldrn::rinex {
namespace {

using gnss::SatId;
using gnss::Signal;
using gnss::System;

std::vector<std::string> lines_of(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

ObsHeader sample_header() {
  ObsHeader h;
  h.program = "ldrn_test";
  h.run_by = "unit";
  h.date = "20240624 104205 UTC";
  h.marker_name = "ROOF";
  h.marker_number = "M-17";
  h.marker_type = "GEODETIC";
  h.observer = "obs";
  h.agency = "LDRN";
  h.receiver_number = "123";
  h.receiver_type = "LDRN SDR";
  h.receiver_version = "0.1";
  h.antenna_number = "A1";
  h.antenna_type = "TRM59800.00     NONE";
  h.approx_position_ecef_m = gnss::Vec3(-3817680.9841, 3562840.0688, 3650158.4543);
  h.antenna_delta_hen_m = gnss::Vec3(1.2345, 0.0, -0.01);
  h.interval_s = 0.2;
  h.leap_seconds = 18;
  h.comments = {"first comment", std::string(70, 'x')};
  return h;
}

TEST(ObsWrite, HeaderLayout) {
  ObsHeader h = sample_header();
  // 17 GPS types: the list continues on a second line.
  h.obs_types[System::Gps] = {"C1C", "L1C", "D1C", "S1C", "C2W", "L2W", "D2W", "S2W", "C2L",
                              "L2L", "D2L", "S2L", "C5Q", "L5Q", "D5Q", "S5Q", "C1W"};
  h.obs_types[System::Galileo] = {"C1C", "L1C"};
  const std::string text = format_obs(h, {});
  const auto lines = lines_of(text);
  ASSERT_GE(lines.size(), 10u);
  EXPECT_EQ(lines[0], "     3.04           OBSERVATION DATA    M                   RINEX VERSION / TYPE");
  std::size_t sys_lines = 0;
  bool end = false;
  for (const auto& l : lines) {
    ASSERT_EQ(l.size(), 80u) << l;
    if (l.substr(60) == "SYS / # / OBS TYPES ") ++sys_lines;
    end = end || l.substr(60) == "END OF HEADER       ";
  }
  EXPECT_TRUE(end);
  EXPECT_EQ(sys_lines, 3u);
  EXPECT_NE(text.find("G   17 C1C L1C D1C S1C C2W L2W D2W S2W C2L L2L D2L S2L C5Q  SYS / # / OBS TYPES \n"
                      "       L5Q D5Q S5Q C1W"),
            std::string::npos);
  EXPECT_NE(text.find(" -3817680.9841  3562840.0688  3650158.4543                  APPROX POSITION XYZ"),
            std::string::npos);
  // SYS / PHASE SHIFT: one record per phase type (GPS 4, Galileo 1), correction blank.
  EXPECT_NE(text.find("G L2W" + std::string(55, ' ') + "SYS / PHASE SHIFT"), std::string::npos);
  EXPECT_NE(text.find("E L1C" + std::string(55, ' ') + "SYS / PHASE SHIFT"), std::string::npos);
  size_t shifts = 0;
  for (const auto& l : lines) shifts += l.substr(60) == "SYS / PHASE SHIFT   " ? 1 : 0;
  EXPECT_EQ(shifts, 5u);
  // A 70-character comment is split over two COMMENT records.
  EXPECT_NE(text.find(std::string(60, 'x') + "COMMENT"), std::string::npos);

  ObsHeader back;
  auto r = read_obs_string(text, "layout", &back);
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_EQ(back.obs_types, h.obs_types);
  EXPECT_EQ(back.marker_name, h.marker_name);
  EXPECT_EQ(back.marker_number, h.marker_number);
  EXPECT_EQ(back.marker_type, h.marker_type);
  EXPECT_EQ(back.agency, h.agency);
  EXPECT_EQ(back.receiver_type, h.receiver_type);
  EXPECT_EQ(back.antenna_type, h.antenna_type);
  EXPECT_EQ(back.program, h.program);
  EXPECT_NEAR((*back.approx_position_ecef_m - *h.approx_position_ecef_m).norm(), 0.0, 1e-6);
  EXPECT_NEAR((back.antenna_delta_hen_m - h.antenna_delta_hen_m).norm(), 0.0, 1e-6);
  EXPECT_DOUBLE_EQ(*back.interval_s, 0.2);
  EXPECT_EQ(*back.leap_seconds, 18);
  ASSERT_EQ(back.comments.size(), 3u);
  EXPECT_EQ(back.comments[0], "first comment");
  EXPECT_EQ(back.comments[2], std::string(10, 'x'));
}

TEST(ObsWrite, EpochAndValueFields) {
  ObsHeader h;
  h.obs_types[System::Gps] = {"C1C", "L1C", "D1C", "S1C", "C2W"};
  gnss::ObsEpoch ep;
  ep.time = gnss::GpsTime::from_calendar({2024, 6, 24, 8, 20, 1.5});
  ep.rx_clock_offset_s = 1.25e-4;
  gnss::SatObs so;
  so.sat = {System::Gps, 5};
  gnss::SignalObs l1;
  l1.sig = gnss::signals::kGpsL1CA;
  l1.pseudorange_m = 20590792.555;
  l1.carrier_cyc = -108205345.409;
  l1.doppler_hz = -105.331;
  l1.cn0_dbhz = 46.938;  // SSI int(46.938 / 6) = 7
  l1.lli = 1;
  so.signals.push_back(l1);
  gnss::SignalObs l2;
  l2.sig = {System::Gps, '2', 'W'};
  l2.pseudorange_m = 2e10;  // does not fit F14.3: written blank
  so.signals.push_back(l2);
  ep.sats.push_back(so);
  const auto lines = lines_of(format_obs(h, {ep}));
  ASSERT_GE(lines.size(), 2u);
  EXPECT_EQ(lines[lines.size() - 2], "> 2024 06 24 08 20  1.5000000  0  1       0.000125000000");
  EXPECT_EQ(lines.back(), "G05  20590792.555 7-108205345.40917      -105.331 7        46.938 7");

  // SSI limits: min(max(int(cn0/6), 1), 9).
  for (const auto& [cn0, digit] : std::vector<std::pair<double, char>>{{3.0, '1'}, {59.9, '9'}, {70.0, '9'}, {12.0, '2'}}) {
    ep.sats[0].signals[0].cn0_dbhz = cn0;
    const auto ls = lines_of(format_obs(h, {ep}));
    EXPECT_EQ(ls.back()[18], digit) << cn0;
  }
}

// Random epochs, written and read back: values agree to the F14.3 resolution.
TEST(ObsWrite, RandomRoundTrip) {
  const unsigned seed = std::random_device{}();
  std::printf("RandomRoundTrip seed %u\n", seed);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const std::vector<std::pair<System, std::vector<Signal>>> catalog = {
      {System::Gps, {{System::Gps, '1', 'C'}, {System::Gps, '2', 'W'}, {System::Gps, '2', 'L'}, {System::Gps, '5', 'Q'}}},
      {System::Galileo, {{System::Galileo, '1', 'C'}, {System::Galileo, '5', 'Q'}, {System::Galileo, '7', 'Q'}}},
      {System::Glonass, {{System::Glonass, '1', 'C'}, {System::Glonass, '2', 'P'}}},
      {System::Beidou, {{System::Beidou, '2', 'I'}, {System::Beidou, '6', 'I'}}},
      {System::Qzss, {{System::Qzss, '1', 'C'}}},
      {System::Sbas, {{System::Sbas, '1', 'C'}}}};
  std::vector<gnss::ObsEpoch> epochs;
  const auto t0 = gnss::GpsTime::from_calendar({2024, 6, 24, 8, 20, 0.0});
  for (int e = 0; e < 40; ++e) {
    gnss::ObsEpoch ep;
    ep.time = t0 + 0.2 * e + 1e-7 * static_cast<int>(u(rng) * 100);
    ep.flag = u(rng) < 0.1 ? 1 : 0;
    if (u(rng) < 0.5) ep.rx_clock_offset_s = (u(rng) - 0.5) * 1e-3;
    for (const auto& [sys, sigs] : catalog) {
      for (int prn = 1; prn <= 36; ++prn) {
        if (u(rng) < 0.7) continue;
        gnss::SatObs so;
        so.sat = {sys, sys == System::Sbas ? 100 + prn : prn};
        for (const auto& sig : sigs) {
          if (u(rng) < 0.2) continue;
          gnss::SignalObs o;
          o.sig = sig;
          if (u(rng) < 0.9) o.pseudorange_m = 1.9e7 + u(rng) * 2.1e7;
          if (u(rng) < 0.8) {
            o.carrier_cyc = (u(rng) - 0.3) * 2.5e8;
            o.lli = static_cast<uint8_t>(u(rng) < 0.8 ? 0 : 1 + static_cast<int>(u(rng) * 3));
          }
          if (u(rng) < 0.6) o.doppler_hz = (u(rng) - 0.5) * 1e4;
          if (u(rng) < 0.8) o.cn0_dbhz = 15.0 + u(rng) * 40.0;
          if (!o.pseudorange_m && !o.carrier_cyc && !o.doppler_hz && !o.cn0_dbhz) o.cn0_dbhz = 30.0;
          so.signals.push_back(o);
        }
        if (!so.signals.empty()) ep.sats.push_back(so);
      }
    }
    epochs.push_back(ep);
  }
  const ObsHeader h = sample_header();  // no obs_types: derived from the epochs
  const auto path = std::filesystem::temp_directory_path() / ("ldrn_rinex_rt_" + std::to_string(seed) + ".obs");
  ASSERT_TRUE(write_obs(path.string(), h, epochs).ok());
  ReadStats st;
  auto r = read_obs(path.string(), nullptr, &st);
  std::filesystem::remove(path);
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_EQ(st.error_count, 0u) << (st.errors.empty() ? "" : st.errors[0].message());
  ASSERT_EQ(r->size(), epochs.size());
  auto near = [](const std::optional<double>& a, const std::optional<double>& b) {
    if (a.has_value() != b.has_value()) return false;
    return !a || std::abs(*a - *b) <= 5.0001e-4;
  };
  std::size_t compared = 0;
  for (std::size_t e = 0; e < epochs.size(); ++e) {
    const auto& w = epochs[e];
    const auto& g = (*r)[e];
    EXPECT_NEAR(g.time - w.time, 0.0, 1e-9);
    EXPECT_EQ(g.flag, w.flag);
    ASSERT_EQ(g.rx_clock_offset_s.has_value(), w.rx_clock_offset_s.has_value());
    if (w.rx_clock_offset_s) {
      EXPECT_NEAR(*g.rx_clock_offset_s, *w.rx_clock_offset_s, 1e-12);
    }
    ASSERT_EQ(g.sats.size(), w.sats.size()) << "epoch " << e;
    for (std::size_t s = 0; s < w.sats.size(); ++s) {
      ASSERT_EQ(g.sats[s].sat, w.sats[s].sat);
      ASSERT_EQ(g.sats[s].signals.size(), w.sats[s].signals.size()) << w.sats[s].sat.to_string();
      for (const auto& ws : w.sats[s].signals) {
        const auto* gs = g.sats[s].find(ws.sig);
        ASSERT_NE(gs, nullptr) << ws.sig.to_string();
        EXPECT_TRUE(near(gs->pseudorange_m, ws.pseudorange_m)) << ws.sig.to_string();
        EXPECT_TRUE(near(gs->carrier_cyc, ws.carrier_cyc)) << ws.sig.to_string();
        EXPECT_TRUE(near(gs->doppler_hz, ws.doppler_hz)) << ws.sig.to_string();
        EXPECT_TRUE(near(gs->cn0_dbhz, ws.cn0_dbhz)) << ws.sig.to_string();
        if (ws.carrier_cyc) {
          EXPECT_EQ(gs->lli, ws.lli);
        }
        ++compared;
      }
    }
  }
  EXPECT_GT(compared, 1000u);
}

TEST(ObsWrite, NoObsTypesStillReadable) {
  // Found by the fuzzer: a header without any obs type list must still be written readably.
  ObsHeader h;
  h.obs_types.clear();
  gnss::ObsEpoch ep;
  ep.time = gnss::GpsTime::from_calendar({2005, 4, 2, 0, 0, 0.0});
  const std::string text = format_obs(h, {ep});
  ReadStats st;
  auto r = read_obs_string(text, "empty_types", nullptr, &st);
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_EQ(r->size(), 1u);
  EXPECT_EQ(st.error_count, 0u);
}

TEST(ObsWrite, RealFileRewriteIsLossless) {
  const char* env = std::getenv("LDRN_SHARED_DATA");
  const std::string path = std::string(env != nullptr ? env : "/work/shared/data") + "/cssrlib_2021078/3034078M1.21O";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared data absent: " << path;
  ObsHeader h;
  auto a = read_obs(path, &h);
  ASSERT_TRUE(a.ok());
  ObsHeader h2;
  ReadStats st;
  auto b = read_obs_string(format_obs(h, *a), "rewrite", &h2, &st);
  ASSERT_TRUE(b.ok()) << b.error().message();
  EXPECT_EQ(st.error_count, 0u);
  EXPECT_EQ(h2.obs_types, h.obs_types);
  EXPECT_EQ(h2.time_first_obs, h.time_first_obs);
  ASSERT_EQ(a->size(), b->size());
  for (std::size_t e = 0; e < a->size(); ++e) {
    ASSERT_EQ((*a)[e].sats.size(), (*b)[e].sats.size());
    EXPECT_EQ((*a)[e].time, (*b)[e].time);
    for (std::size_t s = 0; s < (*a)[e].sats.size(); ++s) {
      const auto& x = (*a)[e].sats[s];
      const auto& y = (*b)[e].sats[s];
      ASSERT_EQ(x.signals.size(), y.signals.size());
      for (std::size_t k = 0; k < x.signals.size(); ++k) {
        EXPECT_EQ(x.signals[k].sig, y.signals[k].sig);
        EXPECT_EQ(x.signals[k].pseudorange_m, y.signals[k].pseudorange_m);
        EXPECT_EQ(x.signals[k].carrier_cyc, y.signals[k].carrier_cyc);
        EXPECT_EQ(x.signals[k].cn0_dbhz, y.signals[k].cn0_dbhz);
        EXPECT_EQ(x.signals[k].lli, y.signals[k].lli);
      }
    }
  }
}

}  // namespace
}  // namespace ldrn::rinex
