#pragma once
// `ldrn_server export`: one station's archived epochs in a GPST time window as a RINEX 3.04
// observation file (common/rinex/obs.hpp writer: F14.3 values, LLI on phases, SSI from C/N0).
//
// Header: MARKER NAME = the station id, APPROX POSITION XYZ = its ARP, REC # / TYPE and
// ANT # / TYPE from the stations table (a station without a stations row gets no position);
// SYS / # / OBS TYPES lists, per system, the C/L/D/S codes of every signal present in the window
// (a first pass over it), so every epoch is written with the same columns. Epochs are written
// in chunks of chunk_epochs (memory stays bounded for a long window). Values are the archive's
// (obs_codec.hpp resolutions; all finer than or equal to RINEX's F14.3).
#include <cstdint>
#include <string>

#include "common/gnss/result.hpp"
#include "ldrn_server/archive/archive.hpp"

namespace ldrn::server {

struct ExportOptions {
  std::string station;
  int64_t from_gps_ns = 0, to_gps_ns = 0;  // inclusive
  std::string out_path;
  size_t chunk_epochs = 2000;
};

struct ExportReport {
  int64_t epochs = 0, signals = 0;
};

// Errors: no epoch of the station in the window, a record that does not decode, the file cannot
// be written.
gnss::Result<ExportReport> export_rinex(const Archive& ar, const ExportOptions& opt);

}  // namespace ldrn::server
