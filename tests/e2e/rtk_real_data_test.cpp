// End to end on real data: `ldrn_rover rtk` (the post-processing library behind it) → .pos →
// the ldrn_eval scorer. The bundled excerpt always runs; the full shared datasets run when
// ../shared/data is present. Thresholds are the RTKLIB baselines recorded in
// ../shared/data/*/rtklib/results.jsonl (100 % fixed, no wrong fix, d95 3D ≈ 5-6 mm), with the
// margin stated per case.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "common/gnss/constants.hpp"
#include "common/metrics/scorer.hpp"
#include "common/rinex/obs.hpp"
#include "common/solution/pos_file.hpp"
#include "rover/app/rtk_postprocess.hpp"
#include "rover/config/rtk_config.hpp"

namespace ldrn {
namespace {

namespace fs = std::filesystem;

struct Case {
  std::string rover, base, nav;
  gnss::Vec3 base_ecef, truth_ecef;
  std::string config;  // "" = the paper's defaults
};

gnss::Vec3 llh(double lat, double lon, double h) {
  return gnss::ecef_from_geodetic({lat * gnss::kDegToRad, lon * gnss::kDegToRad, h});
}

metrics::Score run_case(const Case& c, const std::string& tag) {
  rover::PostprocessArgs a;
  a.rover_obs = c.rover;
  a.base_obs = c.base;
  a.nav_files = {c.nav};
  a.base_ecef_m = c.base_ecef;
  auto o = rover::load_rtk_options(c.config, {});
  EXPECT_TRUE(o) << (o ? "" : o.error().message());
  a.options = *o;
  a.out_pos = (fs::temp_directory_path() / ("ldrn_e2e_" + tag + ".pos")).string();
  a.progress = false;
  a.quiet = true;
  EXPECT_EQ(rover::run_rtk_postprocess(a), 0);
  auto pos = solution::read_pos(a.out_pos);
  EXPECT_TRUE(pos);
  auto epochs = rinex::read_obs(c.rover);
  EXPECT_TRUE(epochs);
  std::vector<gnss::GpsTime> schedule;
  for (const auto& e : *epochs) schedule.push_back(e.time);
  return metrics::score_solution(schedule, metrics::StaticTruth{c.truth_ecef}, pos->records);
}

std::string shared(const std::string& rel) {
  const char* d = std::getenv("LDRN_SHARED_DATA");
  return std::string(d ? d : "../shared/data") + "/" + rel;
}

Case matrtklib(const std::string& dir) {
  return {dir + "/rover.obs", dir + "/base.obs", dir + "/base.nav", llh(35.134707705, 136.977577939, 104.853),
          llh(35.13469901, 136.97757549, 104.8626), ""};
}

TEST(RtkRealData, BundledExcerptFixesEveryEpochToMillimetres) {
  const auto s = run_case(matrtklib("tests/data/matrtklib_static"), "bundled");
  EXPECT_EQ(s.epochs, 180u);
  EXPECT_DOUBLE_EQ(*s.p_v, 1.0);
  EXPECT_EQ(s.failures, 0u);
  ASSERT_TRUE(s.fixed_error.d95_3d_m);
  EXPECT_LT(*s.fixed_error.d95_3d_m, 0.010);  // paper defaults (C/N0 mask on): measured 7.1 mm
}

// --added-age-s (Table 1 rows 6-9): every rover epoch is processed with the base epoch exactly the
// added age older (the excerpt is 1 Hz: 2 s), and the engine reports that age; without it, the
// same epoch. A static rover keeps its fixes with 2 s old base data.
TEST(RtkRealData, AddedAgeGivesTheEngineTheBaseEpochThatMuchOlder) {
  const std::string dir = "tests/data/matrtklib_static";
  for (const double age_s : {0.0, 2.0}) {
    SCOPED_TRACE(age_s);
    rover::PostprocessArgs a;
    a.rover_obs = dir + "/rover.obs";
    a.base_obs = dir + "/base.obs";
    a.nav_files = {dir + "/base.nav"};
    a.base_ecef_m = llh(35.134707705, 136.977577939, 104.853);
    auto o = rover::load_rtk_options("", {});
    ASSERT_TRUE(o);
    a.options = *o;
    a.added_age_s = age_s;
    a.out_pos = (fs::temp_directory_path() / "ldrn_e2e_added_age.pos").string();
    a.progress = false;
    a.quiet = true;
    size_t with_base = 0, exact = 0, fixed = 0;
    a.on_epoch_context = [&](const rover::EpochContext& c) {
      if (!c.base) return;
      ++with_base;
      if (std::abs((c.rover.time - c.base->time) - age_s) < 1e-6) ++exact;
      if (c.solution.status == rtk::FixStatus::kFixed) ++fixed;
    };
    ASSERT_EQ(rover::run_rtk_postprocess(a), 0);
    EXPECT_GE(with_base, 175u);
    EXPECT_EQ(exact, with_base);
    EXPECT_GE(fixed, with_base - 5);
  }
}

TEST(RtkRealData, MatrtklibStaticBeatsTheRtklibBaseline) {
  const std::string dir = shared("matrtklib_static");
  if (!fs::exists(dir + "/rover.obs")) GTEST_SKIP() << "shared data absent: " << dir;
  Case c = matrtklib(dir);
  c.config = "deploy/configs/rtklib_equivalent.toml";
  const auto s = run_case(c, "matrtklib");
  EXPECT_EQ(s.epochs, 301u);
  EXPECT_DOUBLE_EQ(*s.p_v, 1.0);
  EXPECT_EQ(s.failures, 0u);
  EXPECT_LE(*s.fixed_error.d95_3d_m, 0.0051);  // RTKLIB kin_continuous: 5.1 mm; measured 4.1 mm
}

TEST(RtkRealData, Cssrlib5kmBaselineFixesEveryEpoch) {
  const std::string dir = shared("cssrlib_2021078");
  if (!fs::exists(dir + "/SEPT078M1.21O")) GTEST_SKIP() << "shared data absent: " << dir;
  Case c{dir + "/SEPT078M1.21O", dir + "/3034078M1.21O", dir + "/SEPT078M.21P",
         gnss::Vec3(-3959400.631, 3385704.533, 3667523.111), gnss::Vec3(-3962108.673, 3381309.574, 3668678.638),
         "deploy/configs/rtklib_equivalent.toml"};
  const auto s = run_case(c, "cssrlib");
  EXPECT_EQ(s.epochs, 60u);
  EXPECT_DOUBLE_EQ(*s.p_v, 1.0);
  EXPECT_EQ(s.failures, 0u);
  // RTKLIB: 5.6 mm; measured 6.1 mm. The truth itself is uncertain at 3-4 cm (MANIFEST).
  EXPECT_LE(*s.fixed_error.d95_3d_m, 0.0065);
}

}  // namespace
}  // namespace ldrn
