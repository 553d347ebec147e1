#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "common/antex/antex.hpp"
#include "common/antex/tests/antex_fixture.hpp"

namespace ldrn::antex {
namespace {

using test::synthetic_antex;

std::string igs05_path() {
  const char* d = std::getenv("LDRN_SHARED_DATA");
  return std::string(d ? d : "/work/shared/data") + "/nav_antex/igs05.atx";
}

// Replace the first occurrence of `from` (must exist) by `to`.
std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const auto p = s.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  if (p != std::string::npos) s.replace(p, from.size(), to);
  return s;
}

// Remove the n-th (1-based) line.
std::string without_line(const std::string& s, int n) {
  std::istringstream in(s);
  std::string out, line;
  for (int i = 1; std::getline(in, line); ++i) {
    if (i != n) out += line + "\n";
  }
  return out;
}

TEST(AntexReader, SyntheticStructure) {
  const auto r = parse_antex(synthetic_antex(), "mem.atx");
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_DOUBLE_EQ(r->version, 1.4);
  EXPECT_EQ(r->pcv_type, 'A');
  EXPECT_EQ(r->satellite_antenna_count, 1u);
  ASSERT_EQ(r->antennas.size(), 3u);
  const Antenna& a = r->antennas[0];
  EXPECT_EQ(a.type, "TST1000");
  EXPECT_EQ(a.radome, "NONE");
  EXPECT_EQ(a.serial, "");
  EXPECT_EQ(r->antennas[1].serial, "12345");
  ASSERT_EQ(a.freqs.size(), 2u);
  const FreqPattern* g1 = a.find("G01");
  ASSERT_NE(g1, nullptr);
  EXPECT_EQ(a.find("E01"), nullptr);
  EXPECT_DOUBLE_EQ(g1->pco_neu_m.x(), 0.001);
  EXPECT_DOUBLE_EQ(g1->pco_neu_m.y(), -0.002);
  EXPECT_DOUBLE_EQ(g1->pco_neu_m.z(), 0.060);
  EXPECT_DOUBLE_EQ(g1->zen1_deg, 0.0);
  EXPECT_DOUBLE_EQ(g1->zen2_deg, 90.0);
  EXPECT_DOUBLE_EQ(g1->dzen_deg, 30.0);
  EXPECT_DOUBLE_EQ(g1->dazi_deg, 120.0);
  ASSERT_EQ(g1->noazi_m.size(), 4u);
  EXPECT_DOUBLE_EQ(g1->noazi_m[3], 0.003);
  ASSERT_EQ(g1->azi_m.size(), 4u);
  EXPECT_DOUBLE_EQ(g1->azi_m[1][3], 0.004);
  EXPECT_DOUBLE_EQ(g1->azi_m[2][2], -0.003);
  // FREQ RMS block must not have replaced the G01 values
  EXPECT_DOUBLE_EQ(a.find("G01")->pco_neu_m.z(), 0.060);
}

TEST(AntexReader, LookupPrefersTypeMeanAndFallsBackToNone) {
  const auto r = parse_antex(synthetic_antex(), "mem.atx");
  ASSERT_TRUE(r.ok()) << r.error().message();
  const AntexFile& f = *r;
  const Antenna* a = f.find("TST1000");
  ASSERT_NE(a, nullptr);
  EXPECT_TRUE(a->serial.empty());

  const auto combined = f.lookup("TST1000         NONE");
  EXPECT_EQ(combined.antenna, a);
  EXPECT_FALSE(combined.radome_fallback);

  const auto fb = f.lookup("TST1000", "SCIS");
  EXPECT_EQ(fb.antenna, a);
  EXPECT_TRUE(fb.radome_fallback);
  const auto fb2 = f.lookup("TST1000         SCIS");
  EXPECT_EQ(fb2.antenna, a);
  EXPECT_TRUE(fb2.radome_fallback);

  const auto leit = f.lookup("LEITEST", "LEIT");
  ASSERT_NE(leit.antenna, nullptr);
  EXPECT_FALSE(leit.radome_fallback);
  EXPECT_EQ(f.find("LEITEST"), nullptr);  // no NONE entry exists
  EXPECT_EQ(f.find("NOSUCH"), nullptr);
  EXPECT_EQ(f.find("BLOCK IIA"), nullptr);  // satellite antennas are dropped
}

// ---- malformed inputs: errors name file:line:field, never crash ----

TEST(AntexReader, MissingEndOfAntennaBeforeNextAntenna) {
  const std::string t = without_line(synthetic_antex(), 42);  // END OF ANTENNA of TST1000
  const auto r = parse_antex(t, "mem.atx");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().where, "mem.atx:42:END OF ANTENNA");  // the next START OF ANTENNA
  EXPECT_NE(r.error().what.find("START OF ANTENNA before END OF ANTENNA"), std::string::npos) << r.error().what;
}

TEST(AntexReader, MissingEndOfAntennaAtEof) {
  std::string t = synthetic_antex();
  t = t.substr(0, t.rfind(test::rec("", "END OF ANTENNA")));
  const auto r = parse_antex(t, "mem.atx");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().where.find("mem.atx:"), std::string::npos);
  EXPECT_NE(r.error().where.find(":END OF ANTENNA"), std::string::npos) << r.error().where;
  EXPECT_NE(r.error().what.find("truncated"), std::string::npos) << r.error().what;
}

TEST(AntexReader, BadNumberNamesField) {
  const std::string t = replaced(synthetic_antex(), "     60.00", "     6x.00");
  const auto r = parse_antex(t, "mem.atx");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().where, "mem.atx:23:NORTH / EAST / UP.up");
  EXPECT_NE(r.error().what.find("6x.00"), std::string::npos) << r.error().what;
}

TEST(AntexReader, BadGridValueNamesIndex) {
  const std::string t = replaced(synthetic_antex(), "   NOAZI    0.00   -1.00", "   NOAZI    0.00   -1.0?");
  const auto r = parse_antex(t, "mem.atx");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().where, "mem.atx:24:NOAZI[1]");
}

TEST(AntexReader, WrongGridCounts) {
  {  // a missing zenith value in an azimuth row
    const std::string t = replaced(synthetic_antex(), "   120.0    0.00   -0.50   -1.00    4.00", "   120.0    0.00   -0.50   -1.00");
    const auto r = parse_antex(t, "mem.atx");
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().where, "mem.atx:26:azimuth 120.0[3]");
  }
  {  // a missing azimuth row
    const auto r = parse_antex(without_line(synthetic_antex(), 28), "mem.atx");
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().where, "mem.atx:28:END OF FREQUENCY");
  }
  {  // # OF FREQUENCIES disagrees with the blocks
    const std::string t = replaced(synthetic_antex(), test::rec("     2", "# OF FREQUENCIES"), test::rec("     3", "# OF FREQUENCIES"));
    const auto r = parse_antex(t, "mem.atx");
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().where.find(":# OF FREQUENCIES"), std::string::npos) << r.error().where;
  }
}

TEST(AntexReader, MissingEndOfFrequency) {
  const auto r = parse_antex(without_line(synthetic_antex(), 29), "mem.atx");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().where, "mem.atx:29:END OF FREQUENCY");  // line 29 is now START OF FREQUENCY G02
}

TEST(AntexReader, TruncatedFile) {
  const std::string full = synthetic_antex();
  const auto r = parse_antex(full.substr(0, full.size() / 2), "mem.atx");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().what.find("truncated"), std::string::npos) << r.error().message();
  EXPECT_EQ(r.error().where.rfind("mem.atx:", 0), 0u) << r.error().where;
}

TEST(AntexReader, BinaryAndEmptyInput) {
  std::string bin = "\x7f" "ELF\x02\x01\x01";
  bin += std::string(64, '\0');
  const auto r = parse_antex(bin, "mem.bin");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().where, "mem.bin:1:text");

  std::string t = synthetic_antex();
  t[t.find("TST1000") + 2] = '\0';
  const auto r2 = parse_antex(t, "mem.atx");
  ASSERT_FALSE(r2.ok());
  EXPECT_EQ(r2.error().where, "mem.atx:16:text");

  const auto r3 = parse_antex("", "empty.atx");
  ASSERT_FALSE(r3.ok());
  EXPECT_EQ(r3.error().where, "empty.atx:1:ANTEX VERSION / SYST");

  const auto r4 = read_antex("/nonexistent/dir/x.atx");
  ASSERT_FALSE(r4.ok());
  EXPECT_EQ(r4.error().where, "/nonexistent/dir/x.atx");
}

TEST(AntexReader, CrlfLineEndingsAccepted) {
  std::string t;
  for (char c : synthetic_antex()) {
    if (c == '\n') t += '\r';
    t += c;
  }
  const auto r = parse_antex(t, "crlf.atx");
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_EQ(r->antennas.size(), 3u);
}

// Property: every truncation and random byte corruption gives a value or an error naming
// the source, never a crash or an exception.
TEST(AntexReaderProperty, CorruptionNeverCrashes) {
  const std::string full = synthetic_antex();
  for (std::size_t n = 0; n < full.size(); n += 7) {
    const auto r = parse_antex(full.substr(0, n), "cut.atx");
    if (!r.ok()) {
      EXPECT_EQ(r.error().where.rfind("cut.atx", 0), 0u);
    }
  }
  const unsigned seed = std::random_device{}();
  std::cout << "CorruptionNeverCrashes seed=" << seed << "\n";
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::size_t> pos(0, full.size() - 1);
  std::uniform_int_distribution<int> byte(0, 255);
  int errors = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    std::string t = full;
    for (int k = 0; k < 3; ++k) t[pos(rng)] = static_cast<char>(byte(rng));
    const auto r = parse_antex(t, "fuzz.atx");
    if (!r.ok()) {
      ++errors;
      EXPECT_EQ(r.error().where.rfind("fuzz.atx:", 0), 0u) << r.error().where;
    }
  }
  EXPECT_GT(errors, 0);  // corruption is detected at least sometimes

  // structural corruption: delete or duplicate a random line
  std::vector<std::string> lines;
  {
    std::istringstream in(full);
    for (std::string l; std::getline(in, l);) lines.push_back(l);
  }
  std::uniform_int_distribution<std::size_t> pick(0, lines.size() - 1);
  int structural_errors = 0;
  for (int trial = 0; trial < 500; ++trial) {
    std::vector<std::string> v = lines;
    const std::size_t i = pick(rng);
    if (trial % 2 == 0) {
      v.erase(v.begin() + static_cast<std::ptrdiff_t>(i));
    } else {
      v.insert(v.begin() + static_cast<std::ptrdiff_t>(i), v[i]);
    }
    std::string t;
    for (const auto& l : v) t += l + "\n";
    const auto r = parse_antex(t, "lines.atx");
    if (!r.ok()) {
      ++structural_errors;
      EXPECT_EQ(r.error().where.rfind("lines.atx:", 0), 0u) << r.error().where;
    }
  }
  EXPECT_GT(structural_errors, 250);  // most single-line deletions/duplications are caught
}

// ---- the real IGS file ----

struct RefEntry {
  std::string freq;
  double pco_mm[3];
  std::vector<double> pcv_mm;
};

// Reads the single-entry reference extracted from igs05.atx (lines
// "G01 PCO n e u PCV v0 ... v18"; '#' lines are comments).
std::vector<RefEntry> read_reference(const std::string& path) {
  std::ifstream in(path);
  std::vector<RefEntry> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    RefEntry e;
    std::string tag;
    ls >> e.freq >> tag >> e.pco_mm[0] >> e.pco_mm[1] >> e.pco_mm[2] >> tag;
    double v;
    while (ls >> v) e.pcv_mm.push_back(v);
    out.push_back(e);
  }
  return out;
}

TEST(AntexReaderIgs05, Trm57971AgainstReference) {
  const std::string path = igs05_path();
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared data absent: " << path;
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = read_antex(path);
  const double dt_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "read_antex(igs05.atx) took " << dt_s << " s\n";
  RecordProperty("read_antex_igs05_s", std::to_string(dt_s));
  ASSERT_TRUE(r.ok()) << r.error().message();
  // 323 START OF ANTENNA: 216 with a radome field (receivers) and 107 satellite antennas.
  EXPECT_EQ(r->antennas.size(), 216u);
  EXPECT_EQ(r->satellite_antenna_count, 107u);
  EXPECT_DOUBLE_EQ(r->version, 1.4);

  const auto look = r->lookup("TRM57971.00", "NONE");
  ASSERT_NE(look.antenna, nullptr);
  EXPECT_FALSE(look.radome_fallback);
  const Antenna& a = *look.antenna;
  EXPECT_EQ(a.radome, "NONE");
  ASSERT_EQ(a.freqs.size(), 2u);

  const auto ref = read_reference(path.substr(0, path.rfind('/')) + "/trm57971_noazi_pcv.txt");
  ASSERT_EQ(ref.size(), 2u);
  for (const auto& e : ref) {
    SCOPED_TRACE(e.freq);
    const FreqPattern* p = a.find(e.freq);
    ASSERT_NE(p, nullptr);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(p->pco_neu_m[i], e.pco_mm[i] * 1e-3, 1e-12);
    ASSERT_EQ(e.pcv_mm.size(), 19u);
    ASSERT_EQ(p->noazi_m.size(), 19u);
    for (std::size_t i = 0; i < 19; ++i) EXPECT_NEAR(p->noazi_m[i], e.pcv_mm[i] * 1e-3, 1e-12) << "zen " << 5 * i;
    // azimuth grid 0..360 step 5 is present and row 360 closes on row 0
    EXPECT_DOUBLE_EQ(p->dazi_deg, 5.0);
    ASSERT_EQ(p->azi_m.size(), 73u);
    EXPECT_DOUBLE_EQ(p->zen2_deg, 90.0);
  }
  // spot values read by eye from igs05.atx (G01 azimuth 5.0 row, zenith 10 and 65 deg)
  EXPECT_NEAR(a.find("G01")->azi_m[1][2], -0.10e-3, 1e-12);
  EXPECT_NEAR(a.find("G01")->azi_m[1][13], -2.28e-3, 1e-12);

  // combined RINEX-style name and radome fallback
  EXPECT_EQ(r->find("TRM57971.00     NONE"), &a);
  const auto fb = r->lookup("TRM57971.00     SCIT");
  EXPECT_EQ(fb.antenna, &a);
  EXPECT_TRUE(fb.radome_fallback);
}

}  // namespace
}  // namespace ldrn::antex
