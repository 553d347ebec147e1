#include "rover/assist/nav_bits.hpp"

namespace ldrn::rover {

void NavBitStore::add(nav::SymbolStream s) {
  if (s.empty()) return;
  const int64_t key = s.t_first_ns();
  by_sig_[{s.sat(), s.sig()}].insert_or_assign(key, std::move(s));
}

const nav::SymbolStream* NavBitStore::stream_at(const gnss::SatId& sat, const gnss::Signal& sig, const gnss::GpsTime& t) const {
  const auto it = by_sig_.find({sat, sig});
  if (it == by_sig_.end()) return nullptr;
  auto s = it->second.upper_bound(gnss::gps_ns(t));  // first stream starting after t
  if (s == it->second.begin()) return nullptr;
  return &std::prev(s)->second;
}

std::optional<uint8_t> NavBitStore::symbol_at(const gnss::SatId& sat, const gnss::Signal& sig, const gnss::GpsTime& t) const {
  const nav::SymbolStream* s = stream_at(sat, sig, t);
  if (!s) return std::nullopt;
  return s->symbol_at(t);
}

void NavBitStore::prune(const gnss::GpsTime& t) {
  for (auto& [key, spans] : by_sig_)
    for (auto it = spans.begin(); it != spans.end();) {
      if (it->second.t_end() - t < -keep_s_) it = spans.erase(it);
      else ++it;
    }
}

size_t NavBitStore::streams() const {
  size_t n = 0;
  for (const auto& [k, spans] : by_sig_) n += spans.size();
  return n;
}

}  // namespace ldrn::rover
