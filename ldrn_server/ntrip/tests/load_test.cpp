// Issue 9 Show 2 as a test: 200 NTRIP clients per caster on loopback, a reference caster and one
// with a client that never reads, side by side (ldrn_server/ntrip/load.hpp). Every reading
// client receives every frame in order, the slow client is evicted, and the others' latency p99
// stays within the bound derived from the reference run. LDRN_LOAD_SECONDS is the publishing
// time: 15 s in ntrip_load_test (label scenario), 60 s in ntrip_load_slow_test (label slow); the
// full 5 minutes is bench_ntrip_load. Checked: every reading client receives every frame in
// order, the slow client is evicted, the others are not delayed.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include "ldrn_server/ntrip/load.hpp"

namespace ldrn::server::ntrip {
namespace {

// LDRN_LOAD_TEST: the test's name, one per binary (ctest names must differ for their labels).
TEST(NtripLoad, LDRN_LOAD_TEST) {
  LoadOptions o;
  o.clients = 200;
  o.duration_s = LDRN_LOAD_SECONDS;
  auto r = run_side_by_side(o);
  ASSERT_TRUE(r.ok()) << r.error().message();
  fmt::print("{}", format_report(*r));
  for (const RunReport* run : {&r->reference, &r->with_slow}) {
    const uint64_t n = run->caster.frames_published;
    EXPECT_GE(n, static_cast<uint64_t>(0.9 * o.duration_s * o.frame_rate_hz)) << run->name;
    ASSERT_EQ(run->frames_per_client.size(), 200u);
    for (std::size_t i = 0; i < run->frames_per_client.size(); ++i) {
      EXPECT_EQ(run->frames_per_client[i], n) << run->name << " client " << i;
      EXPECT_EQ(run->bytes_per_client[i], run->expected_bytes_per_client) << run->name << " client " << i;
      EXPECT_EQ(run->sequence_errors_per_client[i], 0u) << run->name << " client " << i;
    }
    EXPECT_EQ(run->caster.clients_at_end, 200u) << run->name;
  }
  EXPECT_EQ(r->reference.caster.evicted_slow, 0u);
  EXPECT_EQ(r->with_slow.caster.evicted_slow, 1u);
  EXPECT_TRUE(r->with_slow.slow_client_closed);
  EXPECT_LE(r->with_slow.latency.p99_ms, p99_bound_ms(*r)) << "reference p99 " << r->reference.latency.p99_ms << " ms";
  EXPECT_TRUE(load_failures(*r).empty());
}

}  // namespace
}  // namespace ldrn::server::ntrip
