#pragma once
// The NTRIP server role over TCP (standalone Asio, its own thread): connects to a caster, sends
// the v1 SOURCE or v2 POST request (common/ntrip/push.hpp), and once accepted streams the bytes
// handed to send() (v2: one HTTP chunk per send()). On a refusal, a lost connection or a write
// error it reconnects after reconnect_interval_s, and sends the current header (set_header():
// 1006, 1033, ephemerides) first on every new connection, so a caster knows the station before
// its first MSM.
//
// Never blocks the caller: send() posts to the client thread; bytes offered while not connected,
// or that would take the queue beyond queue_max_bytes, are dropped whole (one send() = whole RTCM
// frames, so the stream stays framed) and counted. stop() sends what is queued (at most
// stop_timeout_s), the v2 last chunk, and closes. Thread safety: every method may be called from
// any thread; `log` is called on the client thread.
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "common/gnss/result.hpp"
#include "common/ntrip/push.hpp"

namespace ldrn::station {

struct NtripPushOptions {
  ntrip::PushRequest request;  // host, port, mountpoint, version, credentials
  double reconnect_interval_s = 5.0;
  double connect_timeout_s = 10.0;  // connect + the caster's answer
  std::size_t queue_max_bytes = 256 * 1024;
  double stop_timeout_s = 2.0;
  std::function<void(const std::string&)> log;  // connection events ("" = silent)
};

struct NtripPushStats {
  std::atomic<uint64_t> connects{0};      // accepted by the caster
  std::atomic<uint64_t> refusals{0};      // answered with anything but OK
  std::atomic<uint64_t> failures{0};      // resolve/connect/timeout/write/read errors
  std::atomic<uint64_t> bytes_sent{0};    // RTCM bytes written (without chunk framing)
  std::atomic<uint64_t> bytes_dropped{0}; // offered while disconnected or with the queue full
  std::atomic<uint64_t> sends_dropped{0};
  std::atomic<bool> connected{false};
};

class NtripPushClient {
 public:
  explicit NtripPushClient(NtripPushOptions o);
  ~NtripPushClient();
  NtripPushClient(const NtripPushClient&) = delete;
  NtripPushClient& operator=(const NtripPushClient&) = delete;
  // Checks the request (format_push_request) and starts the thread, which connects.
  gnss::Status start();
  void set_header(std::vector<uint8_t> frames);
  void send(std::vector<uint8_t> frames);
  void stop();
  const NtripPushStats& stats() const;
  std::string last_error() const;

  struct Impl;

 private:
  std::shared_ptr<Impl> impl_;
};

}  // namespace ldrn::station
