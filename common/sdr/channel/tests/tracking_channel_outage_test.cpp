// The loss test of a Doppler-aided adaptive channel across a blockage (ChannelOptions::
// aided_loss_after_s): the aid bridges a short one, a long one loses the channel, whatever its
// estimates read on the noise (docs/receiver.md "The aided outage limit").
#include <gtest/gtest.h>

#include <complex>
#include <cstdio>
#include <tuple>
#include <vector>

#include "common/gnss/ids.hpp"
#include "common/sdr/channel/tests/synthetic_if.hpp"
#include "common/sdr/channel/tracking_channel.hpp"
#include "common/sdr/sample_window.hpp"

namespace ldrn::sdr {
namespace {

using test::SyntheticIf;
using test::SyntheticIfOptions;

struct Outcome {
  bool lost = false;
  double lost_at_s = 0;  // signal time of the loss
  LossReason reason = LossReason::kNone;
  double open_loop_s = 0;  // time in the open-loop tier before the loss (or the end)
};

// One channel on `spec` at 42 dB-Hz, handed over on the signal, aided with the signal's true
// Doppler (the vector filter's f̄_D) from 2 s on (tracking by then), the signal blocked over [block_from, block_to).
Outcome run(const SignalSpec& spec, uint64_t seed, double block_from_s, double block_to_s, double duration_s) {
  SyntheticIfOptions io;
  io.sample_rate_hz = 2.1e6;
  io.t0_s = 100.3 / io.sample_rate_hz;
  io.cn0_dbhz = 42.0;
  io.doppler_rate_hzps = 0.0;
  io.seed = seed;
  io.blocked_s = {{block_from_s, block_to_s}};
  SyntheticIf sif(spec, io, duration_s);
  ChannelOptions o;
  o.sample_rate_hz = io.sample_rate_hz;
  o.carrier_adaptive = true;
  auto ch = TrackingChannel::create(spec, Handover{sif.code_epoch_sample(0), sif.doppler_hz(0) + 5.0}, o).value();
  SampleWindow w(static_cast<int64_t>(0.1 * io.sample_rate_hz));
  std::vector<std::complex<int16_t>> block;
  const auto per_block = static_cast<int64_t>(std::lround(0.02 * io.sample_rate_hz));
  Outcome out;
  for (int64_t idx = 0; static_cast<double>(idx) / io.sample_rate_hz < duration_s; idx += per_block) {
    const double t = static_cast<double>(idx) / io.sample_rate_hz;
    if (t >= 2.0 && ch->state() == ChannelState::kTracking) {
      if (!ch->polarity()) ch->set_polarity(false);  // "telemetry"
      ch->set_doppler_aid({static_cast<double>(idx), sif.doppler_hz(t), 0.0, static_cast<double>(idx) + 0.5 * io.sample_rate_hz});
    }
    sif.next(per_block, block);
    w.append(idx, block);
    ch->advance(w);
    if (ch->state() == ChannelState::kTracking && ch->carrier_tier() == tracking::CarrierTier::kOpenLoop) out.open_loop_s += 0.02;
    if (ch->state() == ChannelState::kLost) {
      out.lost = true;
      out.lost_at_s = t;
      out.reason = ch->loss_reason();
      break;
    }
  }
  return out;
}

SignalSpec ca_spec() { return signal_spec(gnss::SatId{gnss::System::Gps, 7}, gnss::signals::kGpsL1CA).value(); }
SignalSpec sbas_spec() { return signal_spec(gnss::SatId{gnss::System::Sbas, 129}, gnss::signals::kSbasL1).value(); }

// A 10 s blockage (an urban canyon's; the rover's C/A, E1 and SBAS channels were open loop
// through blockages of 10-90 s on urban-core-drive seed 7): the channel is lost about
// aided_loss_after_s (6 s) of open loop after it starts. Before the fix the noise's C/N0 and
// s_θ (a Costas s_θ folded to Re ≥ 0 reads ≈ 0.7 on noise) passed the loss floors now and then,
// each pass restarted the loss timer and the channel stayed "tracking" through the whole
// blockage, its observations noise. Costas C/A (10 ms) and SBAS (2 ms), several seeds.
TEST(TrackingChannelOutage, AnAidedChannelIsLostAfterItsOpenLoopLimitInALongBlockage) {
  const double from = 3.0, to = 13.0;
  for (const auto& [name, spec, seed] : {std::tuple{"C/A", ca_spec(), 1U}, std::tuple{"C/A", ca_spec(), 2U},
                                         std::tuple{"SBAS", sbas_spec(), 1U}, std::tuple{"SBAS", sbas_spec(), 2U}}) {
    {
      SCOPED_TRACE(::testing::Message() << name << " seed " << seed);
      const Outcome r = run(spec, seed, from, to, 14.0);
      std::printf("%s seed %llu: %s at %.2f s (%s), %.2f s open loop\n", name, static_cast<unsigned long long>(seed),
                  r.lost ? "lost" : "not lost", r.lost_at_s, to_string(r.reason), r.open_loop_s);
      ASSERT_TRUE(r.lost);
      EXPECT_GT(r.lost_at_s, from + 1.5);
      EXPECT_LT(r.lost_at_s, from + 6.0 + 3.0);
    }
  }
}

// The aid still bridges a blockage shorter than the limit: 3 s, the channel stays in tracking
// and is back in the nominal tier after it.
TEST(TrackingChannelOutage, AShortBlockageIsBridged) {
  for (const auto& [name, spec] : {std::pair{"C/A", ca_spec()}, std::pair{"SBAS", sbas_spec()}}) {
    for (uint64_t seed : {1U}) {
      SCOPED_TRACE(::testing::Message() << name << " seed " << seed);
      const Outcome r = run(spec, seed, 3.0, 6.0, 8.0);
      EXPECT_FALSE(r.lost) << to_string(r.reason) << " at " << r.lost_at_s;
      EXPECT_GT(r.open_loop_s, 1.0);  // the blockage was seen: open loop on the aid
    }
  }
}

}  // namespace
}  // namespace ldrn::sdr
