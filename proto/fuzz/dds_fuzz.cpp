// libFuzzer target: a DDS sample as a remote writer could send it, through Cyclone's
// deserialisation and proto's validating from_wire. Input format and properties:
// dds_fuzz_body.hpp. Run: deploy/fuzz/run.sh dds [-runs=N]
#include <cstddef>
#include <cstdint>
#include <cstdio>

#include "proto/fuzz/dds_fuzz_body.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (const auto failed = ldrn::proto::dds_fuzz_check({data, size})) {
    std::fprintf(stderr, "property failed: %s\n", failed->c_str());
    __builtin_trap();
  }
  return 0;
}
