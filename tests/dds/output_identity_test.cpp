// One output path (issue 12 item 2): the same RINEX through `ldrn_rover rtk` (post-processing)
// and through `ldrn_rover live` (station replaying the base file -> server -> rover over DDS)
// gives identical .pos records, diagnostics CSV and NMEA (label dds). Both files are copies of
// the bundled real excerpt whose headers declare a non-zero ANTENNA: DELTA H/E/N (the bundled
// ones are zero), with APPROX POSITION XYZ moved by −delta so the antennas stay where they were:
// both programs must add the base's delta to its marker and report the rover's marker.
#include <gtest/gtest.h>

#include <cstdio>

#include "common/rinex/antenna_delta.hpp"
#include "common/solution/pos_file.hpp"
#include "tests/dds/harness.hpp"

namespace ldrn::testing {
namespace {

using namespace std::chrono_literals;

// A copy of a RINEX observation file with ANTENNA: DELTA H/E/N = d_hen and the marker
// (APPROX POSITION XYZ) moved so that marker + delta is the original position.
void write_with_antenna_delta(const std::string& src, const std::string& dst, const gnss::Vec3& d_hen) {
  std::ifstream in(src);
  std::ofstream out(dst);
  bool header = true;
  char buf[128];
  for (std::string line; std::getline(in, line);) {
    const std::string label = header && line.size() > 60 ? line.substr(60) : "";
    if (label.rfind("APPROX POSITION XYZ", 0) == 0) {
      gnss::Vec3 arp;
      ASSERT_EQ(std::sscanf(line.c_str(), "%lf %lf %lf", &arp.x(), &arp.y(), &arp.z()), 3) << line;
      const gnss::Vec3 m = rinex::marker_from_arp(arp, d_hen);
      std::snprintf(buf, sizeof buf, "%14.4f%14.4f%14.4f%18s%-20s", m.x(), m.y(), m.z(), "", "APPROX POSITION XYZ");
      line = buf;
    } else if (label.rfind("ANTENNA: DELTA H/E/N", 0) == 0) {
      std::snprintf(buf, sizeof buf, "%14.4f%14.4f%14.4f%18s%-20s", d_hen.x(), d_hen.y(), d_hen.z(), "",
                    "ANTENNA: DELTA H/E/N");
      line = buf;
    } else if (label.rfind("END OF HEADER", 0) == 0) {
      header = false;
    }
    out << line << '\n';
  }
}

// The data lines of a file: every line not starting with '%' (.pos header), in order.
std::vector<std::string> records(const std::string& path) {
  std::vector<std::string> out;
  std::ifstream f(path);
  for (std::string l; std::getline(f, l);)
    if (!l.empty() && l[0] != '%') out.push_back(l);
  return out;
}

// Where the lines of a and b differ (at most 5 shown), for the failure message.
std::string first_differences(const std::vector<std::string>& a, const std::vector<std::string>& b) {
  std::string s;
  int shown = 0;
  for (size_t i = 0; i < std::max(a.size(), b.size()) && shown < 5; ++i) {
    const std::string x = i < a.size() ? a[i] : "(none)", y = i < b.size() ? b[i] : "(none)";
    if (x == y) continue;
    s += "line " + std::to_string(i) + ":\n  rtk:  " + x + "\n  live: " + y + "\n";
    ++shown;
  }
  return s;
}

TEST(Network, LiveAndPostprocessedOutputIdentical) {
  TempDir d("identity");
  const std::string nav = data_dir() + "/base.nav";
  const std::string rover_obs = d / "rover.obs", base_obs = d / "base.obs";
  const gnss::Vec3 rover_delta{1.2345, 0.0210, -0.0320}, base_delta{0.8765, -0.0150, 0.0250};  // H, E, N
  write_with_antenna_delta(data_dir() + "/rover.obs", rover_obs, rover_delta);
  write_with_antenna_delta(data_dir() + "/base.obs", base_obs, base_delta);

  // A C/N0 mask at a value the files record (39.781 dB-Hz, on 76 signals): C/N0 crosses the
  // network as a float, which is below that double; it must arrive as the RINEX value.
  const std::string mask = "cn0_min_dbhz=39.781";
  // Post-processing.
  Proc rtk({bin_dir() + "/ldrn_rover", "rtk", "--rover", rover_obs, "--base", base_obs, "--nav", nav, "--out",
            d / "rtk.pos", "--no-progress", "--set", mask},
           d / "rtk.log");
  ASSERT_EQ(rtk.wait(60s), 0) << rtk.log();

  // Live: station and rover start their first epochs at the same wall time; the rover waits up
  // to 5 s of data time (250 ms at 20x) for the base epoch of its own epoch's time.
  const DomainLease lease;
  const uint32_t kDomain = lease.domain();
  Server srv(d, kDomain, d / "a.sqlite");
  ASSERT_GT(srv.port(), 0) << srv.proc->log();
  const double speed = 20;
  const double t0 = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count() + 5.0;
  const std::string t0_arg = std::to_string(t0);
  write_file(d / "rover.toml", "[live]\nbase_wait_ms = 5000\n");
  Proc rover({bin_dir() + "/ldrn_rover", "live", "--config", d / "rover.toml", "--rinex", rover_obs, "--nav", nav,
              "--speed", std::to_string(speed), "--out", d / "live.pos", "--domain", std::to_string(kDomain),
              "--sync-wall", t0_arg, "--set", "rtk." + mask},
             d / "live.log");
  write_file(d / "base1.toml", station_toml("base1", kDomain));
  Proc station({bin_dir() + "/ldrn_station", "--config", d / "base1.toml", "--rinex", base_obs, "--nav", nav,
                "--speed", std::to_string(speed), "--domain", std::to_string(kDomain), "--sync-wall", t0_arg,
                "--quiet"},
               d / "station.log");
  ASSERT_EQ(station.wait(60s), 0) << station.log();
  ASSERT_EQ(rover.wait(60s), 0) << rover.log();

  // Identical record lines (the headers name different inputs and modes).
  const auto pos_rtk = records(d / "rtk.pos"), pos_live = records(d / "live.pos");
  EXPECT_EQ(pos_rtk.size(), 180u);  // every epoch of the excerpt has a solution
  EXPECT_NE(read_file(d / "rtk.pos.diag.csv").find(":cn0"), std::string::npos);  // the mask screens signals
  EXPECT_EQ(pos_rtk, pos_live) << first_differences(pos_rtk, pos_live) << rover.log();
  const auto diag_rtk = records(d / "rtk.pos.diag.csv"), diag_live = records(d / "live.pos.diag.csv");
  EXPECT_EQ(diag_rtk.size(), 181u);  // header + 180 epochs
  EXPECT_EQ(diag_rtk, diag_live) << first_differences(diag_rtk, diag_live);
  const auto nmea_rtk = records(d / "rtk.pos.nmea"), nmea_live = records(d / "live.pos.nmea");
  EXPECT_EQ(nmea_rtk.size(), pos_rtk.size());
  EXPECT_EQ(nmea_rtk, nmea_live) << first_differences(nmea_rtk, nmea_live);
  std::printf("compared %zu .pos records, %zu diagnostics lines, %zu NMEA sentences (rtk vs live): %s\n",
              pos_rtk.size(), diag_rtk.size(), nmea_rtk.size(),
              pos_rtk == pos_live && diag_rtk == diag_live && nmea_rtk == nmea_live ? "identical" : "DIFFERENT");
  // Live writes its own files besides.
  EXPECT_EQ(read_csv(d / "live.pos.age.csv").size(), 180u);
  EXPECT_TRUE(std::filesystem::exists(d / "live.pos.navbits.txt"));

  // The records report the rover's marker: the antenna positions that the bundled files (no
  // deltas, the same antenna positions) give, minus the rover's delta.
  Proc plain({bin_dir() + "/ldrn_rover", "rtk", "--rover", data_dir() + "/rover.obs", "--base", data_dir() + "/base.obs",
              "--nav", nav, "--out", d / "plain.pos", "--no-progress", "--quiet", "--set", mask},
             d / "plain.log");
  ASSERT_EQ(plain.wait(60s), 0) << plain.log();
  auto with_delta = solution::read_pos(d / "rtk.pos"), without = solution::read_pos(d / "plain.pos");
  ASSERT_TRUE(with_delta.ok() && without.ok());
  ASSERT_EQ(with_delta->records.size(), without->records.size());
  for (size_t i = 0; i < without->records.size(); ++i) {
    const gnss::Vec3 marker = rinex::marker_from_arp(without->records[i].r_ecef_m, rover_delta);
    ASSERT_LT((with_delta->records[i].r_ecef_m - marker).norm(), 1e-3) << pos_rtk[i];  // APPROX rounded to 0.1 mm
  }
}

}  // namespace
}  // namespace ldrn::testing
