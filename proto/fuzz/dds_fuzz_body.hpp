#pragma once
// The DDS-sample validation path under fuzzing (deploy/fuzz/run.sh dds): bytes as a remote
// writer could put on the wire -> Cyclone's own receive-side check and deserialisation
// (dds_stream_normalize_data, then dds_stream_read into the IDL sample: what the default serdata
// does with every sample it receives) -> proto's from_wire (proto/convert.hpp) with validation.
//
// Input: byte 0 selects the IDL type (kDdsFuzzTypes, modulo their number); byte 1 bit 0 selects
// XCDR2 (else XCDR1), bit 1 that the payload is in the other byte order; the rest is the
// serialised sample (CDR, without the 4-byte encapsulation header).
// Properties beyond "no crash, leak or undefined behaviour" (ASan/UBSan):
//   - a rejection carries a message;
//   - a sample from_wire accepts passes to_wire's validation (the checks are the same both
//     ways), and is a fixed point: from_wire(to_wire(v)) is accepted and serialises to the same
//     CDR bytes as to_wire(v).
// Returns the property that failed, or nullopt.
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "common/nav/ephemeris.hpp"

namespace ldrn::proto {

inline constexpr const char* kDdsFuzzTypes[] = {"station_info", "observation_v1", "observation_v2", "ephemeris",
                                                "bitstream",    "solution",       "heartbeat",      "station_request",
                                                "station_assignment"};
inline constexpr size_t kNumDdsFuzzTypes = sizeof(kDdsFuzzTypes) / sizeof(kDdsFuzzTypes[0]);

std::optional<std::string> dds_fuzz_check(std::span<const uint8_t> data);

// Valid samples of every type in the input format (XCDR1 and XCDR2), named "<type>_<n>_xcdr<v>":
// the fuzzer's seeds; `ephemerides` (e.g. a RINEX navigation file's) are added as Ephemeris samples.
struct DdsFuzzSeed {
  std::string name;
  std::vector<uint8_t> bytes;
};
std::vector<DdsFuzzSeed> dds_fuzz_seeds(const std::vector<nav::Ephemeris>& ephemerides = {});

}  // namespace ldrn::proto
