// Bad input: fatal header errors name file:line:field; bad epochs are skipped and counted.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "common/rinex/obs.hpp"

namespace ldrn::rinex {
namespace {

const std::string kHeader =
    "     3.04           OBSERVATION DATA    G                   RINEX VERSION / TYPE\n"
    "G    4 C1C L1C D1C S1C                                      SYS / # / OBS TYPES\n"
    "  2020     1     1     0     0    0.0000000     GPS         TIME OF FIRST OBS\n"
    "                                                            END OF HEADER\n";  // lines 1-4

std::string epoch(int sec, int nsat = 2) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "> 2020 01 01 00 00 %2d.0000000  0 %2d\n", sec, nsat);
  std::string s = buf;
  for (int k = 1; k <= nsat; ++k) {
    std::snprintf(buf, sizeof buf, "G%02d  20000000.%03d 6 100000000.000 6      -100.000 6        40.000\n", k, sec);
    s += buf;
  }
  return s;
}

struct Outcome {
  std::vector<gnss::ObsEpoch> epochs;
  ReadStats stats;
};

Outcome read_all(const std::string& text) {
  Outcome o;
  auto r = read_obs_string(text, "t.obs", nullptr, &o.stats);
  EXPECT_TRUE(r.ok()) << r.error().message();
  if (r) o.epochs = *r;
  return o;
}

gnss::Error open_error(const std::string& text) {
  auto r = ObsReader::from_string(text, "t.obs");
  EXPECT_FALSE(r.ok());
  return r ? gnss::Error{} : r.error();
}

TEST(ObsMalformed, CleanInputBaseline) {
  const auto o = read_all(kHeader + epoch(0) + epoch(1) + epoch(2));
  EXPECT_EQ(o.epochs.size(), 3u);
  EXPECT_EQ(o.stats.error_count, 0u);
  EXPECT_DOUBLE_EQ(*o.epochs[2].sats[1].signals[0].pseudorange_m, 20000000.002);
}

TEST(ObsMalformed, EmptyAndMissingFiles) {
  EXPECT_EQ(open_error("").what, "empty file");
  auto r = ObsReader::open("/nonexistent/dir/x.obs");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().where, "/nonexistent/dir/x.obs");
  auto rr = read_obs("/nonexistent/dir/x.obs");
  EXPECT_FALSE(rr.ok());
}

TEST(ObsMalformed, NotAnObservationFile) {
  EXPECT_EQ(open_error("hello world\n").where, "t.obs:1:RINEX VERSION / TYPE");
  const auto nav = open_error("     3.04           N: GNSS NAV DATA    M                   RINEX VERSION / TYPE\n");
  EXPECT_NE(nav.what.find("not an observation file"), std::string::npos);
  EXPECT_NE(open_error("1.0                 COMPACT RINEX FORMAT                    CRINEX VERS   / TYPE\n")
                .what.find("CRINEX"),
            std::string::npos);
  EXPECT_NE(open_error("     9.99           OBSERVATION DATA    G                   RINEX VERSION / TYPE\n")
                .what.find("unsupported"),
            std::string::npos);
}

TEST(ObsMalformed, BinaryGarbage) {
  std::string g;
  uint32_t x = 12345;
  for (int i = 0; i < 100000; ++i) {
    x = x * 1664525u + 1013904223u;
    g += static_cast<char>(x >> 24);
  }
  const auto e = open_error(g);
  EXPECT_EQ(e.where.substr(0, 8), "t.obs:1:");
  // Garbage after a good header: every line is an error or skipped, nothing crashes.
  ReadStats st;
  auto r = read_obs_string(kHeader + g, "t.obs", nullptr, &st);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->empty());
  EXPECT_GE(st.error_count, 1u);
}

TEST(ObsMalformed, HeaderErrorsNameLineAndField) {
  std::string bad_pos = kHeader;
  bad_pos.insert(bad_pos.find("  2020"),
                 " -3817680.98x1  3562840.0688  3650158.4543                  APPROX POSITION XYZ\n");
  EXPECT_EQ(open_error(bad_pos).where, "t.obs:3:APPROX POSITION XYZ");

  std::string bad_count = kHeader;
  bad_count.replace(bad_count.find("G    4"), 6, "G   4x");
  EXPECT_EQ(open_error(bad_count).where, "t.obs:2:SYS / # / OBS TYPES");

  std::string short_list = kHeader;  // 15 types announced, only 4 given, no continuation line
  short_list.replace(short_list.find("G    4"), 6, "G   15");
  const auto e = open_error(short_list);
  EXPECT_EQ(e.where, "t.obs:2:SYS / # / OBS TYPES");

  std::string bad_time = kHeader;
  bad_time.replace(bad_time.find("  2020     1"), 12, "  2020    13");
  EXPECT_EQ(open_error(bad_time).where, "t.obs:3:TIME OF FIRST OBS");

  // No END OF HEADER.
  EXPECT_EQ(open_error(kHeader.substr(0, kHeader.find("    END OF HEADER") - 56)).where.substr(0, 6), "t.obs:");
  const std::string no_types =
      "     3.04           OBSERVATION DATA    G                   RINEX VERSION / TYPE\n"
      "                                                            END OF HEADER\n";
  EXPECT_EQ(open_error(no_types).where, "t.obs:2:SYS / # / OBS TYPES");
}

TEST(ObsMalformed, TruncatedMidEpoch) {
  std::string text = kHeader + epoch(0) + epoch(1);
  text += epoch(2).substr(0, 60);  // epoch line + part of the first satellite line; EOF
  const auto o = read_all(text);
  EXPECT_EQ(o.epochs.size(), 2u);
  EXPECT_EQ(o.stats.skipped_epochs, 1u);
  EXPECT_EQ(o.stats.skipped_values, 1u);  // the L1C field cut short by the end of the line
  ASSERT_EQ(o.stats.errors.size(), 2u);
  EXPECT_EQ(o.stats.errors[0].where, "t.obs:12:L1C");
  EXPECT_EQ(o.stats.errors[1].where, "t.obs:12:epoch");
  // The epoch line parsed: its time is kept for the scorer.
  ASSERT_EQ(o.stats.skipped_epoch_times.size(), 1u);
  EXPECT_EQ(o.stats.skipped_epoch_times[0] - o.epochs[0].time, 2.0);
}

TEST(ObsMalformed, TruncatedByNextEpoch) {
  std::string e1 = epoch(1);
  e1 = e1.substr(0, e1.rfind("G02"));  // epoch 1 announces 2 satellites but has 1
  const auto o = read_all(kHeader + epoch(0) + e1 + epoch(2));
  ASSERT_EQ(o.epochs.size(), 2u);
  EXPECT_EQ(o.stats.skipped_epochs, 1u);
  EXPECT_EQ(o.stats.errors.at(0).where, "t.obs:10:epoch");
  EXPECT_EQ(o.epochs[1].time - o.epochs[0].time, 2.0);  // the following epoch survives
  ASSERT_EQ(o.stats.skipped_epoch_times.size(), 1u);
  EXPECT_EQ(o.stats.skipped_epoch_times[0] - o.epochs[0].time, 1.0);
}

TEST(ObsMalformed, BadNumberFieldSkipsOnlyTheValue) {
  std::string e1 = epoch(1);
  e1.replace(e1.find("100000000.000"), 13, "1000x0000.000");
  const auto o = read_all(kHeader + epoch(0) + e1 + epoch(2));
  ASSERT_EQ(o.epochs.size(), 3u);
  EXPECT_EQ(o.stats.skipped_epochs, 0u);
  EXPECT_EQ(o.stats.skipped_values, 1u);
  ASSERT_EQ(o.stats.errors.size(), 1u);
  EXPECT_EQ(o.stats.errors[0].where, "t.obs:9:L1C");
  const auto& g01 = o.epochs[1].sats[0].signals[0];
  EXPECT_FALSE(g01.carrier_cyc.has_value());
  EXPECT_TRUE(g01.pseudorange_m.has_value());
  EXPECT_TRUE(g01.doppler_hz.has_value());
}

TEST(ObsMalformed, BadEpochLineResynchronises) {
  std::string e1 = epoch(1);
  e1.replace(e1.find("01 00 00"), 2, "41");  // day 41
  std::string e2 = epoch(2);
  e2.replace(e2.find(" 0  2"), 5, " 0 2x");  // bad numsat
  const auto o = read_all(kHeader + epoch(0) + e1 + e2 + epoch(3));
  ASSERT_EQ(o.epochs.size(), 2u);
  EXPECT_EQ(o.stats.skipped_epochs, 2u);
  ASSERT_EQ(o.stats.errors.size(), 2u);
  EXPECT_EQ(o.stats.errors[0].where, "t.obs:8:day");
  EXPECT_EQ(o.stats.errors[1].where, "t.obs:11:numsat");
  EXPECT_EQ(o.epochs[1].time - o.epochs[0].time, 3.0);
  EXPECT_TRUE(o.stats.skipped_epoch_times.empty());  // unreadable epoch lines: time unknown
}

TEST(ObsMalformed, BadSatelliteIdAndAbsurdCounts) {
  std::string e1 = epoch(1);
  e1.replace(e1.find("G01"), 3, "G#1");
  const auto o = read_all(kHeader + epoch(0) + e1 + epoch(2));
  EXPECT_EQ(o.epochs.size(), 2u);
  EXPECT_EQ(o.stats.skipped_epochs, 1u);
  EXPECT_EQ(o.stats.errors.at(0).where, "t.obs:9:satellite");
  ASSERT_EQ(o.stats.skipped_epoch_times.size(), 1u);
  EXPECT_EQ(o.stats.skipped_epoch_times[0] - o.epochs[0].time, 1.0);
  // numsat 999 with two satellite lines: truncated by EOF, no over-allocation trouble.
  const auto o2 = read_all(kHeader + "> 2020 01 01 00 00  0.0000000  0999\n" + epoch(1).substr(36));
  EXPECT_EQ(o2.epochs.size(), 0u);
  EXPECT_EQ(o2.stats.skipped_epochs, 1u);
  // Unknown system letters are skipped silently; undeclared systems are reported.
  const auto o3 = read_all(kHeader + "> 2020 01 01 00 00  0.0000000  0  3\n"
                                     "X05  20000000.000\n"
                                     "E05  20000000.000\n"
                                     "G05  20000000.000\n");
  ASSERT_EQ(o3.epochs.size(), 1u);
  EXPECT_EQ(o3.epochs[0].sats.size(), 1u);
  EXPECT_EQ(o3.stats.error_count, 1u);
  EXPECT_EQ(o3.stats.skipped_epochs, 0u);
}

TEST(ObsMalformed, OneMegabyteLine) {
  const std::string huge(1 << 20, '7');
  // In the data: counted as an error; the reader goes on with the next epoch.
  const auto o = read_all(kHeader + epoch(0) + huge + "\n" + epoch(1));
  EXPECT_EQ(o.epochs.size(), 2u);
  EXPECT_GE(o.stats.error_count, 1u);
  EXPECT_EQ(o.stats.errors.at(0).where, "t.obs:8:line");
  // Inside an epoch: the epoch is skipped.
  std::string e1 = epoch(1);
  e1.insert(e1.find("G02"), huge + "\n");
  const auto o2 = read_all(kHeader + e1 + epoch(2));
  EXPECT_EQ(o2.epochs.size(), 1u);
  EXPECT_EQ(o2.stats.skipped_epochs, 1u);
  // In the header: fatal.
  EXPECT_EQ(open_error(kHeader.substr(0, 162) + huge + "\n" + kHeader.substr(162)).where, "t.obs:3:line");
  // The same through a file stream (chunked reading path), without a final newline.
  const auto path = std::filesystem::temp_directory_path() / "ldrn_rinex_hugeline.obs";
  {
    std::ofstream f(path, std::ios::binary);
    f << kHeader << epoch(0) << huge << huge << "\n" << epoch(1) << huge;
  }
  ReadStats st;
  auto r = read_obs(path.string(), nullptr, &st);
  std::filesystem::remove(path);
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_EQ(r->size(), 2u);
  EXPECT_EQ(st.error_count, 2u);
  ASSERT_EQ(st.errors.size(), 2u);
  EXPECT_EQ(st.errors[0].where, path.string() + ":8:line");
  EXPECT_EQ(st.errors[1].where, path.string() + ":12:line");
}

TEST(ObsMalformed, ErrorStorageIsCappedButCountsAreExact) {
  std::string text = kHeader;
  for (int i = 0; i < 300; ++i) {
    std::string e = epoch(i % 60, 1);
    e.replace(e.find("20000000."), 9, "2000x000.");
    text += e;
  }
  const auto o = read_all(text);
  EXPECT_EQ(o.epochs.size(), 300u);
  EXPECT_EQ(o.stats.skipped_values, 300u);
  EXPECT_EQ(o.stats.error_count, 300u);
  EXPECT_EQ(o.stats.errors.size(), kMaxStoredErrors);
}

TEST(ObsMalformed, Rinex2BadAndTruncatedEpochs) {
  const std::string h2 =
      "     2.11           OBSERVATION DATA    G (GPS)             RINEX VERSION / TYPE\n"
      "     2    C1    L1                                          # / TYPES OF OBSERV\n"
      "                                                            END OF HEADER\n";
  auto ep = [](int sec, int nsat) {
    char buf[96];
    std::snprintf(buf, sizeof buf, " 20  1  1  0  0 %2d.0000000  0%3d", sec, nsat);
    std::string s = buf;
    for (int k = 1; k <= nsat; ++k) s += "G" + std::string(k < 10 ? "0" : "") + std::to_string(k);
    s += "\n";
    for (int k = 1; k <= nsat; ++k) s += "  20000000.000   100000000.000\n";
    return s;
  };
  std::string bad = ep(1, 2);
  bad.replace(bad.find(" 1  1  0"), 2, "13");  // month 13
  std::string trunc = ep(2, 3);
  trunc = trunc.substr(0, trunc.rfind("  2000"));
  ReadStats st;
  auto r = read_obs_string(h2 + ep(0, 2) + bad + trunc + ep(3, 2) + ep(4, 1).substr(0, 36), "t.11o", nullptr, &st);
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_EQ(r->size(), 2u);
  EXPECT_EQ(st.skipped_epochs, 3u);
  ASSERT_EQ(st.errors.size(), 3u);
  EXPECT_EQ(st.errors[0].where, "t.11o:7:epoch");
  EXPECT_EQ(st.errors[1].where, "t.11o:13:epoch");
  EXPECT_EQ(st.errors[2].where, "t.11o:16:epoch");
}

}  // namespace
}  // namespace ldrn::rinex
