// The tracking channel on a synthetic GPS L1 C/A signal (code, 50 bit/s data, carrier, white
// noise), fed window by window as the receiver does.
#include "common/sdr/channel/tracking_channel.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <random>
#include <vector>

#include "common/gnss/ids.hpp"
#include "common/sdr/replica.hpp"
#include "common/sdr/sample_window.hpp"

namespace ldrn::sdr {
namespace {

constexpr double kFs = 2.1e6;  // the network demo's station sample rate
constexpr double kTwoPi = 6.283185307179586;

// The code × data product (±1 per sample, code epoch at sample 0) and the noise, shared by the
// runs of one Doppler; the carrier (its initial phase) is applied per run.
struct Baseband {
  std::vector<int8_t> chips;
  std::vector<std::complex<double>> noise;  // complex white noise, sigma per component
  double amplitude = 0;
  double doppler_hz = 0;
};

// Data bits alternate (+1, -1, ...): the symbol-edge histogram then has its 20 sign changes after
// 0.4 s and the channel leaves pull-in at ~0.43 s, as the urban-core-drive MAST G06 channel did
// (docs/receiver.md, "pull-in rate").
Baseband make_baseband(const SignalSpec& spec, double doppler_hz, double cn0_dbhz, double duration_s, unsigned seed) {
  Baseband b;
  b.doppler_hz = doppler_hz;
  const auto n = static_cast<size_t>(duration_s * kFs);
  const auto& code = spec.components.front().table.slots;
  const double len = static_cast<double>(code.size());
  const double chip_rate = spec.chip_rate_hz * (1.0 + doppler_hz / spec.carrier_hz);
  b.chips.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const double chips = static_cast<double>(i) * chip_rate / kFs;
    const auto c = static_cast<size_t>(std::fmod(chips, len));
    const auto bit = static_cast<long>(chips / (20.0 * len));
    b.chips[i] = static_cast<int8_t>(code[c] * (bit % 2 ? -1 : 1));
  }
  const double sigma = 100.0;
  // C/N0 = A² / N0 with N0 = 2 sigma² / f_s (complex noise, sigma per component, over f_s).
  b.amplitude = sigma * std::sqrt(2.0 * std::pow(10.0, cn0_dbhz / 10.0) / kFs);
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, sigma);
  b.noise.resize(n);
  for (auto& v : b.noise) v = {g(rng), g(rng)};
  return b;
}

struct RunResult {
  ChannelState state = ChannelState::kPullIn;
  double doppler_hz = 0;
};

// One channel from a hand-over at `handover_doppler_hz` (an acquisition bin centre) on the signal
// with its carrier starting at `phase0_cyc`: its state and Doppler at the end.
RunResult run(const SignalSpec& spec, const Baseband& b, double phase0_cyc, double handover_doppler_hz) {
  ChannelOptions opt;  // the defaults: pull-in 1 ms, PLL 15 Hz + FLL 10 Hz; tracking T_a 10 ms, PLL 10 Hz
  opt.sample_rate_hz = kFs;
  auto ch = TrackingChannel::create(spec, Handover{0.0, handover_doppler_hz}, opt);
  EXPECT_TRUE(ch.ok());
  if (!ch) return {};
  SampleWindow w(static_cast<int64_t>(0.2 * kFs));
  const auto block = static_cast<size_t>(0.02 * kFs);
  std::vector<SampleWindow::Sample> x(block);
  const std::complex<double> step = std::polar(1.0, kTwoPi * b.doppler_hz / kFs);
  std::complex<double> z = std::polar(1.0, kTwoPi * phase0_cyc);
  for (size_t n0 = 0; n0 + block <= b.chips.size(); n0 += block) {
    for (size_t i = 0; i < block; ++i) {
      const std::complex<double> s = b.amplitude * static_cast<double>(b.chips[n0 + i]) * z + b.noise[n0 + i];
      x[i] = {static_cast<int16_t>(std::lround(s.real())), static_cast<int16_t>(std::lround(s.imag()))};
      z *= step;
    }
    z /= std::abs(z);
    w.append(static_cast<int64_t>(n0), x);
    (*ch)->advance(w);
  }
  return {(*ch)->state(), (*ch)->doppler_hz()};
}

// Regression (issue 8, urban-core-drive MAST G06): the channel must leave pull-in without
// carrying pull-in's rate transient into tracking. Hand-over at 0 Hz (the acquisition bin), the
// signal tens of Hz away, 48 dB-Hz, the carrier's initial phase swept: with the pull-in rate
// integrator carried over (up to ~55 Hz/s at the hand-over to tracking here) 5 of these 25 runs
// slipped onto a Costas false lock (28-66 Hz away after 2 s; they kept ramping, as G06 did to
// +134 Hz); with tracking started at a zero rate all stay within 1 Hz.
TEST(TrackingChannel, PullInRateTransientDoesNotThrowTrackingOffTheCarrier) {
  const auto spec = signal_spec({gnss::System::Gps, 6}, gnss::signals::kGpsL1CA);
  ASSERT_TRUE(spec.ok());
  int off = 0;
  for (const double doppler_hz : {-15.0, -30.0, -60.0, 60.0, -100.0}) {
    const Baseband b = make_baseband(*spec, doppler_hz, 48.0, 1.5, 7);
    for (const double phase0_cyc : {0.0, 0.1, 0.2, 0.3, 0.4}) {
      SCOPED_TRACE(::testing::Message() << "Doppler " << doppler_hz << " Hz, carrier phase " << phase0_cyc << " cyc");
      const RunResult r = run(*spec, b, phase0_cyc, 0.0);
      EXPECT_EQ(r.state, ChannelState::kTracking);
      // A 10 Hz PLL on 48 dB-Hz: the frequency error is far below 1 Hz; a false lock is >= 25 Hz off.
      EXPECT_NEAR(r.doppler_hz, doppler_hz, 1.0);
      if (std::abs(r.doppler_hz - doppler_hz) > 1.0) ++off;
    }
  }
  std::printf("channels off the carrier after 1.5 s: %d of 25\n", off);
}

}  // namespace
}  // namespace ldrn::sdr
