#include "common/sdr/io/sample_format.hpp"

namespace ldrn::sdr::io {

std::string to_string(SampleType t) {
  switch (t) {
    case SampleType::kCi8: return "ci8";
    case SampleType::kCi16Le: return "ci16_le";
    case SampleType::kCf32Le: return "cf32_le";
  }
  return "unknown";
}

gnss::Result<SampleType> sample_type_from_string(const std::string& datatype, const std::string& where) {
  for (auto t : {SampleType::kCi8, SampleType::kCi16Le, SampleType::kCf32Le})
    if (datatype == to_string(t)) return t;
  return gnss::Error{where, "unsupported datatype \"" + datatype + "\" (supported: ci8, ci16_le, cf32_le)"};
}

std::size_t bytes_per_sample(SampleType t) {
  switch (t) {
    case SampleType::kCi8: return 2;
    case SampleType::kCi16Le: return 4;
    case SampleType::kCf32Le: return 8;
  }
  return 0;
}

}  // namespace ldrn::sdr::io
