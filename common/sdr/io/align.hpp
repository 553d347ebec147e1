#pragma once
// Several streams (e.g. the L1 and L2 bands of one front end) aligned by sample time: the
// streams that start earlier drop their head so that every stream's next sample is the
// latest start instant (to within half a sample of its own rate; the residue is reported).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/gnss/result.hpp"
#include "common/gnss/time.hpp"
#include "common/sdr/io/sample_source.hpp"

namespace ldrn::sdr::io {

struct StreamTiming {
  std::string name;                          // for errors
  gnss::GpsTime start_gpst;                  // time of sample 0
  double sample_rate_hz = 0.0;
  std::optional<std::int64_t> total_samples;  // when known, used to check the overlap
};

struct AlignmentPlan {
  gnss::GpsTime common_start_gpst;        // the latest start
  std::vector<std::int64_t> skip_samples;  // per stream, in input order
  std::vector<double> residual_s;          // start + skip / rate - common start, |r| <= half a sample
};

// Errors: no streams, a non-positive rate, or a stream that ends before the common start.
gnss::Result<AlignmentPlan> plan_alignment(const std::vector<StreamTiming>& streams);
// Skips each source's head per the plan (sources in the plan's order, at sample index 0).
gnss::Status apply_alignment(const AlignmentPlan& plan, const std::vector<SampleSource*>& sources);
// The timing of an opened SigMF recording (start from start_gpst_of).
gnss::Result<StreamTiming> timing_of(const SigmfRecording& rec);

}  // namespace ldrn::sdr::io
