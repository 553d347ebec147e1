// The receiver decodes LNAV ephemerides from simulated IF (40 s of samples: label slow) and
// solves its clock from them without assistance; the station's receiver source does the same
// from a pipe, as `ldrn_ifgen --out -` feeds it, and hands the decoded ephemerides over.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include "common/nav/codecs/lnav_prediction.hpp"
#include "ldrn_station/frontend/receiver_source.hpp"
#include "sim/navsym/nav_symbols.hpp"
#include "tests/receiver/receiver_sim_util.hpp"

namespace ldrn::receiver_test {
namespace {

TEST(ReceiverSimSlow, DecodesTheBroadcastEphemeridesFromTheAir) {
  const nav::NavStore nav = bundled_nav();
  const SimRun r = run_receiver(nav, 40.0, /*assistance=*/false, 5);
  ASSERT_GE(r.diag.ephemerides_decoded, 6);
  for (const auto& sat : r.decoded.satellites()) {
    const auto* got = r.decoded.select(sat, kStart + 30.0);
    const auto* want = nav.select(sat, kStart + 30.0);
    ASSERT_TRUE(got && want) << sat.to_string();
    const auto& g = std::get<nav::KeplerEph>(*got);
    const auto& w = std::get<nav::KeplerEph>(*want);
    EXPECT_EQ(g.iode, w.iode) << sat.to_string();
    EXPECT_NEAR(g.sqrt_a_sqrtm, w.sqrt_a_sqrtm, 1e-6) << sat.to_string();
    EXPECT_NEAR(g.e, w.e, 1e-9) << sat.to_string();
    EXPECT_NEAR(g.m0_rad, w.m0_rad, 1e-8) << sat.to_string();
    EXPECT_NEAR(g.af0_s, w.af0_s, 1e-11) << sat.to_string();
  }
  // Without assistance the clock is solved from the decoded ephemerides: epochs follow.
  EXPECT_GT(r.epochs.size(), 10u);
}

TEST(StationReceiverSourceSlow, PublishesEpochsAndTheEphemeridesItDecoded) {
  const nav::NavStore nav = bundled_nav();
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const double duration_s = 40.0;
  std::thread writer([&] {
    StationIf sky(nav, duration_s, 1);
    auto& gen = sky.gen;
    std::vector<int8_t> iq;
    for (int ms = 0; ms < static_cast<int>(duration_s * 1000); ++ms) {
      gen.next_block(iq);
      const auto* p = reinterpret_cast<const char*>(iq.data());
      size_t left = iq.size();
      while (left > 0) {
        const ssize_t w = ::write(fds[1], p, left);
        if (w <= 0) break;
        p += w;
        left -= static_cast<size_t>(w);
      }
    }
    ::close(fds[1]);
  });
  station::ReceiverSourceOptions o;
  o.receiver.position_ecef_m = station();
  o.marker_name = "SIM1";
  sdr::StreamSpec sp;
  sp.kind = sdr::StreamKind::kPipe;
  sp.path = "/dev/fd/" + std::to_string(fds[0]);
  sp.type = sdr::io::SampleType::kCi8;
  sp.sample_rate_hz = kFs;
  sp.center_frequency_hz = gnss::kFreqL1_hz;
  sp.start_time = kStart;
  o.streams.push_back(sp);
  auto src = station::ReceiverSource::open(o);
  ASSERT_TRUE(src.ok()) << src.error().message();
  EXPECT_EQ((*src)->metadata().marker_name, "SIM1");
  size_t epochs = 0, ephemerides = 0, subframes = 0, predicted = 0;
  std::map<gnss::SatId, nav::codecs::LnavObservedCopies> copies;
  std::optional<gnss::GpsTime> last_edge;
  // The subframe of sat starting at t as the simulator transmitted it.
  auto sent = [&](const gnss::SatId& sat, const gnss::GpsTime& t) {
    auto st = sim::make_symbol_stream(nav, sat, gnss::signals::kGpsL1CA, t, t + 6.0);
    EXPECT_TRUE(st.ok());
    auto part = st->stream.slice({t, t + 6.0});
    EXPECT_TRUE(part.has_value());
    return part ? part->symbols() : std::vector<uint8_t>{};
  };
  std::optional<gnss::GpsTime> last;
  for (;;) {
    auto e = (*src)->next();
    ASSERT_TRUE(e.ok()) << e.error().message();
    if (!*e) break;
    const auto& ep = (**e).epoch;
    if (last) {
      EXPECT_NEAR(ep.time - *last, 0.2, 1e-9);  // 5 Hz on GPS time
    }
    last = ep.time;
    EXPECT_NEAR(std::fmod(ep.time.tow_s() + 1e-9, 0.2), 0.0, 1e-6);
    ++epochs;
    const auto u = (*src)->take_navigation();
    for (const auto& eph : u.ephemerides) {
      const auto& k = std::get<nav::KeplerEph>(eph);
      const auto* want = nav.select(k.sat, kStart + 30.0);
      ASSERT_TRUE(want) << k.sat.to_string();
      EXPECT_EQ(k.iode, std::get<nav::KeplerEph>(*want).iode) << k.sat.to_string();
      ++ephemerides;
    }
    // Subframes as received: each equals what was sent; a prediction made from them at the next
    // subframe edge (the station's lead) equals what is then sent.
    for (const auto& got : u.lnav_subframes) {
      ++subframes;
      const int tow = static_cast<int>(std::lround(got.t_start.tow_s()));
      auto again = nav::codecs::predict_lnav_subframe(got.subframe, tow);
      ASSERT_TRUE(again.ok()) << again.error().message();
      EXPECT_EQ(*again, sent(got.sat, got.t_start)) << got.sat.to_string() << " " << got.t_start.to_string();
      copies[got.sat].add(got.subframe, got.t_start);
    }
    // as the station does: the subframe after the next edge, once per edge
    const gnss::GpsTime edge = gnss::GpsTime::from_week_tow(ep.time.week(), std::floor(ep.time.tow_s() / 6.0 + 1e-9) * 6.0 + 6.0);
    if (!last_edge || *last_edge < edge) {
      last_edge = edge;
      for (const auto& [sat, c] : copies)
        if (auto p = c.predict(edge)) {
          EXPECT_EQ(p->bits, sent(sat, edge)) << sat.to_string() << " " << edge.to_string();
          ++predicted;
        }
    }
  }
  writer.join();
  ::close(fds[0]);
  std::printf("%zu epochs, %zu ephemerides, %zu LNAV subframes handed over, %zu subframes predicted\n", epochs,
              ephemerides, subframes, predicted);
  EXPECT_GT(epochs, 10u);
  EXPECT_GE(ephemerides, 6u);
  EXPECT_GE(subframes, 30u);
  EXPECT_GT(predicted, 0u);
  for (const auto& l : (*src)->summary_lines(0)) std::printf("%s\n", l.c_str());
}

// A paced run long enough for epochs: every epoch the node says it published, and only those, is
// timed from its sample's due time (latency > 0 and, paced at 2x on a shared core, below 1 s).
TEST(StationReceiverSourceSlow, TimesEveryPublishedEpochFromItsSampleOnAPacedSource) {
  const double duration_s = 40.0;  // epochs need the clock solved from decoded ephemerides (~30 s)
  const auto path = std::filesystem::temp_directory_path() / ("ldrn_rs_epochs_" + std::to_string(::getpid()) + ".ci8");
  {
    StationIf sky(bundled_nav_cached(), duration_s, 4);
    std::ofstream f(path, std::ios::binary);
    std::vector<int8_t> iq;
    for (int ms = 0; ms < static_cast<int>(duration_s * 1000); ++ms) {
      sky.gen.next_block(iq);
      f.write(reinterpret_cast<const char*>(iq.data()), static_cast<std::streamsize>(iq.size()));
    }
  }
  station::ReceiverSourceOptions o;
  o.receiver.position_ecef_m = station();
  o.realtime = true;
  o.realtime_speed = 2.0;
  sdr::StreamSpec sp;
  sp.kind = sdr::StreamKind::kRawFile;
  sp.path = path.string();
  sp.type = sdr::io::SampleType::kCi8;
  sp.sample_rate_hz = kFs;
  sp.center_frequency_hz = gnss::kFreqL1_hz;
  sp.start_time = kStart;
  o.streams.push_back(sp);
  auto src = station::ReceiverSource::open(o);
  ASSERT_TRUE(src.ok()) << src.error().message();
  int64_t offered = 0, published = 0;
  for (;;) {
    auto e = (*src)->next();
    ASSERT_TRUE(e.ok()) << e.error().message();
    if (!*e) break;
    if (offered++ % 3 == 2) continue;  // as if its DDS write had failed: not published, not timed
    (*src)->epoch_published((**e).epoch.time);
    ++published;
  }
  std::filesystem::remove(path);
  const auto rt = (*src)->realtime_status();
  ASSERT_TRUE(rt);
  std::printf("%lld epochs timed; p50 %.2f p99 %.2f max %.2f ms, rtf %.1f, overruns %lld\n",
              static_cast<long long>(rt->epochs_measured), rt->latency_ms_p50.value_or(-1), rt->latency_ms_p99.value_or(-1),
              rt->latency_ms_max.value_or(-1), rt->processing_rtf.value_or(-1), static_cast<long long>(rt->overruns));
  EXPECT_GT(published, 10);
  EXPECT_EQ(rt->epochs_measured, published);
  ASSERT_TRUE(rt->latency_ms_p50 && rt->latency_ms_max);
  EXPECT_GT(*rt->latency_ms_p50, 0.0);
  EXPECT_LT(*rt->latency_ms_max, 1000.0);
}

}  // namespace
}  // namespace ldrn::receiver_test
