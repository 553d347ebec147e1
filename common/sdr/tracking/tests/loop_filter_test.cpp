#include "common/sdr/tracking/loop_filter.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <functional>
#include <random>
#include <stdexcept>

#include "common/sdr/tracking/discriminators.hpp"

namespace ldrn::sdr::tracking {
namespace {

constexpr double kTwoPi = 6.283185307179586;

// True carrier phase θ(t) = θ0 + f0·t + ½·a·t² (cycles), with its exact mean over an interval.
struct Dynamics {
  double phase0_cyc = 0, freq_hz = 0, rate_hzps = 0;
  double mean(double t0, double T) const {
    return phase0_cyc + freq_hz * (t0 + 0.5 * T) + 0.5 * rate_hzps * (t0 * t0 + t0 * T + T * T / 3.0);
  }
};

// The loop model of the header: a replica with constant NCO frequency over each interval,
// discriminator e = mean(θ) − mean(replica) + noise.
struct CarrierPlant {
  double p_cyc = 0;  // replica phase at the interval start
  double f_hz = 0;   // NCO frequency over the current interval
  double t_s = 0;
  double true_error(const Dynamics& d, double T) const { return d.mean(t_s, T) - (p_cyc + 0.5 * f_hz * T); }
  void advance(double T, double next_f_hz) {
    p_cyc += f_hz * T;
    t_s += T;
    f_hz = next_f_hz;
  }
};

// Independent check of the design: the loop's impulse response driven through the class itself,
// Σ h² / 2 = B_n·T.
double simulated_bandwidth_time(int order, double bt) {
  const double T = 1.0;
  double sum_sq = 0;
  if (order == 1) {
    CodeLoopFilter f({.chip_rate_hz = 1.0, .carrier_hz = 1.0});
    double p = 0, u = 0;
    for (int k = 0; k < 200000; ++k) {
      const double a = p + 0.5 * u;
      sum_sq += a * a;
      const double e = (k == 0 ? 1.0 : 0.0) - a;
      const double rate = f.update({.code_error_chips = e, .interval_s = T, .bandwidth_hz = bt, .carrier_doppler_hz = -1.0});
      p += u;
      u = rate;  // the aiding term is 1·(1 − 1) = 0
    }
    return 0.5 * sum_sq;
  }
  CarrierLoopFilter f({.order = order == 2 ? LoopOrder::kSecond : LoopOrder::kThird, .fll_bandwidth_hz = 0});
  f.reset(0.0);
  double p = 0, u = 0;
  for (int k = 0; k < 400000; ++k) {
    const double a = p + 0.5 * u;
    sum_sq += a * a;
    const double e = (k == 0 ? 1.0 : 0.0) - a;
    const double next = f.update({.phase_error_cyc = e, .interval_s = T, .bandwidth_hz = bt});
    p += u;
    u = next;
  }
  return 0.5 * sum_sq;
}

TEST(ControlledRoot, GainsRealiseTheRequestedNoiseBandwidth) {
  for (int order = 1; order <= 3; ++order) {
    for (double bt : {1e-3, 0.01, 0.05, 0.1, 0.2, 0.3, 0.5, 0.6}) {
      if (bt > kMaxBandwidthTime[static_cast<std::size_t>(order)]) continue;
      const LoopGains g = controlled_root_gains(order, bt);
      const LoopAnalysis a = analyse_loop(g);
      ASSERT_TRUE(a.stable) << order << " " << bt;
      EXPECT_NEAR(a.bandwidth_time, bt, 1e-9 * std::max(1.0, bt)) << order << " " << bt;
      EXPECT_NEAR(simulated_bandwidth_time(order, bt), bt, 1e-6 * bt + 1e-9) << "order " << order << " B_n*T " << bt;
    }
  }
}

TEST(ControlledRoot, SmallBandwidthApproachesTheAnalogLoop) {
  // Order 1: K = 4 B_n T. Order 2 (ζ = 1/√2): K1 → 2ζω_n T with ω_n = B_n / 0.5303, K2 → (ω_n T)².
  const double bt = 1e-3;
  EXPECT_NEAR(controlled_root_gains(1, bt).k[0], 4 * bt, 0.01 * 4 * bt);
  const double wn = bt / 0.530330;
  const LoopGains g2 = controlled_root_gains(2, bt);
  EXPECT_NEAR(g2.k[0], std::sqrt(2.0) * wn, 0.01 * std::sqrt(2.0) * wn);
  EXPECT_NEAR(g2.k[1], wn * wn, 0.02 * wn * wn);
  // Order 3 (a 1.1, b 2.4, ω0 = B_n / 0.7845): K1 → 2.4 ω0 T, K2 → 1.1 (ω0T)², K3 → (ω0T)³.
  const double w0 = bt / 0.7845;
  const LoopGains g3 = controlled_root_gains(3, bt);
  EXPECT_NEAR(g3.k[0], 2.4 * w0, 0.01 * 2.4 * w0);
  EXPECT_NEAR(g3.k[1], 1.1 * w0 * w0, 0.02 * 1.1 * w0 * w0);
  EXPECT_NEAR(g3.k[2], w0 * w0 * w0, 0.03 * w0 * w0 * w0);
}

TEST(ControlledRoot, StabilityLimits) {
  for (int order = 1; order <= 3; ++order) {
    const double lim = kMaxBandwidthTime[static_cast<std::size_t>(order)];
    const LoopAnalysis a = analyse_loop(controlled_root_gains(order, lim));
    EXPECT_TRUE(a.stable) << order;
    std::printf("order %d: B_n*T limit %.2f, largest closed-loop root |z| %.3f\n", order, lim, a.max_root_magnitude);
    EXPECT_THROW(controlled_root_gains(order, lim + 0.02), std::invalid_argument) << order;
  }
  // The peaks the limits sit below: order 2 cannot realise 0.31, order 3 cannot realise 0.62,
  // whatever the root scale (the header's measured maxima 0.307 and 0.617).
  EXPECT_THROW(controlled_root_gains(2, 0.31), std::invalid_argument);
  EXPECT_THROW(controlled_root_gains(3, 0.62), std::invalid_argument);
  EXPECT_THROW(controlled_root_gains(4, 0.1), std::invalid_argument);
  EXPECT_THROW(controlled_root_gains(2, -0.1), std::invalid_argument);
}

struct SimResult {
  double last_error_cyc = 0;
  double prev_error_cyc = 0;
  double max_late_abs_error_cyc = 0;
};

// Closed loop with the linear plant, no noise.
SimResult run_linear(LoopOrder order, const Dynamics& d, double bandwidth_hz, double T, int n, double start_freq_hz = 0) {
  CarrierLoopFilter f({.order = order, .fll_bandwidth_hz = 0});
  f.reset(start_freq_hz);
  CarrierPlant plant;
  plant.f_hz = start_freq_hz;
  SimResult r;
  for (int k = 0; k < n; ++k) {
    const double e = plant.true_error(d, T);
    r.prev_error_cyc = r.last_error_cyc;
    r.last_error_cyc = e;
    if (k > n / 2) r.max_late_abs_error_cyc = std::max(r.max_late_abs_error_cyc, std::abs(e));
    plant.advance(T, f.update({.phase_error_cyc = e, .interval_s = T, .bandwidth_hz = bandwidth_hz}));
  }
  return r;
}

TEST(CarrierLoop, SecondOrderZeroSteadyStateForPhaseAndFrequencySteps) {
  for (double bw : {2.0, 10.0, 30.0}) {  // B_n·T 0.02, 0.1, 0.3 at 10 ms
    const double T = 0.01;
    EXPECT_LT(run_linear(LoopOrder::kSecond, {.phase0_cyc = 0.2}, bw, T, 20000).max_late_abs_error_cyc, 1e-9) << bw;
    EXPECT_LT(run_linear(LoopOrder::kSecond, {.phase0_cyc = 0.1, .freq_hz = 3.0}, bw, T, 20000).max_late_abs_error_cyc,
              1e-9)
        << bw;
    // A frequency ramp leaves a constant error (type-2 loop): it must not vanish.
    const SimResult ramp = run_linear(LoopOrder::kSecond, {.rate_hzps = 5.0}, bw, T, 20000);
    EXPECT_GT(std::abs(ramp.last_error_cyc), 1e-6) << bw;
    EXPECT_NEAR(ramp.last_error_cyc, ramp.prev_error_cyc, 1e-9) << bw;
  }
}

TEST(CarrierLoop, ThirdOrderZeroSteadyStateForAFrequencyRamp) {
  for (double bw : {2.0, 10.0, 30.0, 60.0}) {  // up to B_n·T 0.6
    const double T = 0.01;
    const SimResult r = run_linear(LoopOrder::kThird, {.phase0_cyc = 0.3, .freq_hz = 5.0, .rate_hzps = 20.0}, bw, T, 40000);
    EXPECT_LT(r.max_late_abs_error_cyc, 1e-8) << bw;
  }
}

// Closed-loop phase jitter with white discriminator noise: var(θ − θ̂) = 2·B_n·T·σ_e².
double measured_bandwidth_hz(LoopOrder order, double bw_hz, double T, unsigned seed, int n) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.05);
  CarrierLoopFilter f({.order = order, .fll_bandwidth_hz = 0});
  f.reset(0.0);
  CarrierPlant plant;
  const Dynamics d{.phase0_cyc = 0.0, .freq_hz = 1.5};
  double sum = 0, sum_sq = 0;
  int used = 0;
  for (int k = 0; k < n; ++k) {
    const double truth = plant.true_error(d, T);
    if (k > 5000) {
      sum += truth;
      sum_sq += truth * truth;
      ++used;
    }
    plant.advance(T, f.update({.phase_error_cyc = truth + noise(rng), .interval_s = T, .bandwidth_hz = bw_hz}));
  }
  const double mean = sum / used;
  const double var = sum_sq / used - mean * mean;
  return var / (2.0 * T * 0.05 * 0.05);
}

TEST(CarrierLoop, MeasuredNoiseBandwidthMatchesTheDesign) {
  const unsigned seed = 20261217;
  std::printf("seed %u\n", seed);
  struct Case {
    LoopOrder order;
    double bw_hz, T;
  };
  for (const Case c : {Case{LoopOrder::kSecond, 5.0, 0.01}, Case{LoopOrder::kSecond, 15.0, 0.001},
                       Case{LoopOrder::kSecond, 30.0, 0.01}, Case{LoopOrder::kThird, 10.0, 0.01},
                       Case{LoopOrder::kThird, 2.0, 0.02}, Case{LoopOrder::kThird, 60.0, 0.01}}) {
    const double b = measured_bandwidth_hz(c.order, c.bw_hz, c.T, seed, 1'000'000);
    std::printf("order %s B_n %.1f Hz T %.3f s (B_n*T %.3f): measured %.3f Hz (%+.2f %%)\n", to_string(c.order), c.bw_hz,
                c.T, c.bw_hz * c.T, b, 100.0 * (b / c.bw_hz - 1.0));
    EXPECT_NEAR(b, c.bw_hz, 0.03 * c.bw_hz) << to_string(c.order) << " " << c.bw_hz << " " << c.T;
  }
}

// Tiers and T_a switching while tracking a frequency ramp: the integrators carry over, so the
// frequency state moves only by the true rate × the centre-to-centre time and the phase error
// stays at the noise-free steady state (0 for order 3) through every switch.
struct SwitchRun {
  double worst_jump_hz = 0, worst_error_cyc = 0, final_rate_hzps = 0;
};
SwitchRun run_switching(bool tell_next_interval) {
  CarrierLoopFilter f({.order = LoopOrder::kThird, .fll_bandwidth_hz = 0});
  f.reset(100.0);
  CarrierPlant plant;
  plant.f_hz = 100.0;
  const double rate = 8.0;
  const Dynamics d{.phase0_cyc = 0.0, .freq_hz = 100.0, .rate_hzps = rate};
  auto bw_at = [](int k) { return (k / 500) % 3 == 0 ? 15.0 : ((k / 500) % 3 == 1 ? 3.0 : 8.0); };
  auto T_at = [](int k) { return (k / 700) % 2 == 0 ? 0.01 : 0.001; };
  double prev_state = f.state().freq_state_hz;
  SwitchRun r;
  for (int k = 0; k < 6000; ++k) {
    const double T = T_at(k);
    const double e = plant.true_error(d, T);
    CarrierLoopInput in{.phase_error_cyc = e, .interval_s = T, .bandwidth_hz = bw_at(k)};
    if (tell_next_interval) in.next_interval_s = T_at(k + 1);
    plant.advance(T, f.update(in));
    if (k > 300) {
      const double step_s = tell_next_interval ? 0.5 * (T + T_at(k + 1)) : T;
      r.worst_jump_hz = std::max(r.worst_jump_hz, std::abs(f.state().freq_state_hz - prev_state - rate * step_s));
      r.worst_error_cyc = std::max(r.worst_error_cyc, std::abs(e));
    }
    prev_state = f.state().freq_state_hz;
  }
  r.final_rate_hzps = f.state().rate_hzps;
  return r;
}

TEST(CarrierLoop, BandwidthAndIntervalChangesKeepTheState) {
  const SwitchRun exact = run_switching(true);
  const SwitchRun plain = run_switching(false);
  // What remains is the interval-mean curvature term a·T²/24 changing with T (3e-5 cyc) and its
  // transient.
  EXPECT_LT(exact.worst_jump_hz, 1e-3);
  EXPECT_LT(exact.worst_jump_hz, plain.worst_jump_hz);
  EXPECT_LT(exact.worst_error_cyc, 5e-4);
  EXPECT_NEAR(exact.final_rate_hzps, 8.0, 1e-4);
  // Without next_interval_s a T_a switch costs a transient of rate·ΔT/2 in frequency (0.036 Hz
  // here): small, bounded, and it decays.
  std::printf("T_a switch 10 ms <-> 1 ms on an 8 Hz/s ramp: worst phase error %.2e cyc with next_interval_s, %.2e without\n",
              exact.worst_error_cyc, plain.worst_error_cyc);
  EXPECT_LT(plain.worst_error_cyc, 0.02);
  EXPECT_GT(plain.worst_error_cyc, exact.worst_error_cyc);
}

TEST(CarrierLoop, ZeroBandwidthIsOpenLoopAndRelaxDecays) {
  CarrierLoopFilter f2({.order = LoopOrder::kSecond});
  f2.reset(250.0);
  for (int k = 0; k < 10; ++k) EXPECT_DOUBLE_EQ(f2.update({.phase_error_cyc = 0.2, .interval_s = 0.01, .bandwidth_hz = 0}), 250.0);
  f2.relax(0.5);
  EXPECT_DOUBLE_EQ(f2.state().frequency_hz, 125.0);
  f2.relax(0.0);
  EXPECT_DOUBLE_EQ(f2.update({.phase_error_cyc = 0.1, .interval_s = 0.01, .bandwidth_hz = 0}), 0.0);
  CarrierLoopFilter f3({.order = LoopOrder::kThird});
  f3.reset(10.0, 2.0);  // 2 Hz/s propagates open loop
  double out = 0;
  for (int k = 0; k < 100; ++k) out = f3.update({.phase_error_cyc = 0.3, .interval_s = 0.01, .bandwidth_hz = 0});
  EXPECT_NEAR(out, 12.0, 1e-9);
  EXPECT_THROW(f3.update({.phase_error_cyc = 0, .interval_s = 0.0, .bandwidth_hz = 1}), std::invalid_argument);
  EXPECT_THROW(f3.update({.phase_error_cyc = 0, .interval_s = 0.01, .bandwidth_hz = 70}), std::invalid_argument);
  EXPECT_THROW(f3.relax(1.5), std::invalid_argument);
}

// Nonlinear pull-in: the prompt is the interval's mean of exp(j2π(θ − θ̂)) and the loop sees the
// atan2 discriminator (and optionally the FLL); returns the cycles slipped and the final errors.
struct PullIn {
  double final_freq_error_hz = 0;
  double final_phase_error_cyc = 0;
  long slips = 0;
};
PullIn pull_in(double offset_hz, double pll_bw_hz, bool fll, double fll_bw_hz, int n, double T) {
  CarrierLoopFilter f({.order = LoopOrder::kThird, .fll_bandwidth_hz = fll_bw_hz});
  f.reset(0.0);
  CarrierPlant plant;
  const Dynamics d{.phase0_cyc = 0.37, .freq_hz = offset_hz};
  std::complex<double> prev(0, 0);
  for (int k = 0; k < n; ++k) {
    std::complex<double> prompt(0, 0);
    const int m = 16;
    for (int i = 0; i < m; ++i) {
      const double t = plant.t_s + (i + 0.5) * T / m;
      const double err = d.phase0_cyc + d.freq_hz * t - (plant.p_cyc + plant.f_hz * (t - plant.t_s));
      prompt += std::polar(1.0, kTwoPi * err);
    }
    prompt /= static_cast<double>(m);
    CarrierLoopInput in{.phase_error_cyc = pll_atan2_cyc(prompt), .interval_s = T, .bandwidth_hz = pll_bw_hz};
    if (fll && k > 0) in.freq_error_hz = fll_atan2_hz(prev, prompt, T);
    prev = prompt;
    plant.advance(T, f.update(in));
  }
  PullIn r;
  r.final_freq_error_hz = offset_hz - plant.f_hz;
  const double total = d.mean(plant.t_s, T) - (plant.p_cyc + 0.5 * plant.f_hz * T);
  r.slips = std::lround(total);
  r.final_phase_error_cyc = total - static_cast<double>(r.slips);
  return r;
}

TEST(CarrierLoop, FllAssistPullsInALargeFrequencyOffset) {
  const double T = 0.001;
  // FLL alone (PLL bandwidth 0): frequency converges, phase free.
  const PullIn fll_only = pull_in(150.0, 0.0, true, 10.0, 1500, T);
  EXPECT_NEAR(fll_only.final_freq_error_hz, 0.0, 0.05);
  // FLL-assisted PLL: locked in phase and frequency; PLL alone at the same offset slips more.
  const PullIn assisted = pull_in(150.0, 15.0, true, 10.0, 3000, T);
  const PullIn pll_only = pull_in(150.0, 15.0, false, 10.0, 3000, T);
  std::printf("150 Hz offset, T 1 ms, PLL 15 Hz: slipped %ld cycles with FLL assist (10 Hz), %ld without\n",
              assisted.slips, pll_only.slips);
  std::printf("after 3 s: frequency error %.2e Hz, phase error %.2e cyc\n", assisted.final_freq_error_hz,
              assisted.final_phase_error_cyc);
  EXPECT_NEAR(assisted.final_freq_error_hz, 0.0, 1e-2);
  EXPECT_NEAR(assisted.final_phase_error_cyc, 0.0, 1e-2);
  EXPECT_LT(std::abs(assisted.slips), std::abs(pll_only.slips));
}

// A tracking loop (Costas, third order) started in phase and frequency but with its rate state
// wrong by `rate_error_hzps` (what a receiver hands over when it carries a wide pull-in loop's
// rate integrator into tracking): the peak phase error and the final frequency error, noiseless.
struct RateStart {
  double peak_phase_error_cyc = 0;
  double final_freq_error_hz = 0;
};
RateStart rate_start(double rate_error_hzps, double T, double bw_hz) {
  CarrierLoopFilter f({.order = LoopOrder::kThird, .fll_bandwidth_hz = 0});
  f.reset(0.0, rate_error_hzps);
  CarrierPlant plant;
  const Dynamics d{};
  RateStart r;
  for (int k = 0; k < static_cast<int>(3.0 / T); ++k) {
    std::complex<double> prompt(0, 0);
    const int m = 16;
    for (int i = 0; i < m; ++i) {
      const double t = plant.t_s + (i + 0.5) * T / m;
      prompt += std::polar(1.0, kTwoPi * (d.mean(t, 0) - (plant.p_cyc + plant.f_hz * (t - plant.t_s))));
    }
    r.peak_phase_error_cyc = std::max(r.peak_phase_error_cyc, std::abs(plant.true_error(d, T)));
    plant.advance(T, f.update({.phase_error_cyc = costas_atan_cyc(prompt), .interval_s = T, .bandwidth_hz = bw_hz}));
  }
  r.final_freq_error_hz = plant.f_hz - d.freq_hz;
  return r;
}

// The tolerance behind the channel's zero-rate start of tracking (docs/receiver.md, "pull-in
// rate"): at the default T_a 10 ms and 10 Hz the peak error is 0.0043 cycles per Hz/s of rate
// error, so 50 Hz/s stays inside Costas's ±0.25 cycle and 60 Hz/s slips onto the alias 3/(2 T_a)
// (+150 Hz); a car's ~20 Hz/s, the error of starting at a zero rate, peaks below 0.1 cycle.
TEST(CarrierLoop, RateStateErrorThatTheTrackingLoopAbsorbs) {
  const RateStart car = rate_start(20.0, 0.01, 10.0);
  const RateStart ok = rate_start(50.0, 0.01, 10.0);
  const RateStart slip = rate_start(60.0, 0.01, 10.0);
  std::printf("T 10 ms, B 10 Hz, Costas: rate error 20 Hz/s peak %.3f cyc; 50 Hz/s peak %.3f cyc; 60 Hz/s ends %.1f Hz off\n",
              car.peak_phase_error_cyc, ok.peak_phase_error_cyc, slip.final_freq_error_hz);
  EXPECT_LT(car.peak_phase_error_cyc, 0.1);
  EXPECT_LT(ok.peak_phase_error_cyc, 0.25);
  EXPECT_NEAR(ok.final_freq_error_hz, 0.0, 0.05);
  EXPECT_GT(std::abs(slip.final_freq_error_hz), 100.0);
  // A wider loop or a shorter interval absorbs more (the two settings that hid the fault):
  EXPECT_NEAR(rate_start(60.0, 0.001, 10.0).final_freq_error_hz, 0.0, 0.05);
  EXPECT_NEAR(rate_start(60.0, 0.01, 25.0).final_freq_error_hz, 0.0, 0.05);
}

TEST(CodeLoop, CarrierAidedRateAndConvergence) {
  const CodeLoopOptions opt{.chip_rate_hz = 1.023e6, .carrier_hz = 1575.42e6};
  CodeLoopFilter f(opt);
  const double doppler = 3500.0;
  const double true_rate = opt.chip_rate_hz * (1.0 + doppler / opt.carrier_hz);
  EXPECT_DOUBLE_EQ(f.update({.code_error_chips = 0, .interval_s = 0.01, .bandwidth_hz = 2.0, .carrier_doppler_hz = doppler}),
                   true_rate);
  // Closed loop from a 0.4-chip offset with exact aiding: the error decays to zero.
  const double T = 0.01;
  double c_true = 0.4, c_rep = 0.0, rate = opt.chip_rate_hz;
  double e = 0;
  for (int k = 0; k < 1000; ++k) {
    e = (c_true + 0.5 * true_rate * T) - (c_rep + 0.5 * rate * T);
    c_true += true_rate * T;
    c_rep += rate * T;
    rate = f.update({.code_error_chips = e, .interval_s = T, .bandwidth_hz = 2.0, .carrier_doppler_hz = doppler});
  }
  EXPECT_LT(std::abs(e), 1e-9);
}

TEST(CodeLoop, MeasuredNoiseBandwidthMatchesTheDesign) {
  const unsigned seed = 99;
  std::printf("seed %u\n", seed);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.1);
  for (double bw : {0.5, 2.0, 10.0}) {
    const double T = 0.02;
    CodeLoopFilter f({.chip_rate_hz = 1000.0, .carrier_hz = 1e9});
    double c_true = 0, c_rep = 0, rate = 1000.0;
    double sum = 0, sum_sq = 0;
    int used = 0;
    for (int k = 0; k < 1'000'000; ++k) {
      const double e = (c_true + 500.0 * T) - (c_rep + 0.5 * rate * T);
      if (k > 2000) {
        sum += e;
        sum_sq += e * e;
        ++used;
      }
      c_true += 1000.0 * T;
      c_rep += rate * T;
      rate = f.update({.code_error_chips = e + noise(rng), .interval_s = T, .bandwidth_hz = bw, .carrier_doppler_hz = 0});
    }
    const double var = sum_sq / used - (sum / used) * (sum / used);
    const double b = var / (2.0 * T * 0.01);
    std::printf("code loop B_n %.1f Hz T %.2f s: measured %.3f Hz (%+.2f %%)\n", bw, T, b, 100.0 * (b / bw - 1.0));
    EXPECT_NEAR(b, bw, 0.03 * bw);
  }
}

}  // namespace
}  // namespace ldrn::sdr::tracking
