#pragma once
// Collects the stations' bit streams of one span (same satellite, signal, first-symbol time,
// period, length and kind) until they are voted (fuse_bits). A span is due when
//   (a) every regular station has sent its stream: a station is regular for a signal (satellite,
//       signal, kind) when it sent a stream of it within the last expect_recent_s of wall time;
//       this rule applies once the signal has been heard for window_ms (before, a station that
//       has not started yet cannot be known to be missing), or
//   (b) window_ms of wall time have passed since the span's first stream arrived (stragglers and
//       stations that stopped tracking the satellite are not waited for longer), or
//   (c) for observed streams (SBAS symbols as demodulated) only, when observed_quorum > 0: that
//       many stations have sent the span and their symbols agree, every one of them. The rover's
//       SBAS tracking waits for these symbols by a fixed lag (the rover's `sbas_lag_s`), so their
//       latency is worth more than the votes of the slowest stations: (a) makes it the slowest
//       regular station's, (c) the quorum-th fastest's. Unanimity keeps the vote's protection: a
//       span on which the first stations disagree waits for (a) or (b). Predicted streams are
//       published ahead of their symbols and gain nothing from (c).
// (a) keeps the fused stream's latency at the slowest regular station's instead of a fixed
// window, which matters for SBAS: the rover's SBAS tracking runs behind its samples by the whole
// network latency; (b) bounds it. A stream of a span already voted is late: it is not voted
// again (a second vote from fewer streams would replace the first at the rover), only counted;
// its station is regular from then on, so the next spans wait for it. A late stream of a span
// voted by (c) is still compared with the vote (its symbols that differ are counted per station,
// late_disagreeing_symbols()), so the monitoring of each station's demodulation keeps every
// station. Pure: wall times are passed in.
#include <cstdint>
#include <deque>
#include <map>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "proto/messages.hpp"

namespace ldrn::server {

struct FusionCollectorOptions {
  int window_ms = 1000;
  double expect_recent_s = 10.0;
  int observed_quorum = 0;  // rule (c); 0 = off
};

class FusionCollector {
 public:
  explicit FusionCollector(FusionCollectorOptions o) : o_(o) {}
  // Adds one station's stream (not a fused one: callers archive those and stop). False when its
  // span was already voted (counted in late()).
  bool add(proto::BitStreamMsg m, int64_t now_ns);
  // The spans due at now_ns, each with its streams in arrival order; they are removed.
  std::vector<std::vector<proto::BitStreamMsg>> take_due(int64_t now_ns);
  size_t pending() const { return slots_.size(); }
  // Spans voted because every regular station had sent / because the window elapsed; streams
  // that came after their span was voted.
  uint64_t closed_complete() const { return complete_; }
  uint64_t closed_by_window() const { return by_window_; }
  uint64_t closed_by_quorum() const { return by_quorum_; }
  uint64_t late() const { return late_; }
  // Symbols of late streams that differ from the vote of their span (rule (c) spans), per station.
  const std::map<std::string, uint64_t>& late_disagreeing_symbols() const { return late_disagree_; }

 private:
  using SigKey = std::tuple<gnss::SatId, gnss::Signal, nav::SymbolKind>;
  using SpanId = std::tuple<int64_t, int64_t, size_t>;  // t_first_ns, period_ns, symbols
  struct Slot {
    int64_t first_wall_ns = 0;
    std::vector<proto::BitStreamMsg> streams;
  };
  struct Heard {
    int64_t since_ns = 0;                    // signal heard continuously (within expect_recent_s) since
    std::map<std::string, int64_t> last_ns;  // per station
    struct Voted {
      SpanId id;
      std::vector<uint8_t> symbols;  // the unanimous quorum's symbols (rule (c)); empty otherwise
    };
    std::deque<Voted> voted;  // the latest spans voted, oldest first (bounded)
  };
  bool complete(const SigKey& sk, const Slot& slot, int64_t now_ns) const;
  bool quorum(const SigKey& sk, const Slot& slot) const;
  FusionCollectorOptions o_;
  std::map<std::pair<SigKey, SpanId>, Slot> slots_;
  std::map<SigKey, Heard> heard_;
  uint64_t complete_ = 0, by_window_ = 0, by_quorum_ = 0, late_ = 0;
  std::map<std::string, uint64_t> late_disagree_;
};

}  // namespace ldrn::server
