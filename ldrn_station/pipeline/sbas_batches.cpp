#include "ldrn_station/pipeline/sbas_batches.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace ldrn::station {

namespace {
uint64_t fnv1a(const std::string& s) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}
int64_t floor_div(int64_t a, int64_t b) { return a / b - ((a % b != 0) && ((a < 0) != (b < 0))); }
}  // namespace

gnss::Status validate(const SbasBatchOptions& o) {
  if (o.batch_symbols < 1 || o.batch_symbols > 250 || 500 % o.batch_symbols != 0)
    return gnss::Error{"symbols.batch_symbols", fmt::format("{} must divide 500 and lie in 1..250", o.batch_symbols)};
  const double batch_s = o.batch_symbols * 0.002;
  if (!(o.max_latency_s >= batch_s - 1e-12) || o.max_latency_s > 2.0)
    return gnss::Error{"symbols.max_latency_s",
                       fmt::format("{} must lie in [batch_symbols x 2 ms = {} s, 2 s]", o.max_latency_s, batch_s)};
  if (!(o.extra_error_rate >= 0 && o.extra_error_rate <= 0.5))
    return gnss::Error{"symbols.extra_error_rate", fmt::format("{} outside [0, 0.5]", o.extra_error_rate)};
  return {};
}

SbasSymbolBatcher::SbasSymbolBatcher(SbasBatchOptions opt, const std::string& station_id)
    : opt_(opt), batch_ns_(kSbasSymbolPeriodNs * opt.batch_symbols),
      rng_(fnv1a(station_id) ^ (opt.seed * 0x9e3779b97f4a7c15ull) ^ 0x5ba5u) {}

void SbasSymbolBatcher::add(const sdr::SbasSymbolDecision& d) {
  ++n_.decisions;
  if (!d.t_transmit) {
    ++n_.dropped_before_time_known;
    return;
  }
  // The 2 ms grid: the decision's time is exact, rounded to ns; the nearest slot.
  const int64_t t_ns = gnss::gps_ns(*d.t_transmit);
  const int64_t slot = floor_div(t_ns + kSbasSymbolPeriodNs / 2, kSbasSymbolPeriodNs);
  const int64_t b = floor_div(slot, opt_.batch_symbols);
  const auto j = static_cast<size_t>(slot - b * opt_.batch_symbols);
  if (auto c = closed_through_.find(d.sat); c != closed_through_.end() && b <= c->second) {
    ++n_.dropped_late;
    return;
  }
  auto [it, fresh] = open_.try_emplace({d.sat, b});
  Open& o = it->second;
  if (fresh) {
    const auto n = static_cast<size_t>(opt_.batch_symbols);
    o.symbols.assign(n, 0);
    o.end_samples.assign(n, 0);
    o.held.assign(n, false);
    o.oldest_end_sample = d.end_sample;
  }
  if (o.held[j]) {
    ++n_.duplicates;
    return;
  }
  o.held[j] = true;
  o.symbols[j] = d.bit;
  o.end_samples[j] = d.end_sample;
  o.oldest_end_sample = std::min(o.oldest_end_sample, d.end_sample);
  ++o.count;
}

void SbasSymbolBatcher::add(const sdr::SbasCorrectedSymbols& c) {
  if (!opt_.corrected || c.symbols.empty()) return;
  nav::SymbolStreamFields f;
  f.sat = c.sat;
  f.sig = gnss::signals::kSbasL1;
  f.t_first = c.t_first;
  f.symbol_period_ns = kSbasSymbolPeriodNs;
  f.symbols = c.symbols;
  f.kind = nav::SymbolKind::kObserved;
  auto s = nav::SymbolStream::make(std::move(f), "sbas_corrected:" + c.sat.to_string());
  if (!s) return;  // the receiver's symbols are 0/1: unreachable
  SymbolBatch batch{std::move(*s), {}, true};
  const double per = static_cast<double>(c.end_sample - c.start_sample) / static_cast<double>(c.symbols.size());
  for (size_t k = 0; k < c.symbols.size(); ++k)
    batch.end_samples.push_back(c.start_sample + std::llround(per * static_cast<double>(k + 1)));
  ++n_.corrected_streams;
  n_.corrected_symbols += c.symbols.size();
  corrected_.push_back(std::move(batch));
}

void SbasSymbolBatcher::close(const Key& k, Open& o, std::vector<SymbolBatch>& out) {
  auto& through = closed_through_[k.first];
  through = std::max(through, k.second);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const bool complete = o.count == opt_.batch_symbols;
  const auto n = static_cast<size_t>(opt_.batch_symbols);
  for (size_t j = 0; j < n;) {
    if (!o.held[j]) {
      ++j;
      continue;
    }
    size_t e = j;
    while (e < n && o.held[e]) ++e;  // the run [j, e)
    nav::SymbolStreamFields f;
    f.sat = k.first;
    f.sig = gnss::signals::kSbasL1;
    f.t_first = gnss::gps_from_ns(k.second * batch_ns_ + static_cast<int64_t>(j) * kSbasSymbolPeriodNs);
    f.symbol_period_ns = kSbasSymbolPeriodNs;
    f.symbols.assign(o.symbols.begin() + static_cast<std::ptrdiff_t>(j), o.symbols.begin() + static_cast<std::ptrdiff_t>(e));
    if (opt_.extra_error_rate > 0)
      for (auto& b : f.symbols)
        if (u(rng_) < opt_.extra_error_rate) {
          b ^= 1u;
          ++n_.symbols_flipped;
        }
    f.kind = nav::SymbolKind::kObserved;
    auto s = nav::SymbolStream::make(std::move(f), "sbas_batch:" + k.first.to_string());
    if (s) {
      SymbolBatch batch{std::move(*s), {}, false};
      batch.end_samples.assign(o.end_samples.begin() + static_cast<std::ptrdiff_t>(j),
                               o.end_samples.begin() + static_cast<std::ptrdiff_t>(e));
      ++n_.batches;
      if (!complete) ++n_.incomplete_batches;
      n_.symbols += e - j;
      out.push_back(std::move(batch));
    }
    j = e;
  }
}

std::vector<SymbolBatch> SbasSymbolBatcher::take_due(int64_t now_sample, double fs_hz) {
  std::vector<SymbolBatch> out = std::exchange(corrected_, {});
  const auto wait = static_cast<int64_t>(std::llround(opt_.max_latency_s * fs_hz));
  // A due batch closes the satellite's earlier open ones too: decisions come in time order, so
  // those will get no more symbols.
  std::map<gnss::SatId, int64_t> due_through;
  for (const auto& [k, o] : open_)
    if (o.count == opt_.batch_symbols || now_sample - o.oldest_end_sample >= wait) due_through[k.first] = k.second;
  for (auto it = open_.begin(); it != open_.end();) {
    const auto d = due_through.find(it->first.first);
    if (d != due_through.end() && it->first.second <= d->second) {
      close(it->first, it->second, out);
      it = open_.erase(it);
    } else {
      ++it;
    }
  }
  return out;
}

std::vector<SymbolBatch> SbasSymbolBatcher::take_all() {
  std::vector<SymbolBatch> out = std::exchange(corrected_, {});
  for (auto& [k, o] : open_) close(k, o, out);
  open_.clear();
  return out;
}

void LatencyHistogram::add(double latency_s) {
  const double x = std::max(latency_s, 0.0);
  const auto bin = static_cast<size_t>(std::min(x / kBin_s, static_cast<double>(kBins)));
  ++bins_[std::min(bin, kBins)];
  if (n_ == 0 || x > max_s_) max_s_ = x;
  ++n_;
}

std::optional<double> LatencyHistogram::quantile_s(double p) const {
  if (n_ == 0) return std::nullopt;
  const auto rank = std::max<uint64_t>(1, static_cast<uint64_t>(std::ceil(p * static_cast<double>(n_))));
  uint64_t acc = 0;
  for (size_t i = 0; i <= kBins; ++i) {
    acc += bins_[i];
    if (acc >= rank) return i == kBins ? max_s_ : std::min(static_cast<double>(i + 1) * kBin_s, max_s_);
  }
  return max_s_;
}

std::optional<double> LatencyHistogram::max_s() const {
  if (n_ == 0) return std::nullopt;
  return max_s_;
}

}  // namespace ldrn::station
