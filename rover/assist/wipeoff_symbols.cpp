#include "rover/assist/wipeoff_symbols.hpp"

namespace ldrn::rover {

std::optional<sdr::WipeoffSymbol> NavBitWipeoffSource::symbol_at(const gnss::SatId& sat, const gnss::Signal& sig,
                                                                 const gnss::GpsTime& t_transmit) const {
  auto w = look_up(sat, sig, t_transmit);
  if (observer_) observer_(sat, sig, t_transmit, w.has_value());
  return w;
}

std::optional<sdr::WipeoffSymbol> NavBitWipeoffSource::look_up(const gnss::SatId& sat, const gnss::Signal& sig,
                                                               const gnss::GpsTime& t_transmit) const {
  const nav::SymbolStream* s = store_.stream_at(sat, sig, t_transmit);
  if (!s) return std::nullopt;
  const auto bit = s->symbol_at(t_transmit);
  if (!bit) return std::nullopt;
  sdr::WipeoffSymbol w;
  w.bit = *bit;
  switch (s->kind()) {
    case nav::SymbolKind::kPredicted: w.mode = sdr::WipeoffMode::kPredicted; break;
    case nav::SymbolKind::kObserved: w.mode = sdr::WipeoffMode::kObserved; break;
    case nav::SymbolKind::kFused: w.mode = sat.sys == gnss::System::Sbas ? opt_.fused_sbas : opt_.fused_other; break;
  }
  return w;
}

}  // namespace ldrn::rover
