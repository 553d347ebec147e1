#pragma once
// Rover antenna phase-centre variation by elevation, calibrated against the reference antenna
// from open-sky double differences (DESIGN §4.6; the paper's calibration, after Mader 1999 but
// with double instead of single differences).
//
// Model: the post-fit carrier DD residual of a fixed epoch between satellite j and reference k is
//   r_jk = p(el_j) − p(el_k) + ε,
// where p is the rover antenna's elevation PCV relative to the reference antenna (metres, to be
// ADDED to the modelled range: the engine's rover antenna correction). p is piecewise linear on
// nodes el_0 < … < el_n = 90°, with p(90°) = 0 (the DD cannot see a constant). Least squares
// with a small second-difference smoothness penalty; below the first node p is held constant.
#include <map>
#include <vector>

#include "rover/rtk/engine.hpp"

namespace ldrn::rtk {

struct PcvCalibrationOptions {
  double node_step_deg = 5.0;
  double first_node_deg = 15.0;
  double smoothness_m = 0.002;      // prior σ of a second difference between nodes
  double max_residual_m = 0.05;     // residuals beyond this are outliers, ignored
  int min_residuals_per_node = 20;  // nodes with less support are reported but flagged
};

struct PcvTable {
  std::vector<double> el_deg;     // 0, node_step, …, 90
  std::vector<double> pcv_m;
  std::vector<int> support;       // residuals near each node
};

struct PcvCalibration {
  std::map<char, PcvTable> by_band;  // RINEX band digit → table
  size_t residuals_used = 0, residuals_rejected = 0;
  double rms_before_m = 0, rms_after_m = 0;  // residual RMS without / with the fitted p
};

// Residuals of a fixed epoch moved from its fixed position to the known (surveyed) rover
// position: r_known = r − h·(r_known_ecef − r_fixed_ecef). A calibration must use the known
// position, or the position absorbs the pattern's sin(el) part (a height offset).
std::vector<DdResidual> residuals_at(const EpochSolution& fixed_epoch, const gnss::Vec3& r_known_ecef_m);

PcvCalibration calibrate_pcv(const std::vector<DdResidual>& residuals, const PcvCalibrationOptions& opt = {});

}  // namespace ldrn::rtk
