#pragma once
// The station's observation-source seam: the interface shared with the rover,
// common/source/observation_source.hpp (contract there), under the station's names.
#include "common/source/observation_source.hpp"

namespace ldrn::station {

using source::DueSymbols;
using source::NavigationUpdate;
using source::ObservationSource;
using source::SourceEpoch;
using source::SourceMetadata;
using source::SymbolSink;

}  // namespace ldrn::station
