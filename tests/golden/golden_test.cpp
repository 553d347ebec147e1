// Golden outputs (CONVENTIONS 13): reruns tests/golden/run.sh and compares with the committed
// files, so that every numeric change of the engine, the simulator or the scorer shows in review.
//  .pos:  records only (the header may change): same count, time tags to the written 1 ms,
//         Q and ns exactly, positions to 0.1 mm per local E/N/U axis, i.e. one unit in the last
//         written digit (lat/lon %.9f deg: 1e-9 deg = 0.11 mm north; h %.4f m). The tolerance
//         is kGoldenPosTol_m = 0.12 mm.
//  .json: every key but "file" (a path); strings, booleans, nulls and integers exactly, other
//         numbers (fractions, metres, seconds) to kGoldenJsonTol = 1e-4 absolute: a single
//         epoch changing state moves P_V by 1/180 on the real excerpt, far above it.
// Refresh after a deliberate change: tests/golden/refresh.sh [BUILD_DIR], review git diff.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "common/gnss/frames.hpp"
#include "common/solution/pos_file.hpp"

namespace {

namespace fs = std::filesystem;
constexpr double kGoldenPosTol_m = 1.2e-4;
constexpr double kGoldenJsonTol = 1e-4;

const fs::path kGoldenDir = fs::path(LDRN_SOURCE_DIR) / "tests" / "golden";

void compare_pos(const fs::path& golden, const fs::path& fresh) {
  auto g = ldrn::solution::read_pos(golden.string());
  auto f = ldrn::solution::read_pos(fresh.string());
  ASSERT_TRUE(g.ok()) << g.error().message();
  ASSERT_TRUE(f.ok()) << f.error().message();
  EXPECT_EQ(g->bad_rows, 0u);
  ASSERT_EQ(f->records.size(), g->records.size()) << fresh << " vs " << golden;
  std::size_t shown = 0;
  for (std::size_t i = 0; i < g->records.size(); ++i) {
    const auto& a = g->records[i];
    const auto& b = f->records[i];
    const ldrn::gnss::Vec3 d =
        ldrn::gnss::R_enu_from_ecef(ldrn::gnss::geodetic_from_ecef(a.r_ecef_m)) * (b.r_ecef_m - a.r_ecef_m);
    const bool same = std::abs(b.t - a.t) < 5e-4 && a.q == b.q && a.ns == b.ns && std::abs(d.x()) <= kGoldenPosTol_m &&
                      std::abs(d.y()) <= kGoldenPosTol_m && std::abs(d.z()) <= kGoldenPosTol_m;
    if (!same && shown++ < 10)
      ADD_FAILURE() << golden.filename() << " record " << i << " (" << a.t.to_string() << "): Q "
                    << static_cast<int>(a.q) << " -> " << static_cast<int>(b.q) << ", ns " << a.ns << " -> " << b.ns
                    << ", dENU mm " << 1e3 * d.x() << " " << 1e3 * d.y() << " " << 1e3 * d.z()
                    << ", dt s " << (b.t - a.t);
  }
  EXPECT_EQ(shown, 0u) << shown << " records differ; refresh with tests/golden/refresh.sh if intended";
}

void compare_json(const nlohmann::json& g, const nlohmann::json& f, const std::string& path) {
  if (g.is_number_float() || f.is_number_float()) {
    ASSERT_TRUE(f.is_number()) << path << ": " << f;
    EXPECT_NEAR(f.get<double>(), g.get<double>(), kGoldenJsonTol) << path;
    return;
  }
  ASSERT_EQ(g.type(), f.type()) << path << ": " << g << " vs " << f;
  if (g.is_object()) {
    for (const auto& [k, v] : g.items()) {
      if (k == "file") continue;
      ASSERT_TRUE(f.contains(k)) << path << "." << k << " missing";
      compare_json(v, f[k], path + "." + k);
    }
    for (const auto& [k, v] : f.items()) EXPECT_TRUE(g.contains(k)) << path << "." << k << " is new: refresh";
  } else if (g.is_array()) {
    ASSERT_EQ(g.size(), f.size()) << path << ": " << g << " vs " << f;
    for (std::size_t i = 0; i < g.size(); ++i) compare_json(g[i], f[i], path + "[" + std::to_string(i) + "]");
  } else {
    EXPECT_EQ(g, f) << path;
  }
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

// One test, so run.sh (the simulator, two rover runs, two scorings: a few seconds) runs once.
TEST(Golden, OutputsMatchTheCommittedFiles) {
  const fs::path out = fs::temp_directory_path() / ("ldrn_golden_" + std::to_string(::getpid()));
  fs::create_directories(out);
  const std::string cmd = (kGoldenDir / "run.sh").string() + " " + LDRN_BIN_DIR + " " + out.string();
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  for (const std::string run : {"matrtklib_static", "urban_short"}) {
    SCOPED_TRACE(run);
    compare_pos(kGoldenDir / (run + ".pos"), out / (run + ".pos"));
    compare_json(read_json(kGoldenDir / (run + ".eval.json")), read_json(out / (run + ".eval.json")), run);
  }
  fs::remove_all(out);
}

}  // namespace
