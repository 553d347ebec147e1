// The paper's Table-2 protocol (issue 10): runs `deploy/experiment.sh table2 urban-core-drive
// --length short` (deploy/experiments/table2.py: rnx2rtkp in three modes on the Table-1 baseline
// row's files, then our engine up the ladder deploy/experiments/table2_ladder.toml until its P_F
// is at most the reference mode's) and checks what the protocol must deliver whatever the numbers:
//  - the three rnx2rtkp modes scored on exactly the epochs our rungs were scored on, with fixes
//    (a broken conf, antenna file or time matching gives none), P_V = P_S + P_F;
//  - the reference is the mode with the most correct fixes (P_S), its P_F the target;
//  - the chosen rung is the FIRST rung with P_F <= the target (every rung before it above), or the
//    ladder is exhausted (every rung above) and the last rung is reported as such;
//  - rung 0 is our engine at its defaults: the same P_V / P_S / P_F / fixed as row 1 of the
//    Table-1 golden (tests/golden/table1_urban_short.csv, the same seed and observations);
//  - table2.csv has the chosen rung, the defaults (unless they are the chosen rung) and each mode.
// Label scenario: one short simulator run, nine engine runs and three rnx2rtkp runs on 613 epochs.
// Skips when rnx2rtkp (Debian package rtklib) is not installed.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "csv_rows.hpp"

namespace {

namespace fs = std::filesystem;
const fs::path kRepo = fs::path(LDRN_SOURCE_DIR);

using ldrn::golden_test::Row;
using ldrn::golden_test::read_csv;

bool have_rnx2rtkp() { return std::system("command -v rnx2rtkp > /dev/null 2>&1") == 0; }

TEST(Table2, ProtocolAgainstRnx2rtkpOnTheBaselineRow) {
  if (!have_rnx2rtkp()) GTEST_SKIP() << "rnx2rtkp not installed (Debian package rtklib): no reference for Table 2";
  const fs::path out = fs::temp_directory_path() / ("ldrn_table2_short_" + std::to_string(::getpid()));
  fs::remove_all(out);
  const std::string cmd = std::string("LDRN_BIN=") + LDRN_BIN_DIR + " " + (kRepo / "deploy" / "experiment.sh").string() +
                          " table2 urban-core-drive --length short --out " + out.string() + " > " + out.string() +
                          ".log 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd << " (log " << out << ".log)";

  const auto rtk = read_csv(out / "rtklib.csv");
  const auto ladder = read_csv(out / "ladder.csv");
  const auto table = read_csv(out / "table2.csv");
  std::ifstream js(out / "table2.json");
  ASSERT_TRUE(js);
  const auto sum = nlohmann::json::parse(js);
  ASSERT_FALSE(ladder.empty());
  const std::string epochs = ladder[0].at("epochs");

  // RTKLIB: three modes, the same epochs, fixes, P_V = P_S + P_F.
  ASSERT_EQ(rtk.size(), 3u);
  const std::vector<std::string> modes{"instantaneous", "continuous", "fix-and-hold"};
  double best_ps = -1;
  for (size_t i = 0; i < rtk.size(); ++i) {
    SCOPED_TRACE(rtk[i].at("mode"));
    EXPECT_EQ(rtk[i].at("mode"), modes[i]);
    EXPECT_EQ(rtk[i].at("epochs"), epochs) << "rnx2rtkp scored on another schedule than our rungs";
    EXPECT_GT(std::stoi(rtk[i].at("fixed")), 0) << "rnx2rtkp fixed nothing: conf, antenna file or matching broken";
    EXPECT_NEAR(std::stod(rtk[i].at("P_V")), std::stod(rtk[i].at("P_S")) + std::stod(rtk[i].at("P_F")), 0.011);
    best_ps = std::max(best_ps, std::stod(rtk[i].at("P_S")));
  }
  // The reference: the mode with the most correct fixes.
  const std::string ref_mode = sum.at("reference_mode");
  const auto ref = std::find_if(rtk.begin(), rtk.end(), [&](const Row& r) { return r.at("mode") == ref_mode; });
  ASSERT_NE(ref, rtk.end());
  EXPECT_NEAR(std::stod(ref->at("P_S")), best_ps, 1e-9);
  const double target = sum.at("reference_P_F");
  EXPECT_NEAR(100 * target, std::stod(ref->at("P_F")), 0.006);
  EXPECT_EQ(std::to_string(sum.at("epochs").get<int>()), epochs);

  // The ladder: every rung on the same epochs; the chosen rung the first at or below the target.
  const int n = std::stoi(epochs);
  const bool met = sum.at("met");
  const int chosen = sum.at("chosen_rung");
  ASSERT_EQ(static_cast<int>(ladder.size()), sum.at("rungs_run").get<int>());
  for (size_t i = 0; i < ladder.size(); ++i) {
    SCOPED_TRACE("rung " + ladder[i].at("rung"));
    EXPECT_EQ(ladder[i].at("rung"), std::to_string(i));
    EXPECT_EQ(ladder[i].at("epochs"), epochs);
    const bool meets = std::stoi(ladder[i].at("failures")) <= target * n + 1e-9;
    EXPECT_EQ(ladder[i].at("meets_reference"), meets ? "1" : "0");
    if (met && static_cast<int>(i) < chosen) {
      EXPECT_FALSE(meets) << "an earlier rung already met the target";
    }
    if (met && static_cast<int>(i) == chosen) {
      EXPECT_TRUE(meets);
    }
    if (!met) {
      EXPECT_FALSE(meets);
    }
  }
  if (!met) {
    EXPECT_EQ(chosen, static_cast<int>(ladder.size()) - 1) << "exhausted: the last rung is reported";
  }

  // Rung 0 is the Table-1 baseline row (defaults, the same observations).
  const auto t1 = read_csv(kRepo / "tests" / "golden" / "table1_urban_short.csv");
  ASSERT_FALSE(t1.empty());
  ASSERT_EQ(t1[0].at("scenario"), "1");
  for (const char* k : {"P_V", "P_S", "P_F"}) EXPECT_NEAR(std::stod(ladder[0].at(k)), std::stod(t1[0].at(k)), 0.015) << k;
  EXPECT_EQ(ladder[0].at("fixed"), t1[0].at("fixed"));
  EXPECT_EQ(ladder[0].at("epochs"), t1[0].at("epochs"));

  // table2.csv: the chosen rung first (with the paper's PpRx-PpEngine), then the defaults unless
  // they are the chosen rung, then each mode, the reference one with the paper's commercial RTK.
  ASSERT_EQ(table.size(), chosen == 0 ? 4u : 5u);
  EXPECT_EQ(table[0].at("role").rfind(met ? "ours_chosen" : "ours_exhausted", 0), 0u) << table[0].at("role");
  EXPECT_EQ(table[0].at("paper_availability"), "77.0");
  int refs = 0;
  for (const auto& r : table) {
    EXPECT_EQ(r.at("epochs"), epochs);
    if (r.at("role") == "rtklib_reference") {
      ++refs;
      EXPECT_EQ(r.at("system"), "rnx2rtkp " + ref_mode);
      EXPECT_EQ(r.at("paper_P_F"), "0.8");
    }
  }
  EXPECT_EQ(refs, 1);
  EXPECT_TRUE(fs::exists(out / "table2.md"));
  if (!::testing::Test::HasFailure()) {
    fs::remove_all(out);
    fs::remove(out.string() + ".log");
  }
}

}  // namespace
