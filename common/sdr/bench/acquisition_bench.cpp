// Acquisition speed: one call = one Acquirer::create + search as the receiver does it (a new
// Acquirer per search), on noise at range(0) Msps with the receiver's default policy
// (±5 kHz in 250 Hz bins, 10 code periods summed) unless the name says otherwise. Run on one core:
//   taskset -c 0 build/bin/bench_acquisition
// "searches_per_s" = searches one core does per second (CPU time per search: the CPU column).
#include <benchmark/benchmark.h>

#include <random>

#include "common/sdr/acquisition.hpp"

namespace ldrn::sdr {
namespace {
namespace sig = gnss::signals;

void run(benchmark::State& st, const gnss::SatId& sat, const gnss::Signal& g, AcqOptions o) {
  o.sample_rate_hz = static_cast<double>(st.range(0)) * 1e6;
  const auto probe = Acquirer::create(sat, g, o);
  if (!probe) {
    st.SkipWithError(probe.error().message().c_str());
    return;
  }
  const auto n = static_cast<size_t>(probe->period_samples()) * static_cast<size_t>(o.noncoherent);
  std::mt19937 rng(1);
  std::normal_distribution<float> d(0.0f, 30.0f);
  std::vector<std::complex<float>> x(n);
  for (auto& v : x) v = {d(rng), d(rng)};
  for (auto _ : st) {
    auto a = Acquirer::create(sat, g, o);
    auto r = a->search(x);
    benchmark::DoNotOptimize(r);
  }
  st.counters["searches_per_s"] = benchmark::Counter(static_cast<double>(st.iterations()), benchmark::Counter::kIsRate);
}

// The receiver's hot re-acquisition (ReacquisitionOptions): one bin at the predicted Doppler,
// 10 periods, C/A at the rover's 2.1 Msps; a new Acquirer per search (as before) against one
// Acquirer per signal whose window moves with the prediction (set_doppler_window).
AcqOptions hot() {
  AcqOptions o;
  o.sample_rate_hz = 2.1e6;
  o.doppler_center_hz = 1234.0;
  o.doppler_max_hz = 0.0;
  return o;
}
std::vector<std::complex<float>> noise(size_t n) {
  std::mt19937 rng(1);
  std::normal_distribution<float> d(0.0f, 30.0f);
  std::vector<std::complex<float>> x(n);
  for (auto& v : x) v = {d(rng), d(rng)};
  return x;
}
void BM_CaHotNewAcquirer(benchmark::State& st) {
  const auto x = noise(21000);
  double f = 1234.0;
  for (auto _ : st) {
    AcqOptions o = hot();
    o.doppler_center_hz = f;
    f += 0.37;
    auto a = Acquirer::create({gnss::System::Gps, 1}, sig::kGpsL1CA, o);
    auto r = a->search(x);
    benchmark::DoNotOptimize(r);
  }
}
void BM_CaHotReused(benchmark::State& st) {
  const auto x = noise(21000);
  auto a = Acquirer::create({gnss::System::Gps, 1}, sig::kGpsL1CA, hot());
  double f = 1234.0;
  for (auto _ : st) {
    (void)a->set_doppler_window(f, 0.0);
    f += 0.37;
    auto r = a->search(x);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_CaHotNewAcquirer)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CaHotReused)->Unit(benchmark::kMicrosecond);

AcqOptions cold() { return {}; }
AcqOptions assisted() {  // the receiver's assisted search: predicted Doppler ± 800 Hz
  AcqOptions o;
  o.doppler_center_hz = 1234.0;
  o.doppler_max_hz = 800.0;
  return o;
}

void BM_CaCold(benchmark::State& st) { run(st, {gnss::System::Gps, 1}, sig::kGpsL1CA, cold()); }
void BM_CaAssisted(benchmark::State& st) { run(st, {gnss::System::Gps, 1}, sig::kGpsL1CA, assisted()); }
void BM_E1bcCold(benchmark::State& st) { run(st, {gnss::System::Galileo, 1}, sig::kGalE1BC, cold()); }
void BM_L2cmCold(benchmark::State& st) { run(st, {gnss::System::Gps, 1}, sig::kGpsL2CM, cold()); }
void BM_L2cmAssisted(benchmark::State& st) { run(st, {gnss::System::Gps, 1}, sig::kGpsL2CM, assisted()); }
BENCHMARK(BM_CaCold)->Arg(4)->Arg(5)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CaAssisted)->Arg(4)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_E1bcCold)->Arg(4)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_L2cmCold)->Arg(4)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_L2cmAssisted)->Arg(4)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace ldrn::sdr

BENCHMARK_MAIN();
