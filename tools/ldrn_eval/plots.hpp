#pragma once
// ldrn_eval figures, drawn by gnuplot (terminal "png") from .dat files written into the
// output directory next to the PNGs and the generated plots.gp script:
//   error_cdf.png           CDF of fixed-epoch horizontal and vertical errors, all solutions
//   gap_cdf.png             CDF of availability-gap lengths (s), all solutions with gaps
//   error_time_<k>_<label>.png   3D error vs time, points coloured by epoch state
#include <string>
#include <vector>

#include "common/gnss/result.hpp"
#include "tools/ldrn_eval/report.hpp"

namespace ldrn::eval {

bool gnuplot_available();
// Errors: directory cannot be created, a file cannot be written, gnuplot fails.
gnss::Status write_plots(const std::string& dir, const std::vector<ScoredSolution>& rows);

}  // namespace ldrn::eval
