#include "common/sdr/tracking/carrier_policy.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <functional>
#include <optional>
#include <random>
#include <vector>

#include "common/sdr/tracking/discriminators.hpp"

namespace ldrn::sdr::tracking {
namespace {

constexpr double kTwoPi = 6.283185307179586;
using cd = std::complex<double>;

CarrierPolicyOptions policy(bool adaptive = true) {
  CarrierPolicyOptions p;
  p.adaptive = adaptive;
  return p;
}

// A prompt of amplitude z·σ (σ = 1 per component) at phase error e (cycles), plus noise.
cd prompt(double z, double e_cyc, std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return z * std::polar(1.0, kTwoPi * e_cyc) + cd{n(rng), n(rng)};
}

// The loop against a true carrier θ(t) = θ0 + f·t + ½ a t², amplitude z(t) per interval; the
// discriminator is atan2 of the simulated prompt. Returns per interval the policy output and the
// true frequency, after the same plant as loop_filter_test (constant NCO frequency per interval).
struct Trace {
  std::vector<CarrierPolicyOutput> out;
  std::vector<double> true_freq_hz;
  std::vector<double> phase_error_cyc;
};
struct Scenario {
  double T = 0.01;
  double f0_hz = 1000.0, rate_hzps = 0.0;
  std::function<double(int)> z;                       // amplitude over σ per interval
  std::function<std::optional<double>(double)> aid;   // f̄_D at time t
  std::optional<double> aid_rate_hzps;                // the aid's own rate (default: the truth's)
  int intervals = 500;
  // Every long_every-th interval is long_by_s longer (a segment is a whole number of samples).
  int long_every = 0;
  double long_by_s = 0;
};
Trace run(AdaptiveCarrierLoop& loop, const Scenario& s, std::mt19937_64& rng, double f_start_hz) {
  Trace tr;
  double p = 0, t = 0, f = f_start_hz;
  for (int k = 0; k < s.intervals; ++k) {
    const double T = s.long_every > 0 && k % s.long_every == s.long_every - 1 ? s.T + s.long_by_s : s.T;
    const double mean_theta = s.f0_hz * (t + 0.5 * T) + 0.5 * s.rate_hzps * (t * t + t * T + T * T / 3.0);
    const double e = mean_theta - (p + 0.5 * f * T);
    const cd pk = prompt(s.z(k), e, rng);
    CarrierPolicyInput in;
    in.prompt = pk;
    in.phase_error_cyc = pll_atan2_cyc(pk);
    in.interval_s = T;
    if (s.aid) in.aid_hz = s.aid(t + 1.5 * T);  // the model over the next interval (its centre)
    if (s.aid) in.aid_rate_hzps = s.aid_rate_hzps.value_or(s.rate_hzps);
    const auto o = loop.update(in);
    p += f * T;
    t += T;
    f = o.frequency_hz;
    tr.out.push_back(o);
    tr.true_freq_hz.push_back(s.f0_hz + s.rate_hzps * (t + 0.5 * T));
    tr.phase_error_cyc.push_back(e);
  }
  return tr;
}

TEST(CarrierPolicy, ValidateNamesTheField) {
  auto p = policy();
  EXPECT_TRUE(validate(p).ok());
  p.tiers.gamma0 = 5.0;  // above gamma1
  ASSERT_FALSE(validate(p).ok());
  EXPECT_EQ(validate(p).error().where, "gamma1");
  p = policy();
  p.hysteresis = 0.9;
  EXPECT_EQ(validate(p).error().where, "hysteresis");
  EXPECT_THROW(AdaptiveCarrierLoop({}, p), std::invalid_argument);
}

// Amplitude steps through the three tiers and back; the mean over N_L intervals sets the tier.
TEST(CarrierPolicy, TiersFollowTheAmplitude) {
  const uint64_t seed = 11;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  AdaptiveCarrierLoop loop({}, policy());
  loop.seed_noise_power(2.0);  // σ = 1
  loop.reset(1000.0, 0.0);
  Scenario s;
  s.intervals = 400;
  s.z = [](int k) { return k < 100 ? 12.0 : k < 200 ? 3.0 : k < 300 ? 0.0 : 12.0; };
  const auto tr = run(loop, s, rng, 1000.0);
  // After the N_L = 10 window has filled with the new level (and a margin for noise).
  for (int k = 20; k < 100; ++k) EXPECT_EQ(tr.out[k].tier, CarrierTier::kNominal) << k;
  for (int k = 120; k < 200; ++k) EXPECT_EQ(tr.out[k].tier, CarrierTier::kReduced) << k;
  for (int k = 220; k < 300; ++k) EXPECT_EQ(tr.out[k].tier, CarrierTier::kOpenLoop) << k;
  for (int k = 320; k < 400; ++k) EXPECT_EQ(tr.out[k].tier, CarrierTier::kNominal) << k;
  for (int k = 220; k < 300; ++k) EXPECT_EQ(tr.out[k].bandwidth_hz, 0.0);
  EXPECT_EQ(tr.out[150].bandwidth_hz, loop.options().tiers.reduced_bw_hz);
  EXPECT_EQ(tr.out[50].bandwidth_hz, loop.options().tiers.nominal_bw_hz);
  // z̄ of the signal ≈ its amplitude (Rician mean), of noise alone ≈ √(π/2).
  EXPECT_NEAR(*tr.out[99].amplitude_over_sigma, 12.0, 1.5);
  EXPECT_NEAR(*tr.out[299].amplitude_over_sigma, 1.25, 0.5);
}

// At an amplitude hovering about γ1 the tier toggles without hysteresis and holds with it.
TEST(CarrierPolicy, HysteresisStopsTogglingAtAThreshold) {
  const uint64_t seed = 12;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  auto changes = [&](double hysteresis) {
    std::mt19937_64 rng(seed);
    auto p = policy();
    p.hysteresis = hysteresis;
    AdaptiveCarrierLoop loop({}, p);
    loop.seed_noise_power(2.0);
    loop.reset(1000.0, 0.0);
    Scenario s;
    s.intervals = 2000;
    s.z = [](int k) { return 4.0 + 0.3 * std::sin(0.05 * k); };  // about γ1 = 4
    const auto tr = run(loop, s, rng, 1000.0);
    int n = 0;
    for (std::size_t k = 1; k < tr.out.size(); ++k) n += tr.out[k].tier != tr.out[k - 1].tier;
    return n;
  };
  const int without = changes(1.0), with = changes(1.2);
  std::printf("tier changes over 2000 intervals at z = 4 ± 0.3: hysteresis 1.0: %d, 1.2: %d\n", without, with);
  EXPECT_GT(without, 20);
  EXPECT_LT(with, without / 4);
}

TEST(CarrierPolicy, FixedBandwidthNeverLeavesTheNominalTier) {
  std::mt19937_64 rng(13);
  AdaptiveCarrierLoop loop({}, policy(false));
  loop.seed_noise_power(2.0);
  loop.reset(1000.0, 0.0);
  Scenario s;
  s.intervals = 300;
  s.z = [](int k) { return k < 100 ? 12.0 : 0.0; };
  const auto tr = run(loop, s, rng, 1000.0);
  for (const auto& o : tr.out) {
    EXPECT_EQ(o.tier, CarrierTier::kNominal);
    EXPECT_EQ(o.bandwidth_hz, loop.options().tiers.nominal_bw_hz);
  }
}

// A tier change alters the gains only: the integrators carry over, so with no phase error the NCO
// frequency is the same across the change, and otherwise differs by the proportional term alone.
TEST(CarrierPolicy, BandwidthChangeKeepsTheNcoContinuous) {
  AdaptiveCarrierLoop loop({}, policy());
  loop.seed_noise_power(2.0);
  loop.reset(1234.5, 3.0);
  // Fill the amplitude window at the nominal level, error-free.
  CarrierPolicyInput in;
  in.interval_s = 0.01;
  in.prompt = {12.0, 0.0};
  CarrierPolicyOutput last{};
  for (int k = 0; k < 10; ++k) last = loop.update(in);
  ASSERT_EQ(last.tier, CarrierTier::kNominal);
  const CarrierLoopState before = loop.filter().state();
  // One interval at a low amplitude drops the mean below γ1 only after several: use z = 0.5 until
  // the tier changes, with zero phase error.
  in.prompt = {0.5, 0.0};
  CarrierPolicyOutput o{};
  int k = 0;
  double expect_f = before.frequency_hz;
  for (; k < 20; ++k) {
    expect_f = loop.filter().state().freq_state_hz + loop.filter().state().rate_hzps * 0.01;
    o = loop.update(in);
    if (o.tier != CarrierTier::kNominal) break;
  }
  ASSERT_EQ(o.tier, CarrierTier::kReduced);
  // Order 3 with e = 0: v ← v + w, f = v: the ramp continues, no jump from the new gains.
  EXPECT_NEAR(o.frequency_hz, expect_f, 1e-9);
  // With a phase error the change is the proportional term's: (K1_reduced − K1_nominal)·e/T.
  AdaptiveCarrierLoop a({}, policy()), b({}, policy(false));
  for (auto* l : {&a, &b}) {
    l->seed_noise_power(2.0);
    l->reset(100.0, 0.0);
  }
  CarrierPolicyInput strong;
  strong.prompt = {12.0, 0.0};
  for (int i = 0; i < 10; ++i) {
    a.update(strong);
    b.update(strong);
  }
  CarrierPolicyInput weak;
  weak.prompt = {3.0, 0.0};
  weak.phase_error_cyc = 0.02;
  CarrierPolicyOutput oa{}, ob{};
  for (int i = 0; i < 10 && oa.tier == CarrierTier::kNominal; ++i) {
    const CarrierLoopState sa = a.filter().state();
    oa = a.update(weak);
    ob = b.update(weak);
    if (oa.tier == CarrierTier::kReduced) {
      const double T = 0.01, e = 0.02;
      const auto gr = controlled_root_gains(3, loop.options().tiers.reduced_bw_hz * T);
      // Same starting state, reduced gains: the output follows the filter equations exactly.
      const double w = sa.rate_hzps * T * T + gr.k[2] * e;
      const double v = sa.freq_state_hz * T + w + gr.k[1] * e;
      EXPECT_NEAR(oa.frequency_hz, (v + gr.k[0] * e) / T, 1e-9);
      EXPECT_LT(std::abs(oa.frequency_hz - ob.frequency_hz), std::abs(ob.frequency_hz - sa.freq_state_hz) + 1e-9);
    }
  }
  EXPECT_EQ(oa.tier, CarrierTier::kReduced);
}

// Open loop with an aid: the residual is driven linearly to zero over N intervals and the NCO
// then follows f̄_D exactly; without an aid the frequency is held.
TEST(CarrierPolicy, OpenLoopFollowsTheAid) {
  auto p = policy();
  p.tiers.open_loop_relax_intervals = 5;
  AdaptiveCarrierLoop loop({}, p);
  loop.seed_noise_power(2.0);
  const double aid0 = 2000.0, aid_rate = 4.0, T = 0.01;
  loop.reset(aid0 + 3.0, 0.0, aid0);  // residual 3 Hz
  CarrierPolicyInput in;
  in.interval_s = T;
  in.aid_rate_hzps = aid_rate;
  // No signal from the start: the mean amplitude is below γ0 once the window holds it.
  in.prompt = {0.0, 0.0};
  std::vector<CarrierPolicyOutput> out;
  for (int k = 0; k < 30; ++k) {
    in.aid_hz = aid0 + aid_rate * k * T;
    out.push_back(loop.update(in));
  }
  ASSERT_EQ(out[0].tier, CarrierTier::kOpenLoop);  // z̄ = 0 < γ0 at once
  for (int k = 0; k < 5; ++k) EXPECT_NEAR(out[k].residual_hz, 3.0 * (4 - k) / 5.0, 1e-9) << k;
  for (int k = 5; k < 30; ++k) {
    EXPECT_EQ(out[k].residual_hz, 0.0);
    EXPECT_DOUBLE_EQ(out[k].frequency_hz, aid0 + aid_rate * k * T);
  }

  AdaptiveCarrierLoop scalar({}, p);
  scalar.seed_noise_power(2.0);
  scalar.reset(1500.0, 0.0);
  CarrierPolicyInput s;
  s.phase_error_cyc = 0.1;
  s.interval_s = T;
  for (int k = 0; k < 30; ++k) EXPECT_DOUBLE_EQ(scalar.update(s).frequency_hz, 1500.0);
}

// An aid appearing or going rebases the integrators: the NCO frequency does not jump.
TEST(CarrierPolicy, AidAppearingOrGoingKeepsTheFrequency) {
  AdaptiveCarrierLoop loop({}, policy());
  loop.seed_noise_power(2.0);
  loop.reset(1500.0, 0.0);
  CarrierPolicyInput in;
  in.prompt = {12.0, 0.0};
  EXPECT_DOUBLE_EQ(loop.update(in).frequency_hz, 1500.0);
  in.aid_hz = 1490.0;
  auto o = loop.update(in);
  EXPECT_NEAR(o.frequency_hz, 1500.0, 1e-9);
  EXPECT_NEAR(o.residual_hz, 10.0, 1e-9);
  in.aid_hz.reset();
  o = loop.update(in);
  EXPECT_NEAR(o.frequency_hz, 1500.0, 1e-9);
}

// A lagging aid (the central filter's nearly-constant-velocity f̄_D on an accelerating car: held
// between its 0.2 s updates while the carrier ramps at 10 Hz/s, ≈ 1.9 m/s² along the line of
// sight at L1, then stepped to the truth) into a closed 10 Hz loop at a strong signal. Stepping
// the NCO with every aid update (aid_step_gain 1) is a 2 Hz frequency step every 0.2 s for the
// loop; with aid_step_gain 0 the NCO stays continuous and the loop tracks the ramp itself, as the
// unaided loop does (the default). Phase error rms after 1 s, every seed.
TEST(CarrierPolicy, AidStepsDoNotReachAClosedLoopWithGainZero) {
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    auto rms = [&](std::optional<double> gain) {
      std::mt19937_64 rng(seed);
      auto p = policy();
      if (gain) p.aid_step_gain = *gain;
      AdaptiveCarrierLoop loop({}, p);
      loop.seed_noise_power(2.0);
      loop.reset(1000.0, 0.0);
      Scenario s;
      s.intervals = 600;
      s.rate_hzps = 10.0;
      s.z = [](int) { return 20.0; };
      if (gain) {
        s.aid = [&](double t) { return std::optional<double>(s.f0_hz + s.rate_hzps * 0.2 * std::floor(t / 0.2)); };
        s.aid_rate_hzps = 0.0;
      }
      const auto tr = run(loop, s, rng, 1000.0);
      double ss = 0;
      for (int k = 100; k < s.intervals; ++k) ss += tr.phase_error_cyc[k] * tr.phase_error_cyc[k];
      return std::sqrt(ss / (s.intervals - 100));
    };
    const double g1 = rms(1.0), g0 = rms(CarrierPolicyOptions{}.aid_step_gain), unaided = rms(std::nullopt);
    std::printf("seed %llu: phase error rms, aid steps to the NCO %.4f cyc, continuous %.4f cyc, unaided %.4f cyc\n",
                static_cast<unsigned long long>(seed), g1, g0, unaided);
    EXPECT_LT(g0, 0.5 * g1) << seed;
    EXPECT_LT(g0, 1.2 * unaided) << seed;
  }
}

// The noise floor is learnt from the prompts (M2M4) and held through a blockage: σ does not rise
// while the signal is gone nor across the fade's edges.
TEST(CarrierPolicy, NoiseFloorIsLearntAndHeldThroughAFade) {
  const uint64_t seed = 14;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  AdaptiveCarrierLoop loop({}, policy());
  loop.reset(1000.0, 0.0);
  Scenario s;
  s.intervals = 1500;
  s.z = [](int k) { return k < 800 || k >= 1000 ? 10.0 : 0.0; };  // a 2 s fade
  EXPECT_FALSE(loop.noise_sigma().has_value());
  const auto tr = run(loop, s, rng, 1000.0);
  ASSERT_TRUE(loop.noise_sigma().has_value());
  EXPECT_NEAR(*loop.noise_sigma(), 1.0, 0.15);
  for (int k = 0; k < 99; ++k) EXPECT_EQ(tr.out[k].tier, CarrierTier::kNominal);  // no σ yet
  for (int k = 820; k < 1000; ++k) EXPECT_EQ(tr.out[k].tier, CarrierTier::kOpenLoop) << k;
  for (int k = 1030; k < 1500; ++k) EXPECT_EQ(tr.out[k].tier, CarrierTier::kNominal) << k;
}

// GPS L2C at 40 dB-Hz (CL at 37 dB-Hz, T_a 20 ms: z ≈ 14), its intervals one sample (at
// 2.1 Msps) longer every eighth time, as the channel's are: the noise floor is learnt and the
// loop stays in its nominal tier. Before the fix the M2M4 window restarted at every longer
// interval, never estimated, and the policy took the window's mean power (signal included) for the
// noise: σ ≈ 10, z̄ ≈ 1.4, open loop on a strong signal (the vector receiver's L2C phase 4× the
// scalar one's; docs/receiver.md "L2C under the adaptive tiers").
TEST(CarrierPolicy, IntervalJitterOfOneSampleKeepsAStrongL2cLoopClosed) {
  const uint64_t seed = 41;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  CarrierPolicyOptions p = policy();
  p.noise_window = 50;  // the channel's: about 1 s of 20 ms intervals
  AdaptiveCarrierLoop loop({}, p);
  loop.reset(1000.0, 0.0);
  Scenario s;
  s.T = 0.02;
  s.long_every = 8;
  s.long_by_s = 1.0 / 2.1e6;
  s.intervals = 1000;
  s.z = [](int) { return 14.0; };
  const auto tr = run(loop, s, rng, 1000.0);
  ASSERT_TRUE(loop.noise_sigma().has_value());
  EXPECT_NEAR(*loop.noise_sigma(), 1.0, 0.2);
  int not_nominal = 0;
  for (const auto& o : tr.out) not_nominal += o.tier != CarrierTier::kNominal;
  EXPECT_EQ(not_nominal, 0);
}

// Closed loop through a 1.5 s blockage of a carrier with a 5 Hz/s Doppler ramp: aided and
// adaptive, the NCO stays on the true frequency (the aid) and the phase error is small as soon as
// the signal returns; fixed and scalar, the loop fed noise walks off in frequency. Several seeds.
TEST(CarrierPolicy, AidedOpenLoopBridgesABlockage) {
  int aided_ok = 0, scalar_ok = 0;
  const int n_seeds = 10;
  for (int seed = 1; seed <= n_seeds; ++seed) {
    Scenario s;
    s.intervals = 400;
    s.f0_hz = 1000.0;
    s.rate_hzps = 5.0;
    s.z = [](int k) { return k >= 100 && k < 250 ? 0.0 : 8.0; };
    const double f0 = s.f0_hz, rate = s.rate_hzps;
    auto freq_error_after = [&](bool aided) {
      std::mt19937_64 rng(static_cast<uint64_t>(seed));
      AdaptiveCarrierLoop loop({}, policy(aided));
      loop.seed_noise_power(2.0);
      Scenario si = s;
      if (aided) si.aid = [&](double t) { return std::optional<double>(f0 + rate * t); };
      loop.reset(f0, rate, aided ? std::optional<double>(f0) : std::nullopt);
      const auto tr = run(loop, si, rng, f0);
      // Frequency error at the end of the blockage.
      return std::abs(tr.out[249].frequency_hz - tr.true_freq_hz[249]);
    };
    const double ea = freq_error_after(true), es = freq_error_after(false);
    std::printf("seed %d: |frequency error| at the end of the blockage: aided %.3f Hz, fixed scalar %.3f Hz\n", seed, ea, es);
    aided_ok += ea < 0.5;
    scalar_ok += es < 0.5;
  }
  EXPECT_EQ(aided_ok, n_seeds);
  EXPECT_LE(scalar_ok, n_seeds / 2);
}

// Scalar and adaptive: the open loop holds the frequency and rate the loop had before the
// blockage (the integrators are restored from before the amplitude window that detected it), so
// a slow Doppler ramp stays tracked through it; the fixed loop integrates noise instead.
TEST(CarrierPolicy, ScalarOpenLoopHoldsThePreBlockageFrequency) {
  int adaptive_ok = 0, fixed_ok = 0;
  const int n_seeds = 10;
  for (int seed = 1; seed <= n_seeds; ++seed) {
    Scenario s;
    s.intervals = 300;
    s.f0_hz = 1000.0;
    s.rate_hzps = 0.5;
    s.z = [](int k) { return k >= 100 && k < 250 ? 0.0 : 10.0; };
    auto err = [&](bool adaptive) {
      std::mt19937_64 rng(static_cast<uint64_t>(seed));
      AdaptiveCarrierLoop loop({}, policy(adaptive));
      loop.seed_noise_power(2.0);
      loop.reset(s.f0_hz, s.rate_hzps);
      const auto tr = run(loop, s, rng, s.f0_hz);
      return std::abs(tr.out[249].frequency_hz - tr.true_freq_hz[249]);
    };
    const double ea = err(true), ef = err(false);
    std::printf("seed %d: |frequency error| after a 1.5 s blockage: adaptive %.3f Hz, fixed %.3f Hz\n", seed, ea, ef);
    adaptive_ok += ea < 1.5;  // the rate integrator's jitter at z = 10, held for 1.5 s
    fixed_ok += ef < 1.5;
  }
  EXPECT_EQ(adaptive_ok, n_seeds);
  EXPECT_LE(fixed_ok, n_seeds / 2);
}

// relock_jump: the first closed interval after open loop returns its discriminator error as the
// replica's phase jump and updates the filter with a zero error (no frequency kick through the
// proportional path); no other interval jumps, and without the option none does (the error then
// kicks the frequency by Hz).
TEST(CarrierPolicy, RelockJumpIsTheFirstClosedIntervalsPhaseError) {
  const uint64_t seed = 5;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  for (const bool jump : {true, false}) {
    std::mt19937_64 rng(seed);
    AdaptiveCarrierLoop loop({}, policy());
    loop.seed_noise_power(2.0);  // σ = 1
    loop.reset(1000.0, 0.0);
    int jumps = 0;
    double prev_hz = 1000.0;
    for (int k = 0; k < 300; ++k) {
      const double z = k < 100 || k >= 200 ? 30.0 : 0.0;
      const double e = k >= 200 ? 0.37 : 0.0;  // the phase drifted by 0.37 cycle in the outage
      CarrierPolicyInput in;
      in.prompt = prompt(z, e, rng);
      in.phase_error_cyc = pll_atan2_cyc(in.prompt);
      in.interval_s = 0.01;
      in.relock_jump = jump;
      const auto o = loop.update(in);
      if (k >= 115 && k < 200) {
        EXPECT_EQ(o.tier, CarrierTier::kOpenLoop) << k;
      }
      if (k == 200) {
        EXPECT_NE(o.tier, CarrierTier::kOpenLoop);
        if (jump) {
          EXPECT_LT(std::abs(o.frequency_hz - prev_hz), 0.05);
        } else {
          EXPECT_GT(std::abs(o.frequency_hz - prev_hz), 0.5);
        }
      }
      if (o.phase_jump_cyc) {
        ++jumps;
        EXPECT_EQ(k, 200);
        EXPECT_NEAR(*o.phase_jump_cyc, 0.37, 0.02);
      }
      prev_hz = o.frequency_hz;
    }
    EXPECT_EQ(jumps, jump ? 1 : 0);
  }
}

}  // namespace
}  // namespace ldrn::sdr::tracking
