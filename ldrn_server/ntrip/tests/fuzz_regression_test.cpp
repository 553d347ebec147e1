// The fuzz properties (fuzz/ntrip_fuzz_body.hpp) on hand-picked inputs and on a deterministic
// mutation of valid requests (the libFuzzer target explores further: deploy/fuzz/run.sh ntrip).
#include <gtest/gtest.h>

#include <random>

#include "ldrn_server/ntrip/fuzz/ntrip_fuzz_body.hpp"
#include "ldrn_server/ntrip/protocol.hpp"

namespace ldrn::server::ntrip {
namespace {

std::vector<uint8_t> bytes(const std::string& s) { return {s.begin(), s.end()}; }

TEST(NtripFuzzRegression, SeedsAndMutations) {
  const std::vector<std::string> seeds = {
      "GET / HTTP/1.0\r\n\r\n",
      "GET /BASE1 HTTP/1.1\r\nNtrip-Version: Ntrip/2.0\r\nAuthorization: Basic " + base64_encode("a:b") + "\r\n\r\n",
      "SOURCE pw /NEW\r\nSource-Agent: NTRIP x\r\n\r\n\xD3\x00\x03\x3E\xD0\x05\x00\x00\x00",
      "POST /NEW HTTP/1.1\r\nNtrip-Version: Ntrip/2.0\r\nTransfer-Encoding: chunked\r\n\r\n5\r\nabcde\r\n0\r\n\r\n",
      "GET /NEAR HTTP/1.0\r\n\r\n$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47\r\n",
      "GET /NEAR HTTP/1.0\n\n$GPGGA,1,9999.999,N,99999.999,E,1,0,0,1e308,M,1e308,M,,\n",
  };
  std::mt19937 rng(20261217);
  std::size_t n = 0;
  for (const auto& s : seeds) {
    auto b = bytes(s);
    auto r = ntrip_fuzz_check(b);
    EXPECT_FALSE(r.has_value()) << *r;
    for (int k = 0; k < 2000; ++k) {
      auto m = b;
      const int edits = 1 + static_cast<int>(rng() % 4);
      for (int e = 0; e < edits && !m.empty(); ++e) {
        const std::size_t at = rng() % m.size();
        switch (rng() % 3) {
          case 0: m[at] = static_cast<uint8_t>(rng()); break;
          case 1: m.erase(m.begin() + static_cast<std::ptrdiff_t>(at)); break;
          default: m.insert(m.begin() + static_cast<std::ptrdiff_t>(at), static_cast<uint8_t>(rng())); break;
        }
      }
      auto f = ntrip_fuzz_check(m);
      ASSERT_FALSE(f.has_value()) << *f << " (seed " << s.substr(0, 20) << ", mutation " << k << ")";
      ++n;
    }
  }
  EXPECT_EQ(n, seeds.size() * 2000);
}

}  // namespace
}  // namespace ldrn::server::ntrip
