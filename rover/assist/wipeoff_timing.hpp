#pragma once
// When the network's symbols reach the rover against when its receiver needs them (issue 10: the
// SBAS wipeoff's latency budget, `[wipeoff] sbas_lag_s`). Each stream that arrives
// (arrived(), at wall time now_ns) and each look-up the receiver makes (asked(): the channel asks
// for a symbol before it integrates across its leading edge, and again at every round while the
// symbol is unknown; its first ask is at most one receiver round before the interval that needs
// it) are timed on one wall clock. For every stream of a tracked system:
//   margin = t_first_ask − t_arrival   (wall s; ≥ 0: it was there when first asked for)
// where t_first_ask is the first look-up of any of its symbols: if one was asked for before the
// stream arrived (a miss), the earliest such ask, and the margin is negative (late by −margin);
// else the first look-up after it arrived. Streams no look-up ever fell in are counted apart
// (unused: a satellite the receiver did not track, or dated no channel). A miss is also
// classified by what the store held at that moment: nothing yet at or after the symbol's time
// (ahead: the symbol has not arrived yet) or a later stream only (gap: the symbol's own stream
// never came, or was lost).
// On a network's clock (data_now passed in: the replay clock's data time at that wall time) the
// ages in data time are kept as well: a stream's arrival age, data_now − the transmit time of the
// end of its last symbol (the GEO travel time, ≈ 0.12-0.14 s, + the network's latency), and a
// first ask's age, data_now − the transmit time of the symbol asked for (the travel time + the
// rover's SBAS lag − its look-ahead); their difference is the margin in data time.
// Multiply the wall margins by the replay speed for data seconds. Pure: wall times are passed in; memory bounded
// (asks and arrivals older than keep_s of transmit time behind the newest are dropped).
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "common/gnss/ids.hpp"
#include "common/gnss/time.hpp"
#include "common/nav/symbol_stream.hpp"

namespace ldrn::rover {

struct WipeoffTimingOptions {
  std::set<gnss::System> systems{gnss::System::Sbas};  // the systems timed
  double keep_s = 30.0;  // transmit time kept behind the newest symbol asked for or arrived, > 0
};

struct WipeoffTimingSummary {
  int64_t streams = 0;             // arrived, of the timed systems (a repeat of a held span not again)
  int64_t streams_late = 0;        // margin < 0
  int64_t streams_early = 0;       // margin ≥ 0
  int64_t misses_ahead = 0;        // look-ups missed with no stream at or after the symbol's time yet
  int64_t misses_gap = 0;          // ... with a later stream held
  std::vector<double> margins_s;   // one per used stream, in the order their margins were taken
  std::vector<double> arrival_ages_s;  // data s, per stream arrived with a data time
  std::vector<double> ask_ages_s;      // data s, per first ask (of a symbol) with a data time
  int64_t streams_unused() const { return streams - streams_late - streams_early; }  // no look-up fell in (yet)
  // Quantile p in [0, 1] of margins_s (nearest rank), none when empty.
  std::optional<double> margin_quantile_s(double p) const { return quantile(margins_s, p); }
  static std::optional<double> quantile(const std::vector<double>& v, double p);
};

class WipeoffTiming {
 public:
  explicit WipeoffTiming(WipeoffTimingOptions o = {}) : o_(std::move(o)) {}
  void arrived(const nav::SymbolStream& s, int64_t now_ns, std::optional<gnss::GpsTime> data_now = std::nullopt);
  void asked(const gnss::SatId& sat, const gnss::Signal& sig, const gnss::GpsTime& t, bool found, int64_t now_ns,
             std::optional<gnss::GpsTime> data_now = std::nullopt);
  const WipeoffTimingSummary& summary() const { return sum_; }
  // One line for the rover's summary (margins in ms of wall time and, × speed, of data time).
  std::string summary_line(double speed) const;

 private:
  using Sig = std::pair<gnss::SatId, gnss::Signal>;
  struct Arrival {
    int64_t t_end_ns = 0;
    int64_t arrival_ns = 0;
    bool decided = false;  // margin taken
  };
  struct PerSig {
    std::map<int64_t, Arrival> streams;      // by t_first ns
    std::map<int64_t, int64_t> first_miss;   // symbol time ns -> wall ns of its first (missed) ask
    int64_t newest_asked_ns = 0;             // the latest symbol time asked for (its first ask's age kept)
    int64_t newest_end_ns = 0;               // the latest end of an arrived stream
    int64_t newest_ns = 0;                   // the latest time seen (ask or stream end)
  };
  bool timed(const gnss::SatId& sat) const { return o_.systems.count(sat.sys) > 0; }
  void prune(PerSig& p);
  WipeoffTimingOptions o_;
  std::map<Sig, PerSig> by_sig_;
  WipeoffTimingSummary sum_;
};

}  // namespace ldrn::rover
