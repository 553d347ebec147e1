#include "ldrn_server/app/server_node.hpp"

#include <algorithm>
#include <chrono>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <thread>
#include <unordered_map>

#include "ldrn_server/aggregate/aggregate.hpp"
#include "ldrn_server/aggregate/fusion_collector.hpp"
#include "ldrn_server/archive/archive.hpp"
#include "ldrn_server/archive/archive_writer.hpp"
#include "ldrn_server/http/status_http.hpp"
#include "ldrn_server/ntrip/ntrip_service.hpp"
#include "proto/convert.hpp"
#include "common/gnss/replay_clock.hpp"
#include "proto/dds.hpp"

namespace ldrn::server {

namespace {

using namespace proto;
using gnss::ReplayClock;
using gnss::wall_from_unix_s;
constexpr int64_t kMs = 1'000'000;
constexpr int64_t kS = 1'000'000'000;
// The archive writer thread (ArchiveWriter): epochs it may hold queued (~4 s of 500 stations at
// 5 Hz; beyond that the DDS thread blocks and reliable writers are back-pressured), and the
// epochs after which it commits before commit_period_ms is over.
constexpr size_t kArchiveQueueMax = 10000;
constexpr size_t kArchiveTxnMaxEpochs = 5000;

struct Endpoints {
  MsgReader<StationInfoMsg> info;
  ObservationReaderV2 obs;     // ldrn_v2_observation (stations with tracking flags)
  ObservationReaderV1 obs_v1;  // ldrn_v1_observation (older stations), read during the change
  MsgReader<EphemerisMsg> eph;
  MsgReader<BitStreamMsg> bits;
  MsgReader<HeartbeatMsg> hb;
  MsgReader<SolutionMsg> sol;
  MsgReader<StationRequestMsg> req;
  MsgWriter<StationInfoMsg> a_info;
  ObservationWriterV2 a_obs;     // ldrn_v2_assist_observation in the default partition (older rovers; the
                                 // per-station writers in "assist/<ID>" are Node::a_obs_station_)
  ObservationWriterV1 a_obs_v1;  // ldrn_v1_assist_observation (older rovers), written during the change
  MsgWriter<EphemerisMsg> a_eph;
  MsgWriter<BitStreamMsg> a_bits;
  MsgWriter<StationAssignmentMsg> assign;
  MsgWriter<HeartbeatMsg> hb_out;
};

#define LDRN_TRY_CREATE(var, expr) \
  auto var = expr;                 \
  if (!var) return var.error();

gnss::Result<Endpoints> make_endpoints(const Participant& p) {
  // The stations' topics: every station's partition and the default one (older stations).
  const Partitions st{partitions::kDefault, partitions::kAllStations};
  LDRN_TRY_CREATE(info, MsgReader<StationInfoMsg>::create(p, topics::kStationInfo, QosProfile::kState, st))
  LDRN_TRY_CREATE(obs, ObservationReaderV2::create(p, topics::kObservationV2, QosProfile::kArchive, st))
  LDRN_TRY_CREATE(obs_v1, ObservationReaderV1::create(p, topics::kObservation, QosProfile::kArchive, st))
  LDRN_TRY_CREATE(eph, MsgReader<EphemerisMsg>::create(p, topics::kEphemeris, QosProfile::kState, st))
  LDRN_TRY_CREATE(bits, MsgReader<BitStreamMsg>::create(p, topics::kBitStream, QosProfile::kArchive, st))
  LDRN_TRY_CREATE(hb, MsgReader<HeartbeatMsg>::create(p, topics::kHeartbeat, QosProfile::kHeartbeat))
  LDRN_TRY_CREATE(sol, MsgReader<SolutionMsg>::create(p, topics::kSolution, QosProfile::kEvent))
  LDRN_TRY_CREATE(req, MsgReader<StationRequestMsg>::create(p, topics::kStationRequest, QosProfile::kEvent))
  LDRN_TRY_CREATE(a_info, MsgWriter<StationInfoMsg>::create(p, topics::kAssistStationInfo, QosProfile::kState))
  LDRN_TRY_CREATE(a_obs, ObservationWriterV2::create(p, topics::kAssistObservationV2, QosProfile::kAssist))
  LDRN_TRY_CREATE(a_obs_v1, ObservationWriterV1::create(p, topics::kAssistObservation, QosProfile::kAssist))
  LDRN_TRY_CREATE(a_eph, MsgWriter<EphemerisMsg>::create(p, topics::kAssistEphemeris, QosProfile::kState))
  LDRN_TRY_CREATE(a_bits, MsgWriter<BitStreamMsg>::create(p, topics::kAssistBitStream, QosProfile::kAssist))
  LDRN_TRY_CREATE(assign, MsgWriter<StationAssignmentMsg>::create(p, topics::kStationAssignment, QosProfile::kState))
  LDRN_TRY_CREATE(hb_out, MsgWriter<HeartbeatMsg>::create(p, topics::kHeartbeat, QosProfile::kHeartbeat))
  return Endpoints{std::move(*info), std::move(*obs),  std::move(*obs_v1), std::move(*eph),    std::move(*bits),
                   std::move(*hb),   std::move(*sol),  std::move(*req),    std::move(*a_info), std::move(*a_obs),
                   std::move(*a_obs_v1), std::move(*a_eph), std::move(*a_bits), std::move(*assign), std::move(*hb_out)};
}

// A message that did not come over DDS (an NTRIP upload) gets the checks a DDS sample gets:
// to_wire validates the domain value, from_wire the sample (and rounds C/N0 as the wire does).
template <class T>
Decoded<T> validated(const T& m) {
  auto w = IdlTraits<typename MsgTraits<T>::Idl>::to_wire(m);
  if (!w) return Decoded<T>::bad(RejectReason::kOutOfRange, w.error());
  return from_wire(*w->get());
}
template <>
Decoded<ObservationMsg> validated(const ObservationMsg& m) {  // the form that keeps every field
  auto w = to_wire_v2(m);
  if (!w) return Decoded<ObservationMsg>::bad(RejectReason::kOutOfRange, w.error());
  return from_wire(*w->get());
}

class Node {
 public:
  Node(const Participant& part, ServerConfig cfg, Endpoints ep, Archive ar, bool replay)
      : part_(part),
        cfg_(std::move(cfg)),
        ep_(std::move(ep)),
        ar_(std::move(ar), ArchiveWriterOptions{kArchiveQueueMax, cfg_.commit_period_ms, kArchiveTxnMaxEpochs}),
        replay_(replay),
        queue_(cfg_.age_of_data_ms * 1e-3) {
    rejected_.fill(0);
    latest_ = ar_.latest_epoch_times();
  }

  void poll(int64_t now) {
    if (!replay_) {
      // Station samples count only from the station's own partition (attributed()).
      ep_.info.take_from([&](Decoded<StationInfoMsg>&& d, dds_instance_handle_t w) {
        if (attributed(d, ep_.info.handle(), w, wp_info_)) on_info(std::move(d), now);
      });
      ep_.obs.take_from([&](Decoded<ObservationMsg>&& d, dds_instance_handle_t w) {
        if (attributed(d, ep_.obs.handle(), w, wp_obs_)) on_obs(std::move(d), now);
      }, 4096);
      ep_.obs_v1.take_from([&](Decoded<ObservationMsg>&& d, dds_instance_handle_t w) {
        if (attributed(d, ep_.obs_v1.handle(), w, wp_obs_v1_)) on_obs(std::move(d), now);
      }, 4096);
      ep_.eph.take_from([&](Decoded<EphemerisMsg>&& d, dds_instance_handle_t w) {
        if (attributed(d, ep_.eph.handle(), w, wp_eph_)) on_eph(std::move(d), now);
      });
      ep_.bits.take_from([&](Decoded<BitStreamMsg>&& d, dds_instance_handle_t w) {
        if (attributed(d, ep_.bits.handle(), w, wp_bits_)) on_bits(std::move(d), now);
      });
      expire_pending(now);
      fuse_due(now);
    }
    ep_.hb.take([&](Decoded<HeartbeatMsg>&& d) { on_heartbeat(std::move(d), now); });
    ep_.sol.take([&](Decoded<SolutionMsg>&& d) { on_solution(std::move(d), now); });
    ep_.req.take([&](Decoded<StationRequestMsg>&& d) { on_request(std::move(d), now); });
    // Each station's epochs go to its own partition "assist/<ID>" (a rover reads only the stations
    // it may use). The copies, checked once a second (a reader that just joined gets them within a
    // second): in the default partition only while a reader there exists (a rover older than the
    // per-station partitions), and on the v1 topic only while a node reads v1 and no v2 (a rover
    // older than v2): a current rover also reads v1 until it sees a v2 epoch (to work with an older
    // server), and converting and writing every epoch once more for it doubled the cost.
    if (now >= next_copy_check_) {
      default_copy_ = ep_.a_obs.matched() > 0;
      v1_copy_ = v1_only_readers();
      next_copy_check_ = now + kS;
    }
    for (auto& m : queue_.pop_due(now)) {
      if (auto* w = station_writer(m.source_id)) publish(w->write(m));
      if (default_copy_) publish(ep_.a_obs.write(m));
      if (v1_copy_) publish(ep_.a_obs_v1.write(m));
    }
    for (auto& e : ar_.take_new_ephemerides()) {  // archived just now
      if (ntrip) ntrip->on_ephemeris(e.eph);
      publish(ep_.a_eph.write(e));
    }
    if (ntrip) poll_ntrip(now);
    periodic(now);
  }

  // Replay: feed archived data as if it had just arrived (not archived again).
  void replay_info(const StationInfoMsg& s) {
    reg_.on_info(s);
    station_writer(s.station_id);  // before its first epoch: a rover may subscribe to it by then
    publish(ep_.a_info.write(s));
    if (ntrip) ntrip->on_info(s, false);
  }
  void replay_eph(const EphemerisMsg& e) {
    publish(ep_.a_eph.write(e));
    if (ntrip) ntrip->on_ephemeris(e.eph);
  }
  void replay_epoch(ObservationMsg m, int64_t now) {
    m.publish_wall_ns = now;
    reg_.on_epoch(m, now);
    if (ntrip) ntrip->on_epoch(m);
    queue_.push(std::move(m), now);
  }

  // Whether some participant reads the v1 assistance topic but not the v2 one in any partition
  // (the default one or a station's).
  bool v1_only_readers() const {
    const auto v1 = proto::matched_reader_participants(ep_.a_obs_v1.handle());
    if (v1.empty()) return false;
    auto v2 = proto::matched_reader_participants(ep_.a_obs.handle());
    for (const auto& [id, w] : a_obs_station_) {
      const auto k = proto::matched_reader_participants(w.handle());
      v2.insert(v2.end(), k.begin(), k.end());
    }
    std::sort(v2.begin(), v2.end());
    return std::any_of(v1.begin(), v1.end(), [&](const auto& k) { return !std::binary_search(v2.begin(), v2.end(), k); });
  }

  // The writer of station `id`'s assistance epochs (partition "assist/<id>"; its own implicit
  // publisher, since Cyclone 0.10 cannot change a publisher's partitions), created on the
  // station's first epoch. nullptr (reported) if Cyclone refuses it.
  ObservationWriterV2* station_writer(const std::string& id) {
    auto it = a_obs_station_.find(id);
    if (it != a_obs_station_.end()) return &it->second;
    auto w = ObservationWriterV2::create(part_, topics::kAssistObservationV2, QosProfile::kAssist, {partitions::assist(id)});
    if (!w) {
      publish(gnss::Error{partitions::assist(id), w.error().message()});
      return nullptr;
    }
    return &a_obs_station_.emplace(id, std::move(*w)).first->second;
  }

  // Writes everything still queued, commits and stops the archive writer.
  void finish() {
    report(ar_.commit());
    for (auto& e : ar_.take_new_ephemerides()) publish(ep_.a_eph.write(e));
    ar_.stop();
    report_archive_errors();
  }
  // The first status, before anyone learns the port (until then the page serves "{}").
  void refresh_status(int64_t now) {
    if (http) http->set_status(status_json(now));
  }
  int http_port = 0;
  StatusHttp* http = nullptr;
  ntrip::NtripService* ntrip = nullptr;

 private:
  static const std::string& station_of(const StationInfoMsg& m) { return m.station_id; }
  static const std::string& station_of(const ObservationMsg& m) { return m.source_id; }
  static const std::string& station_of(const EphemerisMsg& m) { return m.source_id; }
  static const std::string& station_of(const BitStreamMsg& m) { return m.source_id; }
  static const char* what(const StationInfoMsg&) { return "StationInfo"; }
  static const char* what(const ObservationMsg&) { return "ObservationEpoch"; }
  static const char* what(const EphemerisMsg&) { return "Ephemeris"; }
  static const char* what(const BitStreamMsg&) { return "BitStream"; }

  // A valid station sample is attributed to the station whose partition its writer is in
  // (proto/dds.hpp partitions): its id must be that station's, or the sample is rejected
  // (kWrongPartition). Writers in the default partition (stations older than the partitions;
  // under DDS Security no station grant allows it) are accepted and counted. Invalid samples
  // pass through to be rejected for their own reason.
  template <class Msg>
  bool attributed(const Decoded<Msg>& d, dds_entity_t reader, dds_instance_handle_t writer, WriterPartitions& wp) {
    if (!d.ok()) return true;
    const std::string& id = station_of(*d.value);
    const auto parts = wp.of(reader, writer);
    if (!parts) {
      reject(RejectReason::kWrongPartition,
             {fmt::format("{}({})", what(*d.value), id), "from a writer the reader does not know: not attributable"});
      return false;
    }
    switch (check_station_partition(*parts, id)) {
      case PartitionCheck::kOwn: return true;
      case PartitionCheck::kDefault: ++default_partition_samples_; return true;
      case PartitionCheck::kOther: break;
    }
    reject(RejectReason::kWrongPartition,
           {fmt::format("{}({})", what(*d.value), id),
            fmt::format("written in partition(s) \"{}\", not \"{}\"", fmt::join(*parts, "\", \""),
                        partitions::station(id))});
    return false;
  }

  void reject(RejectReason r, const gnss::Error& e) {
    const auto i = static_cast<size_t>(r);
    if (++rejected_[i] <= 5) fmt::print(stderr, "ldrn_server: rejected ({}): {}\n", to_string(r), e.message());
  }
  void report(const gnss::Status& s) {
    if (!s && ++errors_ <= 10) fmt::print(stderr, "ldrn_server: {}\n", s.error().message());
  }
  void publish(const gnss::Status& s) {
    if (!s && ++publish_errors_ <= 10) fmt::print(stderr, "ldrn_server: publish: {}\n", s.error().message());
  }

  // NTRIP uploads: validated like DDS samples, then the same path (archive, assistance, caster).
  void poll_ntrip(int64_t now) {
    ntrip->set_network_time(queue_.network_time(now));
    auto up = ntrip->take_uploads();
    for (const auto& e : up.errors)
      if (++ntrip_upload_errors_ <= 10) fmt::print(stderr, "ldrn_server: ntrip: refused upload: {}\n", e);
    for (const auto& m : up.removed) fmt::print(stderr, "ldrn_server: ntrip: finished upload {} left the sourcetable\n", m);
    for (const auto& s : up.infos) on_info(validated(s), now, true);
    for (const auto& m : up.epochs) on_obs(validated(m), now);
    for (const auto& e : up.ephemerides) on_eph(validated(e), now);
  }

  void on_info(Decoded<StationInfoMsg>&& d, int64_t now, bool from_upload = false) {
    if (!d.ok()) return reject(d.reason, d.error);
    const auto& s = *d.value;
    reg_.on_info(s);
    report(ar_.put_station(s, now));
    station_writer(s.station_id);  // before its first epoch: a rover may subscribe to it by then
    publish(ep_.a_info.write(s));
    if (ntrip) ntrip->on_info(s, from_upload);
    auto it = pending_.find(s.station_id);
    if (it != pending_.end()) {
      auto held = std::move(it->second);
      pending_.erase(it);
      for (auto& [m, t] : held) accept_obs(std::move(m), t);
    }
  }

  void on_obs(Decoded<ObservationMsg>&& d, int64_t now) {
    if (!d.ok()) return reject(d.reason, d.error);
    if (!reg_.known(d.value->source_id)) {
      auto& q = pending_[d.value->source_id];
      if (q.size() < 256) q.emplace_back(std::move(*d.value), now);
      else reject(RejectReason::kUnknownStation, {"ObservationEpoch(" + d.value->source_id + ")", "no StationInfo"});
      return;
    }
    accept_obs(std::move(*d.value), now);
  }

  void expire_pending(int64_t now) {
    for (auto it = pending_.begin(); it != pending_.end();) {
      auto& q = it->second;
      while (!q.empty() && now - q.front().second > static_cast<int64_t>(cfg_.unknown_station_grace_s * 1e9)) {
        reject(RejectReason::kUnknownStation, {"ObservationEpoch(" + it->first + ")", "no StationInfo from this station"});
        q.pop_front();
      }
      it = q.empty() ? pending_.erase(it) : std::next(it);
    }
  }

  // Accepted epochs are queued for the archive writer thread (archiving 40 rows per epoch must
  // not delay assistance). An epoch newer than the station's latest archived one cannot be a
  // duplicate; an older one is checked against the archive (after everything queued) before
  // republishing.
  void accept_obs(ObservationMsg m, int64_t recv) {
    if (auto nt = queue_.network_time(recv); nt && std::abs(m.epoch.time - *nt) > cfg_.max_time_offset_s)
      return reject(RejectReason::kTimeFarOff,
                    {"ObservationEpoch(" + m.source_id + ").time",
                     fmt::format("{} is {:.0f} s from the network time {}", m.epoch.time.to_string(), m.epoch.time - *nt,
                                 nt->to_string())});
    const int64_t t = gps_ns(m.epoch.time);
    auto it = latest_.find(m.source_id);
    if (it != latest_.end() && t <= it->second) {
      auto r = ar_.put_epoch(m, recv);  // synchronous: after the queued epochs
      if (!r) return report(r.error());
      if (!*r)
        return reject(RejectReason::kDuplicateEpoch,
                      {"ObservationEpoch(" + m.source_id + ")", m.epoch.time.to_string() + " already archived"});
    } else {
      latest_[m.source_id] = t;
      report(ar_.push_epoch(m, recv));
    }
    reg_.on_epoch(m, recv);
    if (ntrip) ntrip->on_epoch(m);
    queue_.push(std::move(m), recv);
  }

  // Errors of queued archive writes (the writer thread collects them).
  void report_archive_errors() {
    uint64_t not_kept = 0;
    for (const auto& e : ar_.take_errors(&not_kept)) report(e);
    errors_ += not_kept;
    archived_epochs_ = ar_.stats().epochs_archived;
  }

  // Republished once archived (poll: take_new_ephemerides) if the archive did not have that set.
  void on_eph(Decoded<EphemerisMsg>&& d, int64_t now) {
    if (!d.ok()) return reject(d.reason, d.error);
    report(ar_.push_ephemeris(std::move(*d.value), now));
  }

  void on_bits(Decoded<BitStreamMsg>&& d, int64_t now) {
    if (!d.ok()) return reject(d.reason, d.error);
    auto& b = *d.value;
    auto r = ar_.put_bitstream(b);
    if (!r) return report(r.error());
    const nav::SymbolStream& s = b.stream;
    if (s.kind() == nav::SymbolKind::kFused) return;  // another server's output: archived, not voted again
    fusion_.add(std::move(b), now);
  }

  void fuse_due(int64_t now) {
    for (auto& streams : fusion_.take_due(now)) {
      FusionReport rep;
      auto f = fuse_bits(streams, cfg_.id, &rep);
      if (!f) continue;
      (streams.front().stream.kind() == nav::SymbolKind::kObserved ? fusion_observed_ : fusion_predicted_)
          .add(rep, streams.size());
      report(ar_.put_bitstream(*f).ok() ? gnss::Status{} : gnss::Status{gnss::Error{"archive", "fused bits"}});
      publish(ep_.a_bits.write(*f));
      ++fused_;
    }
  }

  void on_heartbeat(Decoded<HeartbeatMsg>&& d, int64_t now) {
    if (!d.ok()) return reject(d.reason, d.error);
    if (d.value->node_id == cfg_.id) return;
    if (d.value->kind == SourceKind::kRover) reg_.on_rover(d.value->node_id, now);
    if (d.value->kind == SourceKind::kStation) station_hb_[d.value->node_id] = *d.value;  // for the status page
    if (!replay_) report(ar_.put_heartbeat(*d.value));
  }

  void on_solution(Decoded<SolutionMsg>&& d, int64_t now) {
    if (!d.ok()) return reject(d.reason, d.error);
    reg_.on_solution(*d.value, now);
    if (!replay_) {
      auto r = ar_.put_solution(*d.value);
      if (!r) report(r.error());
    }
  }

  void on_request(Decoded<StationRequestMsg>&& d, int64_t now) {
    if (!d.ok()) return reject(d.reason, d.error);
    const auto& q = *d.value;
    reg_.on_rover(q.rover_id, now);
    gnss::Vec3 at = q.r_ecef_m;
    StationAssignmentMsg a;
    a.rover_id = q.rover_id;
    a.request_seq = q.seq;
    const int64_t silent = static_cast<int64_t>(cfg_.silent_after_s * 1e9);
    if (q.mode == RequestMode::kStation) {
      auto it = reg_.stations().find(q.station_id);
      if (it != reg_.stations().end() && it->second.has_info) at = it->second.info.arp_ecef_m;
      auto c = reg_.nearest(at, now, silent, kMaxCandidates);
      // The requested station first (even if currently silent, the rover asked for it).
      std::erase_if(c, [&](const auto& x) { return x.station_id == q.station_id; });
      if (it != reg_.stations().end() && it->second.has_info)
        c.insert(c.begin(), StationCandidateMsg{q.station_id, 0.0, it->second.info.arp_ecef_m});
      if (c.size() > kMaxCandidates) c.resize(kMaxCandidates);
      a.candidates = std::move(c);
    } else {
      a.candidates = reg_.nearest(at, now, silent, kMaxCandidates);
    }
    reg_.rovers()[q.rover_id].assigned_station = a.candidates.empty() ? "" : a.candidates.front().station_id;
    publish(ep_.assign.write(a));
  }

  void periodic(int64_t now) {
    if (now >= next_commit_) {  // the writer thread commits every commit_period_ms itself
      report_archive_errors();
      next_commit_ = now + cfg_.commit_period_ms * kMs;
    }
    if (now >= next_retention_ && cfg_.retention_hours > 0 && !replay_) {
      if (auto nt = queue_.network_time(now)) {
        auto r = ar_.delete_before(gps_ns(*nt) - static_cast<int64_t>(cfg_.retention_hours * 3600.0 * 1e9));
        if (!r) report(r.error());
      }
      next_retention_ = now + 60 * kS;
    }
    // Heartbeats carry the network time (rovers align their clocks to it): at once when it first
    // becomes known, then every second of wall time and every second of data time, whichever
    // comes first (a replay at 20x would otherwise leave rovers 20 s of data between two).
    const auto nt = queue_.network_time(now);
    const bool first_time = !hb_last_time_ && nt.has_value();
    const bool data_second = hb_last_time_ && nt && *nt - *hb_last_time_ >= 1.0;
    if (now >= next_hb_ || first_time || data_second) {
      if (nt) hb_last_time_ = nt;
      HeartbeatMsg h;
      h.node_id = cfg_.id;
      h.kind = SourceKind::kServer;
      h.seq = hb_seq_++;
      h.wall_ns = now;
      h.last_data_time = queue_.network_time(now);
      h.published = archived_epochs_;
      h.health = errors_ ? Health::kDegraded : Health::kOk;
      h.detail = fmt::format("{} stations, {} epochs archived", reg_.stations().size(), archived_epochs_);
      publish(ep_.hb_out.write(h));
      next_hb_ = now + kS;
    }
    if (http && now >= next_status_) {
      http->set_status(status_json(now));
      next_status_ = now + 250 * kMs;
    }
  }

  std::string status_json(int64_t now) {
    nlohmann::json j;
    j["server"] = cfg_.id;
    j["mode"] = replay_ ? "replay" : "live";
    const auto nt = queue_.network_time(now);
    j["network_time"] = nt ? nt->to_string() : "";
    j["age_of_data_ms"] = cfg_.age_of_data_ms;
    const int64_t silent = static_cast<int64_t>(cfg_.silent_after_s * 1e9);
    nlohmann::json st = nlohmann::json::array();
    for (const auto& [id, s] : reg_.stations()) {
      st.push_back({{"id", id},
                    {"name", s.info.name},
                    {"has_info", s.has_info},
                    {"arp_ecef_m", {s.info.arp_ecef_m.x(), s.info.arp_ecef_m.y(), s.info.arp_ecef_m.z()}},
                    {"last_epoch", s.last_epoch_time ? s.last_epoch_time->to_string() : ""},
                    {"last_epoch_gps_ns", s.last_epoch_time ? gps_ns(*s.last_epoch_time) : 0},
                    {"rate_hz", s.rate_hz},
                    {"latency_ms", s.latency_ms},
                    {"satellites", s.n_sats},
                    {"signals", s.n_signals},
                    {"epochs", s.epochs},
                    {"seq_gaps", s.seq_gaps},
                    {"live", s.last_epoch_time && now - s.last_recv_wall_ns <= silent}});
      // The station's own word (its last heartbeat): health and detail (a receiver station's
      // strict-real-time figures: latency to publication, processing factor, overruns, shedding).
      if (auto h = station_hb_.find(id); h != station_hb_.end()) {
        st.back()["health"] = to_string(h->second.health);
        st.back()["heartbeat"] = h->second.detail;
      }
    }
    j["stations"] = st;
    nlohmann::json rv = nlohmann::json::array();
    for (const auto& [id, r] : reg_.rovers()) {
      nlohmann::json x{{"id", id},
                       {"station", r.assigned_station},
                       {"connected", now - r.last_seen_wall_ns <= 5 * kS},
                       {"last_seen_s_ago", static_cast<double>(now - r.last_seen_wall_ns) * 1e-9}};
      if (r.last_solution) {
        x["fix"] = to_string(r.last_solution->fix);
        x["age_of_data_s"] = r.last_solution->age_of_data_s;
        x["reference_station"] = r.last_solution->reference_station;
        x["time"] = r.last_solution->time.to_string();
      }
      rv.push_back(x);
    }
    j["rovers"] = rv;
    nlohmann::json rej = nlohmann::json::object();
    uint64_t total = 0;
    for (size_t i = 0; i < kNumRejectReasons; ++i) {
      rej[to_string(static_cast<RejectReason>(i))] = rejected_[i];
      total += rejected_[i];
    }
    j["rejected"] = rej;
    j["rejected_total"] = total;
    j["station_samples_default_partition"] = default_partition_samples_;
    const auto ws = ar_.stats();  // counts kept by the writer thread (no table scans)
    j["archive"] = {{"size_bytes", ws.size_bytes},
                    {"epochs", ws.counts.epochs},
                    {"observations", ws.counts.observations},
                    {"ephemerides", ws.counts.ephemerides},
                    {"solutions", ws.counts.solutions},
                    {"epochs_archived_this_run", ws.epochs_archived},
                    {"writer_queued", ws.queued},
                    {"writer_max_queued", ws.max_queued_seen},
                    {"writer_blocked_pushes", ws.blocked_pushes},
                    {"writer_blocked_s", ws.blocked_s},
                    {"writer_commits", ws.commits}};
    j["fused_bitstreams"] = fused_;
    auto fusion_json = [](const FusionStats& f) {
      return nlohmann::json{{"fused_streams", f.fused_streams},
                            {"input_streams", f.input_streams},
                            {"symbols", f.symbols},
                            {"disagreeing_symbols", f.disagreeing_symbols},
                            {"tied_symbols", f.tied_symbols},
                            {"outvoted_symbols_by_station", f.outvoted}};
    };
    j["bit_fusion"] = {{"predicted", fusion_json(fusion_predicted_)}, {"observed", fusion_json(fusion_observed_)}};
    // Spans voted once every regular station had sent them / when fusion_window_ms ran out / once
    // fusion_observed_quorum stations agreed. Streams of a span already voted are late: archived,
    // not voted again; those of a quorum span are compared with its vote.
    j["bit_fusion_spans"] = {{"complete", fusion_.closed_complete()},
                             {"by_window", fusion_.closed_by_window()},
                             {"by_quorum", fusion_.closed_by_quorum()},
                             {"late_disagreeing_symbols_by_station", fusion_.late_disagreeing_symbols()},
                             {"late_streams", fusion_.late()},
                             {"pending", fusion_.pending()}};
    j["pending_assist_epochs"] = queue_.pending();
    j["assist_v1_copy"] = v1_copy_;
    j["assist_default_copy"] = default_copy_;
    j["assist_station_writers"] = a_obs_station_.size();
    j["errors"] = errors_;
    j["publish_errors"] = publish_errors_;
    if (ntrip) {
      const auto& n = ntrip->stats();
      j["ntrip"] = {{"port", ntrip->port()},
                    {"mountpoints", ntrip->mountpoints()},
                    {"clients", n.clients_now.load()},
                    {"connections", n.connections.load()},
                    {"streams_served", n.streams_served.load()},
                    {"sourcetables_served", n.sourcetables_served.load()},
                    {"bad_requests", n.bad_requests.load()},
                    {"auth_failures", n.auth_failures.load()},
                    {"not_found", n.not_found.load()},
                    {"refused_limits", n.refused_limits.load()},
                    {"timeouts", n.timeouts.load()},
                    {"evicted_slow", n.evicted_slow.load()},
                    {"bytes_sent", n.bytes_sent.load()},
                    {"uploads_accepted", n.uploads_accepted.load()},
                    {"uploads_rejected", n.uploads_rejected.load()},
                    {"upload_bytes", n.upload_bytes.load()},
                    {"near_switches", n.near_switches.load()},
                    {"near_no_gga", n.near_no_gga.load()},
                    {"encode_errors", ntrip->encode_errors()}};
    }
    return j.dump();
  }

  const Participant& part_;
  ServerConfig cfg_;
  Endpoints ep_;
  ArchiveWriter ar_;  // owns the Archive; its thread does every archive write
  bool replay_;
  Registry reg_;
  AgeOfDataQueue queue_;
  RejectCounts rejected_{};
  WriterPartitions wp_info_, wp_obs_, wp_obs_v1_, wp_eph_, wp_bits_;  // per station-topic reader
  uint64_t default_partition_samples_ = 0;  // station samples accepted from the default partition
  std::map<std::string, HeartbeatMsg> station_hb_;  // last heartbeat per station
  std::map<std::string, int64_t> latest_;  // latest archived (or queued) epoch time per station
  std::map<std::string, std::deque<std::pair<ObservationMsg, int64_t>>> pending_;
  FusionCollector fusion_{{cfg_.fusion_window_ms, cfg_.fusion_expect_recent_s, cfg_.fusion_observed_quorum}};
  FusionStats fusion_predicted_, fusion_observed_;
  uint64_t archived_epochs_ = 0, fused_ = 0, errors_ = 0, publish_errors_ = 0, ntrip_upload_errors_ = 0;
  uint32_t hb_seq_ = 0;
  std::optional<gnss::GpsTime> hb_last_time_;  // network time of the last heartbeat
  int64_t next_commit_ = 0, next_retention_ = 0, next_hb_ = 0, next_status_ = 0, next_copy_check_ = 0;
  bool v1_copy_ = true;        // assistance also on the v1 topic (v1_only_readers)
  bool default_copy_ = true;   // also in the default partition (a reader there)
  // Per station, its assistance writer in "assist/<ID>" (after ep_: destroyed before it).
  std::unordered_map<std::string, ObservationWriterV2> a_obs_station_;
};

}  // namespace

int run_server(const ServerArgs& a, const std::atomic<bool>& stop) {
  auto cfg = load_server_config(a.config_path);
  if (!cfg) {
    fmt::print(stderr, "error: {}\n", cfg.error().message());
    return 2;
  }
  if (a.domain_id) cfg->domain_id = *a.domain_id;
  if (a.archive_path) cfg->archive_path = *a.archive_path;
  if (a.http_port) cfg->http_port = *a.http_port;
  if (a.ntrip_port) cfg->ntrip.port = *a.ntrip_port;
  if (a.age_of_data_ms) {
    if (*a.age_of_data_ms < 0 || *a.age_of_data_ms > 1000) {
      fmt::print(stderr, "error: --age-ms must be in [0, 1000]\n");
      return 2;
    }
    cfg->age_of_data_ms = *a.age_of_data_ms;
  }
  const bool replay = a.replay_from.has_value();
  std::optional<gnss::GpsTime> from, to;
  if (replay) {
    auto f = gnss::parse_gps_time(*a.replay_from);
    auto t = gnss::parse_gps_time(a.replay_to.value_or(""));
    if (!f || !t) {
      fmt::print(stderr, "error: --replay: {}\n", (!f ? f.error() : t.error()).message());
      return 2;
    }
    from = *f, to = *t;
    if (*to < *from) {
      fmt::print(stderr, "error: --replay: TO is before FROM\n");
      return 2;
    }
  }
  auto ar = Archive::open(cfg->archive_path, ArchiveOptions{replay, 0});
  if (!ar) {
    fmt::print(stderr, "error: {}\n", ar.error().message());
    return 2;
  }
  auto part = Participant::create(cfg->domain_id);
  if (!part) {
    fmt::print(stderr, "error: {}\n", part.error().message());
    return 2;
  }
  auto ep = make_endpoints(*part);
  if (!ep) {
    fmt::print(stderr, "error: {}\n", ep.error().message());
    return 2;
  }
  auto ws = WaitSet::create(*part);
  if (!ws) {
    fmt::print(stderr, "error: {}\n", ws.error().message());
    return 2;
  }
  for (dds_entity_t r : {ep->info.handle(), ep->obs.handle(), ep->eph.handle(), ep->bits.handle(), ep->hb.handle(),
                         ep->sol.handle(), ep->req.handle()})
    ws->attach(r);

  // Replay input, read before the node takes the archive.
  std::vector<StationInfoMsg> r_stations;
  std::vector<EphemerisMsg> r_eph;
  std::vector<ObservationMsg> r_epochs;
  if (replay) {
    auto s = ar->read_stations();
    auto e = ar->read_ephemerides();
    if (!s || !e) {
      fmt::print(stderr, "error: {}\n", (!s ? s.error() : e.error()).message());
      return 2;
    }
    r_stations = std::move(*s), r_eph = std::move(*e);
    auto st = ar->read_epochs(gps_ns(*from), gps_ns(*to), [&](ObservationMsg&& m) {
      r_epochs.push_back(std::move(m));
      return true;
    });
    if (!st) {
      fmt::print(stderr, "error: {}\n", st.error().message());
      return 2;
    }
    if (r_epochs.empty()) {
      fmt::print(stderr, "error: --replay: no archived epochs between {} and {}\n", from->to_string(), to->to_string());
      return 2;
    }
  }

  Node node(*part, *cfg, std::move(*ep), std::move(*ar), replay);
  StatusHttp http;
  if (cfg->http_enabled) {
    auto port = http.start(cfg->http_bind, cfg->http_port);
    if (!port) {
      fmt::print(stderr, "error: {}\n", port.error().message());
      return 2;
    }
    node.http = &http;
    node.http_port = *port;
    node.refresh_status(wall_now_ns());
    if (!a.port_file.empty()) std::ofstream(a.port_file) << *port << "\n";
  }
  std::unique_ptr<ntrip::NtripService> caster;
  if (cfg->ntrip.port != 0) {
    if (replay) cfg->ntrip.max_uploads = 0;  // a replay archives nothing: no uploads
    auto c = ntrip::NtripService::start(cfg->ntrip);
    if (!c) {
      fmt::print(stderr, "error: ntrip: {}\n", c.error().message());
      return 2;
    }
    caster = std::move(*c);
    node.ntrip = caster.get();
    if (!a.quiet)
      fmt::print(stderr, "ldrn_server[{}]: NTRIP caster on {}:{} ({}{})\n", cfg->id, cfg->ntrip.bind, caster->port(),
                 cfg->ntrip.users_file.empty() ? "open mountpoints" : "users " + cfg->ntrip.users_file,
                 cfg->ntrip.tls_cert.empty() ? "" : ", TLS");
  }
  if (!a.quiet)
    fmt::print(stderr, "ldrn_server[{}]: {} on domain {}, archive {}, age of data {} ms, http {}\n", cfg->id,
               replay ? "replay" : "live", cfg->domain_id, cfg->archive_path, cfg->age_of_data_ms,
               cfg->http_enabled ? fmt::format("http://{}:{}/", cfg->http_bind, node.http_port) : "off");

  size_t next_epoch = 0;
  std::optional<ReplayClock> clock;
  if (replay) {
    for (const auto& s : r_stations) node.replay_info(s);
    for (const auto& e : r_eph) node.replay_eph(e);
    clock = ReplayClock{r_epochs.front().epoch.time,
                        a.sync_wall_s ? wall_from_unix_s(*a.sync_wall_s) : std::chrono::system_clock::now(), a.speed};
  }
  while (!stop.load()) {
    ws->wait(std::chrono::milliseconds(2));
    const int64_t now = wall_now_ns();
    if (replay) {
      const auto wnow = std::chrono::system_clock::now();
      while (next_epoch < r_epochs.size() && clock->wall_at(r_epochs[next_epoch].epoch.time) <= wnow)
        node.replay_epoch(std::move(r_epochs[next_epoch++]), now);
      if (next_epoch >= r_epochs.size()) {
        node.poll(now);
        std::this_thread::sleep_for(std::chrono::milliseconds(300));
        node.poll(wall_now_ns() + 2 * kS);  // flush the age-of-data queue
        break;
      }
    }
    node.poll(now);
  }
  node.finish();
  node.ntrip = nullptr;
  caster.reset();
  http.stop();
  if (!a.quiet) fmt::print(stderr, "ldrn_server[{}]: stopped\n", cfg->id);
  return 0;
}

}  // namespace ldrn::server
