#pragma once
#include <random>

#include "common/gnss/constants.hpp"
#include "common/nav/ephemeris.hpp"

namespace ldrn::nav::codecs::testing {
// A plausible GPS/Galileo ephemeris with values on the LNAV/I/NAV grids (random within ranges).
inline KeplerEph random_eph(std::mt19937_64& rng, gnss::System sys = gnss::System::Gps, int prn = 5) {
  std::uniform_real_distribution<double> u(-1, 1);
  auto grid = [](double x, double scale) { return std::round(x / scale) * scale; };
  const double pi = gnss::kPi;
  KeplerEph e;
  e.sat = {sys, prn};
  e.week = 2270;
  const double toe = 7200.0 * 10;
  e.toe = gnss::GpsTime::from_week_tow(e.week, toe);
  e.toc = e.toe;
  e.iode = 77;
  e.iodc = 77 + 256;
  e.af0_s = grid(1e-4 * u(rng), std::ldexp(1.0, -34));
  e.af1_sps = grid(1e-11 * u(rng), std::ldexp(1.0, -46));
  e.af2_sps2 = 0;
  e.sqrt_a_sqrtm = grid(5153.6 + u(rng), std::ldexp(1.0, -19));
  e.e = grid(0.01 + 0.005 * u(rng), std::ldexp(1.0, -33));
  e.i0_rad = grid(0.3 + 0.01 * u(rng), std::ldexp(1.0, -31)) * pi;
  e.omega0_rad = grid(u(rng), std::ldexp(1.0, -31)) * pi;
  e.omega_rad = grid(u(rng), std::ldexp(1.0, -31)) * pi;
  e.m0_rad = grid(u(rng), std::ldexp(1.0, -31)) * pi;
  e.delta_n_radps = grid(1.5e-9 * u(rng), std::ldexp(1.0, -43)) * pi;
  e.omega_dot_radps = grid(-2.6e-9 + 1e-10 * u(rng), std::ldexp(1.0, -43)) * pi;
  e.idot_radps = grid(1e-10 * u(rng), std::ldexp(1.0, -43)) * pi;
  e.cuc_rad = grid(1e-6 * u(rng), std::ldexp(1.0, -29));
  e.cus_rad = grid(1e-5 * u(rng), std::ldexp(1.0, -29));
  e.cic_rad = grid(1e-7 * u(rng), std::ldexp(1.0, -29));
  e.cis_rad = grid(1e-7 * u(rng), std::ldexp(1.0, -29));
  e.crc_m = grid(200 * u(rng), std::ldexp(1.0, -5));
  e.crs_m = grid(100 * u(rng), std::ldexp(1.0, -5));
  e.tgd_s = grid(5e-9 * u(rng), std::ldexp(1.0, -32));
  e.accuracy_m = 2.0;
  return e;
}
}  // namespace ldrn::nav::codecs::testing
