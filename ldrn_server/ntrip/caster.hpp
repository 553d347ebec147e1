#pragma once
// The NTRIP caster: the I/O edge over standalone Asio (+ OpenSSL for TLS), on its own thread.
// Protocol details are protocol.hpp's; what a mountpoint carries is mount_stream.hpp's (the
// server node builds the frames and hands them in with publish()); uploads are decoded by
// upload.hpp's UploadDecoder on the caster thread and handed out through the UploadSink.
//
//   GET /                 sourcetable: CAS, NET, one STR per mountpoint (+ NEAR), ENDSOURCETABLE
//   GET /<mount>          the mountpoint's header frames (1006, 1033, ephemerides), then live
//   GET /NEAR             the station nearest to the rover's GGA (v1: sent in the stream; v2:
//                         also the Ntrip-GGA header); switches when another station is closer by
//                         more than near_switch_margin_m; dropped without GGA for near_gga_timeout_s
//   SOURCE pw /<mount>    v1 upload; POST /<mount> v2 upload (raw or chunked body)
//
// Slow clients: each client has a bounded queue (client_queue_max_bytes); publish() never
// blocks and never waits for a socket: a client whose queue would overflow is evicted (closed,
// counted). Limits: max_clients in all, max_clients_per_address, max_uploads, request heads of
// at most kMaxRequestHeadBytes arriving within request_timeout_s. A malformed request gets a 400
// (v1 SOURCE: "ERROR - ...") and is closed and counted; a bad upload stream is closed and counted
// and nothing after the error is passed on. Thread safety: every public method may be called from
// any thread (they post to the caster thread).
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/gnss/frames.hpp"
#include "common/gnss/result.hpp"
#include "common/gnss/time.hpp"
#include "ldrn_server/ntrip/protocol.hpp"
#include "ldrn_server/ntrip/upload.hpp"
#include "ldrn_server/ntrip/users.hpp"

namespace ldrn::server::ntrip {

struct CasterOptions {
  std::string bind = "127.0.0.1";
  int port = 2101;  // 0 = any free port (start() returns it)
  std::string tls_cert, tls_key;  // PEM files; both set = TLS only on this port
  std::optional<Users> users;     // nothing = open mountpoints and uploads
  std::size_t max_clients = 1000;
  std::size_t max_clients_per_address = 1000;
  std::size_t max_uploads = 100;
  std::size_t client_queue_max_bytes = 512 * 1024;
  int socket_send_buffer_bytes = 0;  // SO_SNDBUF of client sockets, 0 = the system's (autotuned)
  double request_timeout_s = 10.0;
  double near_gga_timeout_s = 20.0;
  double near_switch_margin_m = 200.0;
  double near_station_silent_s = 10.0;  // stations silent this long (wall) are not chosen
  std::string near_mountpoint = "NEAR";
  std::string server_name = "LDRN-caster/1";
  CasRecord cas;
  NetRecord net;
};

struct CasterStats {
  std::atomic<uint64_t> connections{0}, clients_now{0}, streams_served{0}, sourcetables_served{0};
  std::atomic<uint64_t> bad_requests{0}, auth_failures{0}, not_found{0}, refused_limits{0}, timeouts{0};
  std::atomic<uint64_t> evicted_slow{0}, bytes_sent{0}, frames_published{0};
  std::atomic<uint64_t> uploads_accepted{0}, uploads_rejected{0}, upload_bytes{0};
  std::atomic<uint64_t> near_switches{0}, near_no_gga{0};
};

// What the caster knows of a mountpoint (the node sets it; re-set to update).
struct MountInfo {
  std::string name;
  StrRecord str;               // its sourcetable line (authentication is set by the caster)
  gnss::Vec3 arp_ecef_m{0, 0, 0};
  std::vector<uint8_t> header;  // frames a new client receives first
};

struct UploadEvent {
  enum class Kind { kStart, kData, kEnd, kError };
  Kind kind = Kind::kData;
  std::string mountpoint;
  std::string peer;
  UploadOutput data;   // kData
  std::string error;   // kError
};
// Called on the caster thread. For kStart a failed Status refuses the upload (the reason is sent
// to the client); the return value of other kinds is ignored.
using UploadSink = std::function<gnss::Status(UploadEvent&&)>;
// The reference time for decoding uploads (thread-safe; the network time or the wall clock).
using ReferenceTime = std::function<gnss::GpsTime()>;

class Caster {
 public:
  Caster(CasterOptions o, UploadSink sink, ReferenceTime ref);
  ~Caster();
  Caster(const Caster&) = delete;
  Caster& operator=(const Caster&) = delete;
  // Binds and starts the thread; the bound port. Errors: bind, TLS files.
  gnss::Result<int> start();
  void stop();
  void set_mount(MountInfo m);
  // Leaves the sourcetable; its clients are closed (NEAR clients stay, unsubscribed, and move with
  // their next GGA).
  void remove_mount(const std::string& name);
  // Bytes (whole RTCM frames) to every client of the mountpoint (and NEAR clients on it).
  void publish(const std::string& mount, std::vector<uint8_t> bytes);
  const CasterStats& stats() const;
  bool tls() const;

  struct Impl;

 private:
  std::shared_ptr<Impl> impl_;
};

}  // namespace ldrn::server::ntrip
