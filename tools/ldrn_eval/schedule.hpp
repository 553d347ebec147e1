#pragma once
// The epoch schedule for scoring: the time tags of a RINEX observation file (the rover's
// schedule), read with ldrn::rinex::ObsReader (flag 0/1 epochs, GPST).
#include <cstddef>
#include <string>
#include <vector>

#include "common/gnss/result.hpp"
#include "common/gnss/time.hpp"

namespace ldrn::eval {

struct Schedule {
  std::vector<gnss::GpsTime> epochs;
  std::size_t skipped_epochs = 0;    // malformed epochs the reader dropped
  std::vector<gnss::Error> errors;   // their locations (first few)
};

// Errors: file missing, not RINEX observations, fatal read error, no epochs.
gnss::Result<Schedule> read_schedule(const std::string& rinex_obs_path);

}  // namespace ldrn::eval
