#include "sim/obs/error_models.hpp"

#include <algorithm>
#include <cmath>

#include "common/gnss/constants.hpp"

namespace ldrn::sim {
namespace {
constexpr double kTwoPi = 2.0 * gnss::kPi;
constexpr double kEarthR_m = 6371e3;
}  // namespace

WaveField WaveField::random(int count, double amp, double wl_min_m, double wl_max_m, double speed_mps,
                            std::mt19937_64& rng) {
  WaveField f;
  std::uniform_real_distribution<double> U(0, 1);
  for (int k = 0; k < count; ++k) {
    PlanarWave w;
    const double wl = wl_min_m + U(rng) * (wl_max_m - wl_min_m);
    const double dir = kTwoPi * U(rng), vdir = kTwoPi * U(rng);
    w.kx = std::cos(dir) / wl;
    w.ky = std::sin(dir) / wl;
    w.amp = amp * (0.5 + U(rng));
    w.phase = kTwoPi * U(rng);
    w.vx = speed_mps * std::cos(vdir);
    w.vy = speed_mps * std::sin(vdir);
    f.w_.push_back(w);
  }
  return f;
}

double WaveField::at(double e_m, double n_m, double t_s) const {
  double s = 0;
  for (const auto& w : w_) s += w.amp * std::sin(kTwoPi * (w.kx * (e_m - w.vx * t_s) + w.ky * (n_m - w.vy * t_s)) + w.phase);
  return s;
}

double iono_obliquity(double el_rad, double shell_h_m) {
  const double x = kEarthR_m * std::cos(el_rad) / (kEarthR_m + shell_h_m);
  return 1.0 / std::sqrt(1.0 - x * x);
}

void pierce_point_en(const gnss::Vec3& rx_enu_m, const gnss::AzEl& ae, double shell_h_m, double& e_m, double& n_m) {
  // Earth-centred angle between receiver and pierce point
  const double psi = gnss::kPi / 2 - ae.el_rad - std::asin(kEarthR_m / (kEarthR_m + shell_h_m) * std::cos(ae.el_rad));
  const double d = psi * kEarthR_m;
  e_m = rx_enu_m.x() + d * std::sin(ae.az_rad);
  n_m = rx_enu_m.y() + d * std::cos(ae.az_rad);
}

void step_clock(ClockState& c, const ClockOptions& o, double dt_s, std::mt19937_64& rng) {
  std::normal_distribution<double> N(0, 1);
  const double sq = std::sqrt(dt_s);
  c.drift_sps += o.drift_rw_sps_per_sqrt_s * sq * N(rng);
  c.bias_s += c.drift_sps * dt_s + o.bias_rw_s_per_sqrt_s * sq * N(rng);
  if (o.steering_time_constant_s > 0) {
    // steer frequency so that the bias decays: PI-like control on bias and drift
    const double a = dt_s / o.steering_time_constant_s;
    c.drift_sps -= a * (c.drift_sps + c.bias_s / o.steering_time_constant_s);
  }
}

double dll_sigma_m(double cn0_dbhz, double chip_m, bool boc, const NoiseOptions& n) {
  const double c = std::pow(10.0, cn0_dbhz / 10.0);
  const double D = boc ? n.correlator_spacing_chips / 3.0 : n.correlator_spacing_chips;
  const double T = n.pll_integration_s;
  const double v = n.dll_bandwidth_hz * D / (2 * c) * (1 + 2 / ((2 - D) * T * c));
  return chip_m * std::sqrt(v);
}

double pll_sigma_cyc(double cn0_dbhz, const NoiseOptions& n) {
  const double c = std::pow(10.0, cn0_dbhz / 10.0);
  return std::sqrt(n.pll_bandwidth_hz / c * (1 + 1 / (2 * n.pll_integration_s * c))) / kTwoPi;
}

double fll_sigma_hz(double cn0_dbhz, const NoiseOptions& n) {
  const double c = std::pow(10.0, cn0_dbhz / 10.0);
  const double T = n.fll_integration_s;
  return 1.0 / (kTwoPi * T) * std::sqrt(4 * n.fll_bandwidth_hz / c * (1 + 1 / (T * c)));
}

double rover_pcv_m(double el_rad, double pcv0_m) {
  const double x = 1.0 - std::sin(std::max(el_rad, 0.0));
  return pcv0_m * x * x;
}

double antenna_gain_db(double el_rad, double rolloff_db) {
  const double x = 1.0 - std::sin(std::max(el_rad, 0.0));
  return -rolloff_db * x * x;
}

}  // namespace ldrn::sim
