// Cost of the tracking loops per accumulation, and of a new controlled-root design.
#include <benchmark/benchmark.h>

#include <complex>

#include "common/sdr/tracking/cn0_estimator.hpp"
#include "common/sdr/tracking/discriminators.hpp"
#include "common/sdr/tracking/false_lock.hpp"
#include "common/sdr/tracking/loop_filter.hpp"

namespace ldrn::sdr::tracking {
namespace {

void BM_ControlledRootDesign(benchmark::State& st) {
  const int order = static_cast<int>(st.range(0));
  double bt = 0.1;
  for (auto _ : st) {
    benchmark::DoNotOptimize(controlled_root_gains(order, bt));
    bt = bt == 0.1 ? 0.1000001 : 0.1;  // controlled_root_gains has no cache; vary the input anyway
  }
}
BENCHMARK(BM_ControlledRootDesign)->Arg(2)->Arg(3);

// One interval of a carrier + code loop with cached gains, two alternating tiers.
void BM_LoopUpdate(benchmark::State& st) {
  CarrierLoopFilter c({.order = LoopOrder::kThird});
  CodeLoopFilter d;
  c.reset(1000.0);
  std::complex<double> p(100.0, 3.0), e(60.0, 2.0), l(55.0, 1.0);
  long k = 0;
  for (auto _ : st) {
    const double bw = (k++ & 64) ? 10.0 : 3.0;
    const double f = c.update({.phase_error_cyc = pll_atan2_cyc(p), .interval_s = 0.01, .bandwidth_hz = bw});
    benchmark::DoNotOptimize(d.update({.code_error_chips = dll_noncoherent_chips(e, l, 0.5, Modulation::kBpsk),
                                       .interval_s = 0.01, .bandwidth_hz = 0.5, .carrier_doppler_hz = f}));
  }
}
BENCHMARK(BM_LoopUpdate);

void BM_Cn0Add(benchmark::State& st) {
  CnoEstimator est({.window_accumulations = 100});
  std::complex<double> p(100.0, 3.0);
  for (auto _ : st) {
    est.add(p, 0.01);
    p *= std::complex<double>(0.9999, 0.0001);
    benchmark::DoNotOptimize(est.estimate());
  }
}
BENCHMARK(BM_Cn0Add);

}  // namespace
}  // namespace ldrn::sdr::tracking

// The Costas false-lock detector: one push per interval (SBAS: 500 per second), each a look at
// up to 4 sliding windows (false_lock.hpp).
static void BM_FalseLockPush(benchmark::State& st) {
  ldrn::sdr::tracking::FalseLockDetector det;
  std::complex<double> a{3.0, 1.0}, b{2.9, 1.2};
  const std::complex<double> r = std::polar(1.0, 0.01);
  for (auto _ : st) {
    a *= r;
    b *= r;
    benchmark::DoNotOptimize(det.push(a, b, 0.002));
  }
}
BENCHMARK(BM_FalseLockPush);

BENCHMARK_MAIN();
