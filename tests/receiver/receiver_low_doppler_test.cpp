// GPS L1 C/A signals whose Doppler is near zero (satellites near the zenith of a static station)
// beside one far from it: the carrier loop stays on each. Written while diagnosing the
// urban-core-drive master station, whose G06 arrived at -24 Hz and whose channel ramped to
// +134 Hz (T_a 10 ms, 10 Hz PLL) and never decoded LNAV, while gnss-sdr on the same IF decoded
// it; constant-Doppler signals like these do not reproduce that (docs/receiver.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include "common/sdr/receiver/receiver.hpp"
#include "sim/ifgen/ifgen.hpp"
#include "sim/ifgen/linear_source.hpp"
#include "tests/receiver/receiver_sim_util.hpp"

namespace ldrn::receiver_test {
namespace {

TEST(ReceiverLowDoppler, CarrierLoopStaysOnSignalsNearZeroDoppler) {
  const nav::NavStore& nav = bundled_nav_cached();
  // Satellites of the bundled navigation file (their LNAV data modulates the signals, so the
  // channels find their bit edges and reach tracking).
  const std::vector<int> prns = {5, 6, 7, 9};
  const std::vector<double> dopplers = {-24.0, 0.0, 17.0, -2792.0};
  std::vector<sim::LinearSignal> sigs;
  for (size_t i = 0; i < prns.size(); ++i)
    sigs.push_back({{gnss::System::Gps, prns[i]}, gnss::signals::kGpsL1CA, 0.07 + 0.001 * static_cast<double>(i), dopplers[i], 48.0});
  sim::LinearSource src(kStart, sigs);
  sim::IfOptions io;
  io.sample_rate_hz = 2.1e6;
  io.filter_bandwidth_hz = 1.995e6;
  io.noise_seed = 11;
  const double duration_s = 12.0;
  sim::IfGenerator gen(src, nav, io, kStart, duration_s);
  sdr::ReceiverOptions ro;
  ro.signals = {gnss::signals::kGpsL1CA};
  ro.sbas_prns = {};
  auto rx = sdr::Receiver::create({sdr::BandConfig{2.1e6, gnss::kFreqL1_hz, kStart}}, ro);
  ASSERT_TRUE(rx.ok());
  std::vector<int8_t> iq;
  std::vector<std::complex<int16_t>> block;
  int64_t index = 0;
  for (int ms = 0; ms < static_cast<int>(duration_s * 1000); ms += 20) {
    block.clear();
    for (int k = 0; k < 20; ++k) {
      gen.next_block(iq);
      for (size_t i = 0; i + 1 < iq.size(); i += 2) block.emplace_back(iq[i], iq[i + 1]);
    }
    ASSERT_TRUE((*rx)->push(0, index, block).ok());
    index += static_cast<int64_t>(block.size());
  }
  int tracked = 0;
  for (const auto& c : (*rx)->channels()) {
    const auto it = std::find(prns.begin(), prns.end(), c.sat.prn);
    ASSERT_NE(it, prns.end());
    const double truth = dopplers[static_cast<size_t>(it - prns.begin())];
    SCOPED_TRACE(c.sat.to_string());
    EXPECT_EQ(c.state, sdr::ChannelState::kTracking);
    // A PLL at 10 Hz on a 48 dB-Hz signal: its frequency error is far below 1 Hz; 5 Hz is loose.
    EXPECT_NEAR(c.doppler_hz, truth, 5.0);
    ++tracked;
  }
  EXPECT_EQ(tracked, 4);
}

}  // namespace
}  // namespace ldrn::receiver_test
