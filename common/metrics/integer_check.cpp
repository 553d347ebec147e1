#include "common/metrics/integer_check.hpp"

#include <algorithm>
#include <cmath>

namespace ldrn::metrics {

AmbiguityTruth::AmbiguityTruth(std::vector<LockRow> rows) {
  for (auto& r : rows) by_key_[{r.receiver, r.sat, r.band}].push_back(std::move(r));
  for (auto& [k, v] : by_key_)
    std::stable_sort(v.begin(), v.end(), [](const LockRow& a, const LockRow& b) { return a.t < b.t; });
}

std::optional<std::int64_t> AmbiguityTruth::at(const std::string& rx, const gnss::SatId& sat, char band,
                                               const gnss::GpsTime& t, double tolerance_s) const {
  const auto it = by_key_.find({rx, sat, band});
  if (it == by_key_.end()) return std::nullopt;
  const auto& v = it->second;
  // Latest event at or before t + tolerance.
  const auto after = std::upper_bound(v.begin(), v.end(), t + tolerance_s,
                                      [](const gnss::GpsTime& x, const LockRow& r) { return x < r.t; });
  if (after == v.begin()) return std::nullopt;
  const LockRow& e = *std::prev(after);
  if (!e.line_of_sight) return std::nullopt;
  return e.n_cyc;
}

std::optional<std::int64_t> AmbiguityTruth::dd(const std::string& rover, const std::string& base, const gnss::SatId& sat,
                                               const gnss::SatId& ref, char band, const gnss::GpsTime& t,
                                               double tolerance_s) const {
  const auto rs = at(rover, sat, band, t, tolerance_s), rr = at(rover, ref, band, t, tolerance_s);
  const auto bs = at(base, sat, band, t, tolerance_s), br = at(base, ref, band, t, tolerance_s);
  if (!rs || !rr || !bs || !br) return std::nullopt;
  return (*rs - *rr) - (*bs - *br);
}

IntegerScore score_integers(const Score& score, const std::vector<FixedDdRow>& fixed, const AmbiguityTruth& truth,
                            const std::string& rover_id, const std::string& base_id, double tolerance_s) {
  std::vector<const FixedDdRow*> rows;
  for (const auto& r : fixed) rows.push_back(&r);
  std::stable_sort(rows.begin(), rows.end(), [](const FixedDdRow* a, const FixedDdRow* b) { return a->t < b->t; });
  IntegerScore out;
  for (const auto& ep : score.per_epoch) {
    if (!is_fixed(ep.state)) continue;
    const auto lo = std::lower_bound(rows.begin(), rows.end(), ep.t - tolerance_s,
                                     [](const FixedDdRow* r, const gnss::GpsTime& x) { return r->t < x; });
    std::size_t judged = 0, wrong = 0;
    for (auto it = lo; it != rows.end() && (*it)->t - ep.t <= tolerance_s; ++it) {
      const FixedDdRow& r = **it;
      const auto n_true = truth.dd(rover_id, base_id, r.sat, r.ref, r.band, r.t, tolerance_s);
      if (!n_true) {
        ++out.dd_unknown;
        continue;
      }
      ++judged;
      if (*n_true != r.n_cyc) ++wrong;
    }
    out.dd_judged += judged;
    out.dd_wrong += wrong;
    if (judged == 0) {
      ++out.fixed_unchecked;
      continue;
    }
    ++out.fixed_checked;
    if (wrong > 0) {
      ++out.failures;
      if (ep.state == EpochState::kSuccess) ++out.failures_within_threshold;
    }
  }
  if (score.epochs > 0) out.p_f_integer = static_cast<double>(out.failures) / static_cast<double>(score.epochs);
  return out;
}

}  // namespace ldrn::metrics
