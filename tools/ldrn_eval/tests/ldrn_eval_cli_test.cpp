// Runs the ldrn_eval binary: scores real RTKLIB solutions against the recorded peer numbers,
// and checks that bad inputs fail with a location and a non-zero exit code.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace {

namespace fs = std::filesystem;

struct RunResult {
  int exit_code = -1;
  std::string output;  // stdout + stderr
};

RunResult run_eval(const std::string& args) {
  const std::string cmd = std::string(LDRN_EVAL_BIN) + " " + args + " 2>&1";
  RunResult r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  std::size_t n = 0;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.output.append(buf, n);
  const int st = pclose(p);
  r.exit_code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

fs::path shared_data() {
  const char* env = std::getenv("LDRN_SHARED_DATA");
  return env ? fs::path(env) : fs::path("../shared/data");
}

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

double recorded(const fs::path& results, const std::string& file, const std::string& key) {
  std::ifstream in(results);
  std::string line;
  while (std::getline(in, line)) {
    const auto j = nlohmann::json::parse(line);
    if (j.at("file") == file) return j.at(key).get<double>();
  }
  ADD_FAILURE() << file << " not in " << results;
  return -1;
}

// matrtklib_static: RTKLIB kinematic continuous AR vs the rover truth LLH (rover_position.txt).
// The recorded fixed_p95_3d_m (0.0051) was rounded to 0.1 mm; with N = 301 fixed epochs the
// nearest-rank 95th percentile (rank ceil(0.95 * 301) = 286) and numpy's linear percentile
// (position 0.95 * 300 = 285, 0-based) pick the same order statistic, so only rounding differs.
TEST(LdrnEvalCli, MatrtklibStaticMatchesRecordedRtklibScore) {
  const fs::path ds = shared_data() / "matrtklib_static";
  if (!fs::exists(ds)) GTEST_SKIP() << "shared data absent: " << ds;
  const fs::path out = temp_dir("ldrn_eval_cli") / "m.json";
  const auto r = run_eval("--truth-llh 35.13469901,136.97757549,104.8626 --solution " +
                          (ds / "rtklib/out/kin_continuous.pos").string() + " --label rtklib --schedule " +
                          (ds / "rover.obs").string() + " --json " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("rtklib"), std::string::npos);
  const auto j = read_json(out);
  ASSERT_EQ(j.size(), 1u);
  EXPECT_EQ(j[0]["label"], "rtklib");
  EXPECT_EQ(j[0]["epochs"], 301);
  EXPECT_DOUBLE_EQ(j[0]["P_V"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(j[0]["P_S"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(j[0]["P_F"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(j[0]["P_U"].get<double>(), 0.0);
  const fs::path results = ds / "rtklib/results.jsonl";
  EXPECT_NEAR(j[0]["d95_3d_m"].get<double>(), recorded(results, "rtklib/out/kin_continuous.pos", "fixed_p95_3d_m"), 3e-4);
  EXPECT_NEAR(j[0]["d95_h_m"].get<double>(), recorded(results, "rtklib/out/kin_continuous.pos", "fixed_p95_h_m"), 3e-4);
  EXPECT_NEAR(j[0]["d50_3d_m"].get<double>(), recorded(results, "rtklib/out/kin_continuous.pos", "fixed_p50_3d_m"), 3e-4);
  EXPECT_EQ(j[0]["gap_max_s"], 0.0);
  fs::remove_all(out.parent_path());
}

// The solution file as kinematic truth for another solution: two solutions, labels, no
// schedule (the truth file's epochs are used), and plots when gnuplot is present.
TEST(LdrnEvalCli, TrajectoryTruthTwoSolutionsAndPlots) {
  const fs::path ds = shared_data() / "matrtklib_static";
  if (!fs::exists(ds)) GTEST_SKIP() << "shared data absent: " << ds;
  const fs::path dir = temp_dir("ldrn_eval_cli2");
  const auto r = run_eval("--truth " + (ds / "rover_rtk.pos").string() + " --solution " +
                          (ds / "rtklib/out/kin_continuous.pos").string() + " --label a --solution " +
                          (ds / "rtklib/out/kin_instantaneous.pos").string() + " --label b --json " +
                          (dir / "o.json").string() + " --plots " + (dir / "plots").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("using the 301 epochs of the truth file"), std::string::npos) << r.output;
  const auto j = read_json(dir / "o.json");
  ASSERT_EQ(j.size(), 2u);
  EXPECT_EQ(j[1]["label"], "b");
  EXPECT_EQ(j[0]["epochs"], 301);
  EXPECT_LT(j[0]["d95_3d_m"].get<double>(), 0.02);  // two RTK solutions of one antenna agree
  if (std::system("gnuplot --version >/dev/null 2>&1") == 0) {
    EXPECT_TRUE(fs::exists(dir / "plots" / "error_cdf.png")) << r.output;
    EXPECT_TRUE(fs::exists(dir / "plots" / "error_time_0_a.png")) << r.output;
    EXPECT_GT(fs::file_size(dir / "plots" / "error_cdf.png"), 1000u);
  }
  fs::remove_all(dir);
}

TEST(LdrnEvalCli, BadInputsFailWithLocation) {
  const fs::path dir = temp_dir("ldrn_eval_cli3");
  const fs::path bad = dir / "bad.pos";
  {
    std::ofstream(bad) << "%  GPST          latitude(deg) longitude(deg)  height(m)   Q  ns   sdn(m)   "
                          "sde(m)   sdu(m)  sdne(m)  sdeu(m)  sdun(m) age(s)  ratio\n"
                          "2320 116400.000   35.1346990x4  136.977575476   104.8593   1  15   0.0038   "
                          "0.0034   0.0079   0.0012  -0.0019  -0.0031   0.00   34.0\n";
  }
  auto r = run_eval("--truth-llh 35,136,100 --solution " + bad.string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find(bad.string() + ":2:latitude"), std::string::npos) << r.output;

  r = run_eval("--truth-llh 35,136 --solution " + bad.string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("--truth-llh"), std::string::npos) << r.output;

  r = run_eval("--truth-ecef 1,2,3 --solution " + bad.string());
  EXPECT_EQ(r.exit_code, 1);

  r = run_eval("--truth " + (dir / "missing.csv").string() + " --solution " + bad.string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("missing.csv"), std::string::npos) << r.output;

  r = run_eval("--truth-llh 35,136,100");  // no --solution: CLI usage error
  EXPECT_NE(r.exit_code, 0);
  r = run_eval("--truth-llh 35,136,100 --truth-ecef 1,2,3 --solution " + bad.string());
  EXPECT_NE(r.exit_code, 0);

  const fs::path sched = dir / "sched.obs";
  std::ofstream(sched) << "not a rinex file\n";
  r = run_eval("--truth-llh 35,136,100 --solution " + bad.string() + " --schedule " + sched.string());
  EXPECT_EQ(r.exit_code, 1);
  fs::remove_all(dir);
}

// Static truth without a schedule is refused (epochs no solution produced would vanish).
TEST(LdrnEvalCli, StaticTruthNeedsSchedule) {
  const fs::path dir = temp_dir("ldrn_eval_cli5");
  const fs::path sol = dir / "s.pos";
  std::ofstream(sol) << "2086 259200.000   35.000000000  137.000000000   100.0000   1  15   0.0038   0.0034   0.0079   "
                        "0.0012  -0.0019  -0.0031   0.00   34.0\n";
  const auto r = run_eval("--truth-llh 35,137,100 --solution " + sol.string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("--schedule"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

// A 5 Hz RINEX schedule of 6 epochs: one with a bad satellite id (time readable), one with a
// bad epoch line (time unknown). The solution: the 4 good epochs, fixed, tagged 5 ms late
// (receiver-clock-corrected time tags). All 4 match; N = 6, P_V = 4/6.
TEST(LdrnEvalCli, RinexScheduleMalformedEpochsAndOffsetTags) {
  const fs::path dir = temp_dir("ldrn_eval_cli6");
  {
    std::ofstream o(dir / "r.obs");
    o << "     3.04           OBSERVATION DATA    G                   RINEX VERSION / TYPE\n"
         "G    1 C1C                                                  SYS / # / OBS TYPES\n"
         "  2020     1     1     0     0    0.0000000     GPS         TIME OF FIRST OBS\n"
         "                                                            END OF HEADER\n";
    const char* sec[] = {"  0.0000000", "  0.2000000", "  0.4000000", "  0.6000000", "  0.8000000", "  1.0000000"};
    for (int i = 0; i < 6; ++i) {
      if (i == 3) o << "> 2020 01 41 00 00" << sec[i] << "  0  1\n";  // day 41: bad epoch line
      else o << "> 2020 01 01 00 00" << sec[i] << "  0  1\n";
      o << (i == 1 ? "G#1" : "G01") << "  20000000.000\n";             // epoch 1: bad satellite
    }
    std::ofstream p(dir / "s.pos");
    for (const char* tow : {"259200.005", "259200.405", "259200.805", "259201.005"})
      p << "2086 " << tow << "   35.000000000  137.000000000   100.0000   1  15   0.0038   0.0034   0.0079   0.0012  "
                             "-0.0019  -0.0031   0.00   34.0\n";
  }
  const std::string base = "--truth-llh 35,137,100 --schedule " + (dir / "r.obs").string() + " --solution " +
                           (dir / "s.pos").string() + " --json " + (dir / "o.json").string();
  auto r = run_eval(base);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("1 with a readable time, 1 without"), std::string::npos) << r.output;
  auto j = read_json(dir / "o.json")[0];
  EXPECT_EQ(j["schedule_epochs"], 6);
  EXPECT_EQ(j["schedule_malformed"], 2);
  EXPECT_EQ(j["schedule_untimed"], 1);
  EXPECT_EQ(j["epochs"], 6);
  EXPECT_EQ(j["records_matched"], 4);
  EXPECT_EQ(j["records_outside_schedule"], 0);
  EXPECT_NEAR(j["P_V"].get<double>(), 4.0 / 6.0, 1e-12);
  EXPECT_EQ(j["no_solution"], 2);

  r = run_eval(base + " --time-tolerance-s 0.001");  // the old tolerance: nothing matches
  ASSERT_EQ(r.exit_code, 0) << r.output;
  j = read_json(dir / "o.json")[0];
  EXPECT_EQ(j["records_outside_schedule"], 4);
  EXPECT_EQ(j["P_V"].get<double>(), 0.0);

  r = run_eval(base + " --time-tolerance-s 0.1");  // half the 0.2 s interval: refused
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("--time-tolerance-s"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

// The integer check: one fixed epoch whose DD integer is off by one cycle with a 1 cm error is a
// proxy success and an integer failure; bad rows and missing options fail with a location.
TEST(LdrnEvalCli, IntegerCheckAgainstTrueAmbiguities) {
  const fs::path dir = temp_dir("ldrn_eval_cli7");
  {
    std::ofstream t(dir / "truth.csv");
    t << "gps_week,gps_tow_s,lat_deg,lon_deg,h_m\n";
    for (int i = 0; i < 2; ++i) t << "2320," << 116400 + i << ",35.0,137.0,100.0\n";
    std::ofstream s(dir / "sol.pos");
    for (const char* tow : {"116400.000", "116401.000"})
      s << "2320 " << tow << "   35.000000000  137.000000000   100.0100   1  15   0.0038   0.0034   0.0079   0.0012  "
                             "-0.0019  -0.0031   0.00   34.0\n";
    std::ofstream a(dir / "amb.csv");
    a << "receiver,gps_week,gps_tow_s,sat,signal,ambiguity_cyc,path\n";
    for (const char* rx : {"ROVR", "MAST"})
      for (const char* sat : {"G01", "G02"}) a << rx << ",2320,116400.000," << sat << ",1C,0,los\n";
    std::ofstream f(dir / "fix.csv");
    f << "gps_week,gps_tow_s,sat,ref,band,n_cyc\n2320,116400.000,G02,G01,1,0\n2320,116401.000,G02,G01,1,1\n";
    std::ofstream b(dir / "bad.csv");
    b << "gps_week,gps_tow_s,sat,ref,band,n_cyc\n2320,116400.000,G02,G01,1,x\n";
  }
  const std::string base = "--truth " + (dir / "truth.csv").string() + " --solution " + (dir / "sol.pos").string() +
                           " --true-ambiguities " + (dir / "amb.csv").string();
  auto r = run_eval(base + " --ambiguity-base MAST --fixed-integers " + (dir / "fix.csv").string() + " --json " +
                    (dir / "o.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("P_Fi%"), std::string::npos) << r.output;
  const auto j = read_json(dir / "o.json")[0];
  EXPECT_DOUBLE_EQ(j["P_F"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(j["P_F_integer"].get<double>(), 0.5);
  EXPECT_EQ(j["integer_failures_within_threshold"], 1);
  r = run_eval(base + " --fixed-integers " + (dir / "fix.csv").string());  // no --ambiguity-base
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("--ambiguity-base"), std::string::npos) << r.output;
  r = run_eval(base + " --ambiguity-base MAST --fixed-integers " + (dir / "bad.csv").string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("bad.csv:2:n_cyc"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

// A hand-made CSV truth and solution: a known wrong fix, a float epoch and a missing epoch.
TEST(LdrnEvalCli, CsvTruthKnownScore) {
  const fs::path dir = temp_dir("ldrn_eval_cli4");
  {
    std::ofstream t(dir / "truth.csv");
    t << "gps_week,gps_tow_s,lat_deg,lon_deg,h_m,vn_mps\n";
    for (int i = 0; i < 5; ++i) t << "2320," << 116400 + i << ",35.0,137.0,100.0,0\n";
    std::ofstream s(dir / "sol.pos");
    const char* rows[] = {
        "2320 116400.000   35.000000000  137.000000000   100.0100   1  15   0.0038   0.0034   0.0079   0.0012  -0.0019  -0.0031   0.00   34.0",
        "2320 116401.000   35.000000000  137.000000000   101.0000   1  15   0.0038   0.0034   0.0079   0.0012  -0.0019  -0.0031   0.00   34.0",
        "2320 116402.000   35.000000000  137.000000000   100.0000   2  15   0.0038   0.0034   0.0079   0.0012  -0.0019  -0.0031   0.00    1.0",
        "2320 116404.000   35.000000000  137.000000000   100.0200   1  15   0.0038   0.0034   0.0079   0.0012  -0.0019  -0.0031   0.00   34.0"};
    for (const char* row : rows) s << row << "\n";
  }
  const auto r = run_eval("--truth " + (dir / "truth.csv").string() + " --solution " + (dir / "sol.pos").string() +
                          " --json " + (dir / "o.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = read_json(dir / "o.json")[0];
  EXPECT_EQ(j["epochs"], 5);
  EXPECT_DOUBLE_EQ(j["P_V"].get<double>(), 0.6);
  EXPECT_DOUBLE_EQ(j["P_S"].get<double>(), 0.4);
  EXPECT_DOUBLE_EQ(j["P_F"].get<double>(), 0.2);
  EXPECT_NEAR(j["d95_3d_m"].get<double>(), 1.0, 1e-4);
  EXPECT_NEAR(j["d95_v_m"].get<double>(), 1.0, 1e-4);
  EXPECT_NEAR(j["d95_h_m"].get<double>(), 0.0, 1e-4);
  EXPECT_EQ(j["gap_lengths_epochs"], nlohmann::json::array({2}));
  EXPECT_DOUBLE_EQ(j["gap_max_s"].get<double>(), 2.0);
  EXPECT_EQ(j["wrong_fix_runs"], 1);
  fs::remove_all(dir);
}

}  // namespace
