// ldrn_bench_latency: station publish -> ldrn_server -> rover receipt latency at 10 and 100
// stations (5 Hz x 40 signals). Needs CYCLONEDDS_URI (deploy/dds/loopback.xml). A program, not a test.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "tests/dds/bench/bench_common.hpp"

int main(int argc, char** argv) {
  CLI::App app{"ldrn_bench_latency: station -> server -> rover latency over DDS (loopback)"};
  ldrn::bench::BenchConfig c;
  std::vector<int> counts = {10, 100};
  c.server_bin = "build/bin/ldrn_server";
  app.add_option("--stations", counts, "station counts to run (default 10 100)");
  app.add_option("--duration-s", c.duration_s, "seconds per run");
  app.add_option("--rate-hz", c.rate_hz, "epoch rate per station");
  app.add_option("--signals", c.signals, "signals per epoch");
  app.add_option("--domain", c.domain, "DDS domain id");
  app.add_option("--server", c.server_bin, "ldrn_server binary");
  bool per_station = false;
  app.add_flag("--participant-per-station", per_station,
               "one participant per station (own writers in its partition station/<ID>) instead of one for all");
  app.add_option("--pki", c.pki,
                 "DDS Security: a make-pki.sh directory made with --bench; implies "
                 "--participant-per-station; the server runs secured as 'server'");
  app.add_flag("--assist-default-partition", c.assist_default_partition,
               "the rover reads the default partition (the server's copy for older rovers) instead of "
               "every station's assist/<ID> partition");
  app.add_option("--secure-xml", c.secure_xml, "the secured configuration fragment for the server");
  app.add_option("--discovery-timeout-s", c.discovery_timeout_s, "give up when discovery takes longer");
  CLI11_PARSE(app, argc, argv);
  if (per_station || !c.pki.empty()) c.layout = ldrn::bench::StationLayout::kParticipantPerStation;
  for (int n : counts) {
    c.stations = n;
    fmt::print("{}\n", ldrn::bench::format_result(c, ldrn::bench::run_bench(c)));
  }
  return 0;
}
