#include "common/sdr/tracking/carrier_policy.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ldrn::sdr::tracking {

gnss::Status validate(const CarrierPolicyOptions& p) {
  const auto err = [](const std::string& f, const std::string& w) { return gnss::Status(gnss::Error{f, w}); };
  const auto& t = p.tiers;
  if (!(std::isfinite(t.nominal_bw_hz) && t.nominal_bw_hz >= 0.0)) return err("nominal_bw_hz", "must be >= 0");
  if (!(std::isfinite(t.reduced_bw_hz) && t.reduced_bw_hz >= 0.0 && t.reduced_bw_hz <= t.nominal_bw_hz))
    return err("reduced_bw_hz", "must be in [0, nominal_bw_hz]");
  if (!(std::isfinite(t.gamma0) && t.gamma0 > 0.0)) return err("gamma0", "must be > 0");
  if (!(std::isfinite(t.gamma1) && t.gamma1 > t.gamma0)) return err("gamma1", "must be > gamma0");
  if (t.open_loop_relax_intervals < 1) return err("open_loop_relax_intervals", "must be >= 1");
  if (p.amplitude_window < 1) return err("amplitude_window", "must be >= 1");
  if (!(std::isfinite(p.hysteresis) && p.hysteresis >= 1.0)) return err("hysteresis", "must be >= 1");
  if (p.noise_window < 2) return err("noise_window", "must be >= 2");
  if (p.noise_history < 1) return err("noise_history", "must be >= 1");
  if (!(std::isfinite(p.aid_step_gain) && p.aid_step_gain >= 0.0 && p.aid_step_gain <= 1.0))
    return err("aid_step_gain", "must be in [0, 1]");
  return gnss::Status::success();
}

namespace {
constexpr double kSignalWindowSnr = 2.0;   // Ŝ/N̂ per accumulation: a window with a clear signal
constexpr double kNoiseWindowSnr = 0.1;    // ... a window of noise alone
CarrierPolicyOptions checked(const CarrierPolicyOptions& p) {
  if (const auto st = validate(p); !st.ok())
    throw std::invalid_argument("carrier policy: " + st.error().where + ": " + st.error().what);
  return p;
}
}  // namespace

AdaptiveCarrierLoop::AdaptiveCarrierLoop(const CarrierLoopOptions& loop, const CarrierPolicyOptions& policy)
    : opt_(checked(policy)), pll_(loop), noise_(CnoEstimatorOptions{policy.noise_window}) {}

void AdaptiveCarrierLoop::reset(double frequency_hz, double rate_hzps, std::optional<double> aid_hz) {
  aid_hz_ = aid_hz;
  aid_rate_hzps_ = 0;
  pll_.reset(frequency_hz - aid_hz.value_or(0.0), rate_hzps);
  amplitudes_.clear();
  amplitude_sum_ = 0;
  past_.clear();
  tier_ = CarrierTier::kNominal;
  open_loop_k_ = 0;
}

void AdaptiveCarrierLoop::seed_noise_power(double noise_power) {
  if (!(std::isfinite(noise_power) && noise_power > 0.0)) throw std::invalid_argument("seed_noise_power: must be > 0");
  seeded_noise_power_ = noise_power;
}

std::optional<double> AdaptiveCarrierLoop::noise_sigma() const {
  if (!noise_estimates_.empty())
    return std::sqrt(*std::min_element(noise_estimates_.begin(), noise_estimates_.end()) / 2.0);
  if (seeded_noise_power_) return std::sqrt(*seeded_noise_power_ / 2.0);
  return std::nullopt;
}

CarrierTier AdaptiveCarrierLoop::choose_tier(double z) const {
  const auto& t = opt_.tiers;
  CarrierTier next = carrier_tier(t, z);
  // Hysteresis: climb out of a lower tier only past the threshold times the factor.
  if (next < tier_) {  // a higher tier (kNominal < kReduced < kOpenLoop)
    const double h = opt_.hysteresis;
    if (tier_ == CarrierTier::kOpenLoop) {
      next = z >= t.gamma1 * h ? CarrierTier::kNominal : z >= t.gamma0 * h ? CarrierTier::kReduced : CarrierTier::kOpenLoop;
    } else if (tier_ == CarrierTier::kReduced) {
      next = z >= t.gamma1 * h ? CarrierTier::kNominal : CarrierTier::kReduced;
    }
  }
  return next;
}

void AdaptiveCarrierLoop::rebase(double delta_hz, double delta_rate_hzps) {
  const CarrierLoopState s = pll_.state();
  pll_.reset(s.freq_state_hz + delta_hz, s.rate_hzps + delta_rate_hzps);
}

CarrierPolicyOutput AdaptiveCarrierLoop::update(const CarrierPolicyInput& in) {
  if (!(std::isfinite(in.interval_s) && in.interval_s > 0.0)) throw std::invalid_argument("interval_s must be > 0");
  if (in.aid_hz && !std::isfinite(*in.aid_hz)) throw std::invalid_argument("aid_hz must be finite");
  // Aid appearing or going: the integrators switch between full and residual frequency.
  if (in.aid_hz && !aid_hz_) rebase(-*in.aid_hz, -in.aid_rate_hzps), past_.clear();
  if (!in.aid_hz && aid_hz_) rebase(*aid_hz_, aid_rate_hzps_), past_.clear();
  // The aid's change since the last interval (applied below, by tier).
  const double aid_step_hz = in.aid_hz && aid_hz_ ? *in.aid_hz - *aid_hz_ : 0.0;
  aid_hz_ = in.aid_hz;
  aid_rate_hzps_ = in.aid_rate_hzps;

  // Noise floor (non-overlapping windows of K) and the mean amplitude over N_L intervals.
  noise_.add(in.prompt, in.interval_s);
  window_power_ += std::norm(in.prompt);
  if (++noise_adds_ >= opt_.noise_window) {
    // A window with a clear signal gives M2M4's N̂; one with (nearly) none its mean power M2
    // (there Ŝ ≈ 0 and M2M4's N̂ = M2 − Ŝ scatters low); in between (a fade's edge) neither.
    const double m2 = window_power_ / static_cast<double>(noise_adds_);
    const auto e = noise_.estimate();
    std::optional<double> n;
    if (e && e->noise_power > 0.0 && e->signal_power >= kSignalWindowSnr * e->noise_power) n = e->noise_power;
    // "No estimate" means noise only only over a full window of the estimator: one it reset (a
    // change of T) holds the signal's power too, and M2 would be taken for the noise (σ then
    // ≈ |S|/√2: z̄ ≈ 1.4, open loop on a strong signal; docs/receiver.md "L2C under the
    // adaptive tiers").
    const bool full = noise_.count() >= opt_.noise_window;
    if ((!e && full) || (e && e->signal_power <= kNoiseWindowSnr * e->noise_power)) n = m2;
    if (n && *n > 0.0) {
      noise_estimates_.push_back(*n);
      while (noise_estimates_.size() > opt_.noise_history) noise_estimates_.pop_front();
    }
    noise_adds_ = 0;
    window_power_ = 0;
  }
  const double a = std::abs(in.prompt);
  amplitudes_.push_back(a);
  amplitude_sum_ += a;
  while (amplitudes_.size() > opt_.amplitude_window) {
    amplitude_sum_ -= amplitudes_.front();
    amplitudes_.pop_front();
  }
  CarrierPolicyOutput out;
  const auto sigma = noise_sigma();
  if (sigma && *sigma > 0.0) out.amplitude_over_sigma = amplitude_sum_ / static_cast<double>(amplitudes_.size()) / *sigma;

  const CarrierTier before = tier_;
  if (opt_.adaptive && out.amplitude_over_sigma) tier_ = choose_tier(*out.amplitude_over_sigma);
  if (!opt_.adaptive) tier_ = CarrierTier::kNominal;
  out.tier = tier_;
  out.bandwidth_hz = tier_bandwidth_hz(opt_.tiers, tier_);
  ++tier_count_[static_cast<std::size_t>(tier_)];

  if (tier_ != CarrierTier::kOpenLoop && aid_step_hz != 0.0 && opt_.aid_step_gain < 1.0) {
    // The residual absorbs (1 − g) of the change, so the NCO moves by g·δ; the saved integrators
    // (restored on entering open loop) are referenced to the same aid, so they move with it.
    const double d = -(1.0 - opt_.aid_step_gain) * aid_step_hz;
    rebase(d, 0.0);
    for (auto& s : past_) s.freq_state_hz += d;
  }
  if (tier_ == CarrierTier::kOpenLoop) {
    if (open_loop_k_ == 0 && !past_.empty()) {  // entering: undo the noise the window integrated
      pll_.reset(past_.front().freq_state_hz, past_.front().rate_hzps);
      past_.clear();
    }
    ++open_loop_k_;
    if (in.aid_hz) {
      // Linear relaxation of Δf̂_D to zero: after n of N intervals (N − n)/N of it is left.
      const auto n_relax = opt_.tiers.open_loop_relax_intervals;
      const std::size_t k = std::min(open_loop_k_, n_relax);
      const double left_before = static_cast<double>(n_relax - (k - 1));
      pll_.relax(static_cast<double>(n_relax - k) / left_before);
    }
    out.residual_hz = pll_.update({0.0, in.interval_s, 0.0, std::nullopt});
  } else {
    open_loop_k_ = 0;
    past_.push_back(pll_.state());
    while (past_.size() > opt_.amplitude_window) past_.pop_front();
    double perr = in.phase_error_cyc;
    if (in.relock_jump && before == CarrierTier::kOpenLoop) {
      out.phase_jump_cyc = perr;
      perr = 0.0;
    }
    out.residual_hz = pll_.update({perr, in.interval_s, out.bandwidth_hz, std::nullopt});
  }
  out.frequency_hz = out.residual_hz + in.aid_hz.value_or(0.0);
  return out;
}

}  // namespace ldrn::sdr::tracking
