// bench_ntrip_load: issue 9 Show 2 as a program -- 200 NTRIP clients per caster on loopback, a
// reference caster and one with a slow client side by side (ldrn_server/ntrip/load.hpp), for
// --seconds (default the full 5 minutes). Prints the figures, then one line
//   ntrip_load: clients=N seconds=S all_frames=yes|no slow_evicted=yes|no p99_ref_ms=X p99_slow_ms=Y p99_bound_ms=Z
// and exits 1 when load_failures() is not empty.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "ldrn_server/ntrip/load.hpp"

int main(int argc, char** argv) {
  ldrn::server::ntrip::LoadOptions o;
  o.duration_s = 300;
  CLI::App app{"NTRIP caster load run (issue 9 Show 2)"};
  app.add_option("--clients", o.clients, "reading clients per caster")->check(CLI::Range(1, 900));
  app.add_option("--seconds", o.duration_s, "publishing time")->check(CLI::PositiveNumber);
  app.add_option("--rate-hz", o.frame_rate_hz, "frames per second")->check(CLI::PositiveNumber);
  app.add_option("--payload-bytes", o.frame_payload_bytes, "RTCM payload per frame")->check(CLI::Range(14, 1023));
  app.add_option("--queue-bytes", o.client_queue_max_bytes, "the caster's per-client queue");
  CLI11_PARSE(app, argc, argv);
  auto r = ldrn::server::ntrip::run_side_by_side(o);
  if (!r) {
    fmt::print(stderr, "bench_ntrip_load: {}\n", r.error().message());
    return 2;
  }
  fmt::print("{}", ldrn::server::ntrip::format_report(*r));
  const auto fails = ldrn::server::ntrip::load_failures(*r);
  for (const auto& f : fails) fmt::print("FAIL: {}\n", f);
  const bool all = r->reference.clients_complete == o.clients && r->with_slow.clients_complete == o.clients;
  const bool evicted = r->with_slow.caster.evicted_slow == 1 && r->with_slow.slow_client_closed;
  fmt::print("ntrip_load: clients={} seconds={:.0f} all_frames={} slow_evicted={} p99_ref_ms={:.3f} p99_slow_ms={:.3f} p99_bound_ms={:.3f}\n",
             o.clients, o.duration_s, all ? "yes" : "no", evicted ? "yes" : "no", r->reference.latency.p99_ms,
             r->with_slow.latency.p99_ms, ldrn::server::ntrip::p99_bound_ms(*r));
  return fails.empty() ? 0 : 1;
}
