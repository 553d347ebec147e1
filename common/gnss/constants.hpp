#pragma once
// Physical and system constants (IS-GPS-200, Galileo OS SIS ICD, WGS-84).
namespace ldrn::gnss {

inline constexpr double kSpeedOfLight_mps = 299792458.0;
inline constexpr double kPi = 3.1415926535897932;          // IS-GPS-200 uses this value
inline constexpr double kDegToRad = kPi / 180.0;
inline constexpr double kRadToDeg = 180.0 / kPi;

// WGS-84
inline constexpr double kWgs84A_m = 6378137.0;
inline constexpr double kWgs84F = 1.0 / 298.257223563;
inline constexpr double kOmegaEarth_radps = 7.2921151467e-5;  // IS-GPS-200 20.3.3.4.3
inline constexpr double kMuGps_m3ps2 = 3.986005e14;           // IS-GPS-200
inline constexpr double kMuGal_m3ps2 = 3.986004418e14;        // Galileo OS SIS ICD 5.1.1
inline constexpr double kRelF_spsqrtm = -4.442807633e-10;     // IS-GPS-200 20.3.3.3.3.1 (F)
inline constexpr double kRelFGal_spsqrtm = -4.442807309e-10;  // Galileo OS SIS ICD 5.1.4

// Carrier frequencies
inline constexpr double kFreqL1_hz = 1575.42e6;  // GPS L1, Galileo E1, SBAS L1
inline constexpr double kFreqL2_hz = 1227.60e6;  // GPS L2
inline constexpr double kFreqL5_hz = 1176.45e6;  // GPS L5, Galileo E5a, SBAS L5
inline constexpr double kFreqE5b_hz = 1207.14e6;
inline constexpr double kFreqE6_hz = 1278.75e6;
inline constexpr double kFreqE5_hz = 1191.795e6;

inline constexpr double kSecondsPerWeek = 604800.0;
inline constexpr long kSecondsPerWeekI = 604800;

}  // namespace ldrn::gnss
