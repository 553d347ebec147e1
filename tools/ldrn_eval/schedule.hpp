#pragma once
// The epoch schedule for scoring: the time tags of a RINEX observation file (the rover's
// schedule), read with ldrn::rinex::ObsReader (flag 0/1 epochs, GPST). Epochs the reader drops
// as malformed stay in the schedule (the rover had to solve them): with their time when their
// epoch line parsed, as untimed epochs otherwise (metrics::EpochSchedule).
#include <cstddef>
#include <string>
#include <vector>

#include "common/gnss/result.hpp"
#include "common/gnss/time.hpp"
#include "common/metrics/scorer.hpp"

namespace ldrn::eval {

struct Schedule {
  metrics::EpochSchedule epochs;
  std::size_t skipped_epochs = 0;    // malformed epochs the reader dropped (timed + untimed)
  std::vector<gnss::Error> errors;   // their locations (first few)
};

// Errors: file missing, not RINEX observations, fatal read error, no epochs at all.
gnss::Result<Schedule> read_schedule(const std::string& rinex_obs_path);

}  // namespace ldrn::eval
