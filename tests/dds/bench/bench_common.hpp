#pragma once
// Network benchmark driver (programs, not tests): N synthetic stations written from one
// participant (one writer per topic, one instance per station, all epochs at each epoch
// boundary) -> the real ldrn_server process (validation, SQLite archive, assistance republish)
// -> a rover-side reader of the assistance topic in this process. Latency = receipt wall time -
// the station's publish_wall_ns (same host clock).
#include <cstdint>
#include <string>

namespace ldrn::bench {

struct BenchConfig {
  int stations = 10;
  double rate_hz = 5;
  int signals = 40;          // per epoch: signals/2 GPS satellites x (L1 C/A, L2C)
  double duration_s = 10;
  uint32_t domain = 40;
  std::string server_bin;    // ldrn_server
  std::string workdir = "/tmp";
  double warmup_s = 1.0;     // latencies of the first seconds are not counted
};

struct BenchResult {
  uint64_t published = 0, write_errors = 0, received = 0, archived = 0, rejected = 0;
  double p50_ms = 0, p90_ms = 0, p99_ms = 0, max_ms = 0;
  double archive_mb = 0;
  double elapsed_s = 0;
  double drain_s = 0;  // time after the run until the archive held every epoch (or gave up)
  std::string error;
};

BenchResult run_bench(const BenchConfig& c);
std::string format_result(const BenchConfig& c, const BenchResult& r);

}  // namespace ldrn::bench
