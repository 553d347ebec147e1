// The paper's Table 1 on urban-core-drive (issue 10, Show 3): reruns
// `deploy/experiment.sh table1 urban-core-drive --length LENGTH` (deploy/experiments/table1.py)
// and compares its table1.csv with the committed golden file, row by row and column by column:
// the description, the setting, the epoch and fix counts and the sign checks exactly, the
// percentages and metres to one unit in their last written digit (0.01 % / 0.1 mm): a single
// epoch changing state moves P_V of the short run by 0.16 %, far above it. Also checks what the
// table must show whatever its numbers: the golden's rows (all 15 in the short run) with the
// paper's values, dP_F computed against row 1, the checked rows those of Show 3 (2, 4, 8-11, 15).
//   Table1.ShortRunMatchesGolden (label scenario; the short run: 613 epochs, a minute of CPU)
//   Table1Full.FullRunMatchesGolden (label slow; the full run, tests/golden/table1_urban_full.csv)
// Also: with rnx2rtkp installed, rtklib.csv (its three modes beside the baseline row) is scored on
// the baseline row's epochs (not compared with a golden).
// Refresh after a deliberate change: tests/golden/refresh_table1.sh [BUILD_DIR] [short|full].
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "csv_rows.hpp"

namespace {

namespace fs = std::filesystem;
const fs::path kRepo = fs::path(LDRN_SOURCE_DIR);

using ldrn::golden_test::Row;
using ldrn::golden_test::read_csv;


const std::set<std::string> kExact{"scenario", "description", "sign_checked", "sign_ok", "epochs", "fixed", "setting"};

void compare(const std::vector<Row>& golden, const std::vector<Row>& fresh) {
  ASSERT_EQ(fresh.size(), golden.size());
  for (size_t i = 0; i < golden.size(); ++i) {
    SCOPED_TRACE("row " + golden[i].at("scenario"));
    for (const auto& [k, g] : golden[i]) {
      ASSERT_TRUE(fresh[i].count(k)) << k;
      const std::string& f = fresh[i].at(k);
      if (kExact.count(k) || g.empty() || f.empty()) {
        EXPECT_EQ(f, g) << k;
      } else {
        const double tol = k.ends_with("_m") ? 1.5e-4 : 0.015;  // one unit in the last digit
        EXPECT_NEAR(std::stod(f), std::stod(g), tol) << k;
      }
    }
  }
}

// What the table shows whatever its numbers: the rows asked for, in order, the baseline first.
void check_shape(const std::vector<Row>& t, const std::vector<int>& ids) {
  ASSERT_EQ(t.size(), ids.size());
  ASSERT_FALSE(t.empty());
  const std::set<int> checked{2, 4, 8, 9, 10, 11, 15};
  const double base_pf = std::stod(t[0].at("P_F"));
  for (size_t i = 0; i < t.size(); ++i) {
    const int id = std::stoi(t[i].at("scenario"));
    EXPECT_EQ(id, ids[i]);
    EXPECT_EQ(t[i].at("sign_checked"), checked.count(id) ? "1" : "0") << id;
    EXPECT_FALSE(t[i].at("paper_P_F").empty()) << id;
    EXPECT_NEAR(std::stod(t[i].at("dP_F")), std::stod(t[i].at("P_F")) - base_pf, 0.011) << id;
    const double pv = std::stod(t[i].at("P_V")), ps = std::stod(t[i].at("P_S")), pf = std::stod(t[i].at("P_F"));
    EXPECT_NEAR(pv, ps + pf, 0.011) << id;  // every validated epoch is a success or a failure
    // The sign check is made on the unrounded dP_F; the CSV's two decimals show its sign only
    // from 0.005 on (a row 0.003 above the baseline reads 0.00 and is "ok" against a positive paper).
    const double dpf = std::stod(t[i].at("dP_F"));
    if (id > 1 && std::abs(dpf) >= 0.005) {
      const bool ours = dpf > 0, paper = std::stod(t[i].at("paper_dP_F")) > 0;
      EXPECT_EQ(t[i].at("sign_ok"), ours == paper ? "1" : "0") << id;
    }
  }
}

// Reruns the rows of the golden file (all 15 for the short run; the full golden holds the rows
// that were affordable when it was made, docs/table1.md) and compares.
void run_and_compare(const std::string& length, const std::string& golden_name) {
  const auto golden = read_csv(kRepo / "tests" / "golden" / golden_name);
  ASSERT_FALSE(golden.empty());
  std::vector<int> ids;
  std::string rows;
  for (const auto& r : golden) {
    ids.push_back(std::stoi(r.at("scenario")));
    rows += (rows.empty() ? "" : ",") + r.at("scenario");
  }
  if (length == "short") {
    ASSERT_EQ(ids.size(), 15u) << "the short golden run has every row";
  }
  const fs::path out = fs::temp_directory_path() / ("ldrn_table1_" + length + "_" + std::to_string(::getpid()));
  fs::remove_all(out);
  const std::string cmd = (kRepo / "deploy" / "experiment.sh").string() + " table1 urban-core-drive --length " + length +
                          " --rows " + rows + " --out " + out.string() + " > " + (out.string() + ".log") + " 2>&1";
  const std::string env = std::string("LDRN_BIN=") + LDRN_BIN_DIR + " ";
  ASSERT_EQ(std::system((env + cmd).c_str()), 0) << cmd << " (log " << out << ".log)";
  const auto fresh = read_csv(out / "table1.csv");
  check_shape(fresh, ids);
  compare(golden, fresh);
  // rnx2rtkp beside the baseline row (rtklib.csv, not part of the golden): its three modes scored
  // on the baseline row's epochs.
  if (std::system("command -v rnx2rtkp > /dev/null 2>&1") == 0) {
    const auto rtk = read_csv(out / "rtklib.csv");
    EXPECT_EQ(rtk.size(), 3u);
    for (const auto& r : rtk) EXPECT_EQ(r.at("epochs"), fresh[0].at("epochs")) << r.at("mode");
  }
  if (!::testing::Test::HasFailure()) {
    fs::remove_all(out);
    fs::remove(out.string() + ".log");
  }
}

#ifdef LDRN_TABLE1_FULL
TEST(Table1Full, FullRunMatchesGolden) { run_and_compare("full", "table1_urban_full.csv"); }
#else
TEST(Table1, ShortRunMatchesGolden) { run_and_compare("short", "table1_urban_short.csv"); }
#endif

}  // namespace
