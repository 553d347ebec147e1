#include "rover/rtk/cn0_reference.hpp"

#include <algorithm>
#include <cmath>

#include "common/gnss/constants.hpp"

namespace ldrn::rtk {

Cn0Reference::Cn0Reference(Cn0ReferenceOptions o) : opt_(o) {
  opt_.bin_deg = std::clamp(opt_.bin_deg, 0.5, 90.0);
  opt_.quantile = std::clamp(opt_.quantile, 0.0, 1.0);
  n_el_bins_ = static_cast<int>(std::ceil(90.0 / opt_.bin_deg - 1e-9));
}

int Cn0Reference::el_bin(double el_rad) const {
  const int k = static_cast<int>(std::floor(el_rad * gnss::kRadToDeg / opt_.bin_deg));
  return std::clamp(k, 0, n_el_bins_ - 1);
}

void Cn0Reference::add(const gnss::Signal& sig, double el_rad, double cn0_dbhz) {
  if (!std::isfinite(el_rad) || !std::isfinite(cn0_dbhz)) return;
  PerSignal& p = sig_[sig];
  if (p.hist.empty()) {
    p.hist.assign(static_cast<size_t>(n_el_bins_), {});
    p.count.assign(static_cast<size_t>(n_el_bins_), 0);
  }
  const int e = el_bin(el_rad);
  const int h = std::clamp(static_cast<int>(std::floor(cn0_dbhz / kHistStepDb)), 0, kHistBins - 1);
  ++p.hist[static_cast<size_t>(e)][static_cast<size_t>(h)];
  ++p.count[static_cast<size_t>(e)];
}

void Cn0Reference::observe(const gnss::ObsEpoch& epoch, const std::vector<nav::SatGeometry>& geo) {
  for (const auto& s : epoch.sats) {
    const auto g = std::find_if(geo.begin(), geo.end(), [&](const nav::SatGeometry& x) { return x.sat == s.sat; });
    if (g == geo.end()) continue;
    for (const auto& o : s.signals)
      if (o.cn0_dbhz) add(o.sig, g->el_rad, *o.cn0_dbhz);
  }
}

std::optional<double> Cn0Reference::reference_dbhz(const gnss::Signal& sig, double el_rad) const {
  const auto it = sig_.find(sig);
  if (it == sig_.end() || !std::isfinite(el_rad)) return std::nullopt;
  const PerSignal& p = it->second;
  const int k = el_bin(el_rad);
  for (int w = 0; w <= kMaxPoolBins; ++w) {
    const int lo = std::max(0, k - w), hi = std::min(n_el_bins_ - 1, k + w);
    std::int64_t n = 0;
    for (int e = lo; e <= hi; ++e) n += p.count[static_cast<size_t>(e)];
    if (n < opt_.min_samples || n == 0) continue;
    // The q-quantile: the smallest histogram bin whose cumulative count reaches ceil(q n) (at
    // least 1), reported at the bin's centre.
    const auto need = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(opt_.quantile * static_cast<double>(n) - 1e-9)));
    std::int64_t cum = 0;
    for (int h = 0; h < kHistBins; ++h) {
      for (int e = lo; e <= hi; ++e) cum += p.hist[static_cast<size_t>(e)][static_cast<size_t>(h)];
      if (cum >= need) return (h + 0.5) * kHistStepDb;
    }
    return (kHistBins - 0.5) * kHistStepDb;
  }
  return std::nullopt;
}

std::int64_t Cn0Reference::samples(const gnss::Signal& sig) const {
  const auto it = sig_.find(sig);
  if (it == sig_.end()) return 0;
  std::int64_t n = 0;
  for (auto c : it->second.count) n += c;
  return n;
}

}  // namespace ldrn::rtk
