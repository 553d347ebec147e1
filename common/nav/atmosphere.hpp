#pragma once
// Atmospheric delay models (pure functions). Angles in radians, delays in metres.
#include "common/gnss/frames.hpp"
#include "common/gnss/time.hpp"
#include "common/nav/ephemeris.hpp"

namespace ldrn::nav {

// Slant troposphere delay: Saastamoinen zenith hydrostatic + wet delay with the standard
// atmosphere, each mapped to elevation el by the Niell (1996) mapping function of the day of
// year of t. Elevations below 0 are treated as 0; heights are clamped to [-500, 20000] m.
double troposphere_delay_m(const gnss::Geodetic& rx, double el_rad, const gnss::GpsTime& t,
                           double rel_humidity = 0.7);
// Saastamoinen (1972) zenith total delay, metres. Standard atmosphere: P = 1013.25 hPa
// (1 - 2.2557e-5 h)^5.2568, T = 288.15 K - 6.5e-3 h, water vapour pressure
// rel_humidity * e_sat(T) (Magnus). ZHD = 0.0022768 P / (1 - 0.00266 cos 2 lat - 0.00028 h_km),
// ZWD = 0.002277 (1255/T + 0.05) e. The hydrostatic part is returned in *zhd_m if given.
double saastamoinen_zenith_m(const gnss::Geodetic& rx, double rel_humidity, double* zhd_m = nullptr);
// Niell (1996) hydrostatic (seasonal, with height correction) and wet mapping functions.
struct NiellMapping { double hydro = 1.0, wet = 1.0; };
NiellMapping niell_mapping(const gnss::Geodetic& rx, double el_rad, double day_of_year);

// Klobuchar L1 ionospheric delay, metres (IS-GPS-200 20.3.3.5.2.5), at GPS time t for the line
// of sight ae from rx. Scale by (f1/f)^2 for other frequencies. Coefficients are in the ICD
// units (alpha: s, s/sc, s/sc^2, s/sc^3; beta: s, s/sc, ...).
double klobuchar_delay_m(const KlobucharCoeffs& k, const gnss::Geodetic& rx, const gnss::AzEl& ae,
                         const gnss::GpsTime& t);

}  // namespace ldrn::nav
