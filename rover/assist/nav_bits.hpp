#pragma once
// The navigation data symbols a rover holds from the network: the server's fused BitStreams
// (LNAV predictions, SBAS observations), kept per satellite signal and span, to wipe the data
// modulation off the signals it tracks (coherent integration beyond one symbol; the receiver is
// a later issue) and to log what arrived (symbol log format, common/nav/codecs/symbol_log.hpp).
// Pure: times are passed in.
#include <cstdint>
#include <map>
#include <optional>
#include <utility>
#include <vector>

#include "common/gnss/result.hpp"
#include "common/nav/codecs/symbol_log.hpp"
#include "proto/convert.hpp"
#include "proto/messages.hpp"

namespace ldrn::rover {

class NavBitStore {
 public:
  explicit NavBitStore(double keep_s = 60.0) : keep_s_(keep_s) {}
  // Adds a stream; a later stream of the same satellite, signal and first-symbol time replaces it.
  void add(proto::BitStreamMsg m);
  // The symbol of sat on sig at transmit time t, when a held stream covers t.
  std::optional<uint8_t> symbol_at(const gnss::SatId& sat, const gnss::Signal& sig, const gnss::GpsTime& t) const;
  // Drops streams that ended more than keep_s before t.
  void prune(const gnss::GpsTime& t);
  size_t streams() const;

 private:
  double keep_s_;
  std::map<std::pair<gnss::SatId, gnss::Signal>, std::map<int64_t, proto::BitStreamMsg>> by_sig_;  // key: t_first ns
};

// A stream as symbol log lines, one per GPS second: the stream must start on a whole second and
// last whole seconds at a whole number of symbols per second (LNAV subframes: 6 lines of 50).
gnss::Result<std::vector<nav::codecs::SymbolLogLine>> symbol_log_lines(const proto::BitStreamMsg& m);

}  // namespace ldrn::rover
