#pragma once
// Error models of the observation simulator (pure functions and small seeded models).
//
// Ionosphere: true L1 slant delay = klobuchar_scale * Klobuchar(rx, az/el, t) + residual, the
// residual = obliquity(el) * sum_k A_k sin(2 pi (k_k . (x_ipp - v_k t)) + phi_k), a field of
// planar waves over the ionospheric pierce point (thin shell at shell_height_m, local ENU
// metres of the IPP about the site origin), wavelengths in [min, max], drift speed v.
// Obliquity = 1 / sqrt(1 - (R cos el / (R + h))^2). Delays scale by (f1/f)^2; code is delayed,
// phase advanced.
// Troposphere: Saastamoinen + Niell (common/nav atmosphere) times (1 + 0) plus a zenith wet
// residual field (planar waves over the receiver position) mapped by the Niell wet function.
// Receiver clock: bias b and drift d; d random walk (drift_rw per sqrt s), b += d dt + white
// phase noise; optional first-order steering b -> 0 with the time constant (a steered receiver).
// Thermal noise (Kaplan & Hegarty, 2nd ed., 8.5): with c = 10^(C/N0 / 10),
//   DLL (early-late, spacing D chips): sigma_chips = sqrt(B_L D / (2 c) (1 + 2 / ((2 - D) T c)))
//     (BOC(1,1) Galileo E1: the same with D/3 as a stand-in for its sharper peak)
//   PLL: sigma_rad = sqrt(B_P / c (1 + 1 / (2 T c)))
//   FLL: sigma_hz = 1 / (2 pi T) sqrt(4 B_F / c (1 + 1 / (T c)))
#include <random>
#include <vector>

#include "common/gnss/frames.hpp"
#include "common/gnss/time.hpp"
#include "sim/scenario/scenario.hpp"

namespace ldrn::sim {

struct PlanarWave {
  double kx = 0, ky = 0;   // cycles per metre (east, north)
  double amp = 0, phase = 0;
  double vx = 0, vy = 0;   // m/s
};

class WaveField {
 public:
  WaveField() = default;
  static WaveField random(int count, double amp, double wl_min_m, double wl_max_m, double speed_mps, std::mt19937_64& rng);
  double at(double e_m, double n_m, double t_s) const;

 private:
  std::vector<PlanarWave> w_;
};

// Pierce point (local ENU east/north metres about the origin) of the line of sight from a receiver
// at local ENU rx (metres) with azimuth/elevation ae, shell height h.
void pierce_point_en(const gnss::Vec3& rx_enu_m, const gnss::AzEl& ae, double shell_h_m, double& e_m, double& n_m);
double iono_obliquity(double el_rad, double shell_h_m);

struct ClockState {
  double bias_s = 0, drift_sps = 0;
};
// Advance a receiver clock by dt with the model of opt.
void step_clock(ClockState& c, const ClockOptions& opt, double dt_s, std::mt19937_64& rng);

double dll_sigma_m(double cn0_dbhz, double chip_m, bool boc, const NoiseOptions& n);
double pll_sigma_cyc(double cn0_dbhz, const NoiseOptions& n);
double fll_sigma_hz(double cn0_dbhz, const NoiseOptions& n);

// Rover patch PCV by elevation: pcv_0 * (1 - sin el)^2 [m] (0 at zenith, pcv_0 at the horizon).
double rover_pcv_m(double el_rad, double pcv0_m);
// Antenna gain relative to zenith, dB: -rolloff * (1 - sin el)^2.
double antenna_gain_db(double el_rad, double rolloff_db);

}  // namespace ldrn::sim
