#pragma once
// The receiver calibration of the observation-level simulator: what the IF receiver
// (common/sdr, `ldrn_receiver`) was measured to do on a scenario, per signal family and wipeoff
// mode, so that `ldrn_sim run` plays that receiver instead of a perfect one (issue 10).
//
// One file (TOML, format_version 1; the committed default is
// sim/data/receiver_calibration_urban-core-drive.toml, its header says how it was made) holds one
// [[row]] per (family, wipeoff, carrier, l2c) — the receiver switches of the paper's Table 1:
//   * re-acquisition after a blockage ends: the delay from the signal's return (line of sight or
//     reflected, C/N0 >= the track threshold) to the first epoch with a pseudorange, as quantiles
//     (Kaplan-Meier over right-censored events: a signal that went away again before the receiver
//     had it is a censored event); `reacq_tail_share` of the events are beyond the largest
//     observed time `reacq_horizon_s` (drawn there as horizon (1 + E), E ~ Exp(1): an
//     extrapolation, said so in the file);
//   * the share of returns the receiver coasted through (still tracking when the signal came
//     back) by blockage length: those output at once (a new lock), the others after the delay;
//   * the half-cycle-unresolved time after the first pseudorange (RINEX LLI bit 1 set, the Costas
//     loop's polarity not yet known; 0 for pilot-tracked families), quantiles;
//   * code and phase noise against C/N0: sigma^2 = a / c + b / c^2, c = 10^(C/N0 / 10) Hz (the
//     shape of the thermal-noise formulas: a ~ loop bandwidth, b ~ squaring loss / (2 T)),
//     fitted by weighted least squares on C/N0 bins of robust (1.4826 MAD) sigmas, for the
//     row's coherent integration time integration_s;
//   * unflagged cycle slips per second of phase tracking, by C/N0 bin, and the share of them that
//     are half cycles;
//   * the delay from an unflagged slip to the receiver's flag of it later in the same arc (a loss
//     of lock, LLI bit 0, at a later epoch with no gap: the channel's half-cycle check, telemetry's
//     polarity), Kaplan-Meier over the slips (censored at the end of their arc), as quantiles of the
//     flagged part and the share never flagged within the largest observed time (optional keys:
//     a file without them is a receiver that never flags a slip, the behaviour before them).
// A row may carry `site = "station"`: measured on the static reference stations alone (open sky,
// no motion). The simulator's stations take such a row where there is one for their mode, else the
// row without a site (measured on the rover, or pooled), which is also what the rover takes: the
// moving rover's re-acquisitions, Costas aliases and slips are not a static station's.
// Rows marked source = "theory" are derived from a measured row of the same family (e.g. data
// wipeoff before the rover's wipeoff exists): see derive_wipeoff_row.
//
// Parse errors are "file:line:row[i].key: why" (common/config Table).
#include <optional>
#include <string>
#include <vector>

#include "common/gnss/result.hpp"
#include "sim/scenario/scenario.hpp"

namespace ldrn::sim {

enum class CalibrationSource { kMeasured, kTheory };  // WipeoffMode: sim/scenario/scenario.hpp
std::string to_string(CalibrationSource s);
// Where a row was measured (key `site`, absent: any): kStation = on the static stations alone.
enum class CalibrationSite { kAny, kStation };
std::string to_string(CalibrationSite s);

// A distribution as quantiles at equally spaced probabilities p_k = k / (n - 1), non-decreasing,
// n >= 2. at(u) is the inverse CDF, linear between the quantiles (u in [0, 1]).
struct QuantileTable {
  std::vector<double> q;
  double at(double u) const;
  double cdf(double x) const;  // the inverse of at (piecewise linear), 0 below q[0], 1 above q[n-1]
};

// sigma(C/N0) = sqrt(a / c + b / c^2), c = 10^(C/N0 / 10) Hz; a in unit^2 Hz, b in unit^2 Hz^2.
struct NoiseFit {
  double a = 0, b = 0;
  double sigma(double cn0_dbhz) const;
};

// Unflagged slips in [cn0_lo_dbhz, cn0_hi_dbhz): count over exposure_s of tracked phase.
struct SlipBin {
  double cn0_lo_dbhz = 0, cn0_hi_dbhz = 0;
  double exposure_s = 0;
  double slips = 0;  // a count when measured; an expected count in theory rows
  double rate_per_s() const { return exposure_s > 0 ? slips / exposure_s : 0.0; }
};

struct FamilyCalibration {
  SignalKind family = SignalKind::kGpsL1CA;
  WipeoffMode wipeoff = WipeoffMode::kNone;
  // The receiver's carrier loop and L2C components the row was measured with (keys `carrier`, `l2c`;
  // absent in the file: scalar_fixed, cm_cl, the station channel). `l2c` is part of the key of
  // gps_l2c rows only (the other families are tracked alike either way).
  CarrierTracking carrier = CarrierTracking::kScalarFixed;
  L2cTracking l2c = L2cTracking::kJoint;
  CalibrationSource source = CalibrationSource::kMeasured;
  CalibrationSite site = CalibrationSite::kAny;  // part of the key
  std::string note;                  // how the row was made (theory rows: what was assumed)
  double integration_s = 0.01;       // coherent integration of the tracking loops
  // re-acquisition after a blockage
  int reacq_events = 0, reacq_censored = 0;
  QuantileTable code_lock_delay_s;   // conditional on lock before reacq_horizon_s
  double reacq_tail_share = 0;       // beyond the horizon (Kaplan-Meier survival at it)
  double reacq_horizon_s = 0;
  QuantileTable half_cycle_s;        // LLI bit 1 after the first pseudorange (0 = never set)
  // The receiver still tracking when the signal returns (it coasted through the blockage), by
  // blockage length [coast_blocked_lo_s, coast_blocked_hi_s): the share of returns, from coast_events.
  std::vector<double> coast_blocked_lo_s, coast_blocked_hi_s, coast_share;
  std::vector<int> coast_events;
  double coast_share_at(double blocked_s) const;
  QuantileTable full_cycle_lock_delay_s;  // signal return -> first phase without LLI bit 1 (reporting)
  // noise
  int noise_samples = 0;
  double noise_cn0_min_dbhz = 0, noise_cn0_max_dbhz = 0;  // range of the fitted bins
  NoiseFit code_m, phase_cyc;
  // slips
  std::vector<SlipBin> slips;
  double half_cycle_slip_share = 0;
  // The receiver's later flag of an unflagged slip (keys slip_flag_*; absent: never flagged).
  QuantileTable slip_flag_delay_s;   // slip epoch -> first flagged epoch, conditional on a flag; empty: none measured
  double slip_flag_tail_share = 1;   // never flagged within the largest observed time (KM survival there)
  int slip_flag_events = 0, slip_flag_censored = 0;
  // The slip rate at a C/N0: the bin's; below the lowest bin the lowest's, above the highest the
  // highest's.
  double slip_rate_per_s(double cn0_dbhz) const;
};

struct ReceiverCalibration {
  int format_version = 1;
  std::string scenario, receiver, made_with;
  std::vector<FamilyCalibration> rows;
  const FamilyCalibration* find(SignalKind f, WipeoffMode w) const;  // carrier scalar_fixed, l2c cm_cl
  // The row of family f for the receiver mode m (m.l2c matters for gps_l2c only) at `site`: the
  // row of that site if there is one, else the row without a site; nullptr if neither.
  const FamilyCalibration* find(SignalKind f, const ReceiverMode& m, CalibrationSite site = CalibrationSite::kAny) const;
};

// Reads a calibration; errors name file:line:key. Checks: format_version 1, quantiles
// non-decreasing and >= 0, shares in [0, 1], one row per (family, wipeoff, carrier, l2c, site).
gnss::Result<ReceiverCalibration> parse_receiver_calibration(const std::string& text, const std::string& name);
gnss::Result<ReceiverCalibration> load_receiver_calibration(const std::string& path);
// The file: `header` (lines, written as '# ' comments: how it was made, units), then the keys.
// parse(format(c)) == c up to the printed precision.
std::string format_receiver_calibration(const ReceiverCalibration& c, const std::vector<std::string>& header);

// A row for data wipeoff derived from the measured no-wipeoff row of the same family by the
// thermal-noise formulas (common/sdr/tracking/thermal_noise.hpp; Kaplan & Hegarty 3rd ed. 8.40,
// 8.52): with the symbols wiped off the carrier loop is a pure PLL, so the Costas squaring-loss
// term b of the phase goes (phase b = 0, a unchanged); the code b term scales with the coherent
// integration, b * integration_s(measured) / integration_wipeoff_s; the half-cycle time is 0 (the
// wiped symbols fix the polarity), full-cycle lock = code lock (acquisition is unchanged); slip
// rate at a C/N0 = the measured rate at the C/N0 where the measured phase sigma equals the derived
// one (equal jitter, equal slips). Pilot-tracked families (gal_e1, gps_l2c) keep their phase
// model and half-cycle time (the carrier is on the pilot either way); only the code b scales.
bool pilot_tracked(SignalKind f);
FamilyCalibration derive_wipeoff_row(const FamilyCalibration& measured, double integration_wipeoff_s);

}  // namespace ldrn::sim
