#pragma once
// Readers of the integer-check inputs (common/metrics/integer_check.hpp):
//  * the simulator's ambiguities.csv: receiver,gps_week,gps_tow_s,sat,signal,ambiguity_cyc,path
//    (signal "1C": its band digit is used; path los|reflected);
//  * the rover's <pos>.fixed_dd.csv: gps_week,gps_tow_s,sat,ref,band,n_cyc.
// Both are machine-written: the header must match and any bad row is an error (file:line:field).
#include <string>
#include <vector>

#include "common/gnss/result.hpp"
#include "common/metrics/integer_check.hpp"

namespace ldrn::eval {

gnss::Result<std::vector<metrics::LockRow>> read_ambiguities(const std::string& path);
gnss::Result<std::vector<metrics::FixedDdRow>> read_fixed_integers(const std::string& path);

}  // namespace ldrn::eval
