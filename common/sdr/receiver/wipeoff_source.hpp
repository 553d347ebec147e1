#pragma once
// Where a receiver finds the navigation data symbols it wipes off a signal before it has demodulated
// them (the paper's data wipeoff; issue 10): LNAV predictions and network-observed SBAS symbols,
// fused by the server, held by the rover (rover/assist/nav_bits.hpp) and looked up by transmit GPS
// time — never by arrival time. The receiver aligns a channel's code epochs to transmit time with
// the channel's telemetry anchor and asks this interface for each symbol before it integrates
// across the symbol's edges. A symbol the source does not know (missing, late, contradicted) is
// std::nullopt: the channel falls back to Costas for that interval and flags it.
//
// Symbol convention: common/nav/symbol_stream.hpp (bit 0 is level +1, bit 1 level −1; symbol k of
// a stream starts at t_first + k·T).
#include <cstdint>
#include <optional>

#include "common/gnss/ids.hpp"
#include "common/gnss/time.hpp"
#include "common/sdr/channel/tracking_channel.hpp"

namespace ldrn::sdr {

struct WipeoffSymbol {
  uint8_t bit = 0;                            // 0/1, 1 = level −1
  WipeoffMode mode = WipeoffMode::kPredicted;  // kPredicted (LNAV prediction) or kObserved (network SBAS)
};

class WipeoffSymbolSource {
 public:
  virtual ~WipeoffSymbolSource() = default;
  // The symbol of sat's data component `sig` (the symbol stream's signal: GPS 1C, SBAS 1C, ...) whose
  // transmission starts at GPS time t_transmit (a leading edge on the signal's symbol grid), if known.
  virtual std::optional<WipeoffSymbol> symbol_at(const gnss::SatId& sat, const gnss::Signal& sig,
                                                 const gnss::GpsTime& t_transmit) const = 0;
};

}  // namespace ldrn::sdr
