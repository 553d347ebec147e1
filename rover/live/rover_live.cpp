#include "rover/live/rover_live.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <deque>
#include <fmt/format.h>
#include <map>
#include <memory>
#include <thread>

#include "common/gnss/replay_clock.hpp"
#include "common/nav/codecs/symbol_log.hpp"
#include "common/nav/rinex_nav.hpp"
#include "common/source/observation_source.hpp"
#include "common/sdr/config/receiver_config.hpp"
#include "proto/dds.hpp"
#include "rover/assist/nav_bits.hpp"
#include "rover/assist/wipeoff_symbols.hpp"
#include "rover/assist/wipeoff_timing.hpp"
#include "rover/config/antennas.hpp"
#include "rover/config/aperture_config.hpp"
#include "rover/live/live_config.hpp"
#include "rover/live/receiver_rover_source.hpp"
#include "rover/live/rinex_rover_source.hpp"
#include "rover/live/solution_msg.hpp"
#include "rover/live/station_choice.hpp"
#include "rover/output/messages.hpp"
#include "rover/output/solution_output.hpp"
#include "rover/rtk/engine.hpp"

namespace ldrn::rover {

namespace {

using namespace proto;
using gnss::ReplayClock;
using gnss::wall_from_unix_s;
using Clock = std::chrono::system_clock;
constexpr int64_t kS = 1'000'000'000;

// The observation readers are Live's (one per station partition, and the v1 one).
struct Endpoints {
  MsgReader<StationInfoMsg> info;
  MsgReader<EphemerisMsg> eph;
  MsgReader<StationAssignmentMsg> assign;
  MsgReader<HeartbeatMsg> hb_in;
  MsgReader<BitStreamMsg> bits;
  MsgWriter<SolutionMsg> sol;
  MsgWriter<StationRequestMsg> req;
  MsgWriter<HeartbeatMsg> hb;
};

gnss::Result<Endpoints> make_endpoints(const Participant& p) {
  auto info = MsgReader<StationInfoMsg>::create(p, topics::kAssistStationInfo, QosProfile::kState);
  if (!info) return info.error();
  auto eph = MsgReader<EphemerisMsg>::create(p, topics::kAssistEphemeris, QosProfile::kState);
  if (!eph) return eph.error();
  auto assign = MsgReader<StationAssignmentMsg>::create(p, topics::kStationAssignment, QosProfile::kState);
  if (!assign) return assign.error();
  auto hb_in = MsgReader<HeartbeatMsg>::create(p, topics::kHeartbeat, QosProfile::kHeartbeat);
  if (!hb_in) return hb_in.error();
  auto bits = MsgReader<BitStreamMsg>::create(p, topics::kAssistBitStream, QosProfile::kAssist);
  if (!bits) return bits.error();
  auto sol = MsgWriter<SolutionMsg>::create(p, topics::kSolution, QosProfile::kEvent);
  if (!sol) return sol.error();
  auto req = MsgWriter<StationRequestMsg>::create(p, topics::kStationRequest, QosProfile::kEvent);
  if (!req) return req.error();
  auto hb = MsgWriter<HeartbeatMsg>::create(p, topics::kHeartbeat, QosProfile::kHeartbeat);
  if (!hb) return hb.error();
  return Endpoints{std::move(*info), std::move(*eph), std::move(*assign),
                   std::move(*hb_in), std::move(*bits), std::move(*sol), std::move(*req), std::move(*hb)};
}

// A base epoch and when it reached the rover: the server's publication time (the sample's source
// timestamp), or the local reception if that is earlier (clocks of other hosts may be ahead).
struct BaseEpoch {
  ObservationMsg msg;
  int64_t arrived_wall_ns = 0;
  bool v2 = false;  // came on ldrn_v2_assist_observation (with the tracking flags)
};

struct StationFeed {
  std::optional<StationInfoMsg> info;
  std::deque<BaseEpoch> epochs;  // time order, bounded
  int64_t last_recv_wall_ns = 0;
};

// A heartbeat must put the network this much further ahead (data time) to realign the replay.
constexpr double kRealignMinS = 1e-3;
// A station's assistance reader no longer wanted is deleted after this long (wall): a station
// missing from one candidate list and back in the next keeps its reader (and its feed).
constexpr int64_t kUnwantedReaderLingerNs = 5 * kS;

// A reader of one station's assistance epochs (partition "assist/<ID>", its own subscriber).
struct StationReader {
  ObservationReaderV2 reader;
  int64_t unwanted_since_ns = 0;  // 0 = wanted
};

class Live {
 public:
  Live(const Participant& part, const RoverLiveArgs& a, LiveOptions o, Endpoints ep, nav::NavStore& nav,
       std::optional<gnss::Vec3> approx, SolutionOutput out)
      : part_(part), a_(a), o_(std::move(o)), ep_(std::move(ep)), nav_(nav), approx_(approx), out_(std::move(out)) {}

  void poll(int64_t now) {
    ep_.info.take([&](Decoded<StationInfoMsg>&& d) {
      if (valid(d, sum_.invalid_station_info, topics::kAssistStationInfo)) feeds_[d.value->station_id].info = *d.value;
    });
    bool new_eph = false;
    ep_.eph.take([&](Decoded<EphemerisMsg>&& d) {
      if (!valid(d, sum_.invalid_ephemeris, topics::kAssistEphemeris)) return;
      nav_.add(d.value->eph);
      new_eph = true;
    });
    if (new_eph && assisted_) assisted_->add_assistance(nav_);
    // A server during the version change publishes each epoch on both topics: v2 first, and a
    // v1 copy of an epoch already held is dropped; a v2 copy replaces a v1 one (same time).
    for (auto& [id, r] : readers_)
      r.reader.take_stamped(
          [&](Decoded<ObservationMsg>&& d, int64_t source_ns) { on_base_epoch(std::move(d), source_ns, now, true); },
          4096);
    if (obs_v1_)
      obs_v1_->take_stamped(
          [&](Decoded<ObservationMsg>&& d, int64_t source_ns) { on_base_epoch(std::move(d), source_ns, now, false); },
          4096);
    if (seen_v2_ && obs_v1_) close_v1_reader();  // after taking what it holds
    ep_.bits.take([&](Decoded<BitStreamMsg>&& d) {
      if (valid(d, sum_.invalid_bit_stream, topics::kAssistBitStream)) on_bits(std::move(*d.value));
    });
    ep_.hb_in.take([&](Decoded<HeartbeatMsg>&& d) {
      // The server's heartbeat carries the network time (undelayed by any added age of data).
      // A station that was late when a heartbeat went out makes that network time late, never
      // early: keep the pair that puts the network furthest ahead (it only moves forward).
      if (!valid(d, sum_.invalid_heartbeat, topics::kHeartbeat)) return;
      if (d.value->kind != SourceKind::kServer || !d.value->last_data_time) return;
      ++network_time_heartbeats_;
      const auto p = std::make_pair(*d.value->last_data_time, d.value->wall_ns);
      if (!network_time_) {
        network_time_ = p;
        return;
      }
      const double ahead_s =
          (p.first - network_time_->first) - static_cast<double>(p.second - network_time_->second) * 1e-9 * a_.speed;
      if (ahead_s > kRealignMinS) {
        network_time_ = p;
        ++network_time_updates_;
      }
    });
    ep_.assign.take([&](Decoded<StationAssignmentMsg>&& d) {
      if (valid(d, sum_.invalid_assignment, topics::kStationAssignment) && d.value->rover_id == o_.rover_id)
        on_assignment(*d.value, now);
    });
    if (now >= next_request_) {
      request();
      // Until a station is assigned, ask often (100 ms); then at the configured period.
      const double period_s = station_.empty() ? std::min(0.1, o_.request_period_s) : o_.request_period_s;
      next_request_ = now + static_cast<int64_t>(period_s * 1e9);
    }
    if (now >= next_hb_) {
      HeartbeatMsg h;
      h.node_id = o_.rover_id;
      h.kind = SourceKind::kRover;
      h.seq = hb_seq_++;
      h.wall_ns = now;
      h.published = out_.counts().epochs;
      h.detail = station_.empty() ? "no station" : "station " + station_;
      written(ep_.hb.write(h), sum_.heartbeat_write_errors, "heartbeat");
      next_hb_ = now + kS;
    }
    check_silence(now);
    update_subscriptions(now);
  }

  // Polls DDS until wall time `until` (or stop); returns false when stopped.
  bool wait_until(Clock::time_point until, const std::atomic<bool>& stop) {
    for (;;) {
      if (stop.load()) return false;
      poll(wall_now_ns());
      const auto now = Clock::now();
      if (now >= until) return true;
      std::this_thread::sleep_for(std::min<Clock::duration>(until - now, std::chrono::milliseconds(2)));
    }
  }

  const std::optional<std::pair<gnss::GpsTime, int64_t>>& first_assist() const { return first_assist_; }
  // (network data time, wall ns) from the server's heartbeats: the one furthest ahead so far;
  // network_time_updates() counts how often a later heartbeat moved it forward.
  const std::optional<std::pair<gnss::GpsTime, int64_t>>& network_time() const { return network_time_; }
  uint64_t network_time_updates() const { return network_time_updates_; }
  uint64_t network_time_heartbeats() const { return network_time_heartbeats_; }

  void on_base_epoch(Decoded<ObservationMsg>&& d, int64_t source_ns, int64_t now, bool v2) {
    if (!valid(d, sum_.invalid_observation, v2 ? topics::kAssistObservationV2 : topics::kAssistObservation)) return;
    auto& f = feeds_[d.value->source_id];
    f.last_recv_wall_ns = now;
    if (!first_assist_) first_assist_ = std::make_pair(d.value->epoch.time, now);
    if (v2) ++sum_.observations_v2; else ++sum_.observations_v1;
    if (v2) seen_v2_ = true;
    if (f.epochs.empty() || d.value->epoch.time > f.epochs.back().msg.epoch.time) {
      f.epochs.push_back({std::move(*d.value), source_ns > 0 ? std::min(source_ns, now) : now, v2});
    } else if (v2) {
      for (auto& e : f.epochs)
        if (!e.v2 && e.msg.epoch.time == d.value->epoch.time) {
          e.msg = std::move(*d.value);  // keeps the v1 copy's arrival time (it was there then)
          e.v2 = true;
          break;
        }
    }
    while (f.epochs.size() > 64) f.epochs.pop_front();
  }

  // The base epoch for rover time t: newest of the current station with time <= t (1 ms).
  // Only epochs that had arrived by `deadline_wall_ns` count: when the rover epoch was due plus
  // the base wait. A rover that runs late (a loaded machine) then uses what it would have had on
  // time, not fresher data, so an added age of data holds whatever the load.
  const ObservationMsg* base_for(const gnss::GpsTime& t, int64_t deadline_wall_ns) const {
    auto it = feeds_.find(station_);
    if (it == feeds_.end()) return nullptr;
    const ObservationMsg* best = nullptr;
    for (const auto& e : it->second.epochs)
      if (e.msg.epoch.time - t <= 1e-3 && e.arrived_wall_ns <= deadline_wall_ns) best = &e.msg;
    return best;
  }
  bool have_epoch_at(const gnss::GpsTime& t, int64_t deadline_wall_ns) const {
    const auto* b = base_for(t, deadline_wall_ns);
    return b && std::abs(b->epoch.time - t) <= 1e-3;
  }

  // One rover epoch: the engine against the current station's base epoch (if one is usable),
  // the rover's outputs (rover/output), the age CSV row and the DDS Solution.
  gnss::Status process(const gnss::ObsEpoch& re, int64_t deadline_wall_ns, std::FILE* age_csv) {
    std::string note = std::exchange(note_, "");
    const ObservationMsg* b = base_for(re.time, deadline_wall_ns);
    if (b && re.time - b->epoch.time > std::min(o_.rtk.max_age_s, o_.max_base_age_s)) b = nullptr;  // never stale
    if (b && (!engine_ || engine_station_ != station_)) {
      if (auto s = make_engine(); !s) return s;
    }
    const rtk::EpochSolution s = solve(re, b);
    const double age_s = b ? re.time - b->epoch.time : 0.0;
    if (b) {
      age_sum_ += age_s;
      ++age_n_;
    }
    auto rec = out_.write(s);
    if (!rec) return rec.error();
    fmt::print(age_csv, "{},{:.3f},{},{},{},{},{}\n", re.time.week(), re.time.tow_s(), b ? station_ : "",
               b ? fmt::format("{:.3f}", age_s) : "", rtk::to_string(s.status), s.diag.n_dd, note);
    if (*rec)
      written(ep_.sol.write(solution_msg(s, (*rec)->r_ecef_m, o_.rover_id, b ? station_ : "")),
              sum_.solution_write_errors, "solution");
    return {};
  }

  gnss::Status flush() { return out_.flush(); }
  const SolutionOutput& output() const { return out_; }

  RoverLiveSummary summary() const {
    auto s = sum_;
    const auto& c = out_.counts();
    s.epochs = c.epochs, s.fixed = c.fixed, s.floats = c.floats, s.single = c.single, s.none = c.none;
    s.mean_age_s = age_n_ ? age_sum_ / static_cast<double>(age_n_) : 0.0;
    return s;
  }
  const std::string& station() const { return station_; }
  void set_bits_log(std::FILE* f) { bits_log_ = f; }
  // The rover's source, handed the network's ephemerides as they arrive (a receiver's assistance).
  void set_assisted(RoverSource* s) { assisted_ = s; }
  // The network's navigation symbols held for the receiver's data wipeoff.
  const NavBitStore& nav_bits() const { return nav_bits_; }
  // The data time now on the rover's source's network clock (a paced receiver), if it has one.
  std::optional<gnss::GpsTime> network_data_now() const {
    if (!assisted_) return std::nullopt;
    const auto c = assisted_->clock();
    if (!c) return std::nullopt;
    return c->data_now();
  }

  // The SBAS streams' arrival against the receiver's look-ups (wipeoff_timing.hpp).
  WipeoffTiming& wipeoff_timing() { return timing_; }
  const WipeoffTiming& wipeoff_timing() const { return timing_; }
  // The position --nearest asks with (a receiver source's latest single-point position).
  void set_approx(const gnss::Vec3& p) { approx_ = p; }
  // Navigation data from the rover's own source (its navigation files; a receiver's decoded data).
  void on_navigation(const source::NavigationUpdate& u) {
    for (const auto& e : u.ephemerides) nav_.add(e);
    if (u.klobuchar) nav_.set_klobuchar(*u.klobuchar);
  }

 private:
  // The engine's epoch; without a usable base epoch a code solution, or none before the engine
  // exists (it needs the station's position).
  rtk::EpochSolution solve(const gnss::ObsEpoch& re, const ObservationMsg* b) {
    if (engine_ && b) {
      warned_no_assist_ = false;
      return engine_->process(re, &b->epoch);
    }
    ++sum_.without_assistance;
    if (!warned_no_assist_) {
      fmt::print(stderr, "ldrn_rover[{}]: no assistance{} at {}: no RTK solution until it arrives\n", o_.rover_id,
                 station_.empty() ? " (no station assigned)" : " from " + station_, re.time.to_string());
      warned_no_assist_ = true;
    }
    if (engine_) return engine_->process(re, nullptr);
    rtk::EpochSolution s;
    s.time = re.time;
    return s;
  }

  // A received sample: true when valid; an invalid one is counted in `count`, the first of
  // each topic logged with its field and reason.
  template <class T>
  bool valid(const Decoded<T>& d, size_t& count, const char* topic) {
    if (d.ok()) return true;
    if (++count == 1)
      fmt::print(stderr, "ldrn_rover[{}]: {}: invalid sample discarded ({}): {} (further ones counted only)\n",
                 o_.rover_id, topic, to_string(d.reason), d.error.message());
    return false;
  }
  // A write result: failures counted in `count`, the first of each kind logged.
  void written(const gnss::Status& st, size_t& count, const char* what) {
    if (st) return;
    if (++count == 1)
      fmt::print(stderr, "ldrn_rover[{}]: {} write failed: {} (further ones counted only)\n", o_.rover_id, what,
                 st.error().message());
  }

  // Fused navigation symbols from the server: kept for the receiver, logged.
  void on_bits(BitStreamMsg m) {
    ++sum_.bit_streams;
    if (m.stream.sig().sys == gnss::System::Sbas) ++sum_.sbas_bit_streams;
    if (bits_log_) {
      if (auto lines = nav::codecs::format_symbol_log_lines(m.stream))
        for (const auto& l : *lines) std::fprintf(bits_log_, "%s\n", l.c_str());
    }
    const gnss::GpsTime t = m.stream.t_first();
    timing_.arrived(m.stream, wall_now_ns(), network_data_now());
    nav_bits_.add(std::move(m.stream));
    if (sum_.bit_streams % 256 == 0) nav_bits_.prune(t);
  }

  // The stations whose assistance the rover reads: the current one and the next assist_candidates
  // of the server's latest list. Before the first assignment: the station --station names, else
  // the 1 + assist_candidates nearest to the rover's position by the StationInfos received (the
  // server writes a station's partition from its StationInfo on, so the rover is matched before
  // the station's first epochs, which it would otherwise miss while it waits for the list).
  std::vector<std::string> wanted_stations() const {
    std::vector<std::string> w;
    if (!station_.empty()) w.push_back(station_);
    else if (a_.station) w.push_back(*a_.station);
    else if (approx_ && candidates_.empty()) return nearest_by_info(static_cast<size_t>(1 + o_.assist_candidates));
    int extra = 0;
    for (const auto& c : candidates_) {
      if (extra >= o_.assist_candidates) break;
      if (std::find(w.begin(), w.end(), c.station_id) != w.end()) continue;
      w.push_back(c.station_id);
      ++extra;
    }
    return w;
  }

  // The n stations nearest to approx_ among those whose StationInfo the rover holds.
  std::vector<std::string> nearest_by_info(size_t n) const {
    std::vector<std::pair<double, std::string>> d;
    for (const auto& [id, f] : feeds_)
      if (f.info) d.emplace_back((f.info->arp_ecef_m - *approx_).norm(), id);
    std::sort(d.begin(), d.end());
    std::vector<std::string> w;
    for (size_t i = 0; i < std::min(n, d.size()); ++i) w.push_back(d[i].second);
    return w;
  }

  // Readers for the wanted stations (created before any is deleted, so the server never sees the
  // rover without a v2 reader while it reads v1); readers unwanted for kUnwantedReaderLingerNs
  // deleted, with their feed (the station is no longer known to be live). The v1 reader (default
  // partition: an older server writes every station there) with the first station reader, until a
  // v2 epoch shows the server writes per-station partitions.
  void update_subscriptions(int64_t now) {
    const auto want = wanted_stations();
    for (const auto& id : want) {
      auto it = readers_.find(id);
      if (it != readers_.end()) {
        it->second.unwanted_since_ns = 0;
        continue;
      }
      auto r = ObservationReaderV2::create(part_, topics::kAssistObservationV2, QosProfile::kAssist,
                                           {partitions::assist(id)});
      if (!r) {
        if (++sum_.subscription_errors == 1)
          fmt::print(stderr, "ldrn_rover[{}]: cannot subscribe to {}: {} (further ones counted only)\n", o_.rover_id,
                     partitions::assist(id), r.error().message());
        continue;
      }
      readers_.emplace(id, StationReader{std::move(*r), 0});
      ++sum_.station_subscriptions;
    }
    for (auto it = readers_.begin(); it != readers_.end();) {
      auto& r = it->second;
      if (std::find(want.begin(), want.end(), it->first) != want.end()) {
        ++it;
        continue;
      }
      if (r.unwanted_since_ns == 0) r.unwanted_since_ns = now;
      if (now - r.unwanted_since_ns < kUnwantedReaderLingerNs) {
        ++it;
        continue;
      }
      if (auto f = feeds_.find(it->first); f != feeds_.end()) {
        f->second.epochs.clear();
        f->second.last_recv_wall_ns = 0;
      }
      it = readers_.erase(it);
    }
    if (!obs_v1_ && !v1_closed_ && !readers_.empty()) {
      auto r = ObservationReaderV1::create(part_, topics::kAssistObservation, QosProfile::kAssist);
      if (r) obs_v1_.emplace(std::move(*r));
      else v1_closed_ = true;  // not fatal: only an older server needs it
    }
  }
  void close_v1_reader() {
    obs_v1_.reset();
    v1_closed_ = true;
    if (!a_.quiet)
      fmt::print(stderr, "ldrn_rover[{}]: the server writes per-station assistance (v2): v1 reader closed\n", o_.rover_id);
  }

  void request() {
    StationRequestMsg q;
    q.rover_id = o_.rover_id;
    q.seq = req_seq_++;
    if (a_.station) {
      q.mode = RequestMode::kStation;
      q.station_id = *a_.station;
    } else {
      if (!approx_) return;  // no position yet (a receiver before its first fix): asked once it has one
      q.mode = RequestMode::kNearest;
      q.r_ecef_m = *approx_;
    }
    written(ep_.req.write(q), sum_.request_write_errors, "station request");
  }

  void on_assignment(const StationAssignmentMsg& a, int64_t now) {
    candidates_ = a.candidates;
    distances_.update(candidates_);
    if (station_.empty() && !candidates_.empty()) {
      station_ = candidates_.front().station_id;
      if (!a_.quiet)
        fmt::print(stderr, "ldrn_rover[{}]: using station {} ({:.1f} m away)\n", o_.rover_id, station_,
                   candidates_.front().distance_m);
      return;
    }
    choose(now, false);
  }

  bool alive(const std::string& id, int64_t now) const {
    auto it = feeds_.find(id);
    return it != feeds_.end() && it->second.last_recv_wall_ns > 0 &&
           now - it->second.last_recv_wall_ns <= static_cast<int64_t>(o_.station_silent_s * 1e9);
  }

  StationFeedState feed_state(const std::string& id, int64_t now) const {
    StationFeedState f;
    f.live = alive(id, now);
    if (auto it = feeds_.find(id); it != feeds_.end() && !it->second.epochs.empty())
      f.newest_epoch = it->second.epochs.back().msg.epoch.time;
    return f;
  }

  // The station choice (rover/live/station_choice.hpp) on the rover's own distance table and feeds.
  // on_silence: called from the silence check (the current station silent), else on an assignment.
  void choose(int64_t now, bool on_silence) {
    const auto sw = choose_station(station_, distances_, [&](const std::string& id) { return feed_state(id, now); },
                                   o_.nearer_switch_ratio);
    if (!sw || (on_silence != (sw->reason == SwitchReason::kSilent))) return;
    const auto dist = [&](const std::string& id) { return distances_.distance_m(id).value_or(0.0); };
    if (sw->reason == SwitchReason::kSilent) {
      const auto it = feeds_.find(station_);
      const double silent_s = it == feeds_.end() ? 0.0 : static_cast<double>(now - it->second.last_recv_wall_ns) * 1e-9;
      fmt::print(stderr, "ldrn_rover[{}]: station {} silent for {:.2f} s: switching to {} ({:.1f} m away, the nearest live)\n",
                 o_.rover_id, station_, silent_s, sw->station, dist(sw->station));
      note_ = fmt::format("switch {}->{} after {:.2f}s", station_, sw->station, silent_s);
    } else {
      if (!a_.quiet)
        fmt::print(stderr, "ldrn_rover[{}]: station {} ({:.1f} m away) is nearer than {} ({:.1f} m): switching\n",
                   o_.rover_id, sw->station, dist(sw->station), station_, dist(station_));
      note_ = fmt::format("switch {}->{}: nearer", station_, sw->station);
    }
    station_ = sw->station;
    ++sum_.switches;
    if (sw->reason == SwitchReason::kSilent) request();
  }

  void check_silence(int64_t now) {
    if (station_.empty()) return;
    auto it = feeds_.find(station_);
    const int64_t last = it == feeds_.end() ? 0 : it->second.last_recv_wall_ns;
    if (last == 0 || alive(station_, now)) return;
    choose(now, true);
  }

  gnss::Status make_engine() {
    auto it = feeds_.find(station_);
    if (it == feeds_.end() || !it->second.info) return {};  // no position yet: wait for StationInfo
    const auto& info = *it->second.info;
    auto ant = load_antenna_models(o_.rtk, info.antenna_type);
    if (!ant) return ant.error();
    auto table = load_difference_table(o_.rtk);
    if (!table) return table.error();
    engine_ = std::make_unique<rtk::RtkEngine>(o_.rtk, nav_, info.arp_ecef_m, ant->models, std::move(*table));
    engine_station_ = station_;
    return {};
  }

  const Participant& part_;
  const RoverLiveArgs& a_;
  LiveOptions o_;
  Endpoints ep_;
  std::map<std::string, StationReader> readers_;  // by station id
  std::optional<ObservationReaderV1> obs_v1_;
  bool v1_closed_ = false, seen_v2_ = false;
  nav::NavStore& nav_;
  std::optional<gnss::Vec3> approx_;
  RoverSource* assisted_ = nullptr;
  std::map<std::string, StationFeed> feeds_;
  std::vector<StationCandidateMsg> candidates_;
  StationDistances distances_;  // every station's latest distance from the server's lists
  std::string station_, engine_station_, note_;
  std::unique_ptr<rtk::RtkEngine> engine_;
  SolutionOutput out_;
  std::optional<std::pair<gnss::GpsTime, int64_t>> first_assist_, network_time_;
  RoverLiveSummary sum_;
  NavBitStore nav_bits_;
  WipeoffTiming timing_;
  std::FILE* bits_log_ = nullptr;
  double age_sum_ = 0;
  size_t age_n_ = 0;
  bool warned_no_assist_ = false;
  uint32_t req_seq_ = 0, hb_seq_ = 0;
  uint64_t network_time_updates_ = 0, network_time_heartbeats_ = 0;
  int64_t next_request_ = 0, next_hb_ = 0;
};

int fail(const gnss::Error& e) {
  fmt::print(stderr, "error: {}\n", e.message());
  return 2;
}

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

// What only the live rover writes: the age of data per epoch and the navigation symbols received.
struct LiveFiles {
  std::string age_path, bits_path;
  File age, bits;
};

gnss::Result<LiveFiles> open_live_files(const RoverLiveArgs& a) {
  LiveFiles f;
  f.age_path = a.out_age_csv.empty() ? a.out_pos + ".age.csv" : a.out_age_csv;
  f.bits_path = a.out_bits_log.empty() ? a.out_pos + ".navbits.txt" : a.out_bits_log;
  f.age.reset(std::fopen(f.age_path.c_str(), "w"));
  if (!f.age) return gnss::Error{f.age_path, "cannot open for writing"};
  f.bits.reset(std::fopen(f.bits_path.c_str(), "w"));
  if (!f.bits) return gnss::Error{f.bits_path, "cannot open for writing"};
  std::fputs("gps_week,gps_tow_s,station,age_s,status,n_dd,note\n", f.age.get());
  std::fputs("# ldrn nav symbols received by the rover (server's fused streams): gps_week tow_s sat sig "
             "symbol_period_s hex\n", f.bits.get());
  return f;
}

gnss::Result<SolutionOutput> open_output(const RoverLiveArgs& a, const LiveOptions& o, const source::SourceMetadata& m) {
  solution::PosHeaderInfo hi;
  hi.input_files = {m.origin};
  for (const auto& n : a.nav_paths) hi.input_files.push_back(n);
  hi.options = {{"pos mode", "Kinematic (live, DDS assistance)"},
                {"station", a.station ? *a.station : "nearest"},
                {"rover id", o.rover_id}};
  SolutionOutputOptions so;
  so.pos_path = a.out_pos;
  so.diag_path = a.out_diag;
  so.nmea_path = a.out_nmea;
  so.rover_delta_hen_m = m.antenna_delta_hen_m.value_or(gnss::Vec3::Zero());
  return SolutionOutput::open(so, hi);
}

// The position --nearest ranks stations by: [live] approx_ecef_m, else the source's approximate
// antenna position (a RINEX header's APPROX POSITION XYZ + ANTENNA: DELTA H/E/N).
std::optional<gnss::Vec3> approx_position(const LiveOptions& o, const source::SourceMetadata& m) {
  if (o.approx_ecef_m) return gnss::Vec3{(*o.approx_ecef_m)[0], (*o.approx_ecef_m)[1], (*o.approx_ecef_m)[2]};
  return m.approx_arp_ecef_m;
}

// The rover's own epochs from its source, the navigation data that came with each handed to the
// node. next(): nullopt at the end of the stream or on a source error (then error()).
class OwnEpochs {
 public:
  // follow_position: the source's approximate position (a receiver's fix) is what --nearest asks with.
  OwnEpochs(RoverSource& src, Live& live, bool follow_position) : src_(src), live_(live), follow_position_(follow_position) {}
  std::optional<source::SourceEpoch> next() {
    if (error_) return std::nullopt;
    auto r = src_.next();
    if (!r) {
      error_ = r.error();
      return std::nullopt;
    }
    if (auto u = src_.take_navigation(); !u.empty()) live_.on_navigation(u);
    if (follow_position_)
      if (const auto& p = src_.metadata().approx_arp_ecef_m) live_.set_approx(*p);
    return std::move(*r);
  }
  const std::optional<gnss::Error>& error() const { return error_; }
  RoverSource& source() { return src_; }

 private:
  RoverSource& src_;
  Live& live_;
  bool follow_position_;
  std::optional<gnss::Error> error_;
};

// The replay clock: --sync-wall, else aligned to the network time of the server's heartbeat (the
// first assistance epoch as fallback: it lags the network by the added age of data), else the
// wall clock now. Rover epochs before the network time are skipped.
ReplayClock align_clock(const RoverLiveArgs& a, const LiveOptions& o, Live& live, OwnEpochs& own,
                        std::optional<source::SourceEpoch>& re, const std::atomic<bool>& stop) {
  if (const auto c = own.source().clock()) return *c;  // paced on the network's clock (--start, sync)
  if (a.sync_wall_s) return ReplayClock{re->epoch.time, wall_from_unix_s(*a.sync_wall_s), a.speed};
  const auto deadline = Clock::now() + std::chrono::milliseconds(static_cast<int64_t>(o.start_timeout_s * 1000));
  // Two heartbeats: the first network time a server knows can come from a station epoch that
  // reached it late (before discovery completed); the next one, a second of data later at most,
  // is the better of the two when it puts the network further ahead.
  while ((!live.network_time() || live.network_time_heartbeats() < 2) && Clock::now() < deadline && !stop.load())
    live.wait_until(Clock::now() + std::chrono::milliseconds(5), stop);
  const auto& f = live.network_time() ? live.network_time() : live.first_assist();
  if (!f) {
    fmt::print(stderr, "ldrn_rover[{}]: no assistance received within {} s: running without (no RTK solutions)\n",
               o.rover_id, o.start_timeout_s);
    return ReplayClock{re->epoch.time, Clock::now(), a.speed};
  }
  const auto wall = Clock::time_point(std::chrono::nanoseconds(f->second));
  while (re && re->epoch.time < f->first - 1e-3) re = own.next();
  if (!a.quiet) fmt::print(stderr, "ldrn_rover[{}]: aligned to the network at {}\n", o.rover_id, f->first.to_string());
  return ReplayClock{f->first, std::chrono::time_point_cast<Clock::duration>(wall), a.speed};
}

// Plays the rover epochs in time, each not before it is due at its source; returns 0, or 2 when an
// output failed.
int replay(const RoverLiveArgs& a, const LiveOptions& o, Live& live, OwnEpochs& own,
           std::optional<source::SourceEpoch> re, ReplayClock clock, std::FILE* age_csv, const std::atomic<bool>& stop) {
  // base_wait_ms is data time: at N x speed the rover waits base_wait_ms / N of wall time.
  const auto base_wait =
      std::chrono::microseconds(std::max<int64_t>(1000, static_cast<int64_t>(o.base_wait_ms * 1000.0 / a.speed)));
  uint64_t realigned = live.network_time_updates();
  const bool follow_network = !a.sync_wall_s && !own.source().clock();
  while (re && !stop.load()) {
    // Without --sync-wall the replay follows the network time: when a heartbeat shows the network
    // further ahead than the clock was aligned to (it was aligned to a late station), move on.
    if (follow_network && live.network_time() && live.network_time_updates() != realigned) {
      realigned = live.network_time_updates();
      const auto& f = *live.network_time();
      const auto wall = Clock::time_point(std::chrono::nanoseconds(f.second));
      const ReplayClock c{f.first, std::chrono::time_point_cast<Clock::duration>(wall), a.speed};
      if (c.wall_at(re->epoch.time) < clock.wall_at(re->epoch.time)) clock = c;
    }
    const gnss::GpsTime t = re->epoch.time;
    const auto due = std::max(clock.wall_at(t), re->due_wall);
    if (!live.wait_until(due, stop)) break;
    own.source().epoch_played(t, due);
    // Give the base epoch of this time a moment to arrive: until base_wait after the epoch was due.
    const auto limit = clock.wall_at(t) + base_wait;
    const int64_t deadline_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(limit.time_since_epoch()).count();
    const auto wait0 = Clock::now();
    while (!live.have_epoch_at(t, deadline_ns) && Clock::now() < limit && !stop.load())
      live.wait_until(Clock::now() + std::chrono::milliseconds(1), stop);
    own.source().base_waited(t, std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - wait0));
    if (auto st = live.process(re->epoch, deadline_ns, age_csv); !st) return fail(st.error());
    own.source().epoch_published(t);
    re = own.next();
  }
  return 0;
}

void print_summary(const RoverLiveArgs& a, const LiveOptions& o, const RoverLiveSummary& s, const Live& live,
                   const LiveFiles& f) {
  fmt::print(stderr,
             "ldrn_rover[{}]: {} epochs: {} fixed, {} float, {} single, {} none; {} without assistance, {} station "
             "switches, {} station subscriptions, mean age of data {:.3f} s; base epochs received {} v2, {} v1; {} navigation bit streams ({} SBAS); invalid samples discarded: "
             "{} station info, {} observation, {} ephemeris, {} bit stream, {} heartbeat, {} assignment; write "
             "errors: {} solution, {} heartbeat, {} station request -> {}, {}, {}, {}, {}\n",
             o.rover_id, s.epochs, s.fixed, s.floats, s.single, s.none, s.without_assistance, s.switches,
             s.station_subscriptions, s.mean_age_s,
             s.observations_v2, s.observations_v1, s.bit_streams, s.sbas_bit_streams, s.invalid_station_info, s.invalid_observation, s.invalid_ephemeris,
             s.invalid_bit_stream, s.invalid_heartbeat, s.invalid_assignment, s.solution_write_errors,
             s.heartbeat_write_errors, s.request_write_errors, a.out_pos, live.output().diag_path(),
             live.output().nmea_path(), f.age_path, f.bits_path);
}

// The rover's receiver on the [source] streams: the receiver options of [source]
// receiver_config, no position; paced on the network's clock with --start and a sync wall time.
gnss::Result<std::unique_ptr<ReceiverRoverSource>> open_receiver_source(const RoverLiveArgs& a, const LiveOptions& o,
                                                                        const std::atomic<bool>& stop) {
  if (!a.rinex_path.empty() || !a.nav_paths.empty())
    return gnss::Error{"--rinex", "the rover's observations come from its receiver ([source] kind = \"" + o.streams.kind +
                                      "\"): no --rinex or --nav (ephemerides come from the network and the signals)"};
  ReceiverRoverSourceOptions ro;
  auto specs = source::stream_specs(o.streams);
  if (!specs) return specs.error();
  ro.receiver.streams = std::move(*specs);
  auto rx = sdr::receiver_options(o.receiver_config, {}, rover_receiver_defaults());
  if (!rx) return rx.error();
  ro.receiver.receiver = *rx;
  ro.receiver.receiver.position_ecef_m.reset();
  // [live] approx_ecef_m: a rough position for assisted acquisition until the receiver's own fix.
  if (o.approx_ecef_m) ro.receiver.receiver.approx_position_ecef_m = gnss::Vec3((*o.approx_ecef_m)[0], (*o.approx_ecef_m)[1], (*o.approx_ecef_m)[2]);
  ro.receiver.realtime = o.realtime;
  ro.samples_on_network_clock = o.samples_on_network_clock;
  ro.receiver.marker_name = o.rover_id;
  if (!a.start.empty()) {
    auto t = gnss::parse_gps_time(a.start);
    if (!t) return gnss::Error{"--start", "a GPS time (\"WEEK:TOW\" or a GPST date), " + t.error().what};
    ro.pacing.start = *t;
    if (!a.sync_wall_s && a.sync_wall_file.empty())
      return gnss::Error{"--start", "with --sync-wall or --sync-wall-file (the network's clock)"};
  } else if (!a.sync_wall_file.empty() || !a.ready_file.empty()) {
    return gnss::Error{"--sync-wall-file", "--sync-wall-file and --ready-file need --start"};
  }
  ro.pacing.speed = a.speed;
  if (ro.pacing.start) ro.pacing.sync_wall_s = a.sync_wall_s;
  ro.pacing.sync_wall_file = a.sync_wall_file;
  ro.pacing.ready_file = a.ready_file;
  ro.rinex_out = a.out_rinex.empty() ? a.out_pos + ".obs" : a.out_rinex;
  return ReceiverRoverSource::open(std::move(ro), &stop);
}

}  // namespace

int run_rover_live(const RoverLiveArgs& a) {
  static const std::atomic<bool> never{false};
  return run_rover_live(a, never, nullptr);
}

int run_rover_live(const RoverLiveArgs& a, const std::atomic<bool>& stop, RoverLiveSummary* summary_out) {
  auto o = load_live_options(a.config_path, a.sets);
  if (!o) return fail(o.error());
  if (!o->receiver_source()) {
    if (a.rinex_path.empty() || a.nav_paths.empty())
      return fail({a.config_path.empty() ? "--rinex" : a.config_path,
                   "[source] kind = \"rinex\" (the default) replays --rinex FILE with --nav FILE"});
    if (!a.start.empty() || !a.sync_wall_file.empty() || !a.ready_file.empty())
      return fail({"--start", "--start, --sync-wall-file and --ready-file are for a receiver source ([source] kind)"});
    auto src = RinexRoverSource::open({a.rinex_path, a.nav_paths, a.quiet});
    if (!src) return fail(src.error());
    return run_rover_live(a, **src, stop, summary_out);
  }
  auto src = open_receiver_source(a, *o, stop);
  if (!src) return fail(src.error());
  if (!a.quiet) fmt::print(stderr, "ldrn_rover[{}]: {}\n", o->rover_id, (*src)->describe());
  return run_rover_live(a, **src, stop, summary_out);
}

int run_rover_live(const RoverLiveArgs& args, RoverSource& src, const std::atomic<bool>& stop, RoverLiveSummary* summary_out) {
  // A copy: a source paced on the network's clock brings its speed (a sync file's) once it starts.
  RoverLiveArgs a = args;
  auto o = load_live_options(a.config_path, a.sets);
  if (!o) return fail(o.error());
  if (a.domain_id) o->domain_id = *a.domain_id;
  if (!(a.speed > 0) || a.speed > 1000) return fail({"--speed", "must be in (0, 1000]"});
  auto approx = approx_position(*o, src.metadata());
  // A receiver with no known position: --nearest asks with its first fix.
  const bool follow_position = !approx && o->receiver_source();
  if (!approx && !a.station && !follow_position)
    return fail({src.metadata().origin, "--nearest needs [live] approx_ecef_m or APPROX POSITION XYZ"});
  auto part = Participant::create(o->domain_id);
  if (!part) return fail(part.error());
  auto ep = make_endpoints(*part);
  if (!ep) return fail(ep.error());
  auto out = open_output(a, *o, src.metadata());
  if (!out) return fail(out.error());
  auto files = open_live_files(a);
  if (!files) return fail(files.error());

  nav::NavStore nav;  // from the source (take_navigation) and over DDS
  Live live(*part, a, *o, std::move(*ep), nav, approx, std::move(*out));
  live.set_bits_log(files->bits.get());
  live.set_assisted(&src);
  NavBitWipeoffSource wipeoff(live.nav_bits());
  wipeoff.set_observer([&live](const gnss::SatId& sat, const gnss::Signal& sig, const gnss::GpsTime& t, bool found) {
    live.wipeoff_timing().asked(sat, sig, t, found, wall_now_ns(), live.network_data_now());
  });
  src.set_wipeoff_source(&wipeoff);
  src.set_poll_hook([&live] { live.poll(wall_now_ns()); });
  OwnEpochs own(src, live, follow_position);
  std::optional<source::SourceEpoch> re = own.next();
  if (!re) return fail(own.error().value_or(gnss::Error{src.metadata().origin, "no observation epochs"}));
  if (const auto c = src.clock()) a.speed = c->speed;
  const ReplayClock clock = align_clock(a, *o, live, own, re, stop);
  int rc = replay(a, *o, live, own, std::move(re), clock, files->age.get(), stop);
  src.set_poll_hook({});
  if (auto st = live.flush(); !st) rc = fail(st.error());
  if (auto st = src.finish(); !st) rc = fail(st.error());
  if (own.error()) rc = fail(*own.error());
  if (!a.quiet)
    for (const auto& l : src.summary_lines(0)) fmt::print(stderr, "{}\n", l);
  const auto s = live.summary();
  if (!a.quiet) {
    print_summary(a, *o, s, live, *files);
    if (live.wipeoff_timing().summary().streams > 0)
      fmt::print(stderr, "ldrn_rover[{}]: SBAS wipeoff timing: {}\n", o->rover_id, live.wipeoff_timing().summary_line(a.speed));
  }
  if (summary_out) *summary_out = s;
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // let the last Solution go out
  return rc;
}

}  // namespace ldrn::rover
