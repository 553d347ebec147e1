#include "tools/ldrn_eval/schedule.hpp"

#include "common/rinex/obs.hpp"

namespace ldrn::eval {

gnss::Result<Schedule> read_schedule(const std::string& path) {
  auto reader = rinex::ObsReader::open(path);
  if (!reader) return reader.error();
  Schedule s;
  while (auto ep = reader->next()) s.epochs.epochs.push_back(ep->time);
  if (reader->fatal_error()) return *reader->fatal_error();
  const auto& st = reader->stats();
  s.skipped_epochs = st.skipped_epochs;
  s.errors = st.errors;
  s.epochs.epochs.insert(s.epochs.epochs.end(), st.skipped_epoch_times.begin(), st.skipped_epoch_times.end());
  s.epochs.malformed_timed = st.skipped_epoch_times.size();
  s.epochs.untimed_epochs = st.skipped_epochs - st.skipped_epoch_times.size();
  if (s.epochs.epochs.empty()) return gnss::Error{path, "no observation epochs for the schedule"};
  return s;
}

}  // namespace ldrn::eval
