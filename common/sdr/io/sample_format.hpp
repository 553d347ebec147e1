#pragma once
// Sample formats of IF streams: interleaved complex I/Q, named as SigMF datatypes.
#include <cstddef>
#include <string>

#include "common/gnss/result.hpp"

namespace ldrn::sdr::io {

enum class SampleType { kCi8, kCi16Le, kCf32Le };

std::string to_string(SampleType t);  // "ci8", "ci16_le", "cf32_le"
// Parses a SigMF core:datatype; anything else is an Error at `where`.
gnss::Result<SampleType> sample_type_from_string(const std::string& datatype, const std::string& where);
std::size_t bytes_per_sample(SampleType t);  // one complex sample (I and Q)

// What a stream carries: the sample type and the rate its sample index counts at.
struct StreamFormat {
  SampleType type = SampleType::kCi8;
  double sample_rate_hz = 0.0;
};

}  // namespace ldrn::sdr::io
