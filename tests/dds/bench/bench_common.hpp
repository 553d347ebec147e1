#pragma once
// Network benchmark driver (programs, not tests): N synthetic stations written from one
// participant (one writer per topic, one instance per station, all epochs at each epoch
// boundary) -> the real ldrn_server process (validation, SQLite archive, assistance republish)
// -> a rover-side reader of the assistance topic in this process. Latency = receipt wall time -
// the station's publish_wall_ns (same host clock).
#include <cstdint>
#include <string>
#include <vector>

namespace ldrn::bench {

// Station layout. kOneParticipant: one participant writes every station (one writer per topic,
// one instance per station, default partition). kParticipantPerStation: one participant per
// station in this process, each with its own writers in its partition "station/<ID>" and, with
// a PKI, its own handshake and keys with the server, as separate station processes would have
// (all with the certificate "bench": Cyclone 0.10's access control holds one permissions
// document per process); the rover-side reader has a participant of its own.
enum class StationLayout { kOneParticipant, kParticipantPerStation };

struct BenchConfig {
  StationLayout layout = StationLayout::kOneParticipant;
  // DDS Security: a directory deploy/security/make-pki.sh made with --bench; "" = plain. Needs kParticipantPerStation. The server runs with
  // CYCLONEDDS_URI + secure_xml as node "server", each station participant with its identity's
  // DDS Security properties in its participant QoS.
  std::string pki;
  std::string secure_xml = "deploy/security/secure.xml";
  double discovery_timeout_s = 600;
  int stations = 10;
  double rate_hz = 5;
  int signals = 40;          // per epoch: signals/2 GPS satellites x (L1 C/A, L2C)
  double duration_s = 10;
  uint32_t domain = 40;
  std::string server_bin;    // ldrn_server
  std::string workdir = "/tmp";
  double warmup_s = 1.0;     // latencies of the first seconds are not counted
  // The rover's reader: every station's assistance partition ("assist/*", the path ldrn_rover
  // live takes: the server's per-station writers), or the default partition (the copy the
  // server makes only while such a reader exists, for rovers older than the partitions).
  bool assist_default_partition = false;
};

struct BenchResult {
  uint64_t published = 0, write_errors = 0, received = 0, archived = 0, rejected = 0;
  double p50_ms = 0, p90_ms = 0, p99_ms = 0, max_ms = 0;
  double archive_mb = 0;
  double elapsed_s = 0;
  double drain_s = 0;  // time after the run until the archive held every epoch (or gave up)
  // Discovery: from the first participant's creation until every station's observation writer
  // had matched the server's reader (and the rover reader the server's assistance writer).
  double discovery_s = 0;
  // The server process's CPU time (user + system, /proc/PID/stat) during discovery and during the
  // publishing run + drain, and its peak resident set (VmHWM); this process's CPU time and peak RSS.
  double server_cpu_discovery_s = 0, server_cpu_run_s = 0, server_rss_mb = 0;
  double bench_cpu_s = 0, bench_rss_mb = 0;
  std::string error;
};

BenchResult run_bench(const BenchConfig& c);
std::string format_result(const BenchConfig& c, const BenchResult& r);
std::string to_string(StationLayout l);

}  // namespace ldrn::bench
