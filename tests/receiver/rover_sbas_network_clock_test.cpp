// The rover's SBAS wipeoff against a network on one clock (issue 10; rover/live/
// receiver_rover_source.hpp "Samples on the network's clock"), on simulated GPS L1 C/A + SBAS L1 IF
// (sim/ifgen, open sky, static) read from a raw file as fast as the disk allows — as the demo's
// simulator pipe runs ahead of the network's time — with the epochs paced on a replay clock at 2x
// (formed early, held until due, as `ldrn_rover live` plays them).
//
// The network: the simulator's transmitted symbols, each SBAS symbol known once the clock's data
// time has passed its end's arrival at the rover's place plus kNetworkLatencyS (GPS LNAV known
// always: predictions come ahead). The rover runs SBAS sbas_lag_s = 0.1 s behind: more than the
// network's 50 ms, so every SBAS symbol is there when its channel integrates it — when the SBAS
// channels are 0.1 s behind the network's time. Measured before the fix (samples taken as fast as
// the file gives them): the SBAS channels integrate each epoch's samples the moment the epoch
// before is released, at the network's own time, whatever the lag: 0 SBAS observations wiped.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

#include "common/sdr/receiver/wipeoff_source.hpp"
#include "rover/live/receiver_rover_source.hpp"
#include "tests/receiver/receiver_sim_util.hpp"

namespace ldrn::receiver_test {
namespace {

constexpr double kRateHz = 2.1e6, kDurationS = 16.0, kWarmupS = 8.0, kSpeed = 2.0, kNetworkLatencyS = 0.05;

// The IF of the L1 band (C/A + SBAS) as raw ci8, and the simulator's symbol streams.
struct Recording {
  std::string path;
  std::vector<nav::SymbolStream> transmitted;
};

Recording record(const nav::NavStore& nav, const std::string& path) {
  const SimBand band{gnss::kFreqL1_hz, {gnss::signals::kGpsL1CA, gnss::signals::kSbasL1}, {}, {}};
  sim::OpenSkySource src(nav, sky(band));
  sim::IfOptions io;
  io.sample_rate_hz = kRateHz;
  io.filter_bandwidth_hz = 0.95 * kRateHz;
  io.noise_seed = 43;
  io.write_symbols = false;
  sim::IfGenerator gen(src, nav, io, kStart, kDurationS);
  std::ofstream f(path, std::ios::binary);
  std::vector<int8_t> iq;
  for (int ms = 0; ms < static_cast<int>(kDurationS * 1000); ++ms) {
    gen.next_block(iq);
    f.write(reinterpret_cast<const char*>(iq.data()), static_cast<std::streamsize>(iq.size()));
  }
  Recording r{path, {}};
  for (const auto* s : gen.symbol_streams())
    if (s) r.transmitted.push_back(*s);
  return r;
}

// The network's symbols on the replay clock (set once the timeline begins).
class NetworkSymbols final : public sdr::WipeoffSymbolSource {
 public:
  NetworkSymbols(const std::vector<nav::SymbolStream>& tx, const sim::OpenSkySource& sky) : tx_(tx), sky_(sky) {}
  std::optional<gnss::ReplayClock> clock;

  std::optional<sdr::WipeoffSymbol> symbol_at(const gnss::SatId& sat, const gnss::Signal& sig,
                                              const gnss::GpsTime& t) const override {
    for (const auto& st : tx_) {
      if (st.sat() != sat || !(st.sig() == sig)) continue;
      if (sat.sys == gnss::System::Sbas) {
        if (!clock) return std::nullopt;
        // Arrived: the symbol's end reached the rover's place kNetworkLatencyS of data before now.
        if (!(transmit_time_at(sat, clock->data_now() - kNetworkLatencyS) >= t + st.symbol_period_s())) {
          ++late;
          return std::nullopt;
        }
      }
      const auto b = st.symbol_at(t + 0.25 * st.symbol_period_s());
      if (!b) return std::nullopt;
      return sdr::WipeoffSymbol{*b, sat.sys == gnss::System::Sbas ? sdr::WipeoffMode::kObserved : sdr::WipeoffMode::kPredicted};
    }
    return std::nullopt;
  }
  mutable int64_t late = 0;

 private:
  // Transmit time of sat's signal received at t_rx (1 ms resolution: the sky is evaluated once a ms).
  gnss::GpsTime transmit_time_at(const gnss::SatId& sat, const gnss::GpsTime& t_rx) const {
    const gnss::GpsTime q = t_rx.rounded(1e-3);
    if (!(q == at_)) {
      at_ = q;
      tx_at_.clear();
      for (const auto& c : sky_.channels_at(q)) tx_at_[c.sat] = c.t_tx + (t_rx - q);
    }
    const auto it = tx_at_.find(sat);
    return it != tx_at_.end() ? it->second : t_rx - 1.0;
  }
  const std::vector<nav::SymbolStream>& tx_;
  const sim::OpenSkySource& sky_;
  mutable gnss::GpsTime at_;
  mutable std::map<gnss::SatId, gnss::GpsTime> tx_at_;
};

struct RoverRun {
  int64_t sbas_observed = 0;  // SBAS observations wiped with the network's symbols
  int64_t sbas_missing = 0;   // SBAS symbols missing when a channel integrated them, from the first paced epoch on
  int64_t late_asks = 0;      // SBAS look-ups before the symbol had reached the network
  int64_t epochs = 0;         // paced
};

int64_t sbas_missing(const sdr::ReceiverDiagnostics& d) {
  const auto it = d.wipeoff_symbols_missing_by_signal.find(gnss::signals::kSbasL1.to_string());
  return it != d.wipeoff_symbols_missing_by_signal.end() ? it->second : 0;
}

RoverRun run_rover(const Recording& rec, bool samples_on_network_clock) {
  const nav::NavStore& nav = bundled_nav_cached();
  rover::ReceiverRoverSourceOptions o;
  sdr::StreamSpec sp;
  sp.kind = sdr::StreamKind::kRawFile;
  sp.path = rec.path;
  sp.type = sdr::io::SampleType::kCi8;
  sp.sample_rate_hz = kRateHz;
  sp.center_frequency_hz = gnss::kFreqL1_hz;
  sp.start_time = kStart;
  o.receiver.streams.push_back(sp);
  auto& ro = o.receiver.receiver;
  ro.signals = {gnss::signals::kGpsL1CA, gnss::signals::kSbasL1};
  ro.max_channels_per_band = 16;
  for (const auto& sat : nav.satellites())
    if (sat.sys == gnss::System::Sbas) ro.sbas_prns.push_back(sat.prn);
  ro.wipeoff.enabled = true;
  ro.wipeoff.sbas_lag_s = 0.1;
  o.pacing.start = kStart + kWarmupS;
  o.pacing.speed = kSpeed;
  o.samples_on_network_clock = samples_on_network_clock;
  auto src = rover::ReceiverRoverSource::open(o);
  EXPECT_TRUE(src.ok()) << src.error().message();
  if (!src) return {};
  const SimBand band{gnss::kFreqL1_hz, {gnss::signals::kGpsL1CA, gnss::signals::kSbasL1}, {}, {}};
  const sim::OpenSkySource sky_src(nav, sky(band));
  NetworkSymbols net(rec.transmitted, sky_src);
  (*src)->add_assistance(only_system(nav, gnss::System::Gps));
  (*src)->set_wipeoff_source(&net);
  RoverRun out;
  int64_t missing_in_warmup = 0;  // the network has no clock before the first paced epoch: it answers no SBAS look-up
  for (;;) {
    auto r = (*src)->next();
    EXPECT_TRUE(r.ok()) << r.error().message();
    if (!r || !*r) break;
    if (!net.clock) {
      net.clock = (*src)->clock();
      missing_in_warmup = sbas_missing((*src)->receiver_diagnostics());
    }
    const auto& se = **r;
    std::this_thread::sleep_until(se.due_wall);  // played when due, as ldrn_rover live does
    (*src)->epoch_played(se.epoch.time, se.due_wall);
    (*src)->epoch_published(se.epoch.time);
    ++out.epochs;
  }
  const auto& d = (*src)->receiver_diagnostics();
  out.sbas_observed = d.wipeoff_obs_by_mode.count("observed") ? d.wipeoff_obs_by_mode.at("observed") : 0;
  out.sbas_missing = sbas_missing(d) - missing_in_warmup;
  out.late_asks = net.late;
  for (const auto& l : (*src)->summary_lines(0)) std::printf("%s\n", l.c_str());
  std::printf("samples on the network clock %d: %lld paced epochs, SBAS observations wiped %lld, SBAS symbols missing "
              "after the warm-up %lld, SBAS look-ups before arrival %lld\n",
              samples_on_network_clock, static_cast<long long>(out.epochs), static_cast<long long>(out.sbas_observed),
              static_cast<long long>(out.sbas_missing), static_cast<long long>(out.late_asks));
  return out;
}

class RoverSbasNetworkClock : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const auto dir = std::filesystem::temp_directory_path() / ("rover_sbas_clock_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    rec_ = new Recording(record(bundled_nav_cached(), (dir / "l1.ci8").string()));
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(std::filesystem::path(rec_->path).parent_path());
    delete rec_;
  }
  static Recording* rec_;
};
Recording* RoverSbasNetworkClock::rec_ = nullptr;

// The fix: samples on the network's clock, the SBAS channels 0.1 s behind it: the network's
// symbols (50 ms) are there, SBAS is wiped; the epochs are due sbas_lag_s after their instant.
TEST_F(RoverSbasNetworkClock, TheSbasLagCountsAgainstTheNetworkAndSbasIsWiped) {
  const RoverRun r = run_rover(*rec_, true);
  ASSERT_GE(r.epochs, 30);
  EXPECT_GE(r.sbas_observed, 40);  // 4 GEOs x 5 Hz x 8 s at most; they are dated within the warm-up or soon after
  EXPECT_LT(r.sbas_missing, 500);  // 1 s of one GEO (a channel dated meanwhile, a straggling ask)
  EXPECT_EQ(r.late_asks, 0);
}

// As before the fix: samples as fast as the file gives them. The lag buys nothing: the SBAS
// channels integrate at the network's time, the network's symbols are always late.
// Its premise is that the receiver runs ahead of the network's clock: a machine too loaded to
// process the IF faster than the 2x pacing leaves the samples behind it, the symbols then arrive
// in time, and the test says so and skips (the look-ups before arrival, late_asks, measure the lead:
// thousands when ahead, as on a quiet machine).
TEST_F(RoverSbasNetworkClock, SamplesAheadOfTheNetworkLeaveEverySbasSymbolLate) {
  const RoverRun r = run_rover(*rec_, false);
  ASSERT_GE(r.epochs, 30);
  if (r.late_asks <= 1000)
    GTEST_SKIP() << "the receiver did not run ahead of the network's clock (" << r.late_asks
                 << " SBAS look-ups before arrival): the machine is too loaded for this test's premise";
  EXPECT_LE(r.sbas_observed, 8);  // ≤ 5 % of the 160 possible (4 GEOs x 5 Hz x 8 s); ≥ 40 with the fix
  EXPECT_GT(r.sbas_missing, 4 * 4 * 500);  // most of the 4 GEOs' symbols over the 8 s
}

}  // namespace
}  // namespace ldrn::receiver_test
