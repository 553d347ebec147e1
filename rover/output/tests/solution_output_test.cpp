#include "rover/output/solution_output.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/gnss/frames.hpp"
#include "rover/output/messages.hpp"

namespace ldrn::rover {
namespace {

const gnss::Vec3 kArp{-3817680.727, 3562839.5216, 3650159.2407};

rtk::EpochSolution epoch(rtk::FixStatus st, double tow_s) {
  rtk::EpochSolution s;
  s.time = gnss::GpsTime::from_week_tow(2320, tow_s);
  s.status = st;
  s.r_ecef_m = kArp;
  s.cov_r_m2 = gnss::Mat3::Identity() * 1e-4;
  s.n_sats = 12;
  s.ratio = 5000.0;
  s.diag.age_s = 0.5;
  s.diag.n_dd = 20;
  return s;
}

std::vector<std::string> lines_of(const std::string& path, bool skip_comments = false) {
  std::ifstream f(path);
  std::vector<std::string> out;
  for (std::string l; std::getline(f, l);)
    if (!skip_comments || (!l.empty() && l[0] != '%')) out.push_back(l);
  return out;
}

TEST(SolutionOutput, QualityOfEachStatus) {
  EXPECT_EQ(pos_quality(rtk::FixStatus::kFixed), solution::Quality::kFix);
  EXPECT_EQ(pos_quality(rtk::FixStatus::kFloat), solution::Quality::kFloat);
  EXPECT_EQ(pos_quality(rtk::FixStatus::kSingle), solution::Quality::kSingle);
  EXPECT_FALSE(pos_quality(rtk::FixStatus::kNone));
  EXPECT_FALSE(pos_record(epoch(rtk::FixStatus::kNone, 0), gnss::Vec3::Zero()));
}

TEST(SolutionOutput, RecordReportsTheMarkerBelowTheAntenna) {
  const auto same = pos_record(epoch(rtk::FixStatus::kFixed, 0), gnss::Vec3::Zero());
  ASSERT_TRUE(same);
  EXPECT_EQ(same->r_ecef_m, kArp);  // no delta: bit for bit the engine's position
  const gnss::Vec3 d_hen{1.25, 0.5, -0.25};
  const auto rec = pos_record(epoch(rtk::FixStatus::kFixed, 0), d_hen);
  ASSERT_TRUE(rec);
  const gnss::Vec3 arp_from_marker_enu = gnss::enu_from_ecef(kArp, rec->r_ecef_m);
  EXPECT_NEAR(arp_from_marker_enu.x(), 0.5, 1e-9);    // east
  EXPECT_NEAR(arp_from_marker_enu.y(), -0.25, 1e-9);  // north
  EXPECT_NEAR(arp_from_marker_enu.z(), 1.25, 1e-9);   // up
  EXPECT_EQ(reported_position(epoch(rtk::FixStatus::kFixed, 0), d_hen), rec->r_ecef_m);
}

TEST(SolutionOutput, RatioCovarianceAndAge) {
  const auto fixed = pos_record(epoch(rtk::FixStatus::kFixed, 0), gnss::Vec3::Zero());
  EXPECT_DOUBLE_EQ(fixed->ratio, 999.9);  // capped to the column
  EXPECT_TRUE(fixed->cov_ecef_m2);
  EXPECT_DOUBLE_EQ(fixed->age_s, 0.5);
  EXPECT_EQ(fixed->ns, 12);
  const auto flt = pos_record(epoch(rtk::FixStatus::kFloat, 0), gnss::Vec3::Zero());
  EXPECT_DOUBLE_EQ(flt->ratio, 0.0);
  EXPECT_TRUE(flt->cov_ecef_m2);
  const auto single = pos_record(epoch(rtk::FixStatus::kSingle, 0), gnss::Vec3::Zero());
  EXPECT_FALSE(single->cov_ecef_m2);
  EXPECT_EQ(single->q, solution::Quality::kSingle);
}

TEST(SolutionOutput, WritesPosDiagAndNmea) {
  const std::string dir = (std::filesystem::temp_directory_path() / ("ldrn_output_" + std::to_string(::getpid()))).string();
  std::filesystem::create_directories(dir);
  const gnss::Vec3 d_hen{1.0, 0, 0};
  SolutionOutputOptions o;
  o.pos_path = dir + "/sol.pos";
  o.rover_delta_hen_m = d_hen;
  solution::PosHeaderInfo h;
  h.input_files = {"rover.obs"};
  {
    auto out = SolutionOutput::open(o, h);
    ASSERT_TRUE(out.ok()) << out.error().message();
    EXPECT_EQ(out->diag_path(), o.pos_path + ".diag.csv");
    EXPECT_EQ(out->nmea_path(), o.pos_path + ".nmea");
    const rtk::FixStatus sts[] = {rtk::FixStatus::kFixed, rtk::FixStatus::kNone, rtk::FixStatus::kFloat,
                                  rtk::FixStatus::kSingle};
    for (int i = 0; i < 4; ++i) {
      auto w = out->write(epoch(sts[i], 116400.0 + i));
      ASSERT_TRUE(w.ok()) << w.error().message();
      EXPECT_EQ(w->has_value(), sts[i] != rtk::FixStatus::kNone);
    }
    EXPECT_EQ(out->counts().epochs, 4u);
    EXPECT_EQ(out->counts().fixed, 1u);
    EXPECT_EQ(out->counts().none, 1u);
    ASSERT_TRUE(out->flush().ok());
  }
  const auto pos = lines_of(o.pos_path, true);
  ASSERT_EQ(pos.size(), 3u);  // fixed, float, single; nothing for none
  EXPECT_EQ(pos[0], solution::format_pos_row(*pos_record(epoch(rtk::FixStatus::kFixed, 116400.0), d_hen), {}));
  const auto diag = lines_of(o.pos_path + ".diag.csv");
  ASSERT_EQ(diag.size(), 5u);  // header + every epoch
  EXPECT_EQ(diag[0] + "\n", diag_csv_header());
  EXPECT_EQ(diag[2].rfind("2320,116401.000,none,", 0), 0u) << diag[2];
  const auto nmea = lines_of(o.pos_path + ".nmea");
  ASSERT_EQ(nmea.size(), 3u);
  EXPECT_EQ(nmea[0].rfind("$GPGGA,", 0), 0u);
  EXPECT_EQ(nmea[0].back(), '\r');
  std::filesystem::remove_all(dir);
}

TEST(SolutionOutput, OpenNamesTheFileItCannotCreate) {
  SolutionOutputOptions o;
  o.pos_path = "/nonexistent-dir/sol.pos";
  auto out = SolutionOutput::open(o, {});
  ASSERT_FALSE(out.ok());
  EXPECT_NE(out.error().message().find("/nonexistent-dir/sol.pos"), std::string::npos);
}

TEST(SkippedWarning, CountThenTheFirstErrors) {
  EXPECT_EQ(skipped_warning("a.nav", 0, "navigation records skipped", {}), "");
  std::vector<gnss::Error> errs;
  for (int i = 1; i <= 7; ++i) errs.push_back({"a.nav:" + std::to_string(10 * i) + ":system", "GLONASS not decoded"});
  const std::string w = skipped_warning("a.nav", 8, "navigation records skipped", errs);
  std::istringstream in(w);
  std::vector<std::string> l;
  for (std::string s; std::getline(in, s);) l.push_back(s);
  ASSERT_EQ(l.size(), 1 + kSkipErrorsShown + 1);
  EXPECT_EQ(l[0], "warning: a.nav: 8 navigation records skipped");
  EXPECT_EQ(l[1], "  a.nav:10:system: GLONASS not decoded");
  EXPECT_EQ(l.back(), "  (... and 3 more)");
}

}  // namespace
}  // namespace ldrn::rover
