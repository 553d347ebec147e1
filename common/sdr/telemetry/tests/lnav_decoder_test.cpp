#include "common/sdr/telemetry/lnav_decoder.hpp"

#include <gtest/gtest.h>

#include <map>
#include <random>
#include <vector>

#include "common/nav/codecs/lnav.hpp"
#include "common/sdr/telemetry/tests/telemetry_test_util.hpp"

namespace ldrn::sdr::telemetry {
namespace {
namespace codecs = nav::codecs;
using testing::Channel;

constexpr int kTow0 = 534600;  // first subframe start of every generated stream (04:30 GPST)
const gnss::SatId kSat{gnss::System::Gps, 6};

// LNAV content for kSat from the nav file, as the simulator builds it (sim/navsym): the selected
// ephemeris, an almanac of every GPS record, the file's Klobuchar, and UTC from its GPUT line.
codecs::LnavContent content(const nav::NavStore& store) {
  codecs::LnavContent c;
  const gnss::GpsTime t = testing::scenario_time();
  for (const auto& s : store.satellites()) {
    if (s.sys != gnss::System::Gps || s.prn > 32) continue;
    if (const auto* e = store.select(s, t, true))
      if (const auto* k = std::get_if<nav::KeplerEph>(e)) c.almanac.push_back(codecs::almanac_from_ephemeris(*k, k->toe));
  }
  c.eph = std::get<nav::KeplerEph>(*store.select(kSat, t, true));
  c.almanac_week = c.eph.week;
  c.almanac_toa_s = 4096.0 * 130;
  c.iono = store.klobuchar();
  c.utc.a0_s = 1.8626451492E-09;  // GPUT of SEPT1890.23P
  c.utc.a1_sps = 4.440892099E-15;
  c.utc.tot_s = 61440;
  c.utc.wnt = 2270;
  c.utc.dt_ls_s = 18;
  c.utc.wn_lsf = 2185;
  c.utc.dn = 7;
  c.utc.dt_lsf_s = 18;
  return c;
}

// Transmitted bits of n subframes from kTow0.
codecs::Bits lnav_bits(const codecs::LnavContent& c, int n, int tow0 = kTow0) {
  codecs::Bits out;
  for (int i = 0; i < n; ++i) {
    auto sf = codecs::encode_lnav_subframe(c, tow0 + 6 * i);
    EXPECT_TRUE(sf.ok()) << sf.error().message();
    if (sf) out.insert(out.end(), sf->begin(), sf->end());
  }
  return out;
}

void expect_almanac(const codecs::LnavAlmanac& got, const codecs::LnavAlmanac& want) {
  const double sc = gnss::kPi;
  using testing::expect_lsb;
  expect_lsb(got.e, want.e, std::ldexp(1.0, -21), "alm.e");
  expect_lsb(got.toa_s, want.toa_s, 4096, "alm.toa");
  expect_lsb(got.delta_i_rad, want.delta_i_rad, std::ldexp(sc, -19), "alm.delta_i");
  expect_lsb(got.omega_dot_radps, want.omega_dot_radps, std::ldexp(sc, -38), "alm.omega_dot");
  expect_lsb(got.sqrt_a_sqrtm, want.sqrt_a_sqrtm, std::ldexp(1.0, -11), "alm.sqrt_a");
  expect_lsb(std::remainder(got.omega0_rad - want.omega0_rad, 2 * sc), 0, std::ldexp(sc, -23), "alm.omega0");
  expect_lsb(std::remainder(got.omega_rad - want.omega_rad, 2 * sc), 0, std::ldexp(sc, -23), "alm.omega");
  expect_lsb(std::remainder(got.m0_rad - want.m0_rad, 2 * sc), 0, std::ldexp(sc, -23), "alm.m0");
  expect_lsb(got.af0_s, want.af0_s, std::ldexp(1.0, -20), "alm.af0");
  expect_lsb(got.af1_sps, want.af1_sps, std::ldexp(1.0, -38), "alm.af1");
  EXPECT_EQ(got.health, want.health);
}

// A frame's anchor against the truth: pushed symbol j is stream symbol stream_index[j].
void expect_anchor(const LnavFrame& f, const std::vector<int64_t>& stream_index, const Channel& ch) {
  const int64_t k = stream_index[static_cast<size_t>(f.first_symbol)];
  EXPECT_EQ(k % 300, 0) << "subframe does not start on a subframe boundary";
  EXPECT_EQ(f.tow_start_s, kTow0 + static_cast<int>(k / 50));
  EXPECT_EQ(f.start_sample, ch.start_sample(f.first_symbol));
  EXPECT_EQ(f.end_sample, ch.end_sample(f.first_symbol + 299));
  EXPECT_EQ(f.inverted, ch.inverted);
}

const nav::KeplerEph& eph_of(const codecs::LnavContent& c) { return c.eph; }
testing::EphLsb lnav_lsb() {
  auto p = [](int e) { return std::ldexp(1.0, e); };
  return {p(-31), p(-43), p(-55), p(-19), p(-33), p(-31), p(-43), p(-43), p(-29), p(-5), p(-31)};
}

// Real content, random offset and polarity, Es/N0 12 dB, 13 minutes (every SF4/SF5 page).
TEST(LnavDecoder, DecodesEphemerisPagesAndTowFromNoisySymbols) {
  const auto* store = testing::nav_store();
  if (!store) GTEST_SKIP() << "SEPT1890.23P not found";
  const auto c = content(*store);
  const codecs::Bits bits = lnav_bits(c, 132);
  std::mt19937_64 rng(testing::seed(8001));
  for (int trial = 0; trial < 4; ++trial) {
    Channel ch{std::mt19937_64(rng())};
    ch.es_n0_db = 12.0;
    ch.inverted = trial % 2 == 1;
    ch.first_end_sample = 1000 + static_cast<int64_t>(rng() % 100000);
    const int64_t offset = static_cast<int64_t>(rng() % 300);
    SCOPED_TRACE("trial " + std::to_string(trial) + " offset " + std::to_string(offset) + " inverted " + std::to_string(ch.inverted));
    LnavDecoderOptions o;
    o.prn = kSat.prn;
    o.week_reference = testing::scenario_time() + 86400.0 * 100;
    LnavDecoder dec(o);
    std::vector<int64_t> stream_index;
    int64_t first_frame_at = -1;
    int ephemeris_updates = 0;
    for (int64_t k = offset; k < static_cast<int64_t>(bits.size()); ++k) {
      stream_index.push_back(k);
      const int64_t j = k - offset;
      auto u = dec.push(ch.soft(bits[static_cast<size_t>(k)]), ch.end_sample(j));
      if (u.frame) {
        if (first_frame_at < 0) first_frame_at = j + 1;
        expect_anchor(*u.frame, stream_index, ch);
      }
      ephemeris_updates += u.ephemeris;
    }
    // Sync: the first preamble is < 300 symbols in, its successor's TLM/HOW 360 symbols later.
    ASSERT_GT(first_frame_at, 0);
    EXPECT_LE(first_frame_at, 660);
    EXPECT_EQ(dec.sync().inverted(), ch.inverted);
    EXPECT_EQ(ephemeris_updates, 1);
    ASSERT_TRUE(dec.ephemeris());
    testing::expect_eph_equal(*dec.ephemeris(), eph_of(c), lnav_lsb());
    EXPECT_EQ(dec.ephemeris()->iode, c.eph.iode);
    EXPECT_EQ(dec.ephemeris()->iodc, c.eph.iodc);
    EXPECT_EQ(dec.ephemeris()->health, c.eph.health);
    EXPECT_EQ(dec.week(), 2269);
    for (int id = 4; id <= 5; ++id)
      for (int page = 1; page <= 25; ++page) EXPECT_TRUE(dec.last_page(id, page)) << "SF" << id << " page " << page;
    ASSERT_EQ(dec.almanac().size(), 32u);  // 31 almanac pages + SF4 page 25 has none: PRNs 1-32
    for (const auto& a : c.almanac) {
      ASSERT_TRUE(dec.almanac().count(a.prn)) << a.prn;
      expect_almanac(dec.almanac().at(a.prn), a);
    }
    ASSERT_TRUE(dec.almanac_reference());
    EXPECT_EQ(*dec.almanac_reference(), gnss::GpsTime::from_week_tow(c.almanac_week, c.almanac_toa_s));
    ASSERT_TRUE(dec.klobuchar());
    for (int i = 0; i < 4; ++i) {
      EXPECT_NEAR(dec.klobuchar()->alpha[i], c.iono.alpha[i], std::ldexp(1.0, i == 0 ? -31 : i == 1 ? -28 : -25));
      EXPECT_NEAR(dec.klobuchar()->beta[i], c.iono.beta[i], std::ldexp(1.0, i == 0 ? 10 : i == 1 ? 13 : 15));
    }
    ASSERT_TRUE(dec.utc());
    EXPECT_DOUBLE_EQ(dec.utc()->a0_s, c.utc.a0_s > 0 ? std::round(c.utc.a0_s / std::ldexp(1.0, -30)) * std::ldexp(1.0, -30) : 0);
    EXPECT_NEAR(dec.utc()->a1_sps, c.utc.a1_sps, std::ldexp(1.0, -51));
    EXPECT_EQ(dec.utc()->tot_s, c.utc.tot_s);
    EXPECT_EQ(dec.utc()->wnt, c.utc.wnt);
    EXPECT_EQ(dec.utc()->dt_ls_s, c.utc.dt_ls_s);
    EXPECT_EQ(dec.utc()->wn_lsf, c.utc.wn_lsf);
    EXPECT_EQ(dec.utc()->dn, c.utc.dn);
    EXPECT_EQ(dec.utc()->dt_lsf_s, c.utc.dt_lsf_s);
    const auto& d = dec.sync().diagnostics();
    EXPECT_EQ(d.syncs, 1u);
    EXPECT_EQ(d.sync_losses, 0u);
    EXPECT_EQ(d.subframe_parity_failures, 0u);
    // Each subframe's stored copy is the transmitted one.
    const auto& sf1 = dec.last_subframe(1);
    ASSERT_TRUE(sf1);
    const int64_t k1 = stream_index[static_cast<size_t>(sf1->first_symbol)];
    EXPECT_TRUE(std::equal(sf1->bits.begin(), sf1->bits.end(), bits.begin() + k1));
  }
}

// Pure noise: no sync; the candidate rate is printed (expected about 2.3e-7 per symbol).
TEST(LnavFrameSync, NoFalseSyncOnNoise) {
  std::mt19937_64 rng(testing::seed(8002));
  std::normal_distribution<float> n(0.0f, 1.0f);
  LnavFrameSync sync;
  const int64_t kSymbols = 2'000'000;  // 11.1 hours at 50 bps
  uint64_t frames = 0;
  for (int64_t k = 0; k < kSymbols; ++k) frames += sync.push(n(rng), 1000 * (k + 1)).has_value();
  const auto& d = sync.diagnostics();
  std::cout << "noise: " << kSymbols << " symbols, " << d.preamble_matches << " preamble matches, " << d.candidates
            << " TLM/HOW candidates (" << static_cast<double>(d.candidates) / kSymbols << " per symbol), " << d.syncs << " syncs\n";
  EXPECT_EQ(d.syncs, 0u);
  EXPECT_EQ(frames, 0u);
  EXPECT_GT(d.preamble_matches, 0u);  // the search ran
}

struct SyncRun {
  std::vector<LnavFrame> frames;
  std::vector<int64_t> stream_index;
};
// Pushes bits[k] for the stream indices in order (clean channel, Es/N0 20 dB), with edits.
template <class Edit>
SyncRun run(const codecs::Bits& bits, const std::vector<int64_t>& order, Channel& ch, LnavFrameSync& sync, Edit edit) {
  SyncRun r;
  for (size_t j = 0; j < order.size(); ++j) {
    const int64_t k = order[j];
    r.stream_index.push_back(k);
    float s = ch.soft(bits[static_cast<size_t>(k)]);
    s = edit(k, s);
    if (auto f = sync.push(s, ch.end_sample(static_cast<int64_t>(j)))) r.frames.push_back(*f);
  }
  return r;
}
std::vector<int64_t> iota(int64_t from, int64_t to) {
  std::vector<int64_t> v;
  for (int64_t k = from; k < to; ++k) v.push_back(k);
  return v;
}
bool has_tow(const SyncRun& r, int tow) {
  return std::any_of(r.frames.begin(), r.frames.end(), [&](const LnavFrame& f) { return f.tow_start_s == tow; });
}

TEST(LnavFrameSync, CorruptDataWordAndHowRejectedAndCounted) {
  const auto* store = testing::nav_store();
  if (!store) GTEST_SKIP() << "SEPT1890.23P not found";
  const codecs::Bits bits = lnav_bits(content(*store), 20);
  Channel ch{std::mt19937_64(testing::seed(8003))};
  ch.es_n0_db = 20;
  LnavFrameSync sync;
  // Subframe 5 (from 0): one bit of word 5 flipped; subframe 9: one bit of the HOW flipped.
  const int64_t bad_data = 5 * 300 + 4 * 30 + 11, bad_how = 9 * 300 + 30 + 3;
  SyncRun r = run(bits, iota(100, 20 * 300), ch, sync, [&](int64_t k, float s) { return k == bad_data || k == bad_how ? -s : s; });
  const auto& d = sync.diagnostics();
  EXPECT_EQ(d.subframe_parity_failures, 1u);
  EXPECT_EQ(d.tlm_how_misses, 1u);
  EXPECT_EQ(d.sync_losses, 0u);
  EXPECT_FALSE(has_tow(r, kTow0 + 5 * 6));
  EXPECT_FALSE(has_tow(r, kTow0 + 9 * 6));
  for (int i = 1; i < 20; ++i)
    if (i != 5 && i != 9) {
      EXPECT_TRUE(has_tow(r, kTow0 + 6 * i)) << i;
    }
  for (const auto& f : r.frames) expect_anchor(f, r.stream_index, ch);
}

TEST(LnavFrameSync, HalfCycleSlipFlipsPolaritySymbolSlipResyncs) {
  const auto* store = testing::nav_store();
  if (!store) GTEST_SKIP() << "SEPT1890.23P not found";
  const codecs::Bits bits = lnav_bits(content(*store), 30);
  Channel ch{std::mt19937_64(testing::seed(8004))};
  ch.es_n0_db = 20;
  LnavFrameSync sync;
  // Polarity reverses inside subframe 6 (a half-cycle slip of the Costas loop).
  const int64_t flip_from = 6 * 300 + 150;
  SyncRun r = run(bits, iota(0, 12 * 300), ch, sync, [&](int64_t k, float s) { return k >= flip_from ? -s : s; });
  EXPECT_EQ(sync.diagnostics().polarity_flips, 1u);
  EXPECT_EQ(sync.inverted(), true);
  EXPECT_FALSE(has_tow(r, kTow0 + 6 * 6));  // the subframe with the slip fails parity
  EXPECT_TRUE(has_tow(r, kTow0 + 7 * 6));
  EXPECT_EQ(sync.diagnostics().sync_losses, 0u);

  // A lost symbol (bit slip) in subframe 15: sync lost within two subframes, found again.
  LnavFrameSync sync2;
  Channel ch2{std::mt19937_64(testing::seed(8005))};
  ch2.es_n0_db = 20;
  std::vector<int64_t> order = iota(0, 30 * 300);
  order.erase(order.begin() + 15 * 300 + 77);
  SyncRun r2 = run(bits, order, ch2, sync2, [](int64_t, float s) { return s; });
  EXPECT_EQ(sync2.diagnostics().sync_losses, 1u);
  EXPECT_EQ(sync2.diagnostics().syncs, 2u);
  EXPECT_TRUE(has_tow(r2, kTow0 + 20 * 6));
  for (const auto& f : r2.frames) {
    const int64_t k = r2.stream_index[static_cast<size_t>(f.first_symbol)];
    EXPECT_EQ(k % 300, 0);
    EXPECT_EQ(f.tow_start_s, kTow0 + static_cast<int>(k / 50));
    EXPECT_EQ(f.start_sample, ch2.start_sample(f.first_symbol));
  }
}

TEST(LnavDecoder, UploadAndLossOfLock) {
  const auto* store = testing::nav_store();
  if (!store) GTEST_SKIP() << "SEPT1890.23P not found";
  auto c = content(*store);
  codecs::Bits bits = lnav_bits(c, 10);
  auto c2 = c;  // an upload: new IODE/IODC and a new toe/toc
  c2.eph.iode = (c.eph.iode + 1) & 0xFF;
  c2.eph.iodc = (c.eph.iodc & 0x300) | c2.eph.iode;
  c2.eph.toe = c.eph.toe + 7200.0;
  c2.eph.toc = c.eph.toc + 7200.0;
  const codecs::Bits tail = lnav_bits(c2, 10, kTow0 + 60);
  bits.insert(bits.end(), tail.begin(), tail.end());
  Channel ch{std::mt19937_64(testing::seed(8006))};
  ch.es_n0_db = 20;
  LnavDecoderOptions o;
  o.prn = kSat.prn;
  o.week_reference = testing::scenario_time();
  LnavDecoder dec(o);
  std::vector<int> updates_at;  // subframe index (from kTow0) after which the ephemeris changed
  for (int64_t k = 0; k < static_cast<int64_t>(bits.size()); ++k) {
    if (k == 12 * 300 + 40) dec.reset_lost_lock();
    auto u = dec.push(ch.soft(bits[static_cast<size_t>(k)]), ch.end_sample(k));
    if (u.ephemeris) updates_at.push_back(static_cast<int>(k / 300));
  }
  ASSERT_TRUE(dec.ephemeris());
  EXPECT_EQ(dec.ephemeris()->iode, c2.eph.iode);
  EXPECT_EQ(dec.ephemeris()->toe, c2.eph.toe);
  EXPECT_EQ(dec.diagnostics().ephemerides, 2u);
  EXPECT_EQ(dec.sync().diagnostics().resets, 1u);
  ASSERT_EQ(updates_at.size(), 2u);
  // First: once SF3 (index 2, the stream starts with SF1 at 04:30) arrives; second after the
  // upload's SF1-3, delayed by the re-sync after the loss of lock at subframe 12.
  EXPECT_EQ(updates_at[0], 2);
  EXPECT_LE(updates_at[1], 17);
}

// Low SNR (Es/N0 7 dB, bit error rate 7.7e-4: about one subframe in five has an error): every
// subframe emitted is the transmitted one with the exact anchor; the rest are counted.
TEST(LnavFrameSync, LowSnrEmitsOnlyCorrectSubframesAndCountsTheRest) {
  const auto* store = testing::nav_store();
  if (!store) GTEST_SKIP() << "SEPT1890.23P not found";
  const codecs::Bits bits = lnav_bits(content(*store), 200);
  Channel ch{std::mt19937_64(testing::seed(8007))};
  ch.es_n0_db = 7;
  LnavFrameSync sync;
  SyncRun r = run(bits, iota(0, static_cast<int64_t>(bits.size())), ch, sync, [](int64_t, float s) { return s; });
  const auto& d = sync.diagnostics();
  for (const auto& f : r.frames) {
    const int64_t k = r.stream_index[static_cast<size_t>(f.first_symbol)];
    expect_anchor(f, r.stream_index, ch);
    EXPECT_TRUE(std::equal(f.bits.begin(), f.bits.end(), bits.begin() + k)) << "undetected error at symbol " << k;
  }
  std::cout << "Es/N0 7 dB: " << r.frames.size() << " of 200 subframes emitted, " << d.subframe_parity_failures
            << " parity failures, " << d.tlm_how_misses << " TLM/HOW misses, " << d.sync_losses << " sync losses\n";
  EXPECT_GT(d.subframe_parity_failures + d.tlm_how_misses, 10u);
  EXPECT_GT(r.frames.size(), 100u);
}

}  // namespace
}  // namespace ldrn::sdr::telemetry

namespace ldrn::sdr::telemetry {
namespace {

// Time-assisted sync: with a correct transmit-time prediction the TOW and polarity are known 60
// symbols into the first whole subframe (not 360), and that subframe is still decoded at its end;
// a prediction 6 s off (the wrong subframe) or 20 ms off (outside the tolerance) does not sync early.
TEST(LnavFrameSync, TimeHintSyncsOnTheFirstTlmHow) {
  const auto* store = testing::nav_store();
  if (!store) GTEST_SKIP() << "SEPT1890.23P not found";
  const codecs::Bits bits = lnav_bits(content(*store), 4);
  for (const double hint_error_s : {0.0, 6.0, 0.02}) {
    Channel ch{std::mt19937_64(testing::seed(8101))};
    ch.es_n0_db = 20;
    ch.inverted = true;
    LnavFrameSync sync;
    const int64_t first = 100;  // pushed symbol j is stream symbol first + j
    sync.set_time_hint([&](int64_t sample) -> std::optional<double> {
      return kTow0 + (static_cast<double>(first) + static_cast<double>(sample - ch.start_sample(0)) / static_cast<double>(ch.samples_per_symbol)) * 0.02 +
             hint_error_s;
    });
    std::optional<int64_t> synced_at;  // stream symbol after which the anchor was known
    std::vector<LnavFrame> frames;
    for (int64_t k = first; k < 4 * 300; ++k) {
      const int64_t j = k - first;
      if (auto f = sync.push(ch.soft(bits[static_cast<size_t>(k)]), ch.end_sample(j))) frames.push_back(*f);
      if (!synced_at && sync.anchor()) synced_at = k + 1;
    }
    ASSERT_TRUE(synced_at) << hint_error_s;
    const auto a = *sync.anchor();
    if (hint_error_s == 0.0) {
      EXPECT_EQ(*synced_at, 300 + 60);
      EXPECT_EQ(sync.diagnostics().syncs_time_assisted, 1u);
      EXPECT_EQ(sync.inverted(), true);
      ASSERT_FALSE(frames.empty());
      EXPECT_EQ(frames.front().tow_start_s, kTow0 + 6);  // the subframe synced on, decoded at its end
    } else {
      EXPECT_EQ(*synced_at, 600 + 60) << hint_error_s;  // the ordinary rule: a second TLM/HOW 300 symbols on
      EXPECT_EQ(sync.diagnostics().syncs_time_assisted, 0u);
    }
    EXPECT_EQ((a.tow_s - kTow0) % 6, 0);
  }
}

}  // namespace
}  // namespace ldrn::sdr::telemetry
