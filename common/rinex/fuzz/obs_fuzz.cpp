// libFuzzer target: the observation reader must never crash, hang or read out of bounds on
// any input, and must then write something the reader accepts again.
// Build: cmake -DLDRN_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++ ..; run: fuzz_rinex_obs corpus/
#include <cstddef>
#include <cstdint>
#include <string>

#include "common/rinex/obs.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string content(reinterpret_cast<const char*>(data), size);
  auto r = ldrn::rinex::ObsReader::from_string(std::move(content), "fuzz");
  if (!r) return 0;
  std::vector<ldrn::gnss::ObsEpoch> epochs;
  while (auto ep = r->next()) {
    if (epochs.size() < 64) epochs.push_back(std::move(*ep));
  }
  const std::string text = ldrn::rinex::format_obs(r->header(), epochs);
  auto again = ldrn::rinex::read_obs_string(text, "fuzz-rewrite");
  if (!again) __builtin_trap();  // our own output must always be readable
  return 0;
}
