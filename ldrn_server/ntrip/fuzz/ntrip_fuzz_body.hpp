#pragma once
// Properties checked on arbitrary bytes arriving at the caster (the libFuzzer target
// ntrip_fuzz.cpp and the regression test share them):
//  * find_head_end / parse_request never crash; a parsed request's mountpoint holds no space,
//    '/', ';' or control character and is at most kMaxMountpointChars; an upload has a
//    mountpoint; a stream request is never one for "" (that is the sourcetable);
//  * the bytes after the head, as a chunked body and as a raw upload, go through ChunkedDecoder
//    and UploadDecoder without crashing; parse_gga on every line neither crashes nor returns a
//    latitude beyond +-90 deg or a longitude beyond +-180 deg.
// Returns the first property that failed, nothing when all hold.
#include <cstdint>
#include <optional>
#include <span>
#include <string>

namespace ldrn::server::ntrip {
std::optional<std::string> ntrip_fuzz_check(std::span<const uint8_t> data);
}
