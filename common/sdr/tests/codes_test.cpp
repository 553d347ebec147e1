#include <gtest/gtest.h>

#include <fstream>
#include <numeric>
#include <sstream>

#include "common/sdr/code_tables.hpp"
#include "common/sdr/codes.hpp"

namespace ldrn::sdr {
namespace {

// SHA-256 of the ICD tables (equal to /work/shared/data/icd/MANIFEST.md).
struct Pinned {
  const char* file;
  const std::string_view* embedded;
  const char* sha256;
};
const Pinned kPinned[] = {
    {"galileo_e1b_codes.txt", &tables::k_galileo_e1b_codes, "ac3abbbc83f6275e4e58f1e0e8b98461c03ed4156f2dbf27b6a8370aa1b9b9e5"},
    {"galileo_e1c_codes.txt", &tables::k_galileo_e1c_codes, "97125dc09ada06d8ad2e882168e0ad569be480004f095b67e6a2f784a8bf3f2f"},
    {"galileo_e1c_secondary.txt", &tables::k_galileo_e1c_secondary, "7fcd2e7b0c7bea18b808454d1b4bf35428adeeed312b0392d6944f8abcc51908"},
    {"gps_ca_test_vectors.txt", &tables::k_gps_ca_test_vectors, "62b74e895750bdde7a74a98e95b5f8790a2823a2ec58610ef2d876e558590aac"},
    {"gps_l2c_initial_states.txt", &tables::k_gps_l2c_initial_states, "47427de4413d8a5905db226d8195a7f01652b146bb2e6d9682803d5bb03d871c"},
    {"sbas_prn_codes.txt", &tables::k_sbas_prn_codes, "5c29df8f8d072e2be79fb7c4813165f0df78eca5dc2e044e94a6bc1b52186f96"},
};

TEST(Sha256, KnownVectors) {
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST(CodeTables, EmbeddedAndOnDiskMatchPinnedChecksums) {
  for (const auto& p : kPinned) {
    EXPECT_EQ(sha256_hex(*p.embedded), p.sha256) << p.file << " (embedded)";
    std::ifstream in(std::string("common/sdr/data/") + p.file, std::ios::binary);
    ASSERT_TRUE(in) << p.file;
    std::stringstream ss;
    ss << in.rdbuf();
    EXPECT_EQ(sha256_hex(ss.str()), p.sha256) << p.file << " (on disk)";
  }
}

int first10(const Chips& c) {
  int v = 0;
  for (int i = 0; i < 10; ++i) v = (v << 1) | (c[i] < 0 ? 1 : 0);
  return v;
}

TEST(GpsCa, FirstTenChipsMatchIcdForAllPrns) {
  for (int prn = 1; prn <= 63; ++prn) {
    auto c = gps_ca_code(prn);
    ASSERT_TRUE(c) << prn;
    ASSERT_EQ(c->size(), 1023u);
    EXPECT_EQ(first10(*c), *ca_first10_octal(prn)) << "PRN " << prn;
    EXPECT_EQ(std::count(c->begin(), c->end(), int8_t{-1}), 512) << prn;
  }
  EXPECT_EQ(first10(*gps_ca_code(1)), 01440);  // IS-GPS-200 Table 3-I
  EXPECT_FALSE(gps_ca_code(0));
  EXPECT_FALSE(gps_ca_code(64));
}

TEST(GpsCa, TwoTapSelectorEquivalentForPrn1) {
  // PRN 1 taps 2 and 6 (Table 3-I): G2i = G2 stage 2 xor stage 6.
  std::array<int, 10> g1{}, g2{};
  g1.fill(1);
  g2.fill(1);
  auto c = *gps_ca_code(1);
  for (int i = 0; i < 1023; ++i) {
    int chip = g1[9] ^ g2[1] ^ g2[5];
    ASSERT_EQ(chip ? -1 : 1, c[i]) << i;
    int f1 = g1[2] ^ g1[9];
    int f2 = g2[1] ^ g2[2] ^ g2[5] ^ g2[7] ^ g2[8] ^ g2[9];
    for (int k = 9; k > 0; --k) g1[k] = g1[k - 1], g2[k] = g2[k - 1];
    g1[0] = f1;
    g2[0] = f2;
  }
}

TEST(Sbas, FirstTenChipsMatchIcd) {
  for (int prn = 120; prn <= 158; ++prn) {
    auto c = sbas_code(prn);
    ASSERT_TRUE(c) << prn;
    EXPECT_EQ(first10(*c), *ca_first10_octal(prn)) << "PRN " << prn;
  }
  EXPECT_EQ(*ca_g2_delay(120), 145);
  EXPECT_FALSE(sbas_code(119));
}

TEST(Galileo, PrimaryCodesBalancedDistinctAndKnownPrefix) {
  for (int prn = 1; prn <= 50; ++prn) {
    auto b = galileo_e1b_code(prn), c = galileo_e1c_code(prn);
    ASSERT_TRUE(b && c) << prn;
    EXPECT_EQ(b->size(), 4092u);
    EXPECT_EQ(std::count(b->begin(), b->end(), int8_t{-1}), 2046) << prn;
    EXPECT_EQ(std::count(c->begin(), c->end(), int8_t{-1}), 2046) << prn;
    EXPECT_NE(*b, *c);
  }
  // E1-B PRN 1 starts with hex F5D7 = 1111 0101 1101 0111.
  auto b1 = *galileo_e1b_code(1);
  const int prefix[16] = {1, 1, 1, 1, 0, 1, 0, 1, 1, 1, 0, 1, 0, 1, 1, 1};
  for (int i = 0; i < 16; ++i) EXPECT_EQ(b1[i], prefix[i] ? -1 : 1) << i;
  EXPECT_FALSE(galileo_e1b_code(51));
}

TEST(Galileo, SecondaryCode) {
  const auto& s = galileo_e1c_secondary_code();
  ASSERT_EQ(s.size(), 25u);
  const char* bits = "0011100000001010110110010";
  for (int i = 0; i < 25; ++i) EXPECT_EQ(s[i], bits[i] == '1' ? -1 : 1);
}

TEST(L2c, EndStatesReproduced) {
  // CM end states for all PRNs (fast); CL end states for a few (767250 shifts each).
  int n = 0;
  for (int prn : {1, 2, 3, 10, 37, 38, 63, 159, 210}) {
    auto s = gps_l2c_states(prn);
    ASSERT_TRUE(s) << prn;
    EXPECT_EQ(l2c_advance(s->cm_init, kL2cmCodeLength - 1), s->cm_end) << "CM PRN " << prn;
    EXPECT_EQ(l2c_advance(s->cl_init, kL2clCodeLength - 1), s->cl_end) << "CL PRN " << prn;
    ++n;
  }
  for (int prn = 1; prn <= 63; ++prn) {
    auto s = gps_l2c_states(prn);
    ASSERT_TRUE(s);
    EXPECT_EQ(l2c_advance(s->cm_init, kL2cmCodeLength - 1), s->cm_end) << "CM PRN " << prn;
  }
  EXPECT_EQ(n, 9);
  auto cm = *gps_l2cm_code(1);
  EXPECT_EQ(cm.size(), 10230u);
  EXPECT_EQ(std::count(cm.begin(), cm.end(), int8_t{-1}), 5115);
  EXPECT_FALSE(gps_l2cm_code(100));
}

}  // namespace
}  // namespace ldrn::sdr
