#pragma once
// Builds the RTK engine's antenna models from files: the reference (base) antenna pattern from
// ANTEX by its RINEX antenna type, the rover's elevation-dependent PCV from a CSV table.
#include <memory>
#include <string>
#include <vector>

#include "common/gnss/result.hpp"
#include "rover/rtk/double_difference.hpp"

namespace ldrn::rover {

struct AntennaSetup {
  rtk::AntennaModels models;
  std::vector<std::string> notes;  // what was found and applied, for the log
};

// base_antenna_type: the RINEX "ANT # / TYPE" field of the base file (20 columns incl. radome),
// overridden by opt.base_antenna_type when set. Missing files are errors; an antenna type absent
// from the ANTEX file is a note (no base correction), not an error.
gnss::Result<AntennaSetup> load_antenna_models(const rtk::RtkOptions& opt, const std::string& base_antenna_type);

}  // namespace ldrn::rover
