// ldrn_bench_load: 500 stations at 5 Hz x 40 signals through ldrn_server for a bounded time;
// reports published / archived / lost and latency under that load. A program, not a test.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "tests/dds/bench/bench_common.hpp"

int main(int argc, char** argv) {
  CLI::App app{"ldrn_bench_load: network load run over DDS (loopback)"};
  ldrn::bench::BenchConfig c;
  c.stations = 500;
  c.duration_s = 20;
  c.domain = 41;
  c.server_bin = "build/bin/ldrn_server";
  app.add_option("--stations", c.stations, "stations");
  app.add_option("--duration-s", c.duration_s, "seconds");
  app.add_option("--rate-hz", c.rate_hz, "epoch rate per station");
  app.add_option("--signals", c.signals, "signals per epoch");
  app.add_option("--domain", c.domain, "DDS domain id");
  app.add_option("--server", c.server_bin, "ldrn_server binary");
  CLI11_PARSE(app, argc, argv);
  const auto r = ldrn::bench::run_bench(c);
  fmt::print("{}\n", ldrn::bench::format_result(c, r));
  return r.error.empty() ? 0 : 1;
}
