#include "sim/receiver_model/receiver_behaviour.hpp"

#include <algorithm>
#include <cmath>

#include "common/gnss/constants.hpp"
#include "sim/obs/error_models.hpp"

namespace ldrn::sim {

SignalKind family_of(const gnss::Signal& s) {
  switch (s.sys) {
    case gnss::System::Galileo: return SignalKind::kGalE1;
    case gnss::System::Sbas: return SignalKind::kSbasL1;
    default: return s.band == '2' ? SignalKind::kGpsL2C : SignalKind::kGpsL1CA;
  }
}

ReceiverBehaviour ReceiverBehaviour::ideal(const NoiseOptions& noise, double reacquisition_s) {
  ReceiverBehaviour b;
  b.noise_ = noise;
  b.reacquisition_s_ = reacquisition_s;
  return b;
}

gnss::Result<ReceiverBehaviour> ReceiverBehaviour::calibrated(std::shared_ptr<const ReceiverCalibration> cal, const ReceiverMode& mode,
                                                              const std::vector<SignalKind>& families, const std::string& file,
                                                              CalibrationSite site) {
  ReceiverBehaviour b;
  b.cal_ = std::move(cal);
  b.mode_ = mode;
  for (SignalKind f : families) {
    const FamilyCalibration* r = b.cal_->find(f, mode, site);
    if (!r) return gnss::Error{file, "no [[row]] for family " + to_string(f) + " with " + to_string(mode)};
    b.rows_[static_cast<int>(f)] = r;
  }
  return b;
}

const FamilyCalibration* ReceiverBehaviour::row(SignalKind f) const { return rows_[static_cast<int>(f)]; }

ReacquisitionDraw ReceiverBehaviour::draw_reacquisition(SignalKind f, double blocked_s, double u_coast, double u_delay,
                                                        double u_exp, double u_half) const {
  const FamilyCalibration* r = row(f);
  if (!r) return {reacquisition_s_, 0.0};
  ReacquisitionDraw d;
  if (u_coast < r->coast_share_at(blocked_s)) return d;  // still tracking: output at once
  const double keep = 1.0 - r->reacq_tail_share;
  if (u_delay < keep) {
    d.code_lock_s = r->code_lock_delay_s.at(u_delay / keep);
  } else {
    d.code_lock_s = std::max(r->reacq_horizon_s, r->code_lock_delay_s.q.back()) * (1.0 - std::log1p(-std::min(u_exp, 1 - 1e-12)));
  }
  d.half_cycle_s = r->half_cycle_s.at(u_half);
  return d;
}

double ReceiverBehaviour::code_sigma_m(const gnss::Signal& s, double cn0_dbhz) const {
  const FamilyCalibration* r = row(family_of(s));
  if (!r) return dll_sigma_m(cn0_dbhz, gnss::kSpeedOfLight_mps / 1.023e6, s.sys == gnss::System::Galileo, noise_);
  return r->code_m.sigma(cn0_dbhz);
}

double ReceiverBehaviour::phase_sigma_cyc(const gnss::Signal& s, double cn0_dbhz) const {
  const FamilyCalibration* r = row(family_of(s));
  if (!r) return pll_sigma_cyc(cn0_dbhz, noise_);
  return r->phase_cyc.sigma(cn0_dbhz);
}

double ReceiverBehaviour::slip_probability(SignalKind f, double cn0_dbhz, double dt_s) const {
  const FamilyCalibration* r = row(f);
  if (!r) return 0;
  return -std::expm1(-r->slip_rate_per_s(cn0_dbhz) * dt_s);
}

std::optional<double> ReceiverBehaviour::slip_flag_delay_s(SignalKind f, double u) const {
  const FamilyCalibration* r = row(f);
  if (!r || r->slip_flag_delay_s.q.size() < 2) return std::nullopt;
  const double flagged = 1.0 - r->slip_flag_tail_share;
  if (!(u < flagged)) return std::nullopt;
  return r->slip_flag_delay_s.at(u / flagged);
}

double ReceiverBehaviour::frame_period_s(SignalKind f) {
  switch (f) {
    case SignalKind::kGpsL1CA: return 6.0;
    case SignalKind::kSbasL1: return 1.0;
    case SignalKind::kGpsL2C: return 12.0;
    case SignalKind::kGalE1: return 2.0;
  }
  return 6.0;
}

std::optional<double> ReceiverBehaviour::polarity_flag_delay_s(SignalKind f, double t_s) const {
  if (!polarity_flag_ || !cal_) return std::nullopt;
  const double T = frame_period_s(f);
  const double next_start = std::ceil(t_s / T - 1e-9) * T;
  return next_start - t_s + T;
}

double ReceiverBehaviour::half_cycle_slip_share(SignalKind f) const {
  const FamilyCalibration* r = row(f);
  return r ? r->half_cycle_slip_share : 0.0;
}

}  // namespace ldrn::sim
