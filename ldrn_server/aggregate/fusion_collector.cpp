#include "ldrn_server/aggregate/fusion_collector.hpp"

#include <algorithm>

namespace ldrn::server {
namespace {
constexpr size_t kVotedKept = 1024;  // spans remembered per signal to recognise late streams
}

bool FusionCollector::add(proto::BitStreamMsg m, int64_t now_ns) {
  const nav::SymbolStream& s = m.stream;
  const SigKey sk{s.sat(), s.sig(), s.kind()};
  const SpanId id{s.t_first_ns(), s.symbol_period_ns(), s.size()};
  Heard& h = heard_[sk];
  const auto recent = static_cast<int64_t>(o_.expect_recent_s * 1e9);
  std::erase_if(h.last_ns, [&](const auto& kv) { return now_ns - kv.second > recent; });
  if (h.last_ns.empty()) h.since_ns = now_ns;  // (re)heard after a silence: the hold-off restarts
  h.last_ns[m.source_id] = now_ns;
  const auto v = std::find_if(h.voted.begin(), h.voted.end(), [&](const Heard::Voted& x) { return x.id == id; });
  if (v != h.voted.end()) {
    ++late_;
    if (!v->symbols.empty()) {
      const std::vector<uint8_t>& got = s.symbols();
      uint64_t differ = 0;
      for (size_t i = 0; i < got.size() && i < v->symbols.size(); ++i) differ += got[i] != v->symbols[i];
      late_disagree_[m.source_id] += differ;  // an entry (maybe 0) for every station heard late
    }
    return false;
  }
  auto [it, fresh] = slots_.try_emplace({sk, id});
  if (fresh) it->second.first_wall_ns = now_ns;
  it->second.streams.push_back(std::move(m));
  return true;
}

bool FusionCollector::complete(const SigKey& sk, const Slot& slot, int64_t now_ns) const {
  const auto hit = heard_.find(sk);
  if (hit == heard_.end()) return false;
  const Heard& h = hit->second;
  if (now_ns - h.since_ns < static_cast<int64_t>(o_.window_ms) * 1'000'000) return false;
  const auto recent = static_cast<int64_t>(o_.expect_recent_s * 1e9);
  for (const auto& [station, last] : h.last_ns) {
    if (now_ns - last > recent) continue;
    const bool sent = std::any_of(slot.streams.begin(), slot.streams.end(),
                                  [&](const proto::BitStreamMsg& m) { return m.source_id == station; });
    if (!sent) return false;
  }
  return true;
}

bool FusionCollector::quorum(const SigKey& sk, const Slot& slot) const {
  if (o_.observed_quorum <= 0 || std::get<2>(sk) != nav::SymbolKind::kObserved) return false;
  if (slot.streams.size() < static_cast<size_t>(o_.observed_quorum)) return false;
  const nav::SymbolStream& first = slot.streams.front().stream;
  return std::all_of(slot.streams.begin() + 1, slot.streams.end(), [&](const proto::BitStreamMsg& m) {
    return m.stream.symbols() == first.symbols();
  });
}

std::vector<std::vector<proto::BitStreamMsg>> FusionCollector::take_due(int64_t now_ns) {
  std::vector<std::vector<proto::BitStreamMsg>> out;
  const int64_t window = static_cast<int64_t>(o_.window_ms) * 1'000'000;
  for (auto it = slots_.begin(); it != slots_.end();) {
    const auto& [sk, id] = it->first;
    const bool done = complete(sk, it->second, now_ns);
    const bool by_quorum = !done && quorum(sk, it->second);
    if (!done && !by_quorum && now_ns - it->second.first_wall_ns < window) {
      ++it;
      continue;
    }
    ++(done ? complete_ : by_quorum ? by_quorum_ : by_window_);
    auto& voted = heard_[sk].voted;
    voted.push_back({id, by_quorum ? it->second.streams.front().stream.symbols() : std::vector<uint8_t>{}});
    if (voted.size() > kVotedKept) voted.pop_front();
    out.push_back(std::move(it->second.streams));
    it = slots_.erase(it);
  }
  return out;
}

}  // namespace ldrn::server
