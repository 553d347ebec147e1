#include <gtest/gtest.h>

#include <random>

#include "common/nav/codecs/lnav.hpp"
#include "common/nav/codecs/tests/test_eph.hpp"

namespace ldrn::nav::codecs {
namespace {

LnavContent content(const KeplerEph& e) {
  LnavContent c;
  c.eph = e;
  for (int prn = 1; prn <= 32; prn += 3) {
    KeplerEph o = e;
    o.sat.prn = prn;
    c.almanac.push_back(almanac_from_ephemeris(o, e.toe));
  }
  c.iono.alpha[0] = 1.1176e-8;
  c.iono.beta[0] = 110592;
  c.iono.valid = true;
  c.almanac_week = e.week & 0xFF;
  c.almanac_toa_s = std::fmod(e.toe.tow_s(), 602112.0);
  return c;
}

TEST(Lnav, EverySubframeHasValidParityPreambleAndTow) {
  std::mt19937_64 rng(1);
  auto c = content(testing::random_eph(rng));
  for (int tow = 72000; tow < 72000 + 750; tow += 6) {
    auto bits = encode_lnav_subframe(c, tow);
    ASSERT_TRUE(bits) << bits.error().message();
    ASSERT_EQ(bits->size(), 300u);
    // words 2 and 10 end in 00
    EXPECT_EQ((*bits)[58], 0);
    EXPECT_EQ((*bits)[59], 0);
    EXPECT_EQ((*bits)[298], 0);
    EXPECT_EQ((*bits)[299], 0);
    auto sf = decode_lnav_subframe(*bits);
    ASSERT_TRUE(sf) << sf.error().message();
    EXPECT_EQ(sf->subframe_id, (tow / 6) % 5 + 1);
    EXPECT_EQ(sf->tow_next_s, tow + 6);
  }
}

TEST(Lnav, KnownParityOfTlmWord) {
  // TLM data 0x8B0000 after a word ending in 00 -> parity by hand from Table 20-XIV.
  uint32_t p = lnav_parity(0x8B0000, 0, 0);
  // d1..d8 = 10001011: D25 = d1^d2^d3^d5^d6 = 1^0^0^1^0 = 0 ... check against a direct evaluation
  auto bit = [](uint32_t d, int i) { return static_cast<int>((d >> (24 - i)) & 1u); };
  uint32_t d = 0x8B0000;
  int d25 = bit(d, 1) ^ bit(d, 2) ^ bit(d, 3) ^ bit(d, 5) ^ bit(d, 6);
  int d30 = bit(d, 3) ^ bit(d, 5) ^ bit(d, 6) ^ bit(d, 8);
  EXPECT_EQ((p >> 5) & 1u, static_cast<uint32_t>(d25));
  EXPECT_EQ(p & 1u, static_cast<uint32_t>(d30));
}

TEST(Lnav, EphemerisRoundTripProperty) {
  const uint64_t seed = 424242;
  std::mt19937_64 rng(seed);
  SCOPED_TRACE(::testing::Message() << "seed " << seed);
  for (int trial = 0; trial < 50; ++trial) {
    KeplerEph e = testing::random_eph(rng);
    e.tgd_s = std::round(e.tgd_s / std::ldexp(1.0, -31)) * std::ldexp(1.0, -31);
    e.af0_s = std::round(e.af0_s / std::ldexp(1.0, -31)) * std::ldexp(1.0, -31);
    e.af1_sps = std::round(e.af1_sps / std::ldexp(1.0, -43)) * std::ldexp(1.0, -43);
    auto c = content(e);
    const int t0 = 72000 + 30 * trial;
    std::vector<LnavSubframe> sfs;
    for (int k = 0; k < 3; ++k) {
      auto b = encode_lnav_subframe(c, t0 + 6 * k);
      ASSERT_TRUE(b);
      auto sf = decode_lnav_subframe(*b);
      ASSERT_TRUE(sf) << sf.error().message();
      sfs.push_back(*sf);
    }
    auto d = lnav_ephemeris(sfs[0], sfs[1], sfs[2], e.toe, e.sat.prn);
    ASSERT_TRUE(d) << d.error().message();
    EXPECT_EQ(d->week, e.week);
    EXPECT_EQ(d->toe, e.toe);
    EXPECT_EQ(d->toc, e.toc);
    EXPECT_EQ(d->iode, e.iode);
    EXPECT_EQ(d->iodc, e.iodc);
    EXPECT_DOUBLE_EQ(d->sqrt_a_sqrtm, e.sqrt_a_sqrtm);
    EXPECT_DOUBLE_EQ(d->e, e.e);
    EXPECT_NEAR(d->m0_rad, e.m0_rad, 1e-15);
    EXPECT_NEAR(d->omega0_rad, e.omega0_rad, 1e-15);
    EXPECT_NEAR(d->omega_rad, e.omega_rad, 1e-15);
    EXPECT_NEAR(d->i0_rad, e.i0_rad, 1e-15);
    EXPECT_NEAR(d->omega_dot_radps, e.omega_dot_radps, 1e-22);
    EXPECT_NEAR(d->idot_radps, e.idot_radps, 1e-22);
    EXPECT_NEAR(d->delta_n_radps, e.delta_n_radps, 1e-22);
    EXPECT_DOUBLE_EQ(d->crs_m, e.crs_m);
    EXPECT_DOUBLE_EQ(d->crc_m, e.crc_m);
    EXPECT_DOUBLE_EQ(d->cuc_rad, e.cuc_rad);
    EXPECT_DOUBLE_EQ(d->cus_rad, e.cus_rad);
    EXPECT_DOUBLE_EQ(d->cic_rad, e.cic_rad);
    EXPECT_DOUBLE_EQ(d->cis_rad, e.cis_rad);
    EXPECT_DOUBLE_EQ(d->af0_s, e.af0_s);
    EXPECT_DOUBLE_EQ(d->af1_sps, e.af1_sps);
    EXPECT_DOUBLE_EQ(d->tgd_s, e.tgd_s);
  }
}

TEST(Lnav, SingleBitFlipRejectedEverywhere) {
  std::mt19937_64 rng(7);
  auto c = content(testing::random_eph(rng));
  for (int tow : {72000, 72006, 72012, 72018, 72024}) {
    auto b = *encode_lnav_subframe(c, tow);
    for (size_t i = 0; i < 300; ++i) {
      Bits f = b;
      f[i] ^= 1u;
      EXPECT_FALSE(decode_lnav_subframe(f)) << "tow " << tow << " bit " << i;
    }
  }
}

TEST(Lnav, InvertedSubframeAcceptedWithD30Star) {
  std::mt19937_64 rng(3);
  auto c = content(testing::random_eph(rng));
  auto b = *encode_lnav_subframe(c, 72006);
  // If the previous word had ended in D29*=1, D30*=1 ... emulate a receiver with 180-degree
  // ambiguity: all bits inverted, previous bits also inverted (1,1).
  for (auto& x : b) x ^= 1u;
  auto sf = decode_lnav_subframe(b, 0, 1, 1);
  ASSERT_TRUE(sf) << sf.error().message();
  EXPECT_EQ(sf->subframe_id, 2);
}

TEST(Lnav, AlmanacAndIonoPages) {
  std::mt19937_64 rng(9);
  auto c = content(testing::random_eph(rng));
  int found_alm = 0, found_iono = 0;
  for (int tow = 0; tow < 750; tow += 6) {
    auto sf = *decode_lnav_subframe(*encode_lnav_subframe(c, tow));
    if (auto a = lnav_almanac(sf); a && a->health != 63) {
      ++found_alm;
      const LnavAlmanac* src = nullptr;
      for (const auto& x : c.almanac)
        if (x.prn == a->prn) src = &x;
      ASSERT_NE(src, nullptr) << a->prn;
      EXPECT_NEAR(a->sqrt_a_sqrtm, src->sqrt_a_sqrtm, std::ldexp(1.0, -11));
      EXPECT_NEAR(a->e, src->e, std::ldexp(1.0, -21));
      EXPECT_NEAR(a->m0_rad, src->m0_rad, 4e-7);
    }
    if (auto k = lnav_iono(sf)) {
      ++found_iono;
      EXPECT_NEAR(k->alpha[0], 1.1176e-8, std::ldexp(1.0, -30));
      EXPECT_NEAR(k->beta[0], 110592, 2048);
    }
  }
  EXPECT_EQ(found_alm, static_cast<int>(c.almanac.size()));
  EXPECT_EQ(found_iono, 1);
}

TEST(Lnav, OutOfRangeFieldIsAnError) {
  std::mt19937_64 rng(5);
  auto c = content(testing::random_eph(rng));
  c.eph.crs_m = 1e6;
  auto r = encode_lnav_subframe(c, 72006);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().what.find("crs"), std::string::npos);
}

// Start TOW (in the first 12.5 min of a day) of subframe sf_id (4 or 5) page `page` (1..25).
int tow_of_page(int sf_id, int page) { return 72000 + 30 * (page - 1) + 6 * (sf_id - 1); }

// An almanac term that does not fit its field is an error naming the subframe, page, field and
// value, not a 0 in the page; the other subframes still encode.
TEST(Lnav, OutOfRangeAlmanacTermIsAnErrorNamingFieldAndValue) {
  std::mt19937_64 rng(6);
  auto c = content(testing::random_eph(rng));
  ASSERT_GE(c.almanac.size(), 2u);
  const int prn = c.almanac[1].prn;  // 4: SF5 page 4
  ASSERT_LE(prn, 24);
  ASSERT_TRUE(encode_lnav_subframe(c, tow_of_page(5, prn)));
  c.almanac[1].af0_s = 0.01;  // 11-bit signed, 2^-20 s: |af0| < 0.98 ms
  auto r = encode_lnav_subframe(c, tow_of_page(5, prn));
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().what.find("alm.af0 = 0.01"), std::string::npos) << r.error().message();
  EXPECT_NE(r.error().where.find("subframe 5 page " + std::to_string(prn)), std::string::npos) << r.error().message();
  EXPECT_TRUE(encode_lnav_subframe(c, tow_of_page(5, c.almanac[0].prn)));  // another SV's page
  EXPECT_TRUE(encode_lnav_subframe(c, 72000));                              // subframe 1
  c.almanac[1].af0_s = 0.0;
  c.almanac[1].health = 300;  // 8-bit field
  auto h = encode_lnav_subframe(c, tow_of_page(5, prn));
  ASSERT_FALSE(h);
  EXPECT_NE(h.error().what.find("alm.health = 300"), std::string::npos) << h.error().message();
}

// Same for the UTC terms of SF4 page 18 (SV ID 56).
TEST(Lnav, OutOfRangeUtcTermIsAnErrorNamingFieldAndValue) {
  std::mt19937_64 rng(7);
  auto c = content(testing::random_eph(rng));
  const int tow = tow_of_page(4, 18);
  auto ok = encode_lnav_subframe(c, tow);
  ASSERT_TRUE(ok) << ok.error().message();
  auto sf = decode_lnav_subframe(*ok);
  ASSERT_TRUE(sf);
  EXPECT_EQ(sf->page_id, 56);
  c.utc.a0_s = 5.0;  // 32-bit signed, 2^-30 s: |A0| < 2 s
  auto a0 = encode_lnav_subframe(c, tow);
  ASSERT_FALSE(a0);
  EXPECT_NE(a0.error().what.find("A0 = 5"), std::string::npos) << a0.error().message();
  EXPECT_NE(a0.error().where.find("subframe 4 page 18"), std::string::npos) << a0.error().message();
  c.utc.a0_s = 0.0;
  c.utc.dt_ls_s = 300;  // 8-bit signed
  auto ls = encode_lnav_subframe(c, tow);
  ASSERT_FALSE(ls);
  EXPECT_NE(ls.error().what.find("dt_LS = 300"), std::string::npos) << ls.error().message();
  c.utc.dt_ls_s = -3;  // negative fits (two's complement)
  EXPECT_TRUE(encode_lnav_subframe(c, tow));
  c.utc.wnt = -1;
  EXPECT_FALSE(encode_lnav_subframe(c, tow));
  c.utc.wnt = 2300;  // a full week: its 8 LSBs are sent
  EXPECT_TRUE(encode_lnav_subframe(c, tow));
}

}  // namespace
}  // namespace ldrn::nav::codecs
