// Reads a recording written by the project's IF generator (sim/ifgen generate_if).
#include <gtest/gtest.h>

#include <cmath>

#include "common/sdr/io/align.hpp"
#include "common/sdr/io/sample_source.hpp"
#include "common/sdr/io/tests/io_test_util.hpp"
#include "sim/ifgen/ifgen.hpp"
#include "sim/ifgen/linear_source.hpp"

namespace ldrn::sdr::io {
namespace {

TEST(IfgenRoundTrip, NoiseRecordingReadsWithItsRmsAndStart) {
  const auto dir = testutil::scratch_dir();
  const auto t0 = gnss::GpsTime::from_week_tow(2269, 3600.25);
  sim::LinearSource src(t0, {});
  nav::NavStore empty;
  for (auto [fmt, rms_target] :
       {std::pair{sim::SampleFormat::kCi8, 24.0}, std::pair{sim::SampleFormat::kCi16, 2000.0}}) {
    sim::IfOptions o;
    o.sample_rate_hz = 1e6;
    o.center_frequency_hz = gnss::kFreqL2_hz;
    o.format = fmt;
    o.write_symbols = false;
    const auto base = (dir / sim::to_string(fmt)).string();
    auto gen = sim::generate_if(src, empty, o, t0, 0.05, base);
    ASSERT_TRUE(gen.ok()) << gen.error().message();
    auto rec = open_sigmf(base + ".sigmf-meta");
    ASSERT_TRUE(rec.ok()) << rec.error().message();
    EXPECT_EQ(to_string(rec->meta.format.type), sim::to_string(fmt));
    EXPECT_EQ(rec->meta.format.sample_rate_hz, 1e6);
    EXPECT_EQ(rec->meta.center_frequency_hz, gnss::kFreqL2_hz);
    ASSERT_TRUE(rec->meta.start_gpst.has_value());
    EXPECT_NEAR(*rec->meta.start_gpst - t0, 0.0, 1e-9);
    ASSERT_TRUE(rec->meta.datetime_utc.has_value());  // the UTC datetime agrees to its ms precision
    EXPECT_NEAR(*gps_from_iso8601_utc(*rec->meta.datetime_utc, "t") - t0, 0.0, 1e-3);
    EXPECT_EQ(rec->source->total_samples(), 50'000);
    std::vector<SampleF32> buf;
    std::int64_t n = 0;
    double pow = 0;
    std::int64_t used = 0;
    while (true) {
      auto b = rec->source->next_block(4096, buf);
      ASSERT_TRUE(b.ok()) << b.error().message();
      if (!b->has_value()) break;
      EXPECT_EQ((*b)->first_sample_index, n);
      n += static_cast<std::int64_t>((*b)->samples);
      if (n > 25'000) {  // after the AGC settled
        for (auto s : buf) pow += std::norm(s);
        used += static_cast<std::int64_t>(buf.size());
      }
    }
    EXPECT_EQ(n, 50'000);
    const double rms = std::sqrt(pow / (2.0 * static_cast<double>(used)));
    EXPECT_NEAR(rms, rms_target, 0.15 * rms_target) << sim::to_string(fmt);
  }
}

}  // namespace
}  // namespace ldrn::sdr::io

#include <cstdio>
#include <filesystem>

namespace ldrn::sdr::io {
namespace {

// ldrn_ifgen --out - streams ci8 IF to stdout; read it through a pipe as a receiver station would.
TEST(IfgenRoundTrip, IfgenStdoutThroughAPipe) {
  const std::string nav = "sim/data/SEPT1890.23P";  // bundled; tests run from the source dir
  if (!std::filesystem::exists(nav)) GTEST_SKIP() << nav << " absent";
  const std::string cmd = std::string("'") + LDRN_IFGEN_BIN + "' --nav " + nav +
                          " --start-week 2269 --start-tow 534600 --duration 0.02 --out - 2>/dev/null";
  FILE* pipe = ::popen(cmd.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  auto src = open_fd_source(::fileno(pipe), false, "ldrn_ifgen stdout", {SampleType::kCi8, 5e6});
  std::vector<SampleI16> buf;
  std::int64_t n = 0;
  double pow = 0;
  for (;;) {
    auto b = src->next_block(5000, buf);
    ASSERT_TRUE(b.ok()) << b.error().message();
    if (!b->has_value()) break;
    EXPECT_EQ((*b)->first_sample_index, n);
    n += static_cast<std::int64_t>((*b)->samples);
    for (auto s : buf) pow += static_cast<double>(s.real()) * s.real() + static_cast<double>(s.imag()) * s.imag();
  }
  EXPECT_EQ(::pclose(pipe), 0);
  EXPECT_EQ(n, 100'000);  // 0.02 s at the default 5 MHz
  const double rms = std::sqrt(pow / (2.0 * static_cast<double>(n)));
  EXPECT_NEAR(rms, 24.0, 6.0);  // the generator's ci8 AGC target
}

}  // namespace
}  // namespace ldrn::sdr::io
