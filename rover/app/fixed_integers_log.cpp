#include "rover/app/fixed_integers_log.hpp"

#include <fmt/format.h>

namespace ldrn::rover {

FixedIntegerLog::FixedIntegerLog(const std::string& path) : f_(std::fopen(path.c_str(), "w")) {
  if (!f_) {
    fmt::print(stderr, "warning: {}: cannot open for writing: no fixed-integer log\n", path);
    return;
  }
  std::fputs("gps_week,gps_tow_s,sat,ref,band,n_cyc\n", f_);
}

FixedIntegerLog::~FixedIntegerLog() {
  if (f_) std::fclose(f_);
}

void FixedIntegerLog::write(const rtk::EpochSolution& s) {
  if (!f_ || s.status != rtk::FixStatus::kFixed) return;
  for (const auto& r : s.diag.residuals)
    fmt::print(f_, "{},{:.3f},{},{},{},{}\n", s.time.week(), s.time.tow_s(), r.sat.to_string(), r.ref.to_string(),
               r.freq.band, r.n_fixed_cyc);
}

}  // namespace ldrn::rover
