#include "common/sdr/io/align.hpp"

#include <algorithm>
#include <cmath>

namespace ldrn::sdr::io {

gnss::Result<AlignmentPlan> plan_alignment(const std::vector<StreamTiming>& streams) {
  if (streams.empty()) return gnss::Error{"plan_alignment", "no streams"};
  for (const auto& s : streams)
    if (!(s.sample_rate_hz > 0)) return gnss::Error{s.name, "sample_rate_hz must be positive"};
  const auto latest = std::max_element(streams.begin(), streams.end(),
                                       [](const auto& a, const auto& b) { return a.start_gpst < b.start_gpst; });
  AlignmentPlan plan;
  plan.common_start_gpst = latest->start_gpst;
  for (const auto& s : streams) {
    const double head_s = plan.common_start_gpst - s.start_gpst;
    const auto skip = static_cast<std::int64_t>(std::llround(head_s * s.sample_rate_hz));
    if (s.total_samples && skip >= *s.total_samples)
      return gnss::Error{s.name,
                         "does not overlap " + latest->name + ": it ends at " +
                             (s.start_gpst + static_cast<double>(*s.total_samples) / s.sample_rate_hz).to_string() +
                             ", before that starts at " + plan.common_start_gpst.to_string()};
    plan.skip_samples.push_back(skip);
    plan.residual_s.push_back(static_cast<double>(skip) / s.sample_rate_hz - head_s);
  }
  return plan;
}

gnss::Status apply_alignment(const AlignmentPlan& plan, const std::vector<SampleSource*>& sources) {
  if (sources.size() != plan.skip_samples.size())
    return gnss::Error{"apply_alignment", "plan has " + std::to_string(plan.skip_samples.size()) + " streams, got " +
                                              std::to_string(sources.size())};
  for (std::size_t i = 0; i < sources.size(); ++i) {
    if (sources[i]->next_sample_index() != 0)
      return gnss::Error{sources[i]->name(), "must be aligned before its first read"};
    auto dropped = sources[i]->skip(plan.skip_samples[i]);
    if (!dropped) return dropped.error();
    if (*dropped != plan.skip_samples[i])
      return gnss::Error{sources[i]->name(), "ended after " + std::to_string(*dropped) +
                                                 " samples, before the common start of the aligned streams"};
  }
  return {};
}

gnss::Result<StreamTiming> timing_of(const SigmfRecording& rec) {
  auto start = start_gpst_of(rec.meta);
  if (!start) return start.error();
  return StreamTiming{rec.meta.data_path, *start, rec.meta.format.sample_rate_hz, rec.source->total_samples()};
}

}  // namespace ldrn::sdr::io
