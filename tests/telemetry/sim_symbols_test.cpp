// The receiver's telemetry decoders (common/sdr/telemetry) on the simulator's own symbol streams
// (sim/navsym), so what ldrn_sim transmits is what a station decodes: every family syncs, dates
// its frames exactly from the stream's t_first, and decodes the nav file's ephemeris.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/nav/rinex_nav.hpp"
#include "common/sdr/telemetry/cnav_decoder.hpp"
#include "common/sdr/telemetry/inav_decoder.hpp"
#include "common/sdr/telemetry/lnav_decoder.hpp"
#include "common/sdr/telemetry/sbas_decoder.hpp"
#include "common/sdr/telemetry/tests/telemetry_test_util.hpp"
#include "sim/navsym/nav_symbols.hpp"

namespace ldrn::sdr::telemetry {
namespace {
using testing::Channel;

struct Fixture {
  const nav::NavStore* store = testing::nav_store();
  gnss::GpsTime t0 = testing::scenario_time() + 7.0;  // not on any frame boundary
  std::mt19937_64 rng{testing::seed(8501)};
  nav::SymbolStream stream(const gnss::SatId& sat, const gnss::Signal& sig, double seconds) {
    auto s = sim::make_symbol_stream(*store, sat, sig, t0, t0 + seconds);
    EXPECT_TRUE(s.ok()) << s.error().message();
    EXPECT_TRUE(s->warnings.empty());
    return s->stream;
  }
  // Transmit time of the start of stream symbol k, s of week.
  static double tow_of(const nav::SymbolStream& s, int64_t k) { return s.symbol_start(static_cast<size_t>(k)).tow_s(); }
};

template <class Decoder, class OnPush>
void feed(const nav::SymbolStream& s, int64_t offset, Channel& ch, Decoder& dec, OnPush on_push) {
  for (int64_t k = offset; k < static_cast<int64_t>(s.size()); ++k)
    on_push(dec.push(ch.soft(s.symbols()[static_cast<size_t>(k)]), ch.end_sample(k - offset)), offset);
}

TEST(TelemetryOnSimSymbols, Lnav) {
  Fixture f;
  if (!f.store) GTEST_SKIP() << "SEPT1890.23P not found";
  const gnss::SatId sat{gnss::System::Gps, 6};
  const auto s = f.stream(sat, gnss::signals::kGpsL1CA, 60);
  Channel ch{std::mt19937_64(f.rng())};
  ch.es_n0_db = 10;
  ch.inverted = true;
  LnavDecoder dec({sat.prn, f.t0, {}});
  int frames = 0;
  feed(s, 123, ch, dec, [&](const LnavUpdate& u, int64_t off) {
    if (!u.frame) return;
    EXPECT_DOUBLE_EQ(u.frame->tow_start_s, Fixture::tow_of(s, off + u.frame->first_symbol));
    EXPECT_EQ(u.frame->start_sample, ch.start_sample(u.frame->first_symbol));
    ++frames;
  });
  EXPECT_GE(frames, 8);
  ASSERT_TRUE(dec.ephemeris());
  const auto& want = std::get<nav::KeplerEph>(*f.store->select(sat, f.t0, true));
  EXPECT_EQ(dec.ephemeris()->iode, want.iode);
  EXPECT_EQ(dec.ephemeris()->toe, want.toe);
  EXPECT_NEAR(dec.ephemeris()->sqrt_a_sqrtm, want.sqrt_a_sqrtm, std::ldexp(1.0, -20));
  EXPECT_NEAR(dec.ephemeris()->af0_s, want.af0_s, std::ldexp(1.0, -32));
}

TEST(TelemetryOnSimSymbols, Sbas) {
  Fixture f;
  if (!f.store) GTEST_SKIP() << "SEPT1890.23P not found";
  const gnss::SatId sat{gnss::System::Sbas, 137};
  const auto s = f.stream(sat, gnss::signals::kSbasL1, 20);
  Channel ch{std::mt19937_64(f.rng())};
  ch.es_n0_db = 4;
  ch.samples_per_symbol = 8000;
  SbasDecoder dec({sat.prn, f.t0, 64, 2});
  int msgs = 0, fast = 0;
  std::optional<nav::codecs::SbasFastCorrections> last_fc[2];
  feed(s, 777, ch, dec, [&](const SbasUpdate& u, int64_t off) {
    if (!u.message) return;
    const gnss::GpsTime truth = s.symbol_start(static_cast<size_t>(off + u.message->frame.first_symbol));
    EXPECT_EQ(sbas_message_time(u.message->message.preamble_index, truth + 0.9), truth);
    ++msgs;
    // Odd seconds carry fast corrections (MT2 / MT3), each differing from the last of its type.
    const int type = u.message->message.type;
    EXPECT_EQ(type, truth.whole_s() % 2 == 0 ? 9 : (truth.whole_s() % 4 == 1 ? 2 : 3)) << truth.to_string();
    if (type == 2 || type == 3) {
      auto fc = nav::codecs::sbas_parse_fast_corrections(u.message->message);
      ASSERT_TRUE(fc.ok());
      const auto want = sim::sbas_simulated_fast_corrections(type, truth);
      EXPECT_EQ(fc->iodf, want.iodf);
      EXPECT_EQ(fc->prc_m, want.prc_m);
      auto& last = last_fc[type - 2];
      if (last) {
        EXPECT_NE(last->iodf, fc->iodf);
      }
      last = *fc;
      ++fast;
    }
  });
  EXPECT_GE(msgs, 17);
  EXPECT_GE(fast, 8);
  ASSERT_TRUE(dec.geo_ephemeris());
  EXPECT_EQ(dec.geo_ephemeris()->sat, sat);
}

TEST(TelemetryOnSimSymbols, Inav) {
  Fixture f;
  if (!f.store) GTEST_SKIP() << "SEPT1890.23P not found";
  const gnss::SatId sat{gnss::System::Galileo, 7};
  const auto s = f.stream(sat, gnss::signals::kGalE1B, 40);
  Channel ch{std::mt19937_64(f.rng())};
  ch.es_n0_db = 4;
  ch.samples_per_symbol = 16000;
  InavDecoder dec({sat.prn, 2});
  int dated = 0;
  feed(s, 321, ch, dec, [&](const InavUpdate& u, int64_t off) {
    if (!u.page || !u.page->tow_s) return;
    EXPECT_DOUBLE_EQ(*u.page->tow_s, Fixture::tow_of(s, off + u.page->first_symbol));
    ++dated;
  });
  EXPECT_GE(dated, 15);
  ASSERT_TRUE(dec.ephemeris());
  const auto& want = std::get<nav::KeplerEph>(*f.store->select(sat, f.t0, true));
  EXPECT_EQ(dec.ephemeris()->iode, want.iode);
  EXPECT_EQ(dec.ephemeris()->toe, want.toe);
}

TEST(TelemetryOnSimSymbols, Cnav) {
  Fixture f;
  if (!f.store) GTEST_SKIP() << "SEPT1890.23P not found";
  const gnss::SatId sat{gnss::System::Gps, 6};
  const auto s = f.stream(sat, gnss::signals::kGpsL2CM, 60);
  Channel ch{std::mt19937_64(f.rng())};
  ch.es_n0_db = 4;
  ch.inverted = true;
  CnavDecoder dec({sat.prn, 64, 1});
  int msgs = 0;
  feed(s, 201, ch, dec, [&](const CnavUpdate& u, int64_t off) {
    if (!u.message) return;
    EXPECT_DOUBLE_EQ(u.message->tow_start_s, Fixture::tow_of(s, off + u.message->frame.first_symbol));
    ++msgs;
  });
  EXPECT_GE(msgs, 4);
  ASSERT_TRUE(dec.ephemeris());
  const auto& want = std::get<nav::KeplerEph>(*f.store->select(sat, f.t0, true));
  EXPECT_EQ(dec.ephemeris()->toe, want.toe);
}

}  // namespace
namespace {
// The simulator's LNAV subframes 4/5 carry the almanac of every GPS satellite at one reference
// time and the nav header's UTC; an upload switches every satellite to a reissued ephemeris
// (new IODE/IODC, same orbit and clock) from the next frame, and the decoder sees it.
TEST(TelemetryOnSimSymbols, LnavAlmanacUtcAndUpload) {
  Fixture f;
  if (!f.store) GTEST_SKIP() << "SEPT1890.23P not found";
  auto nf = nav::read_nav(testing::nav_file());
  ASSERT_TRUE(nf.ok());
  sim::NavDataOptions nd;
  nd.lnav_utc = sim::lnav_utc_from_header(*nf);
  ASSERT_TRUE(nd.lnav_utc.has_value()) << "SEPT1890.23P has TIME SYSTEM CORR GPUT";
  nd.upload_at = f.t0 + 800.0;
  const gnss::SatId sat{gnss::System::Gps, 6};
  auto s = sim::make_symbol_stream(*f.store, sat, gnss::signals::kGpsL1CA, f.t0, f.t0 + 900.0, nd);
  ASSERT_TRUE(s.ok()) << s.error().message();
  ASSERT_TRUE(s->warnings.empty()) << s->warnings.front();
  LnavDecoder dec({sat.prn, f.t0, {}});
  const auto& orig = std::get<nav::KeplerEph>(*f.store->select(sat, f.t0, true));
  std::optional<nav::KeplerEph> before, after;
  for (size_t k = 0; k < s->stream.size(); ++k) {
    auto u = dec.push(s->stream.symbols()[k] ? -1.0f : 1.0f, static_cast<int64_t>(k));
    if (u.ephemeris && dec.ephemeris()) (before ? after : before) = *dec.ephemeris();
  }
  // almanac: every GPS record of the file, one toa for all, equal to the health page's
  const auto toa = sim::lnav_almanac_reference(*f.store);
  ASSERT_TRUE(toa.has_value());
  ASSERT_TRUE(dec.almanac_reference().has_value());
  EXPECT_EQ(*dec.almanac_reference(), *toa);
  size_t gps = 0;
  for (const auto& x : f.store->satellites())
    if (x.sys == gnss::System::Gps && x.prn <= 32) {
      ++gps;
      auto it = dec.almanac().find(x.prn);
      ASSERT_NE(it, dec.almanac().end()) << x.to_string();
      EXPECT_NEAR(it->second.toa_s, toa->tow_s(), 1e-9) << x.to_string();
      EXPECT_NE(it->second.health, 63) << x.to_string();
    }
  EXPECT_EQ(dec.almanac().size(), 32u);  // the others sent as "SV not available"
  EXPECT_GE(gps, 10u);
  ASSERT_TRUE(dec.utc().has_value());
  EXPECT_NEAR(dec.utc()->a0_s, nf->gps_utc->a0_s, std::ldexp(1.0, -30));
  EXPECT_NEAR(dec.utc()->a1_sps, nf->gps_utc->a1_sps, std::ldexp(1.0, -50));
  EXPECT_EQ(dec.utc()->tot_s, 61440);
  EXPECT_EQ(dec.utc()->wnt, 2270);
  EXPECT_EQ(dec.utc()->dt_ls_s, 18);
  // the upload: IODE + 1, toe at the upload frame, the same orbit and clock to the LNAV resolution
  ASSERT_TRUE(before && after);
  EXPECT_EQ(before->iode, orig.iode);
  EXPECT_EQ(after->iode, (orig.iode + 1) % 256);
  EXPECT_EQ(after->iodc & 0xFF, after->iode);
  EXPECT_NE(after->iodc, before->iodc);
  EXPECT_EQ(after->toe.whole_s() % 16, 0);
  EXPECT_LE(nd.upload_at->whole_s(), after->toe.whole_s());
  for (double dt : {0.0, 1800.0, 3600.0}) {
    const gnss::GpsTime t = f.t0 + dt;
    const auto a = nav::kepler_state(*before, t), b = nav::kepler_state(*after, t);
    EXPECT_LT((a.r_ecef_m - b.r_ecef_m).norm(), 0.1) << dt;
    EXPECT_NEAR(a.clock_s, b.clock_s, std::ldexp(1.0, -31)) << dt;  // af0 LSB
  }
}

// Without an upload the content does not change over the stream.
TEST(TelemetryOnSimSymbols, LnavWithoutUploadKeepsTheIssueOfData) {
  Fixture f;
  if (!f.store) GTEST_SKIP() << "SEPT1890.23P not found";
  const gnss::SatId sat{gnss::System::Gps, 6};
  const auto s = f.stream(sat, gnss::signals::kGpsL1CA, 900);
  LnavDecoder dec({sat.prn, f.t0, {}});
  int issues = 0;
  for (size_t k = 0; k < s.size(); ++k)
    if (dec.push(s.symbols()[k] ? -1.0f : 1.0f, static_cast<int64_t>(k)).ephemeris) ++issues;
  EXPECT_EQ(issues, 1);
}
}  // namespace

}  // namespace ldrn::sdr::telemetry
