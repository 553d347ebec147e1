#pragma once
// The live rover's RINEX observation source (common/source/observation_source.hpp): the rover's
// own observations from a RINEX file and its navigation files, unpaced. Every epoch is due when
// it is read; the rover plays them on its clock aligned to the network's time (rover_live.cpp),
// so one replay path serves a file and, later, the rover's receiver (epochs due when produced).
//
//   metadata():        the header's marker, receiver, antenna, APPROX POSITION XYZ + ANTENNA:
//                      DELTA H/E/N (the ARP; nullopt when the header has no plausible position),
//                      the delta itself, the code observables.
//   take_navigation(): the navigation files' ephemerides and ionosphere, once (more arrive over
//                      DDS).
//   take_symbols():    none (the rover receives its navigation symbols from the network).
//   summary_lines():   the malformed entries the reader skipped, when there were any.
// Errors: a navigation or observation file that cannot be read (open), a fatal read error
// (next), naming the file.
#include <memory>
#include <string>
#include <vector>

#include "common/nav/rinex_nav.hpp"
#include "common/rinex/obs.hpp"
#include "rover/live/rover_source.hpp"

namespace ldrn::rover {

struct RinexRoverSourceOptions {
  std::string rinex_path;
  std::vector<std::string> nav_paths;
  bool quiet = false;  // false: warn on stderr about skipped navigation records at open
};

class RinexRoverSource final : public RoverSource {
 public:
  static gnss::Result<std::unique_ptr<RinexRoverSource>> open(RinexRoverSourceOptions opt);

  const source::SourceMetadata& metadata() const override { return meta_; }
  gnss::Result<std::optional<source::SourceEpoch>> next() override;
  source::NavigationUpdate take_navigation() override;
  std::vector<nav::SymbolStream> take_symbols(const gnss::ObsEpoch&) override { return {}; }
  std::vector<std::string> summary_lines(size_t symbol_streams_published) const override;
  std::string describe() const override { return "reading " + opt_.rinex_path; }

 private:
  RinexRoverSource(RinexRoverSourceOptions opt, rinex::ObsReader reader, source::NavigationUpdate nav);
  RinexRoverSourceOptions opt_;
  rinex::ObsReader reader_;
  source::SourceMetadata meta_;
  source::NavigationUpdate nav_;
  bool nav_taken_ = false;
};

}  // namespace ldrn::rover
