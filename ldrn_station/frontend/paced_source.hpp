#pragma once
// The station's publication pacing: common/source/paced_source.hpp (shared with the live rover),
// under the station's names.
#include "common/source/paced_source.hpp"

namespace ldrn::station {

using source::PacedSource;
using source::PacingOptions;
using source::PacingStats;

}  // namespace ldrn::station
