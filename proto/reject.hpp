#pragma once
// Why a network sample was rejected. One enum for the conversion layer and the server's own
// checks, so the server can count rejections per reason (and report them in its status API).
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <utility>

#include "common/gnss/result.hpp"

namespace ldrn::proto {

enum class RejectReason {
  kBadId,            // identifier empty, unterminated, too long or with forbidden characters
  kBadEnum,          // enum / system / band / attribute value outside its set
  kBadTime,          // GPS week or time of week outside range
  kNonFinite,        // NaN or infinity in a field flagged present
  kOutOfRange,       // finite value outside its physical range
  kBadLength,        // sequence longer than allowed or inconsistent lengths
  kDuplicateSignal,  // the same (satellite, signal) twice in one epoch
  kUnknownStation,   // server: observation from a station without StationInfo
  kTimeFarOff,       // server: epoch time too far from the network's time
  kDuplicateEpoch,   // server: (station, time) already archived
  kWrongPartition,   // server: a station sample whose id is not that of its writer's partition
                     // ("station/<ID>", proto/dds.hpp partitions), or from a writer it cannot attribute
  kCount
};
inline constexpr size_t kNumRejectReasons = static_cast<size_t>(RejectReason::kCount);
std::string to_string(RejectReason r);

// A decoded message or the error with its reason.
template <class T>
struct Decoded {
  std::optional<T> value;
  gnss::Error error;
  RejectReason reason = RejectReason::kBadLength;
  bool ok() const { return value.has_value(); }
  static Decoded good(T v) { return Decoded{std::move(v), {}, RejectReason::kBadLength}; }
  static Decoded bad(RejectReason r, gnss::Error e) { return Decoded{std::nullopt, std::move(e), r}; }
};

using RejectCounts = std::array<uint64_t, kNumRejectReasons>;

}  // namespace ldrn::proto
