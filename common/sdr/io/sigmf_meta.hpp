#pragma once
// SigMF 1.0 metadata (.sigmf-meta) reader: the fields a receiver needs.
//   global.core:datatype     ci8 | ci16_le | cf32_le
//   global.core:sample_rate  Hz, > 0
//   global.core:dataset      optional data file name (else <base>.sigmf-data beside the meta file)
//   captures[0].core:frequency  centre frequency, Hz (optional)
//   captures[0].core:datetime   ISO 8601 UTC of the first sample (optional)
//   global.ldrn:start_gpst_week / ldrn:start_gpst_tow_s: GPS time of sample 0, as
//     sim/ifgen (sigmf_meta_json) writes it (optional; both or neither)
// Every error names the meta file and the JSON field.
#include <optional>
#include <string>

#include "common/gnss/result.hpp"
#include "common/gnss/time.hpp"
#include "common/sdr/io/sample_format.hpp"

namespace ldrn::sdr::io {

struct SigmfMeta {
  std::string meta_path;
  std::string data_path;
  StreamFormat format;
  std::optional<double> center_frequency_hz;
  std::optional<std::string> datetime_utc;      // as written
  std::optional<gnss::GpsTime> start_gpst;      // from the ldrn:start_gpst_* keys
};

// Parses metadata text; meta_path names errors and locates the data file (not opened here).
gnss::Result<SigmfMeta> parse_sigmf_meta(const std::string& json_text, const std::string& meta_path);
// Reads and parses meta_path; the data file must exist.
gnss::Result<SigmfMeta> read_sigmf_meta(const std::string& meta_path);

// Parses "YYYY-MM-DDTHH:MM:SS[.fff]Z" (UTC) into GPS time; errors name `where`.
gnss::Result<gnss::GpsTime> gps_from_iso8601_utc(const std::string& text, const std::string& where);
// GPS time of sample 0: the ldrn:start_gpst_* keys, else core:datetime; else an Error.
gnss::Result<gnss::GpsTime> start_gpst_of(const SigmfMeta& meta);

}  // namespace ldrn::sdr::io
