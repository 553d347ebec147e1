#include "rover/assist/nav_bits.hpp"

#include <cmath>
#include <fmt/format.h>

namespace ldrn::rover {

void NavBitStore::add(proto::BitStreamMsg m) {
  if (m.symbols.empty() || m.symbol_period_ns == 0) return;
  const int64_t key = gnss::gps_ns(m.t_first);
  by_sig_[{m.sat, m.sig}][key] = std::move(m);
}

std::optional<uint8_t> NavBitStore::symbol_at(const gnss::SatId& sat, const gnss::Signal& sig, const gnss::GpsTime& t) const {
  const auto it = by_sig_.find({sat, sig});
  if (it == by_sig_.end()) return std::nullopt;
  const int64_t tn = gnss::gps_ns(t);
  auto s = it->second.upper_bound(tn);  // first stream starting after t
  if (s == it->second.begin()) return std::nullopt;
  --s;
  const auto& m = s->second;
  const int64_t k = (tn - s->first) / static_cast<int64_t>(m.symbol_period_ns);
  if (k < 0 || k >= static_cast<int64_t>(m.symbols.size())) return std::nullopt;
  return m.symbols[static_cast<size_t>(k)];
}

void NavBitStore::prune(const gnss::GpsTime& t) {
  for (auto& [key, spans] : by_sig_)
    for (auto it = spans.begin(); it != spans.end();) {
      const auto& m = it->second;
      const double end = (m.t_first - t) + static_cast<double>(m.symbols.size()) * static_cast<double>(m.symbol_period_ns) * 1e-9;
      if (end < -keep_s_) it = spans.erase(it);
      else ++it;
    }
}

size_t NavBitStore::streams() const {
  size_t n = 0;
  for (const auto& [k, spans] : by_sig_) n += spans.size();
  return n;
}

gnss::Result<std::vector<nav::codecs::SymbolLogLine>> symbol_log_lines(const proto::BitStreamMsg& m) {
  const std::string where = fmt::format("{} {} {}", m.sat.to_string(), m.sig.code(), m.t_first.to_string());
  if (m.symbol_period_ns == 0 || 1'000'000'000u % m.symbol_period_ns != 0)
    return gnss::Error{where, fmt::format("symbol period {} ns is not 1/N s", m.symbol_period_ns)};
  const size_t per_s = 1'000'000'000u / m.symbol_period_ns;
  if (std::abs(m.t_first.frac_s()) > 1e-9 || m.symbols.empty() || m.symbols.size() % per_s != 0)
    return gnss::Error{where, "not whole GPS seconds"};
  std::vector<nav::codecs::SymbolLogLine> out;
  for (size_t k = 0; k * per_s < m.symbols.size(); ++k) {
    nav::codecs::SymbolLogLine l;
    l.t = m.t_first + static_cast<double>(k);
    l.sat = m.sat;
    l.sig = m.sig;
    l.period_s = static_cast<double>(m.symbol_period_ns) * 1e-9;
    l.symbols.assign(m.symbols.begin() + static_cast<std::ptrdiff_t>(k * per_s),
                     m.symbols.begin() + static_cast<std::ptrdiff_t>((k + 1) * per_s));
    out.push_back(std::move(l));
  }
  return out;
}

}  // namespace ldrn::rover
