#pragma once
// Atmospheric delay models (pure functions).
#include "common/gnss/frames.hpp"
#include "common/gnss/time.hpp"
#include "common/nav/ephemeris.hpp"

namespace ldrn::nav {

// Saastamoinen zenith hydrostatic + wet delay with standard atmosphere (humidity 0.7 default),
// mapped to elevation el by the Niell mapping function (hydrostatic and wet, day of year).
double troposphere_delay_m(const gnss::Geodetic& rx, double el_rad, const gnss::GpsTime& t,
                           double rel_humidity = 0.7);
double saastamoinen_zenith_m(const gnss::Geodetic& rx, double rel_humidity, double* zhd_m = nullptr);
struct NiellMapping { double hydro = 1.0, wet = 1.0; };
NiellMapping niell_mapping(const gnss::Geodetic& rx, double el_rad, double day_of_year);

// Klobuchar L1 ionospheric delay, metres (IS-GPS-200 20.3.3.5.2.5). Scale by (f1/f)^2 for other
// frequencies.
double klobuchar_delay_m(const KlobucharCoeffs& k, const gnss::Geodetic& rx, const gnss::AzEl& ae,
                         const gnss::GpsTime& t);

}  // namespace ldrn::nav
