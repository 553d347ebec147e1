#pragma once
// <pos>.fixed_dd.csv: the DD integers the engine fixed, one row per double difference of every
// fixed epoch, for scoring fixes by the true integers on simulator output (ldrn_eval
// --fixed-integers with the simulator's ambiguities.csv):
//   gps_week,gps_tow_s,sat,ref,band,n_cyc
// sat/ref "G05" (the DD is sat − ref, rover − base), band the carrier band digit ('1', '2', ...),
// n_cyc the integer (rtk::DdResidual::n_fixed_cyc). A file that cannot be opened is reported
// once on stderr and nothing is written (the solution itself is unaffected).
#include <cstdio>
#include <string>

#include "rover/rtk/engine.hpp"

namespace ldrn::rover {

class FixedIntegerLog {
 public:
  explicit FixedIntegerLog(const std::string& path);
  ~FixedIntegerLog();
  FixedIntegerLog(const FixedIntegerLog&) = delete;
  FixedIntegerLog& operator=(const FixedIntegerLog&) = delete;
  void write(const rtk::EpochSolution& s);  // rows for a fixed epoch, nothing otherwise

 private:
  std::FILE* f_ = nullptr;
};

}  // namespace ldrn::rover
