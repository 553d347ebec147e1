// bench_ifgen: IF generation speed. Reports x_realtime = seconds of signal per second of CPU
// (wall) time for 5 Msps complex int8, L1 band, 15 signals (10 GPS C/A, 3 Galileo E1 B+C,
// 2 SBAS), 1 ms blocks with the channel state queried per block. Target: > 3 on one core.
//   build/bin/bench_ifgen --benchmark_min_time=2
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>

#include "common/gnss/constants.hpp"
#include "common/nav/rinex_nav.hpp"
#include "sim/ifgen/ifgen.hpp"
#include "sim/ifgen/linear_source.hpp"
#include "sim/ifgen/open_sky_source.hpp"

namespace {
using namespace ldrn;
namespace sig = gnss::signals;

std::vector<sim::LinearSignal> fifteen() {
  std::vector<sim::LinearSignal> v;
  for (int i = 0; i < 10; ++i)
    v.push_back({{gnss::System::Gps, 1 + 3 * i}, sig::kGpsL1CA, 0.07 + 0.003 * i, -4000.0 + 800 * i, 40.0 + i});
  for (int i = 0; i < 3; ++i) v.push_back({{gnss::System::Galileo, 2 + 5 * i}, sig::kGalE1BC, 0.08 + 0.01 * i, 1500.0 - 900 * i, 44});
  v.push_back({{gnss::System::Sbas, 129}, sig::kSbasL1, 0.12, 30, 42});
  v.push_back({{gnss::System::Sbas, 137}, sig::kSbasL1, 0.121, -60, 41});
  return v;
}

template <class T>
void run_blocks(benchmark::State& state, const sim::ChannelSource& src, const nav::NavStore& nav, sim::IfOptions o,
                gnss::GpsTime t0) {
  const int blocks = 1000;  // 1 s of signal per iteration
  sim::IfGenerator gen(src, nav, o, t0, blocks * 1e-3 * 30);
  std::vector<T> out;
  for (auto _ : state) {
    for (int k = 0; k < blocks; ++k) {
      gen.next_block(out);
      benchmark::DoNotOptimize(out.data());
    }
  }
  state.counters["x_realtime"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["signals"] = gen.report().max_signals;
}

void BM_L1_15sig_5Msps_ci8(benchmark::State& state) {
  const auto t0 = gnss::GpsTime::from_week_tow(2269, 534600.0);
  sim::LinearSource src(t0, fifteen());
  nav::NavStore empty;
  sim::IfOptions o;
  run_blocks<int8_t>(state, src, empty, o, t0);
}
BENCHMARK(BM_L1_15sig_5Msps_ci8)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_L1_15sig_5Msps_ci16(benchmark::State& state) {
  const auto t0 = gnss::GpsTime::from_week_tow(2269, 534600.0);
  sim::LinearSource src(t0, fifteen());
  nav::NavStore empty;
  sim::IfOptions o;
  o.format = sim::SampleFormat::kCi16;
  run_blocks<int16_t>(state, src, empty, o, t0);
}
BENCHMARK(BM_L1_15sig_5Msps_ci16)->Unit(benchmark::kMillisecond)->UseRealTime();

// Open sky from the real broadcast file (GPS + Galileo + SBAS above 10 deg, Tokyo), including the
// ephemeris evaluation of every channel state.
void BM_L1_OpenSky_5Msps_ci8(benchmark::State& state) {
  const char* d = std::getenv("LDRN_SHARED_DATA");
  const std::string path = std::string(d ? d : "../shared/data") + "/nav_antex/SEPT1890.23P";
  if (!std::filesystem::exists(path)) {
    state.SkipWithError("shared nav file absent");
    return;
  }
  auto nf = nav::read_nav(path);
  nav::NavStore store;
  nav::load_into(store, *nf);
  sim::OpenSkyOptions so;
  so.r_rx_ecef_m = gnss::ecef_from_geodetic({35.68 * gnss::kDegToRad, 139.77 * gnss::kDegToRad, 40});
  sim::OpenSkySource src(store, so);
  sim::IfOptions o;
  run_blocks<int8_t>(state, src, store, o, gnss::GpsTime::from_week_tow(2269, 534600.0));
}
BENCHMARK(BM_L1_OpenSky_5Msps_ci8)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
