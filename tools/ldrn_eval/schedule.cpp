#include "tools/ldrn_eval/schedule.hpp"

#include "common/rinex/obs.hpp"

namespace ldrn::eval {

gnss::Result<Schedule> read_schedule(const std::string& path) {
  auto reader = rinex::ObsReader::open(path);
  if (!reader) return reader.error();
  Schedule s;
  while (auto ep = reader->next()) s.epochs.push_back(ep->time);
  if (reader->fatal_error()) return *reader->fatal_error();
  s.skipped_epochs = reader->stats().skipped_epochs;
  s.errors = reader->stats().errors;
  if (s.epochs.empty()) return gnss::Error{path, "no observation epochs for the schedule"};
  return s;
}

}  // namespace ldrn::eval
