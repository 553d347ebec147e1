#include "ldrn_server/aggregate/aggregate.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

namespace ldrn::server {

void Registry::on_info(const proto::StationInfoMsg& s) {
  auto& st = stations_[s.station_id];
  st.info = s;
  st.has_info = true;
}

bool Registry::known(const std::string& station) const {
  auto it = stations_.find(station);
  return it != stations_.end() && it->second.has_info;
}

void Registry::on_epoch(const proto::ObservationMsg& m, int64_t recv_wall_ns) {
  auto& st = stations_[m.source_id];
  if (st.last_epoch_time) {
    const double dt = m.epoch.time - *st.last_epoch_time;
    if (dt > 0) st.rate_hz = 1.0 / dt;
  }
  if (st.last_seq && m.seq > *st.last_seq + 1) st.seq_gaps += m.seq - *st.last_seq - 1;
  st.last_seq = m.seq;
  st.last_epoch_time = m.epoch.time;
  st.last_recv_wall_ns = recv_wall_ns;
  ++st.epochs;
  const double lat_ms = static_cast<double>(recv_wall_ns - m.publish_wall_ns) * 1e-6;
  st.latency_ms = st.epochs == 1 ? lat_ms : 0.9 * st.latency_ms + 0.1 * lat_ms;
  st.n_sats = static_cast<int>(m.epoch.sats.size());
  st.n_signals = 0;
  for (const auto& s : m.epoch.sats) st.n_signals += static_cast<int>(s.signals.size());
}

void Registry::on_rover(const std::string& rover, int64_t wall_ns) { rovers_[rover].last_seen_wall_ns = wall_ns; }

void Registry::on_solution(const proto::SolutionMsg& s, int64_t wall_ns) {
  auto& r = rovers_[s.rover_id];
  r.last_seen_wall_ns = wall_ns;
  r.last_solution = s;
}

std::vector<proto::StationCandidateMsg> Registry::nearest(const gnss::Vec3& r, int64_t now, int64_t silent_after_ns,
                                                          size_t n) const {
  std::vector<proto::StationCandidateMsg> out;
  for (const auto& [id, st] : stations_) {
    if (!st.has_info || !st.last_epoch_time || now - st.last_recv_wall_ns > silent_after_ns) continue;
    out.push_back({id, (st.info.arp_ecef_m - r).norm(), st.info.arp_ecef_m});
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    return a.distance_m != b.distance_m ? a.distance_m < b.distance_m : a.station_id < b.station_id;
  });
  if (out.size() > n) out.resize(n);
  return out;
}

void AgeOfDataQueue::push(proto::ObservationMsg m, int64_t recv_wall_ns) {
  const gnss::GpsTime t = m.epoch.time;
  if (!first_t_) {
    first_t_ = t;
    first_wall_ns_ = recv_wall_ns;
  }
  if (!latest_t_ || t > *latest_t_) {
    if (latest_t_) {
      // Rate of data time over wall time, averaged since the first epoch (robust to bursts);
      // extrapolation stays below one epoch interval so that an epoch is never released
      // before the network has really reached t + age.
      const double dwall = static_cast<double>(recv_wall_ns - first_wall_ns_) * 1e-9;
      if (dwall > 0.05) rate_ = std::clamp((t - *first_t_) / dwall, 0.01, 1000.0);
      max_extrapolate_s_ = 0.95 * std::max(t - *latest_t_, 0.01);
    }
    latest_t_ = t;
    latest_wall_ns_ = recv_wall_ns;
  }
  auto& q = q_[m.source_id];
  // Keep time order per station (late duplicates are the archive's business, not ours).
  if (!q.empty() && m.epoch.time < q.back().epoch.time) return;
  q.push_back(std::move(m));
  while (q.size() > 1000) q.pop_front();
}

std::optional<gnss::GpsTime> AgeOfDataQueue::network_time(int64_t now) const {
  if (!latest_t_) return std::nullopt;
  const double ext = std::clamp(static_cast<double>(now - latest_wall_ns_) * 1e-9 * rate_, 0.0, max_extrapolate_s_);
  return *latest_t_ + ext;
}

std::vector<proto::ObservationMsg> AgeOfDataQueue::pop_due(int64_t now) {
  std::vector<proto::ObservationMsg> out;
  const auto nt = network_time(now);
  if (!nt) return out;
  const gnss::GpsTime limit = *nt - age_s_ + 1e-6;
  for (auto& [id, q] : q_)
    while (!q.empty() && q.front().epoch.time <= limit) {
      out.push_back(std::move(q.front()));
      q.pop_front();
    }
  return out;
}

size_t AgeOfDataQueue::pending() const {
  size_t n = 0;
  for (const auto& [id, q] : q_) n += q.size();
  return n;
}

void FusionStats::add(const FusionReport& r, size_t n_inputs) {
  ++fused_streams;
  input_streams += n_inputs;
  symbols += r.symbols;
  disagreeing_symbols += r.disagreeing_symbols;
  tied_symbols += r.tied_symbols;
  for (const auto& [src, n] : r.outvoted) outvoted[src] += n;
}

gnss::Result<proto::BitStreamMsg> fuse_bits(const std::vector<proto::BitStreamMsg>& in, const std::string& fused_id,
                                            FusionReport* report) {
  if (in.empty()) return gnss::Error{"fuse_bits", "no input"};
  const nav::SymbolStream& f = in.front().stream;
  for (const auto& b : in) {
    const nav::SymbolStream& s = b.stream;
    if (s.sat() != f.sat() || s.sig() != f.sig() || s.t_first_ns() != f.t_first_ns() ||
        s.symbol_period_ns() != f.symbol_period_ns() || s.size() != f.size())
      return gnss::Error{"fuse_bits", fmt::format("stream of {} does not match {}", b.source_id, in.front().source_id)};
  }
  nav::SymbolStreamFields out = f.fields();
  out.kind = nav::SymbolKind::kFused;
  std::vector<std::string> sources;
  for (const auto& b : in) sources.push_back(b.source_id);
  if (sources.size() > proto::kMaxBitSources) sources.resize(proto::kMaxBitSources);
  FusionReport rep;
  rep.symbols = f.size();
  for (size_t i = 0; i < f.size(); ++i) {
    int ones = 0;
    for (const auto& b : in) ones += b.stream.symbols()[i];
    const int zeros = static_cast<int>(in.size()) - ones;
    out.symbols[i] = ones > zeros ? 1 : ones < zeros ? 0 : f.symbols()[i];
    if (ones != 0 && zeros != 0) ++rep.disagreeing_symbols;
    if (ones == zeros) ++rep.tied_symbols;
  }
  int n_agree = 0;
  for (const auto& b : in) {
    size_t differ = 0, lost = 0;
    for (size_t i = 0; i < b.stream.size(); ++i) {
      if (b.stream.symbols()[i] == out.symbols[i]) continue;
      ++differ;
      int ones = 0;
      for (const auto& c : in) ones += c.stream.symbols()[i];
      if (2 * ones != static_cast<int>(in.size())) ++lost;  // a strict majority was against it (not a tie)
    }
    if (differ == 0) ++n_agree;
    rep.outvoted[b.source_id] += lost;
  }
  if (report) *report = std::move(rep);
  // The window is the intersection of the inputs' (empty, at the latest start, when they do not meet).
  nav::GpsInterval w = f.validity();
  for (const auto& b : in) {
    w.begin = std::max(w.begin, b.stream.validity().begin);
    w.end = std::min(w.end, b.stream.validity().end);
  }
  if (w.end < w.begin) w.end = w.begin;
  out.validity = w;
  auto fused = nav::SymbolStream::make(std::move(out), "fuse_bits");
  if (!fused) return fused.error();
  return proto::BitStreamMsg{fused_id, std::move(*fused), std::move(sources), n_agree};
}

}  // namespace ldrn::server
