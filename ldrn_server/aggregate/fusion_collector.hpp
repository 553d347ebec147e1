#pragma once
// Collects the stations' bit streams of one span (same satellite, signal, first-symbol time,
// period, length and kind) until they are voted (fuse_bits). A span is due when
//   (a) every station expected for it has sent its stream: the stations that sent a stream of the
//       same satellite, signal and kind within the last expect_recent_s of wall time before the
//       span's first stream arrived (none: the first span of a signal waits for (b)), or
//   (b) window_ms of wall time have passed since its first stream arrived (stragglers and
//       stations that stopped tracking the satellite are not waited for longer).
// (a) keeps the fused stream's latency at the slowest regular station's instead of a fixed
// window, which matters for SBAS: the rover's SBAS tracking runs behind its samples by the whole
// network latency; (b) bounds it. A station heard for the first time on a satellite is expected
// from its next span on. Pure: wall times are passed in.
#include <cstdint>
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
};

class FusionCollector {
 public:
  explicit FusionCollector(FusionCollectorOptions o) : o_(o) {}
  // Adds one station's stream (not a fused one: callers archive those and stop).
  void add(proto::BitStreamMsg m, int64_t now_ns);
  // The spans due at now_ns, each with its streams in arrival order, oldest span first; they
  // are removed.
  std::vector<std::vector<proto::BitStreamMsg>> take_due(int64_t now_ns);
  size_t pending() const { return slots_.size(); }
  // Spans voted because every expected station had sent / because the window elapsed.
  uint64_t closed_complete() const { return complete_; }
  uint64_t closed_by_window() const { return by_window_; }

 private:
  using SigKey = std::tuple<gnss::SatId, gnss::Signal, nav::SymbolKind>;
  struct SpanKey {
    SigKey sig;
    int64_t t_first_ns, period_ns;
    size_t n;
    auto operator<=>(const SpanKey&) const = default;
  };
  struct Slot {
    int64_t first_wall_ns = 0;
    std::set<std::string> expected;  // at the first stream's arrival
    std::vector<proto::BitStreamMsg> streams;
    bool complete() const;
  };
  FusionCollectorOptions o_;
  std::map<SpanKey, Slot> slots_;
  std::map<SigKey, std::map<std::string, int64_t>> heard_;  // last wall time per station
  uint64_t complete_ = 0, by_window_ = 0;
};

}  // namespace ldrn::server
