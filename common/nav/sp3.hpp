#pragma once
// Minimal SP3-c/d precise orbit reader: satellite positions (km in the file, metres here) and
// clocks (microseconds in the file, seconds here) per epoch. Epochs are taken in the file's
// time system when it is GPS or GAL (treated as GPST), or "ccc" (unspecified, GPST assumed).
// Absent values (position 0,0,0; clock >= 999999) are std::nullopt / skipped.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/gnss/frames.hpp"
#include "common/gnss/ids.hpp"
#include "common/gnss/result.hpp"
#include "common/gnss/time.hpp"

namespace ldrn::nav {

struct Sp3Sat {
  gnss::SatId sat;
  gnss::Vec3 r_ecef_m{0, 0, 0};
  std::optional<double> clock_s;
};

struct Sp3Epoch {
  gnss::GpsTime time;
  std::vector<Sp3Sat> sats;
  const Sp3Sat* find(const gnss::SatId& id) const {
    for (const auto& s : sats)
      if (s.sat == id) return &s;
    return nullptr;
  }
};

struct Sp3File {
  std::vector<Sp3Epoch> epochs;
};

gnss::Result<Sp3File> read_sp3(const std::string& path);
gnss::Result<Sp3File> read_sp3_string(std::string_view text, const std::string& name = "<string>");

}  // namespace ldrn::nav
