#pragma once
// Server aggregation logic, pure (no DDS, SQLite, threads or clocks: times are passed in).
//
//  * Registry: what the server knows of each station (info, last epoch, rate, latency, satellites)
//    and of each rover (last seen); nearest-station ranking.
//  * AgeOfDataQueue: holds each station's epochs and releases epoch t once the network time has
//    reached t + age (deliver the newest epoch with time <= latest_time - age). The network time
//    is the latest epoch time received from any station, extrapolated between epochs with the
//    data-time/wall-time rate averaged since the first epoch, by less than one epoch interval
//    (so a 1 Hz network still honours a 200 ms age, and never releases early).
//  * fuse_bits: majority vote per symbol over stations' bit streams of one satellite/signal/span.
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common/gnss/result.hpp"
#include "proto/messages.hpp"

namespace ldrn::server {

struct StationState {
  proto::StationInfoMsg info;
  bool has_info = false;
  std::optional<gnss::GpsTime> last_epoch_time;
  int64_t last_recv_wall_ns = 0;
  uint64_t epochs = 0;
  uint64_t seq_gaps = 0;           // missing sequence numbers observed
  std::optional<uint32_t> last_seq;
  double rate_hz = 0;              // from the last two epoch times
  double latency_ms = 0;           // EMA of receive - publish wall time
  int n_sats = 0, n_signals = 0;
};

struct RoverState {
  int64_t last_seen_wall_ns = 0;
  std::optional<proto::SolutionMsg> last_solution;
  std::string assigned_station;
};

class Registry {
 public:
  void on_info(const proto::StationInfoMsg& s);
  bool known(const std::string& station) const;
  void on_epoch(const proto::ObservationMsg& m, int64_t recv_wall_ns);
  void on_rover(const std::string& rover, int64_t wall_ns);
  void on_solution(const proto::SolutionMsg& s, int64_t wall_ns);
  // Stations with info and an epoch within silent_after_ns, nearest to r first (at most n).
  std::vector<proto::StationCandidateMsg> nearest(const gnss::Vec3& r_ecef_m, int64_t now_wall_ns,
                                                  int64_t silent_after_ns, size_t n) const;
  const std::map<std::string, StationState>& stations() const { return stations_; }
  std::map<std::string, RoverState>& rovers() { return rovers_; }
  const std::map<std::string, RoverState>& rovers() const { return rovers_; }

 private:
  std::map<std::string, StationState> stations_;
  std::map<std::string, RoverState> rovers_;
};

class AgeOfDataQueue {
 public:
  explicit AgeOfDataQueue(double age_s = 0) : age_s_(age_s) {}
  void set_age(double age_s) { age_s_ = age_s; }
  double age_s() const { return age_s_; }
  void push(proto::ObservationMsg m, int64_t recv_wall_ns);
  // Epochs due at wall time now (in time order per station).
  std::vector<proto::ObservationMsg> pop_due(int64_t now_wall_ns);
  // Network time estimate at wall time now (nullopt before the first epoch).
  std::optional<gnss::GpsTime> network_time(int64_t now_wall_ns) const;
  size_t pending() const;

 private:
  double age_s_;
  std::map<std::string, std::deque<proto::ObservationMsg>> q_;
  std::optional<gnss::GpsTime> latest_t_, first_t_;
  int64_t latest_wall_ns_ = 0, first_wall_ns_ = 0;
  double rate_ = 1.0;          // data seconds per wall second
  double max_extrapolate_s_ = 1.0;
};

// What a vote found: symbols where at least one stream differs from the fused symbol, symbols
// decided by a tie (the first stream's symbol kept), and per source the symbols it lost the vote on.
struct FusionReport {
  size_t symbols = 0;
  size_t disagreeing_symbols = 0;
  size_t tied_symbols = 0;
  // source id -> symbols a strict majority voted against (a tie, where the first stream's symbol
  // is kept, is in tied_symbols and outvotes nobody: two streams cannot say which is wrong)
  std::map<std::string, size_t> outvoted;
};

// Majority vote over bit streams of the same satellite, signal, first-symbol time, period and
// length (callers group them). Ties keep the first stream's symbol. n_agree: the number of
// streams equal to the fused symbols everywhere. Fails on an empty input or mismatched streams.
gnss::Result<proto::BitStreamMsg> fuse_bits(const std::vector<proto::BitStreamMsg>& in, const std::string& fused_id,
                                            FusionReport* report = nullptr);

// Running totals of the server's votes, per bit kind of the inputs (predicted / observed), for
// the status page.
struct FusionStats {
  uint64_t fused_streams = 0;
  uint64_t input_streams = 0;
  uint64_t symbols = 0;
  uint64_t disagreeing_symbols = 0;
  uint64_t tied_symbols = 0;
  std::map<std::string, uint64_t> outvoted;  // per source station
  void add(const FusionReport& r, size_t n_inputs);
};

}  // namespace ldrn::server
