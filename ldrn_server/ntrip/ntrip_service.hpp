#pragma once
// The caster inside ldrn_server: one mountpoint per station (its id), fed by the node with what
// it accepted (StationInfo, observation epochs after validation, ephemerides once archived), and
// station uploads turned into the same DDS-domain messages a station publishes, so the node
// validates (proto to_wire/from_wire checks), archives and republishes them exactly like a DDS
// station's -- and serves them back on the uploaded mountpoint.
//
// Upload -> messages: the mountpoint name is the station id (proto::check_id rules; a name used
// by a DDS station is refused). StationInfo from 1005/1006 (ARP) and 1033 (antenna, receiver),
// its signal list from the epochs; epochs are held (at most kMaxHeldEpochs) until a position has
// arrived, then the StationInfo goes first. StationInfo is sent again when the position or the
// signal set changes. Epoch seq counts from 0 per upload connection.
// A finished upload (its source disconnected, or its stream was refused) keeps its mountpoint for
// upload_mount_keep_s of wall time, so a source reconnecting finds its clients still there; then
// the mountpoint leaves the sourcetable and its clients are closed (take_uploads() does it, and
// lists the mountpoint in Uploaded::removed). The station stays in the node's registry and archive.
// Threads: on_* and take_uploads are called from the node's thread; the caster thread pushes
// decoded uploads into a mutex-protected inbox.
#include <atomic>
#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "common/gnss/result.hpp"
#include "ldrn_server/config/server_config.hpp"
#include "ldrn_server/ntrip/caster.hpp"
#include "ldrn_server/ntrip/mount_stream.hpp"
#include "proto/messages.hpp"

namespace ldrn::server::ntrip {

inline constexpr std::size_t kMaxHeldEpochs = 600;

struct Uploaded {
  std::vector<proto::StationInfoMsg> infos;
  std::vector<proto::ObservationMsg> epochs;
  std::vector<proto::EphemerisMsg> ephemerides;
  std::vector<std::string> errors;  // refused streams ("upload NEW:frame 12:message 1077: ...")
  std::vector<std::string> removed;  // mountpoints of finished uploads removed (upload_mount_keep_s)
};

class NtripService {
 public:
  // Loads the users file and starts the caster. Errors: users file, TLS files, bind.
  static gnss::Result<std::unique_ptr<NtripService>> start(const NtripConfig& c);
  ~NtripService();
  int port() const { return port_; }

  void on_info(const proto::StationInfoMsg& s, bool from_upload);
  void on_epoch(const proto::ObservationMsg& m);
  void on_ephemeris(const nav::Ephemeris& e);
  void set_network_time(const std::optional<gnss::GpsTime>& t);
  Uploaded take_uploads();
  // Counters for the status page (JSON object text is built by the node).
  const CasterStats& stats() const { return caster_->stats(); }
  std::size_t mountpoints() const { return mounts_.size(); }
  uint64_t encode_errors() const;

 private:
  explicit NtripService(const NtripConfig& c);
  gnss::Status on_upload(UploadEvent&& e);  // caster thread
  gnss::GpsTime reference_time() const;     // caster thread
  void refresh_mount(const std::string& id);

  NtripConfig cfg_;
  StreamRates rates_;
  std::unique_ptr<Caster> caster_;
  int port_ = 0;
  char auth_ = 'N';
  // Node thread.
  std::map<std::string, MountStream> mounts_;
  EphemerisFrames eph_;
  uint16_t next_rtcm_id_ = 1;
  uint64_t eph_errors_ = 0;
  // Shared with the caster thread.
  mutable std::mutex mu_;
  std::set<std::string> dds_stations_;
  std::atomic<int64_t> network_time_ns_{0};  // 0 = unknown
  struct UploadState {
    std::optional<proto::StationInfoMsg> info;
    std::vector<proto::ObservationMsg> held;
    std::set<gnss::Signal> signals;
    std::string antenna, receiver;
    uint32_t seq = 0;
  };
  std::map<std::string, UploadState> uploads_;
  std::map<std::string, std::chrono::steady_clock::time_point> ended_;  // finished uploads: when
  Uploaded inbox_;
};

}  // namespace ldrn::server::ntrip
