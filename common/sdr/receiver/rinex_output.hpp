#pragma once
// A software receiver's RINEX 3.04 observation file (ldrn_receiver --rinex, the live rover's
// <out>.obs): header (program, marker, receiver "LDRN SDR", antenna, approximate position when
// known, interval, first observation, C/L/D/S of every requested signal so files of one
// configuration share a header) and the epochs (rinex::write_obs sets LLI and signal strength).
// Fails only when the file cannot be written.
#include <optional>
#include <string>
#include <vector>

#include "common/gnss/frames.hpp"
#include "common/gnss/observation.hpp"
#include "common/gnss/result.hpp"

namespace ldrn::sdr {

struct ReceiverRinexHeader {
  std::string program = "ldrn_receiver";
  std::string marker;
  std::string antenna_type = "UNKNOWN";
  std::optional<gnss::Vec3> position_ecef_m;  // APPROX POSITION XYZ (none: not written)
  std::vector<gnss::Signal> signals;          // the receiver's requested signals
  double interval_s = 0.2;
};

gnss::Status write_receiver_rinex(const std::string& path, const ReceiverRinexHeader& h,
                                  const std::vector<gnss::ObsEpoch>& epochs);

}  // namespace ldrn::sdr
