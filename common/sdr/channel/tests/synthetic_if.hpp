#pragma once
// A one-satellite IF for channel tests and measurements: s[n] = A d(t) c(t) exp(j2π φ(t)) + noise,
// complex baseband (IF 0), the replica's own code table (signal_spec), random ±1 data symbols,
// constant Doppler plus a Doppler rate, white complex Gaussian noise of σ per component, int16.
// C/N0 = A² fs / (2σ²) (signal power A², noise density 2σ²/fs), piecewise constant in time.
// Code time follows the carrier: τ(t) = (t − t0) + (φ(t) − φ(t0)) / f_carrier, so code period m
// starts at τ = m·P and the channel handed over at t0 counts code epochs m = 0, 1, ...; symbol j
// covers periods [b0 + j·pps, b0 + (j+1)·pps).
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdint>
#include <optional>
#include <random>
#include <vector>

#include "common/sdr/replica.hpp"

namespace ldrn::sdr::test {

struct SyntheticIfOptions {
  double sample_rate_hz = 4e6;  // not 2.046e6: at exactly 2 samples per chip the code drift modulates the correlation
  double doppler_hz = 1234.5;
  double doppler_rate_hzps = -0.5;
  double phase0_cyc = 0.3;
  double t0_s = 100.3 / 4e6;      // start of code period 0
  int symbol_offset_periods = 7;   // b0
  double noise_sigma = 200.0;      // per component, int16 units
  uint64_t seed = 1;
  // C/N0 (dB-Hz) from t = 0, and after step_s if set.
  double cn0_dbhz = 40.0;
  std::optional<double> step_s;
  double cn0_after_dbhz = 30.0;
  // A carrier frequency step of doppler_step_hz at doppler_step_at_s (phase continuous): e.g.
  // 1/(2 T_a) puts a Costas loop of T_a that was locked onto its false lock.
  std::optional<double> doppler_step_at_s;
  double doppler_step_hz = 0.0;
  // Blockages: no signal in [first, second) (noise only).
  std::vector<std::pair<double, double>> blocked_s;
  // Carrier phase steps (t_s, Δ cycles) of the signal from t_s on (a receiver's phase slip seen
  // from the signal's side: the half-cycle check's tests).
  std::vector<std::pair<double, double>> phase_steps;
};

class SyntheticIf {
 public:
  SyntheticIf(const SignalSpec& spec, const SyntheticIfOptions& o, double duration_s)
      : spec_(spec), o_(o), rng_(o.seed), noise_(0.0, o.noise_sigma) {
    const auto& data = spec.components.front();
    pps_ = std::max(1, static_cast<int>(std::lround(*data.symbol_period_s / spec.code_period_s)));
    const auto n_sym = static_cast<size_t>(duration_s / (pps_ * spec.code_period_s)) + 4;
    std::bernoulli_distribution coin(0.5);
    levels_.resize(n_sym);
    for (auto& l : levels_) l = coin(rng_) ? 1 : -1;
  }
  int periods_per_symbol() const { return pps_; }
  // The level of the symbol containing code period m (m ≥ 0).
  int level_of_period(int64_t m) const {
    const int64_t j = floor_div(m - o_.symbol_offset_periods, pps_) + 1;
    return levels_.at(static_cast<size_t>(std::max<int64_t>(0, j)));
  }
  double carrier_cyc(double t) const {
    const double step = o_.doppler_step_at_s && t > *o_.doppler_step_at_s ? o_.doppler_step_hz * (t - *o_.doppler_step_at_s) : 0.0;
    double steps = 0;
    for (const auto& [ts, d] : o_.phase_steps) steps += t >= ts ? d : 0.0;
    return o_.phase0_cyc + o_.doppler_hz * t + 0.5 * o_.doppler_rate_hzps * t * t + step + steps;
  }
  double doppler_hz(double t) const {
    const double step = o_.doppler_step_at_s && t > *o_.doppler_step_at_s ? o_.doppler_step_hz : 0.0;
    return o_.doppler_hz + o_.doppler_rate_hzps * t + step;
  }
  double cn0_dbhz(double t) const { return o_.step_s && t >= *o_.step_s ? o_.cn0_after_dbhz : o_.cn0_dbhz; }
  // Code (satellite) time since code period 0 started: τ(t).
  double code_time_s(double t) const { return (t - o_.t0_s) + (carrier_cyc(t) - carrier_cyc(o_.t0_s)) / spec_.carrier_hz; }
  // Fractional sample index at which code period m starts (m = 0: t0).
  double code_epoch_sample(int64_t m) const {
    // τ(t) = m P solved by two fixed-point steps (the carrier term is ~1e-6 of t).
    const double md = static_cast<double>(m);
    double t = o_.t0_s + md * spec_.code_period_s;
    for (int i = 0; i < 3; ++i) t = o_.t0_s + md * spec_.code_period_s - (carrier_cyc(t) - carrier_cyc(o_.t0_s)) / spec_.carrier_hz;
    return t * o_.sample_rate_hz;
  }
  // The next n samples.
  void next(int64_t n, std::vector<std::complex<int16_t>>& out) {
    out.resize(static_cast<size_t>(n));
    const auto& table = spec_.components.front().table;
    const double slots = static_cast<double>(table.slots.size());
    const double phi_t0 = carrier_cyc(o_.t0_s);
    for (int64_t i = 0; i < n; ++i, ++n_) {
      const double t = static_cast<double>(n_) / o_.sample_rate_hz;
      std::complex<double> s{};
      const bool blocked = std::any_of(o_.blocked_s.begin(), o_.blocked_s.end(),
                                       [t](const auto& b) { return t >= b.first && t < b.second; });
      const double tau = (t - o_.t0_s) + (carrier_cyc(t) - phi_t0) / spec_.carrier_hz;
      if (!blocked && tau >= 0) {
        const double a = o_.noise_sigma * std::sqrt(2.0 * std::pow(10.0, cn0_dbhz(t) / 10.0) / o_.sample_rate_hz);
        const auto m = static_cast<int64_t>(std::floor(tau / spec_.code_period_s));
        const double in = tau - static_cast<double>(m) * spec_.code_period_s;
        const auto slot = std::min(static_cast<size_t>(in * spec_.slot_rate_hz), static_cast<size_t>(slots) - 1);
        const double ph = 2.0 * M_PI * std::fmod(carrier_cyc(t), 1.0);
        s = a * level_of_period(m) * table.slots[slot] * std::complex<double>(std::cos(ph), std::sin(ph));
      }
      s += std::complex<double>(noise_(rng_), noise_(rng_));
      out[static_cast<size_t>(i)] = {static_cast<int16_t>(std::lround(s.real())), static_cast<int16_t>(std::lround(s.imag()))};
    }
  }
  int64_t samples_generated() const { return n_; }

 private:
  static int64_t floor_div(int64_t a, int64_t b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }
  SignalSpec spec_;
  SyntheticIfOptions o_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> noise_;
  int pps_ = 1;
  std::vector<int> levels_;
  int64_t n_ = 0;
};

}  // namespace ldrn::sdr::test
