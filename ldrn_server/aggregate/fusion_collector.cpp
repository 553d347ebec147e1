#include "ldrn_server/aggregate/fusion_collector.hpp"

#include <algorithm>

namespace ldrn::server {

bool FusionCollector::Slot::complete() const {
  // Nobody expected (the first span of a signal): wait for the window, where the others come.
  return !expected.empty() && std::all_of(expected.begin(), expected.end(), [&](const std::string& id) {
    return std::any_of(streams.begin(), streams.end(), [&](const proto::BitStreamMsg& m) { return m.source_id == id; });
  });
}

void FusionCollector::add(proto::BitStreamMsg m, int64_t now_ns) {
  const nav::SymbolStream& s = m.stream;
  const SigKey sk{s.sat(), s.sig(), s.kind()};
  const SpanKey k{sk, s.t_first_ns(), s.symbol_period_ns(), s.size()};
  auto& heard = heard_[sk];
  auto [it, fresh] = slots_.try_emplace(k);
  Slot& slot = it->second;
  if (fresh) {
    slot.first_wall_ns = now_ns;
    const auto recent = static_cast<int64_t>(o_.expect_recent_s * 1e9);
    for (auto h = heard.begin(); h != heard.end();) {
      if (now_ns - h->second > recent) {
        h = heard.erase(h);  // not heard on this signal for a while: neither expected nor remembered
        continue;
      }
      slot.expected.insert(h->first);
      ++h;
    }
  }
  heard[m.source_id] = now_ns;
  slot.streams.push_back(std::move(m));
}

std::vector<std::vector<proto::BitStreamMsg>> FusionCollector::take_due(int64_t now_ns) {
  std::vector<std::vector<proto::BitStreamMsg>> out;
  const int64_t window = static_cast<int64_t>(o_.window_ms) * 1'000'000;
  for (auto it = slots_.begin(); it != slots_.end();) {
    const bool complete = it->second.complete();
    if (!complete && now_ns - it->second.first_wall_ns < window) {
      ++it;
      continue;
    }
    ++(complete ? complete_ : by_window_);
    out.push_back(std::move(it->second.streams));
    it = slots_.erase(it);
  }
  return out;
}

}  // namespace ldrn::server
