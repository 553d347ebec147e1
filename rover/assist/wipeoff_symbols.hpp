#pragma once
// The rover's network symbols as the receiver's wipeoff source (common/sdr/receiver/
// wipeoff_source.hpp): sdr::WipeoffSymbolSource on top of NavBitStore (nav_bits.hpp), looked up
// by transmit GPS time, never by arrival time.
//
// Mode of a symbol, from the kind of the stream it comes from (common/nav/symbol_stream.hpp):
//   kPredicted -> WipeoffMode::kPredicted   (a station's LNAV prediction, relayed as is)
//   kObserved  -> WipeoffMode::kObserved    (symbols a station demodulated)
//   kFused     -> by signal (the server's vote; BitStream v1 does not say what was voted): SBAS
//                 -> kObserved (stations publish the SBAS symbols they demodulated), every other
//                 signal -> kPredicted (stations publish LNAV, CNAV and I/NAV as predictions).
//                 WipeoffSourceOptions changes either.
// A symbol the store does not hold (no stream, outside its symbols or validity window) is
// std::nullopt: the channel falls back to Costas for it. The store outlives the source; both
// are used on one thread (the rover's: the store is filled between the receiver's pushes).
// An observer (set_observer) sees every look-up and whether it found a symbol (wipeoff_timing.hpp).
#include <functional>

#include "common/sdr/receiver/wipeoff_source.hpp"
#include "rover/assist/nav_bits.hpp"

namespace ldrn::rover {

struct WipeoffSourceOptions {
  sdr::WipeoffMode fused_sbas = sdr::WipeoffMode::kObserved;
  sdr::WipeoffMode fused_other = sdr::WipeoffMode::kPredicted;
};

class NavBitWipeoffSource final : public sdr::WipeoffSymbolSource {
 public:
  explicit NavBitWipeoffSource(const NavBitStore& store, WipeoffSourceOptions opt = {}) : store_(store), opt_(opt) {}
  std::optional<sdr::WipeoffSymbol> symbol_at(const gnss::SatId& sat, const gnss::Signal& sig,
                                              const gnss::GpsTime& t_transmit) const override;
  using Observer = std::function<void(const gnss::SatId&, const gnss::Signal&, const gnss::GpsTime&, bool found)>;
  void set_observer(Observer f) { observer_ = std::move(f); }

 private:
  std::optional<sdr::WipeoffSymbol> look_up(const gnss::SatId& sat, const gnss::Signal& sig,
                                            const gnss::GpsTime& t_transmit) const;
  const NavBitStore& store_;
  WipeoffSourceOptions opt_;
  Observer observer_;
};

}  // namespace ldrn::rover
