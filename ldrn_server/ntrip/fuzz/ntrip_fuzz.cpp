// libFuzzer target: bytes as a client or an uploading station may send them to the caster
// (request head, then body). Properties: ntrip_fuzz_body.hpp. Run: deploy/fuzz/run.sh ntrip [-runs=N]
#include <cstddef>
#include <cstdint>
#include <cstdio>

#include "ldrn_server/ntrip/fuzz/ntrip_fuzz_body.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (const auto failed = ldrn::server::ntrip::ntrip_fuzz_check({data, size})) {
    std::fprintf(stderr, "property failed: %s\n", failed->c_str());
    __builtin_trap();
  }
  return 0;
}
