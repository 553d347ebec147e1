#pragma once
// The DDS Solution message of an epoch (the rover's one output path, rover/output, ends here for
// the network): the same reported position as the .pos record (the marker, see
// rover/output/solution_output.hpp), the engine's velocity and covariance (symmetrised), its
// float test statistic and ratio (non-finite values sent as 0; the ratio capped at 1e6).
#include <string>

#include "proto/messages.hpp"
#include "rover/rtk/engine.hpp"

namespace ldrn::rover {

proto::FixKind fix_kind(rtk::FixStatus s);
// reported_r_ecef_m: rover::reported_position(s, delta) (the .pos record's position).
// reference_station: "" when the epoch used no base.
proto::SolutionMsg solution_msg(const rtk::EpochSolution& s, const gnss::Vec3& reported_r_ecef_m,
                                const std::string& rover_id, const std::string& reference_station);

}  // namespace ldrn::rover
