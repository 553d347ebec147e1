#pragma once
// Load run of the caster (issue 9 Show 2): N concurrent NTRIP clients on loopback for a bounded
// time, two casters side by side on the same machine at the same time:
//
//   run A ("reference"): N reading clients;
//   run B ("with slow"): the same N reading clients plus one client that reads its response
//                        head and then never reads again.
//
// Each caster runs in its own forked process (so getrusage and /proc/self/status measure the
// caster alone) and publishes one mountpoint at frame_rate_hz for duration_s. The frames are RTCM
// 3 frames (proprietary message 4095, frame_payload_bytes long) carrying a sequence number and
// the CLOCK_MONOTONIC time of the publish() call (system-wide, so comparable across processes).
// The clients run in this process, one thread (and one io_context) per run, half NTRIP v1 (raw
// bytes), half v2 (chunked, de-chunked with ChunkedDecoder); each deframes with rtcm::Deframer and
// checks that the sequence numbers arrive 0, 1, 2, ... without gap, repeat or reordering.
//
// Measured per run:
//   * per client: frames, bytes (frame bytes after de-chunking) and sequence errors;
//   * latency of every (client, frame): receive time after deframing minus the publish time,
//     as p50/p99/max over all reading clients (ms);
//   * caster process: CPU time (user+system, getrusage) over the publishing window, VmRSS before
//     any client, with the clients connected and idle, and at the end, VmHWM; the caster's
//     counters (evicted_slow, bytes_sent, clients at the end);
//   * the client thread's CPU time (RUSAGE_THREAD): the load generator's own cost.
// Failure modes: fork/pipe/connect errors and a child that reports nothing are errors; a client
// that misses frames is not an error (it shows in the counts: the caller asserts on them).
// POSIX only (fork, pipes). Call from a process with no other threads running (fork).
#include <cstdint>
#include <string>
#include <vector>

#include "common/gnss/result.hpp"

namespace ldrn::server::ntrip {

struct LoadOptions {
  int clients = 200;                 // reading clients per run
  double duration_s = 15.0;          // publishing time
  double frame_rate_hz = 10.0;
  int frame_payload_bytes = 1000;    // RTCM payload (<= 1023), like a 20-satellite MSM7 epoch
  std::size_t client_queue_max_bytes = 32 * 1024;  // the caster's per-client queue
  int socket_send_buffer_bytes = 16 * 1024;        // the caster's SO_SNDBUF
  int slow_client_receive_buffer_bytes = 4096;     // the slow client's SO_RCVBUF
  double drain_timeout_s = 10.0;     // after publishing ends, time for the clients to catch up
  double connect_timeout_s = 20.0;   // all clients connected and answered
};

struct LatencySummary {
  std::size_t samples = 0;
  double p50_ms = 0, p99_ms = 0, max_ms = 0;
};

struct CasterProcessReport {
  uint64_t frames_published = 0;
  double publish_window_s = 0;     // wall time of the publishing loop
  double cpu_s = 0;                // user + system over the publishing window
  double max_publish_call_us = 0;  // longest Caster::publish() call
  int64_t rss_baseline_kib = 0, rss_idle_clients_kib = 0, rss_end_kib = 0, hwm_kib = 0;
  uint64_t evicted_slow = 0, bytes_sent = 0, clients_at_end = 0;
};

struct RunReport {
  std::string name;
  bool with_slow_client = false;
  int clients = 0;
  CasterProcessReport caster;
  std::vector<uint64_t> frames_per_client, bytes_per_client, sequence_errors_per_client;
  uint64_t expected_bytes_per_client = 0;  // frames_published * frame size
  int clients_complete = 0;                // every frame, in order, every byte
  LatencySummary latency;
  bool slow_client_closed = false;         // the caster closed the slow client's connection
  double client_thread_cpu_s = 0;
};

struct LoadReport {
  LoadOptions options;
  RunReport reference, with_slow;
};

// Runs A and B side by side (see above).
gnss::Result<LoadReport> run_side_by_side(const LoadOptions& o);

// What Show 2 requires of a report; empty = passed. Each failure names the figure:
//   * both runs: every reading client received every frame, in order, every byte;
//   * B: the slow client was evicted (evicted_slow == 1, its connection closed); A: nothing evicted;
//   * B's latency p99 <= max(kP99Factor * A's p99, A's p99 + kP99SlackMs): the slow client does
//     not delay the others beyond the spread of two identical runs on a shared machine.
inline constexpr double kP99Factor = 2.0;
inline constexpr double kP99SlackMs = 5.0;
std::vector<std::string> load_failures(const LoadReport& r);
double p99_bound_ms(const LoadReport& r);

// Human-readable figures (several lines), including per-client CPU and memory.
std::string format_report(const LoadReport& r);

}  // namespace ldrn::server::ntrip
