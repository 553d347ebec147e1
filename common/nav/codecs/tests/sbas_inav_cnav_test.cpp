#include <gtest/gtest.h>

#include <random>
#include <utility>
#include <vector>

#include "common/nav/codecs/cnav.hpp"
#include "common/nav/codecs/fec.hpp"
#include "common/nav/codecs/inav.hpp"
#include "common/nav/codecs/sbas.hpp"
#include "common/nav/codecs/tests/test_eph.hpp"

namespace ldrn::nav::codecs {
namespace {

TEST(Sbas, FrameRoundTripAndBitFlipRejection) {
  SbasMessage m;
  m.type = 9;
  m.preamble_index = 1;
  for (size_t i = 0; i < 212; ++i) m.data[i] = static_cast<uint8_t>((i * 7) % 3 == 0);
  Bits f = sbas_frame(m);
  ASSERT_EQ(f.size(), 250u);
  EXPECT_EQ(get_u(f, 0, 8), 0x9Au);
  auto p = sbas_parse(f);
  ASSERT_TRUE(p) << p.error().message();
  EXPECT_EQ(p->type, 9);
  EXPECT_EQ(p->data, m.data);
  for (size_t i = 0; i < 250; ++i) {
    Bits g = f;
    g[i] ^= 1u;
    EXPECT_FALSE(sbas_parse(g)) << i;
  }
}

TEST(Sbas, Mt9RoundTripThroughFecWithErrors) {
  SbasGeoEph e;
  e.sat = {gnss::System::Sbas, 131};
  e.t0 = gnss::GpsTime::from_week_tow(2270, 86400 * 3 + 3216);
  e.r_ecef_m = {-33000000.0 + 0.08 * 123, 25000000.0, 12000.4};
  e.v_ecef_mps = {1.25, -0.5, 4.0};
  e.a_ecef_mps2 = {0.0000125 * 3, 0, 0.0000625};
  e.agf0_s = std::ldexp(1.0, -31) * 100;
  e.ura_m = 4;
  auto m = sbas_mt9(e);
  ASSERT_TRUE(m) << m.error().message();
  // three messages, continuous encoding, a few symbol errors
  ConvEncoder enc;
  Bits sym;
  std::vector<Bits> frames;
  for (int k = 0; k < 3; ++k) {
    SbasMessage mk = *m;
    mk.preamble_index = k;
    frames.push_back(sbas_frame(mk));
    for (auto b : frames.back()) enc.push(b, sym);
  }
  for (size_t i = 13; i < sym.size(); i += 37) sym[i] ^= 1u;
  Bits dec = viterbi_decode(to_soft(sym), {});
  Bits second(dec.begin() + 250, dec.begin() + 500);
  auto p = sbas_parse(second);
  ASSERT_TRUE(p) << p.error().message();
  auto d = sbas_parse_mt9(*p, e.t0 + 30.0, 131);
  ASSERT_TRUE(d) << d.error().message();
  EXPECT_EQ(d->t0, e.t0);
  EXPECT_NEAR((d->r_ecef_m - e.r_ecef_m).norm(), 0.0, 1e-6);
  EXPECT_NEAR((d->v_ecef_mps - e.v_ecef_mps).norm(), 0.0, 1e-9);
  EXPECT_NEAR(d->agf0_s, e.agf0_s, 1e-15);
}

TEST(Inav, PageRoundTripAndEphemeris) {
  const uint64_t seed = 99;
  std::mt19937_64 rng(seed);
  KeplerEph e = testing::random_eph(rng, gnss::System::Galileo, 11);
  e.af0_s = std::round(e.af0_s / std::ldexp(1.0, -34)) * std::ldexp(1.0, -34);
  e.toc = e.toe;
  InavEphAccumulator acc;
  const gnss::GpsTime t0 = e.toe + 600.0;
  for (int type = 0; type <= 6; ++type) {
    auto w = inav_word(e, type, t0);
    ASSERT_TRUE(w) << w.error().message();
    Bits sym = inav_page_symbols(*w);
    ASSERT_EQ(sym.size(), 500u);
    // sync patterns
    EXPECT_EQ(get_u(sym, 0, 10), 0b0101100000u);
    EXPECT_EQ(get_u(sym, 250, 10), 0b0101100000u);
    auto soft = to_soft(sym);
    for (size_t i = 15; i < 500; i += 29)
      if (i % 250 >= 10) soft[i] = -soft[i] * 0.5f;  // scattered symbol errors
    auto dec = inav_decode_page(soft);
    ASSERT_TRUE(dec) << "type " << type << ": " << dec.error().message();
    EXPECT_EQ(*dec, *w);
    if (type >= 1 && type <= 5) acc.w[type] = *dec;
  }
  auto d = inav_ephemeris(acc, 11);
  ASSERT_TRUE(d) << d.error().message();
  EXPECT_EQ(d->toe, e.toe);
  EXPECT_DOUBLE_EQ(d->sqrt_a_sqrtm, e.sqrt_a_sqrtm);
  EXPECT_NEAR(d->m0_rad, e.m0_rad, 1e-15);
  EXPECT_NEAR(d->omega_dot_radps, e.omega_dot_radps, 1e-22);
  EXPECT_DOUBLE_EQ(d->crs_m, e.crs_m);
  EXPECT_DOUBLE_EQ(d->af0_s, e.af0_s);
  EXPECT_EQ(d->iode, e.iode & 0x3FF);
}

// SISA (Galileo OS SIS ICD 5.1.12): 1 cm steps to 0.49 m, 2 cm to 0.98 m, 4 cm to 1.96 m,
// 16 cm from 2 m to 6 m. Each value must come back within half its step.
TEST(Inav, SisaRoundTripOverEveryRange) {
  std::mt19937_64 rng(7);
  KeplerEph e = testing::random_eph(rng, gnss::System::Galileo, 11);
  e.toc = e.toe;
  for (const auto& [acc_m, step_m] : std::vector<std::pair<double, double>>{
           {0.23, 0.01}, {0.74, 0.02}, {1.52, 0.04}, {2.0, 0.16}, {3.1, 0.16}, {5.9, 0.16}}) {
    e.accuracy_m = acc_m;
    InavEphAccumulator acc;
    for (int type = 1; type <= 5; ++type) {
      auto w = inav_word(e, type, e.toe + 600.0);
      ASSERT_TRUE(w) << w.error().message();
      acc.w[type] = *w;
    }
    auto d = inav_ephemeris(acc, 11);
    ASSERT_TRUE(d) << d.error().message();
    EXPECT_NEAR(d->accuracy_m, acc_m, step_m / 2 + 1e-9) << "SISA " << acc_m << " m";
  }
}

TEST(Inav, CorruptedPageRejected) {
  std::mt19937_64 rng(4);
  KeplerEph e = testing::random_eph(rng, gnss::System::Galileo, 3);
  Bits w = *inav_word(e, 1, e.toe);
  Bits sym = inav_page_symbols(w);
  auto soft = to_soft(sym);
  for (size_t i = 40; i < 80; ++i) soft[i] = -soft[i];  // a burst the code cannot correct
  EXPECT_FALSE(inav_decode_page(soft));
}

TEST(Cnav, MessagesRoundTripBitFlipAndEphemeris) {
  std::mt19937_64 rng(11);
  KeplerEph e = testing::random_eph(rng, gnss::System::Gps, 12);
  e.af0_s = std::round(e.af0_s / std::ldexp(1.0, -35)) * std::ldexp(1.0, -35);
  e.af1_sps = std::round(e.af1_sps / std::ldexp(1.0, -48)) * std::ldexp(1.0, -48);
  CnavEphAccumulator acc;
  ConvEncoder enc;
  Bits sym;
  std::vector<Bits> msgs;
  for (int k = 0; k < 4; ++k) {
    const int tow = 72000 + 12 * k;
    auto b = encode_cnav_message(e, cnav_type_at(tow), tow);
    ASSERT_TRUE(b) << b.error().message();
    msgs.push_back(*b);
    for (auto x : *b) enc.push(x, sym);
  }
  for (size_t i = 7; i < sym.size(); i += 41) sym[i] ^= 1u;
  Bits dec = viterbi_decode(to_soft(sym), {});
  for (int k = 0; k < 3; ++k) {
    auto m = decode_cnav_message(dec, static_cast<size_t>(300 * k));
    ASSERT_TRUE(m) << m.error().message();
    EXPECT_EQ(m->prn, 12);
    EXPECT_EQ(m->tow_next_s, 72000 + 12 * (k + 1));
    if (m->type == 10) acc.m10 = *m;
    if (m->type == 11) acc.m11 = *m;
    if (m->type == 30) acc.m30 = *m;
  }
  auto d = cnav_ephemeris(acc);
  ASSERT_TRUE(d) << d.error().message();
  EXPECT_EQ(d->toe, e.toe);
  EXPECT_NEAR(d->sqrt_a_sqrtm, e.sqrt_a_sqrtm, 1e-6);
  EXPECT_NEAR(d->m0_rad, e.m0_rad, 1e-9);
  EXPECT_NEAR(d->omega_dot_radps, e.omega_dot_radps, 1e-13);
  EXPECT_NEAR(d->af0_s, e.af0_s, 1e-15);
  for (size_t i = 0; i < 300; i += 7) {
    Bits f = msgs[0];
    f[i] ^= 1u;
    EXPECT_FALSE(decode_cnav_message(f)) << i;
  }
}

}  // namespace
}  // namespace ldrn::nav::codecs
