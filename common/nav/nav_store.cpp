#include "common/nav/nav_store.hpp"

#include <algorithm>
#include <cmath>

namespace ldrn::nav {

namespace {

bool index_valid(const SatId& s) {
  const int n = s.sys == gnss::System::Sbas ? s.prn - 100 : s.prn;
  return n >= 0 && n < 64;
}

int issue_of_data(const Ephemeris& e) {
  if (const auto* k = std::get_if<KeplerEph>(&e)) return k->iode;
  return std::get<SbasGeoEph>(e).iodn;
}

// Records that describe the same broadcast data set (a later copy replaces an earlier one).
bool same_data_set(const Ephemeris& a, const Ephemeris& b) {
  if (a.index() != b.index() || reference_time(a) != reference_time(b)) return false;
  if (issue_of_data(a) != issue_of_data(b)) return false;
  if (const auto* ka = std::get_if<KeplerEph>(&a)) {
    const auto& kb = std::get<KeplerEph>(b);
    if (ka->sat.sys == gnss::System::Galileo && is_inav(*ka) != is_inav(kb)) return false;
  }
  return true;
}

// Lower rank is better: Galileo F/NAV ranks after any I/NAV record.
int rank(const Ephemeris& e) {
  const auto* k = std::get_if<KeplerEph>(&e);
  return (k != nullptr && k->sat.sys == gnss::System::Galileo && !is_inav(*k)) ? 1 : 0;
}

}  // namespace

bool NavStore::add(const Ephemeris& eph) {
  const SatId sat = sat_of(eph);
  if (!index_valid(sat)) return false;
  PerSat& ps = by_sat_[static_cast<size_t>(sat.index())];
  const GpsTime ref = reference_time(eph);
  auto it = std::lower_bound(ps.list.begin(), ps.list.end(), ref,
                             [](const Ephemeris& x, const GpsTime& t) { return reference_time(x) < t; });
  for (auto j = it; j != ps.list.end() && reference_time(*j) == ref; ++j) {
    if (same_data_set(*j, eph)) {
      *j = eph;
      return true;
    }
  }
  // Insert after records with the same reference time (stable order of arrival).
  while (it != ps.list.end() && reference_time(*it) == ref) ++it;
  ps.list.insert(it, eph);
  ps.max_window_s = std::max(ps.max_window_s, validity_window_s(eph));
  return true;
}

const Ephemeris* NavStore::select(const SatId& sat, const GpsTime& t, bool include_unhealthy) const {
  if (!index_valid(sat)) return nullptr;
  const PerSat& ps = by_sat_[static_cast<size_t>(sat.index())];
  if (ps.list.empty()) return nullptr;
  const auto begin = ps.list.begin(), end = ps.list.end();
  const auto mid = std::lower_bound(begin, end, t, [](const Ephemeris& x, const GpsTime& tt) {
    return reference_time(x) < tt;
  });
  const Ephemeris* best = nullptr;
  int best_rank = 0;
  double best_dt = 0.0;
  auto consider = [&](const Ephemeris& e, double adt) {
    if (adt > validity_window_s(e)) return;
    if (!(sat_of(e) == sat)) return;
    if (!include_unhealthy && !is_healthy(e)) return;
    const int r = rank(e);
    if (best == nullptr || r < best_rank || (r == best_rank && adt < best_dt)) {
      best = &e;
      best_rank = r;
      best_dt = adt;
    }
  };
  for (auto it = mid; it != end; ++it) {
    const double adt = reference_time(*it) - t;
    if (adt > ps.max_window_s) break;
    consider(*it, adt);
  }
  for (auto it = mid; it != begin;) {
    --it;
    const double adt = t - reference_time(*it);
    if (adt > ps.max_window_s) break;
    consider(*it, adt);
  }
  return best;
}

std::optional<SatState> NavStore::sat_state(const SatId& sat, const GpsTime& t_tx) const {
  const Ephemeris* e = select(sat, t_tx);
  if (e == nullptr) return std::nullopt;
  return ephemeris_state(*e, t_tx);
}

size_t NavStore::size() const {
  size_t n = 0;
  for (const auto& ps : by_sat_) n += ps.list.size();
  return n;
}

std::vector<SatId> NavStore::satellites() const {
  std::vector<SatId> out;
  for (const auto& ps : by_sat_)
    if (!ps.list.empty()) out.push_back(sat_of(ps.list.front()));
  std::sort(out.begin(), out.end());
  return out;
}

const std::vector<Ephemeris>& NavStore::records(const SatId& sat) const {
  static const std::vector<Ephemeris> kEmpty;
  if (!index_valid(sat)) return kEmpty;
  return by_sat_[static_cast<size_t>(sat.index())].list;
}

}  // namespace ldrn::nav
