#pragma once
// The navigation data symbols a rover holds from the network: the server's fused streams (LNAV
// predictions, SBAS observations; common/nav/symbol_stream.hpp), kept per satellite signal and
// first-symbol time, to wipe the data modulation off the signals it tracks (coherent integration
// beyond one symbol: wipeoff_symbols.hpp hands them to the receiver). The rover logs what arrived with
// nav::codecs::format_symbol_log_lines. Pure: times are passed in.
#include <cstdint>
#include <map>
#include <optional>
#include <utility>

#include "common/nav/symbol_stream.hpp"

namespace ldrn::rover {

class NavBitStore {
 public:
  explicit NavBitStore(double keep_s = 60.0) : keep_s_(keep_s) {}
  // Adds a stream; a later stream of the same satellite, signal and first-symbol time replaces it.
  // Empty streams are not kept.
  void add(nav::SymbolStream s);
  // The symbol of sat on sig at transmit time t, from the latest-starting held stream that starts
  // at or before t, when t is within its symbols and its validity window.
  std::optional<uint8_t> symbol_at(const gnss::SatId& sat, const gnss::Signal& sig, const gnss::GpsTime& t) const;
  // The stream symbol_at looks t up in (the latest-starting held stream starting at or before t),
  // nullptr when none; valid until the next add or prune.
  const nav::SymbolStream* stream_at(const gnss::SatId& sat, const gnss::Signal& sig, const gnss::GpsTime& t) const;
  // Drops streams that ended more than keep_s before t.
  void prune(const gnss::GpsTime& t);
  size_t streams() const;

 private:
  double keep_s_;
  std::map<std::pair<gnss::SatId, gnss::Signal>, std::map<int64_t, nav::SymbolStream>> by_sig_;  // key: t_first ns
};

}  // namespace ldrn::rover
