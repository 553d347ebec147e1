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


// The replica of the segment in progress (snapshot_at between next_sample() and the segment's end,
// before its samples are in) is the one the correlator then uses: the same code epoch, code phase,
// carrier phase and Doppler, bit for bit, once the segment has been processed — through pull-in
// (FLL/PLL and DLL updating at every period) and tracking. Blocks of 0.7 ms end inside the C/A
// channel's 1 ms periods; for GPS L2C (2X, 20 ms CM periods) most blocks do. The L2C signal here
// is not a real one (only the NCO is compared; the channel stays in pull-in).
TEST(TrackingChannel, SnapshotOfTheSegmentInProgressIsTheReplicaItsCorrelationUses) {
  for (const gnss::Signal sig : {gnss::signals::kGpsL1CA, gnss::signals::kGpsL2CML}) {
    SCOPED_TRACE(sig.code());
    const auto spec = signal_spec({gnss::System::Gps, 6}, sig);
    ASSERT_TRUE(spec.ok());
    const Baseband b = make_baseband(*spec, -30.0, 48.0, 1.2, 3);
    ChannelOptions opt;
    opt.sample_rate_hz = kFs;
    auto ch = TrackingChannel::create(*spec, Handover{0.0, 0.0}, opt);
    ASSERT_TRUE(ch.ok());
    SampleWindow w(static_cast<int64_t>(0.2 * kFs));
    const auto block = static_cast<size_t>(0.0007 * kFs);
    std::vector<SampleWindow::Sample> x(block);
    const std::complex<double> step = std::polar(1.0, kTwoPi * b.doppler_hz / kFs);
    std::complex<double> z = 1.0;
    std::vector<std::pair<double, ChannelSnapshot>> pending;  // asked before the segment's samples were in
    int compared = 0, compared_tracking = 0;
    for (size_t n0 = 0; n0 + block <= b.chips.size(); n0 += block) {
      for (size_t i = 0; i < block; ++i) {
        const std::complex<double> v = b.amplitude * static_cast<double>(b.chips[n0 + i]) * z + b.noise[n0 + i];
        x[i] = {static_cast<int16_t>(std::lround(v.real())), static_cast<int16_t>(std::lround(v.imag()))};
        z *= step;
      }
      w.append(static_cast<int64_t>(n0), x);
      (*ch)->advance(w);
      ASSERT_NE((*ch)->state(), ChannelState::kLost);
      // Answered now from the segments completed since.
      for (auto it = pending.begin(); it != pending.end();) {
        if (it->first >= static_cast<double>((*ch)->next_sample())) {
          ++it;
          continue;
        }
        const auto now = (*ch)->snapshot_at(it->first);
        ASSERT_TRUE(now.has_value());
        EXPECT_EQ(now->code_epoch, it->second.code_epoch);
        EXPECT_EQ(now->code_phase_chips, it->second.code_phase_chips);
        EXPECT_EQ(now->carrier_phase_cyc, it->second.carrier_phase_cyc);
        EXPECT_EQ(now->doppler_hz, it->second.doppler_hz);
        ++compared;
        if (now->state == ChannelState::kTracking) ++compared_tracking;
        it = pending.erase(it);
      }
      // The segment in progress: known to its end, before its samples are.
      const auto next = static_cast<double>((*ch)->next_sample());
      const auto until = static_cast<double>((*ch)->measurable_until_sample());
      ASSERT_GT(until, static_cast<double>(w.end_index()));
      for (const double n : {next + 0.25, next + 0.37 * (until - next), until - 1.5}) {
        const auto snap = (*ch)->snapshot_at(n);
        ASSERT_TRUE(snap.has_value()) << n;
        pending.emplace_back(n, *snap);
      }
      EXPECT_FALSE((*ch)->snapshot_at(until + 1.0).has_value());
    }
    std::printf("%s: %d snapshots of a segment in progress compared after it (%d in tracking)\n", sig.code().c_str(),
                compared, compared_tracking);
    EXPECT_GT(compared, 100);
    if (sig == gnss::signals::kGpsL1CA) {
      EXPECT_GT(compared_tracking, 100);
    }
  }
}

}  // namespace
}  // namespace ldrn::sdr
