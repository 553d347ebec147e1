// Troposphere: Saastamoinen (1972) zenith delays with a standard atmosphere, Niell (1996)
// mapping functions. Ionosphere: GPS broadcast Klobuchar model (IS-GPS-200 20.3.3.5.2.5).
#include "common/nav/atmosphere.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "common/gnss/constants.hpp"

namespace ldrn::nav {

using gnss::kPi;

namespace {

// Heights outside this range are clamped (the standard atmosphere formula is undefined above
// ~44 km; the troposphere is negligible above 20 km).
constexpr double kMinHeight_m = -500.0;
constexpr double kMaxHeight_m = 20000.0;

// Niell (1996) Table 3: latitudes 15, 30, 45, 60, 75 degrees.
struct Abc {
  double a, b, c;
};
constexpr std::array<Abc, 5> kHydroAvg{{{1.2769934e-3, 2.9153695e-3, 62.610505e-3},
                                        {1.2683230e-3, 2.9152299e-3, 62.837393e-3},
                                        {1.2465397e-3, 2.9288445e-3, 63.721774e-3},
                                        {1.2196049e-3, 2.9022565e-3, 63.824265e-3},
                                        {1.2045996e-3, 2.9024912e-3, 64.258455e-3}}};
constexpr std::array<Abc, 5> kHydroAmp{{{0.0, 0.0, 0.0},
                                        {1.2709626e-5, 2.1414979e-5, 9.0128400e-5},
                                        {2.6523662e-5, 3.0160779e-5, 4.3497037e-5},
                                        {3.4000452e-5, 7.2562722e-5, 84.795348e-5},
                                        {4.1202191e-5, 11.723375e-5, 170.37206e-5}}};
constexpr std::array<Abc, 5> kWet{{{5.8021897e-4, 1.4275268e-3, 4.3472961e-2},
                                   {5.6794847e-4, 1.5138625e-3, 4.6729510e-2},
                                   {5.8118019e-4, 1.4572752e-3, 4.3908931e-2},
                                   {5.9727542e-4, 1.5007428e-3, 4.4626982e-2},
                                   {6.1641693e-4, 1.7599082e-3, 5.4736038e-2}}};
constexpr Abc kHeightCorr{2.53e-5, 5.49e-3, 1.14e-3};

// Linear interpolation in |latitude| (degrees), constant outside [15, 75].
Abc interp(const std::array<Abc, 5>& t, double abs_lat_deg) {
  if (abs_lat_deg <= 15.0) return t[0];
  if (abs_lat_deg >= 75.0) return t[4];
  const double x = (abs_lat_deg - 15.0) / 15.0;
  const auto i = static_cast<size_t>(x);
  const double f = x - static_cast<double>(i);
  return {t[i].a + f * (t[i + 1].a - t[i].a), t[i].b + f * (t[i + 1].b - t[i].b),
          t[i].c + f * (t[i + 1].c - t[i].c)};
}

// Marini continued fraction, normalised to 1 at zenith.
double marini(double sin_el, const Abc& k) {
  const double top = 1.0 + k.a / (1.0 + k.b / (1.0 + k.c));
  return top / (sin_el + k.a / (sin_el + k.b / (sin_el + k.c)));
}

double day_of_year(const gnss::GpsTime& t) {
  const gnss::CalendarTime c = t.to_calendar();
  const int64_t d0 = gnss::days_from_civil(c.year, 1, 1);
  const int64_t d = gnss::days_from_civil(c.year, c.month, c.day);
  return static_cast<double>(d - d0 + 1) + (c.hour * 3600.0 + c.minute * 60.0 + c.second) / 86400.0;
}

}  // namespace

double saastamoinen_zenith_m(const gnss::Geodetic& rx, double rel_humidity, double* zhd_m) {
  const double h = std::clamp(rx.h_m, kMinHeight_m, kMaxHeight_m);
  const double humidity = std::clamp(rel_humidity, 0.0, 1.0);
  // Standard atmosphere: 1013.25 hPa, 15 C at sea level, lapse rate 6.5 K/km.
  const double p_hpa = 1013.25 * std::pow(1.0 - 2.2557e-5 * h, 5.2568);
  const double t_k = 288.15 - 6.5e-3 * h;
  // Water vapour partial pressure from the saturation pressure (Magnus form, hPa).
  const double t_c = t_k - 273.15;
  const double e_hpa = humidity * 6.1078 * std::exp(17.27 * t_c / (t_c + 237.3));
  const double denom = 1.0 - 0.00266 * std::cos(2.0 * rx.lat_rad) - 0.00028 * h * 1e-3;
  const double zhd = 0.0022768 * p_hpa / denom;
  const double zwd = 0.002277 * (1255.0 / t_k + 0.05) * e_hpa;
  if (zhd_m != nullptr) *zhd_m = zhd;
  return zhd + zwd;
}

NiellMapping niell_mapping(const gnss::Geodetic& rx, double el_rad, double doy) {
  const double el = std::clamp(el_rad, 0.0, kPi / 2);
  const double sin_el = std::sin(el);
  const double lat_deg = rx.lat_rad * gnss::kRadToDeg;
  const double abs_lat = std::abs(lat_deg);
  // Seasonal term, phase DOY 28; southern hemisphere shifted by half a year.
  const double doy_shift = lat_deg < 0.0 ? doy + 365.25 / 2.0 : doy;
  const double cos_season = std::cos(2.0 * kPi * (doy_shift - 28.0) / 365.25);
  const Abc avg = interp(kHydroAvg, abs_lat), amp = interp(kHydroAmp, abs_lat);
  const Abc hyd{avg.a - amp.a * cos_season, avg.b - amp.b * cos_season, avg.c - amp.c * cos_season};
  const double h_km = std::clamp(rx.h_m, kMinHeight_m, kMaxHeight_m) * 1e-3;
  NiellMapping m;
  m.hydro = marini(sin_el, hyd) + (1.0 / std::max(sin_el, 1e-3) - marini(sin_el, kHeightCorr)) * h_km;
  m.wet = marini(sin_el, interp(kWet, abs_lat));
  return m;
}

double troposphere_delay_m(const gnss::Geodetic& rx, double el_rad, const gnss::GpsTime& t,
                           double rel_humidity) {
  double zhd = 0.0;
  const double ztd = saastamoinen_zenith_m(rx, rel_humidity, &zhd);
  const NiellMapping m = niell_mapping(rx, el_rad, day_of_year(t));
  return zhd * m.hydro + (ztd - zhd) * m.wet;
}

double klobuchar_delay_m(const KlobucharCoeffs& k, const gnss::Geodetic& rx, const gnss::AzEl& ae,
                         const gnss::GpsTime& t) {
  // Angles in semicircles as in the ICD.
  const double el_sc = std::max(ae.el_rad, 0.0) / kPi;
  const double lat_u = rx.lat_rad / kPi, lon_u = rx.lon_rad / kPi;
  const double psi = 0.0137 / (el_sc + 0.11) - 0.022;  // Earth-centred angle
  const double lat_i = std::clamp(lat_u + psi * std::cos(ae.az_rad), -0.416, 0.416);
  const double lon_i = lon_u + psi * std::sin(ae.az_rad) / std::cos(lat_i * kPi);
  const double lat_m = lat_i + 0.064 * std::cos((lon_i - 1.617) * kPi);  // geomagnetic
  double t_local = 4.32e4 * lon_i + t.tow_s();
  t_local = std::fmod(t_local, 86400.0);
  if (t_local < 0.0) t_local += 86400.0;
  const double f = 1.0 + 16.0 * std::pow(0.53 - el_sc, 3);  // obliquity
  double amp = 0.0, per = 0.0, lm_n = 1.0;
  for (int i = 0; i < 4; ++i) {
    amp += k.alpha[i] * lm_n;
    per += k.beta[i] * lm_n;
    lm_n *= lat_m;
  }
  amp = std::max(amp, 0.0);
  per = std::max(per, 72000.0);
  const double x = 2.0 * kPi * (t_local - 50400.0) / per;
  double delay_s = 5e-9;
  if (std::abs(x) < 1.57) delay_s += amp * (1.0 - x * x / 2.0 + x * x * x * x / 24.0);
  return gnss::kSpeedOfLight_mps * f * delay_s;
}

}  // namespace ldrn::nav
