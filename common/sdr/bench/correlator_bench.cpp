// Correlator speed per channel and sample rate (range(0), Msps): one call = 1 ms of samples (one
// C/A period; a quarter of an E1 period), counters in samples per second of one channel. Run on
// one core:
//   taskset -c 0 build/bin/bench_correlator
// "Msps" = million samples correlated per second (all taps and tables of one channel);
// "rt_channels" = channels one core keeps in real time at that sample rate (Msps / (fs / 1e6)).
#include <benchmark/benchmark.h>

#include <hwy/targets.h>

#include <random>

#include "common/sdr/correlator.hpp"

namespace ldrn::sdr {
namespace {
namespace sig = gnss::signals;

// fs = range(0) Msps, or range(0) kHz when above 1000 (2100 = the network stations' 2.1 Msps).
void run(benchmark::State& st, const gnss::SatId& sat, const gnss::Signal& g, std::vector<double> taps, bool fast) {
  const double fs = static_cast<double>(st.range(0)) * (st.range(0) > 1000 ? 1e3 : 1e6);
  const auto spec = *signal_spec(sat, g);
  std::vector<const CodeTable*> tables;
  for (const auto& c : spec.components) tables.push_back(&c.table);
  const auto n = static_cast<size_t>(std::lround(1e-3 * fs));
  std::mt19937 rng(1);
  std::uniform_int_distribution<int> d(-127, 127);
  std::vector<std::complex<int16_t>> x(n);
  for (auto& v : x) v = {static_cast<int16_t>(d(rng)), static_cast<int16_t>(d(rng))};
  std::vector<std::complex<double>> out(tables.size() * taps.size());
  NcoSegment nco{0.1, 1234.0 / fs, 17.3, spec.slot_rate_hz / fs};
  for (auto _ : st) {
    (fast ? correlate : correlate_reference)(x, nco, tables, taps, out);
    benchmark::DoNotOptimize(out.data());
    nco.code_phase_slots += 1.0;
  }
  const double samples = static_cast<double>(st.iterations()) * static_cast<double>(n);
  st.counters["Msps"] = benchmark::Counter(samples / 1e6, benchmark::Counter::kIsRate);
  st.counters["rt_channels"] = benchmark::Counter(samples / fs, benchmark::Counter::kIsRate);
}

// The channel's shapes (tracking_channel.cpp: E/P/L, every component of the signal in one call):
// GPS L1 C/A and SBAS (one table, taps +-0.25 chip: early_late_spacing_chips 0.5), Galileo E1 B+C
// (two tables, taps +-0.1 chip = +-0.2 slot: boc_spacing_chips 0.2), GPS L2C CM+CL (two tables,
// taps +-0.25 slot). The cost hardly depends on the spacing.
void BM_CaThreeTaps(benchmark::State& st) { run(st, {gnss::System::Gps, 1}, sig::kGpsL1CA, {0.25, 0.0, -0.25}, true); }
void BM_SbasThreeTaps(benchmark::State& st) { run(st, {gnss::System::Sbas, 133}, sig::kSbasL1, {0.25, 0.0, -0.25}, true); }
void BM_E1bcThreeTapsTwoTables(benchmark::State& st) {
  run(st, {gnss::System::Galileo, 1}, sig::kGalE1BC, {0.2, 0.0, -0.2}, true);
}
void BM_L2cmlThreeTapsTwoTables(benchmark::State& st) {
  run(st, {gnss::System::Gps, 1}, sig::kGpsL2CML, {0.25, 0.0, -0.25}, true);
}
// E1 B+C with very early / very late taps (E, P, L, VE, VL: five taps of two tables).
void BM_E1bcFiveTapsTwoTables(benchmark::State& st) {
  run(st, {gnss::System::Galileo, 1}, sig::kGalE1BC, {2.0, 0.5, 0.0, -0.5, -2.0}, true);
}
void BM_CaThreeTapsReference(benchmark::State& st) {
  run(st, {gnss::System::Gps, 1}, sig::kGpsL1CA, {0.5, 0.0, -0.5}, false);
}
// Cost per tap: C/A at range(0) Msps with range(1) taps spaced 0.25 chip.
void BM_CaTaps(benchmark::State& st) {
  std::vector<double> taps;
  for (int k = 0; k < st.range(1); ++k) taps.push_back(0.25 * k);
  run(st, {gnss::System::Gps, 1}, sig::kGpsL1CA, taps, true);
}
BENCHMARK(BM_CaThreeTaps)->Arg(2100)->Arg(4)->Arg(5)->Arg(10);
BENCHMARK(BM_SbasThreeTaps)->Arg(4)->Arg(5);
BENCHMARK(BM_E1bcThreeTapsTwoTables)->Arg(2100)->Arg(4)->Arg(5);
BENCHMARK(BM_E1bcFiveTapsTwoTables)->Arg(4)->Arg(5)->Arg(10);
BENCHMARK(BM_L2cmlThreeTapsTwoTables)->Arg(4)->Arg(5);
BENCHMARK(BM_CaTaps)->Args({4, 1})->Args({4, 6});
BENCHMARK(BM_CaThreeTapsReference)->Arg(4);

}  // namespace
}  // namespace ldrn::sdr

int main(int argc, char** argv) {
  // the Highway target the kernel dispatches to: the best one compiled and supported
  const int64_t t = hwy::SupportedTargets() & HWY_TARGETS;
  benchmark::AddCustomContext("hwy_target", hwy::TargetName(t & -t));
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
