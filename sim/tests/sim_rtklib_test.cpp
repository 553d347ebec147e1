// Peer check (slow label): RTKLIB rnx2rtkp on the simulated open-sky-drive (short) fixes more than
// 95 % of epochs within 5 cm against the master and is measurably worse on the 15 km alternate.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "common/metrics/scorer.hpp"
#include "common/solution/pos_file.hpp"
#include "common/solution/truth_file.hpp"
#include "sim/run/run.hpp"

namespace ldrn::sim {
namespace {

namespace fs = std::filesystem;

struct Scored {
  double p_v = 0, d95_fixed_m = 1e9, median_all_m = 1e9;
};

Scored score(const fs::path& pos_path, const solution::TruthTrack& tr) {
  Scored r;
  auto pos = solution::read_pos(pos_path.string());
  if (!pos) return r;
  std::vector<gnss::GpsTime> sched;
  for (const auto& s : tr.samples) sched.push_back(s.t);
  const metrics::Score s = metrics::score_solution(sched, metrics::TrajectoryTruth{tr.samples, 1.0}, pos->records);
  r.p_v = s.p_v.value_or(0);
  r.d95_fixed_m = s.fixed_error.d95_3d_m.value_or(1e9);
  std::vector<double> e;
  for (const auto& ep : s.per_epoch)
    if (ep.err_enu_m) e.push_back(ep.err_enu_m->norm());
  if (!e.empty()) {
    std::nth_element(e.begin(), e.begin() + static_cast<long>(e.size() / 2), e.end());
    r.median_all_m = e[e.size() / 2];
  }
  return r;
}

TEST(SimRtklib, Rnx2rtkpFixesOpenSkyDriveAndDegradesAt15km) {
  if (!fs::exists("/usr/bin/rnx2rtkp")) GTEST_SKIP() << "/usr/bin/rnx2rtkp not installed";
  const fs::path d = fs::temp_directory_path() / ("ldrn_sim_rtklib_" + std::to_string(::getpid()));
  fs::remove_all(d);
  auto sc = load_scenario("sim/scenarios/open-sky-drive.toml", LengthMode::kShort);
  ASSERT_TRUE(sc.ok()) << sc.error().message();
  sc->stations.write_network = false;
  // rnx2rtkp on a clean receiver (what this test is about: our files in RTKLIB). With the
  // calibrated receiver's unflagged slips (sim/data/receiver_calibration.toml) the same run gave
  // P_V 18.7 % against MAST, d95 8.7 cm (docs/receiver.md).
  sc->receiver.model = ReceiverModelKind::kIdeal;
  auto w = build_world(*sc, std::nullopt);
  ASSERT_TRUE(w.ok()) << w.error().message();
  RunOptions ro;
  ro.out_dir = d.string();
  ASSERT_TRUE(run_observations(**w, ro).ok());
  auto tr = solution::read_truth_file((d / "truth.csv").string());
  ASSERT_TRUE(tr.ok());
  Scored res[2];
  const char* st[2] = {"MAST", "ALTM"};
  for (int k = 0; k < 2; ++k) {
    const std::string cmd = "cd '" + d.string() + "' && /usr/bin/rnx2rtkp -k '" + fs::absolute("sim/rtklib/kinematic_l12_gesbas.conf").string() +
                            "' -o rtk_" + st[k] + ".pos rover.obs " + st[k] + ".obs nav.rnx > /dev/null 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    res[k] = score(d / (std::string("rtk_") + st[k] + ".pos"), *tr);
    std::printf("rnx2rtkp open-sky-drive short vs %s: P_V %.1f %%, fixed d95 3D %.3f m, median 3D (all) %.3f m\n", st[k],
                100 * res[k].p_v, res[k].d95_fixed_m, res[k].median_all_m);
  }
  EXPECT_GT(res[0].p_v, 0.95);
  EXPECT_LT(res[0].d95_fixed_m, 0.05);
  EXPECT_GT(res[1].median_all_m, 2.0 * res[0].median_all_m);
  fs::remove_all(d);
}

}  // namespace
}  // namespace ldrn::sim
