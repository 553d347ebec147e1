// The receiver calibration file: TOML <-> ReceiverCalibration (the simulator's only other TOML
// reader besides the scenario loader, through the shared strict reader common/config).
#include "sim/receiver_model/receiver_calibration.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <set>

#include <fmt/format.h>

#include "common/config/toml_table.hpp"

namespace ldrn::sim {

std::string to_string(CalibrationSource s) { return s == CalibrationSource::kMeasured ? "measured" : "theory"; }
std::string to_string(CalibrationSite s) { return s == CalibrationSite::kStation ? "station" : "any"; }

double QuantileTable::at(double u) const {
  if (q.empty()) return 0;
  if (q.size() == 1) return q[0];
  const double x = std::clamp(u, 0.0, 1.0) * static_cast<double>(q.size() - 1);
  const size_t k = std::min(q.size() - 2, static_cast<size_t>(std::floor(x)));
  return q[k] + (x - static_cast<double>(k)) * (q[k + 1] - q[k]);
}

double QuantileTable::cdf(double x) const {
  if (q.empty()) return 1;
  if (x < q.front()) return 0;
  if (x >= q.back()) return 1;
  const double n1 = static_cast<double>(q.size() - 1);
  // the largest k with q[k] <= x (k < n - 1 since x < q.back())
  size_t k = static_cast<size_t>(std::upper_bound(q.begin(), q.end(), x) - q.begin()) - 1;
  const double w = q[k + 1] > q[k] ? (x - q[k]) / (q[k + 1] - q[k]) : 1.0;
  return (static_cast<double>(k) + w) / n1;
}

double NoiseFit::sigma(double cn0_dbhz) const {
  const double c = std::pow(10.0, cn0_dbhz / 10.0);
  return std::sqrt(std::max(0.0, a / c + b / (c * c)));
}

double FamilyCalibration::slip_rate_per_s(double cn0_dbhz) const {
  if (slips.empty()) return 0;
  if (cn0_dbhz < slips.front().cn0_lo_dbhz) return slips.front().rate_per_s();
  for (const auto& b : slips)
    if (cn0_dbhz < b.cn0_hi_dbhz) return b.rate_per_s();
  return slips.back().rate_per_s();
}

double FamilyCalibration::coast_share_at(double blocked_s) const {
  for (size_t i = 0; i < coast_share.size(); ++i)
    if (blocked_s >= coast_blocked_lo_s[i] && blocked_s < coast_blocked_hi_s[i]) return coast_share[i];
  return 0;
}

const FamilyCalibration* ReceiverCalibration::find(SignalKind f, WipeoffMode w) const { return find(f, ReceiverMode{w}); }

const FamilyCalibration* ReceiverCalibration::find(SignalKind f, const ReceiverMode& m, CalibrationSite site) const {
  const L2cTracking l2c = f == SignalKind::kGpsL2C ? m.l2c : L2cTracking::kJoint;
  const FamilyCalibration* any = nullptr;
  for (const auto& r : rows) {
    if (!(r.family == f && r.wipeoff == m.wipeoff && r.carrier == m.carrier && r.l2c == l2c)) continue;
    if (r.site == site) return &r;
    if (r.site == CalibrationSite::kAny) any = &r;
  }
  return any;
}

namespace {

template <class E>
bool enum_from(const std::string& s, std::initializer_list<E> all, E& out) {
  for (E e : all)
    if (to_string(e) == s) {
      out = e;
      return true;
    }
  return false;
}

void read_quantiles(config::Table& t, const std::string& key, QuantileTable& out) {
  std::vector<double> v;
  t.get(key, v);
  if (!t.has(key)) return t.fail(key, "missing (an array of at least 2 quantiles)");
  if (v.size() < 2) return t.fail(key, "expected at least 2 quantiles");
  for (size_t i = 0; i < v.size(); ++i) {
    if (!(v[i] >= 0)) return t.fail(key, fmt::format("quantile {} is {}: must be >= 0", i, v[i]));
    if (i && v[i] < v[i - 1]) return t.fail(key, fmt::format("quantile {} ({}) below quantile {} ({})", i, v[i], i - 1, v[i - 1]));
  }
  out.q = std::move(v);
}

FamilyCalibration read_row(config::Table& t) {
  FamilyCalibration r;
  std::string fam, wo, src;
  t.get("family", fam);
  if (!enum_from(fam, {SignalKind::kGpsL1CA, SignalKind::kGpsL2C, SignalKind::kGalE1, SignalKind::kSbasL1}, r.family))
    t.fail("family", "\"" + fam + "\": expected gps_l1ca, gps_l2c, gal_e1 or sbas_l1");
  t.get("wipeoff", wo);
  if (!enum_from(wo, {WipeoffMode::kNone, WipeoffMode::kData}, r.wipeoff)) t.fail("wipeoff", "\"" + wo + "\": expected none or data");
  std::string carrier = to_string(r.carrier), l2c = to_string(r.l2c);
  t.get("carrier", carrier);
  if (!enum_from(carrier, {CarrierTracking::kScalarFixed, CarrierTracking::kScalarAdaptive, CarrierTracking::kVectorAdaptive},
                 r.carrier))
    t.fail("carrier", "\"" + carrier + "\": expected scalar_fixed, scalar_adaptive or vector_adaptive");
  t.get("l2c", l2c);
  if (!enum_from(l2c, {L2cTracking::kJoint, L2cTracking::kPilotOnly}, r.l2c)) t.fail("l2c", "\"" + l2c + "\": expected cm_cl or cl");
  else if (r.l2c != L2cTracking::kJoint && r.family != SignalKind::kGpsL2C) t.fail("l2c", "only gps_l2c rows have l2c = \"cl\"");
  std::string site = to_string(r.site);
  t.get("site", site);
  if (!enum_from(site, {CalibrationSite::kAny, CalibrationSite::kStation}, r.site))
    t.fail("site", "\"" + site + "\": expected station or any");
  t.get("source", src);
  if (!enum_from(src, {CalibrationSource::kMeasured, CalibrationSource::kTheory}, r.source))
    t.fail("source", "\"" + src + "\": expected measured or theory");
  t.get("note", r.note);
  t.get("integration_s", r.integration_s, 1e-4, 1.0);
  t.get("reacq_events", r.reacq_events, 0, 1000000000);
  t.get("reacq_censored", r.reacq_censored, 0, 1000000000);
  t.get("reacq_tail_share", r.reacq_tail_share, 0.0, 1.0);
  t.get("reacq_horizon_s", r.reacq_horizon_s, 0.0, 1e6);
  read_quantiles(t, "code_lock_delay_s", r.code_lock_delay_s);
  read_quantiles(t, "half_cycle_s", r.half_cycle_s);
  t.get("coast_blocked_lo_s", r.coast_blocked_lo_s);
  t.get("coast_blocked_hi_s", r.coast_blocked_hi_s);
  t.get("coast_share", r.coast_share);
  t.get("coast_events", r.coast_events);
  const size_t nc = r.coast_blocked_lo_s.size();
  if (r.coast_blocked_hi_s.size() != nc || r.coast_share.size() != nc || r.coast_events.size() != nc)
    t.fail("coast_share", fmt::format("coast_blocked_lo_s, coast_blocked_hi_s, coast_share and coast_events need one entry per "
                                      "bin ({}, {}, {}, {})", nc, r.coast_blocked_hi_s.size(), r.coast_share.size(),
                                      r.coast_events.size()));
  else
    for (size_t i = 0; i < nc; ++i)
      if (!(r.coast_blocked_hi_s[i] > r.coast_blocked_lo_s[i]) || !(r.coast_share[i] >= 0 && r.coast_share[i] <= 1)) {
        t.fail("coast_share", fmt::format("bin {}: needs lo < hi and a share in [0, 1]", i));
        break;
      }
  read_quantiles(t, "full_cycle_lock_delay_s", r.full_cycle_lock_delay_s);
  t.get("noise_samples", r.noise_samples, 0, 1000000000);
  t.get("noise_cn0_min_dbhz", r.noise_cn0_min_dbhz, 0.0, 80.0);
  t.get("noise_cn0_max_dbhz", r.noise_cn0_max_dbhz, 0.0, 80.0);
  t.get("code_sigma_a_m2hz", r.code_m.a, 0.0, 1e12);
  t.get("code_sigma_b_m2hz2", r.code_m.b, 0.0, 1e18);
  t.get("phase_sigma_a_cyc2hz", r.phase_cyc.a, 0.0, 1e12);
  t.get("phase_sigma_b_cyc2hz2", r.phase_cyc.b, 0.0, 1e18);
  if (!t.has("code_sigma_a_m2hz") || !t.has("phase_sigma_a_cyc2hz"))
    t.fail_table("needs code_sigma_a_m2hz and phase_sigma_a_cyc2hz");
  t.get("half_cycle_slip_share", r.half_cycle_slip_share, 0.0, 1.0);
  if (t.has("slip_flag_delay_s")) {
    read_quantiles(t, "slip_flag_delay_s", r.slip_flag_delay_s);
    t.get("slip_flag_tail_share", r.slip_flag_tail_share, 0.0, 1.0);
    t.get("slip_flag_events", r.slip_flag_events, 0, 1000000000);
    t.get("slip_flag_censored", r.slip_flag_censored, 0, 1000000000);
  }
  std::vector<double> lo, hi, ex, n;
  t.get("slip_cn0_lo_dbhz", lo);
  t.get("slip_cn0_hi_dbhz", hi);
  t.get("slip_exposure_s", ex);
  t.get("slip_count", n);
  if (hi.size() != lo.size()) t.fail("slip_cn0_hi_dbhz", fmt::format("{} entries, slip_cn0_lo_dbhz has {}", hi.size(), lo.size()));
  else if (ex.size() != lo.size()) t.fail("slip_exposure_s", fmt::format("{} entries, slip_cn0_lo_dbhz has {}", ex.size(), lo.size()));
  else if (n.size() != lo.size()) t.fail("slip_count", fmt::format("{} entries, slip_cn0_lo_dbhz has {}", n.size(), lo.size()));
  else
    for (size_t i = 0; i < lo.size(); ++i) {
      if (!(hi[i] > lo[i]) || (i && lo[i] < hi[i - 1])) {
        t.fail("slip_cn0_lo_dbhz", fmt::format("bin {} [{}, {}) is empty or overlaps the previous one", i, lo[i], hi[i]));
        break;
      }
      if (!(ex[i] >= 0) || !(n[i] >= 0)) {
        t.fail("slip_exposure_s", fmt::format("bin {}: exposure and count must be >= 0", i));
        break;
      }
      r.slips.push_back({lo[i], hi[i], ex[i], n[i]});
    }
  t.finish();
  return r;
}

std::string list(const std::vector<double>& v) {
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += fmt::format("{}{:.6g}", i ? ", " : "", v[i]);
  return s + "]";
}
std::string quoted(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}
// A float TOML accepts as a float or an integer (both read as double): %.6g, never "inf"/"nan".
std::string num(double x) { return fmt::format("{:.6g}", std::isfinite(x) ? x : 0.0); }

}  // namespace

gnss::Result<ReceiverCalibration> parse_receiver_calibration(const std::string& text, const std::string& name) {
  config::Table root = config::Table::parse(text, name);
  ReceiverCalibration c;
  if (root.status()) {
    root.get("format_version", c.format_version, 1, 1000);
    if (!root.has("format_version")) root.fail_table("format_version missing (this reader knows version 1)");
    else if (c.format_version != 1) root.fail("format_version", fmt::format("version {} is not known (this reader knows 1)", c.format_version));
    root.get("scenario", c.scenario);
    root.get("receiver", c.receiver);
    root.get("made_with", c.made_with);
    std::set<std::array<int, 5>> seen;
    for (auto& t : root.subs("row")) {
      FamilyCalibration r = read_row(t);
      if (!seen.insert({static_cast<int>(r.family), static_cast<int>(r.wipeoff), static_cast<int>(r.carrier),
                        static_cast<int>(r.l2c), static_cast<int>(r.site)}).second)
        t.fail("family", to_string(r.family) + " " + to_string(ReceiverMode{r.wipeoff, r.carrier, r.l2c}) + " site " +
                             to_string(r.site) + " appears twice");
      c.rows.push_back(std::move(r));
    }
    root.finish();
  }
  if (auto st = root.status(); !st) return st.error();
  return c;
}

gnss::Result<ReceiverCalibration> load_receiver_calibration(const std::string& path) {
  auto text = config::Table::read_file(path);
  if (!text) return text.error();
  return parse_receiver_calibration(*text, path);
}

std::string format_receiver_calibration(const ReceiverCalibration& c, const std::vector<std::string>& header) {
  std::string o;
  for (const auto& h : header) o += h.empty() ? "#\n" : "# " + h + "\n";
  o += fmt::format("\nformat_version = {}\nscenario = {}\nreceiver = {}\nmade_with = {}\n", c.format_version, quoted(c.scenario),
                   quoted(c.receiver), quoted(c.made_with));
  for (const auto& r : c.rows) {
    o += fmt::format("\n[[row]]\nfamily = \"{}\"\nwipeoff = \"{}\"\n", to_string(r.family), to_string(r.wipeoff));
    // carrier / l2c only when not the defaults: files made before they existed read and write back alike
    if (r.carrier != CarrierTracking::kScalarFixed) o += fmt::format("carrier = \"{}\"\n", to_string(r.carrier));
    if (r.l2c != L2cTracking::kJoint) o += fmt::format("l2c = \"{}\"\n", to_string(r.l2c));
    if (r.site != CalibrationSite::kAny) o += fmt::format("site = \"{}\"\n", to_string(r.site));
    o += fmt::format("source = \"{}\"\nnote = {}\n", to_string(r.source), quoted(r.note));
    o += fmt::format("integration_s = {}\n", num(r.integration_s));
    o += fmt::format("reacq_events = {}\nreacq_censored = {}\nreacq_tail_share = {}\nreacq_horizon_s = {}\n", r.reacq_events,
                     r.reacq_censored, num(r.reacq_tail_share), num(r.reacq_horizon_s));
    o += "code_lock_delay_s = " + list(r.code_lock_delay_s.q) + "\n";
    o += "half_cycle_s = " + list(r.half_cycle_s.q) + "\n";
    std::vector<double> ce(r.coast_events.begin(), r.coast_events.end());
    o += "coast_blocked_lo_s = " + list(r.coast_blocked_lo_s) + "\ncoast_blocked_hi_s = " + list(r.coast_blocked_hi_s) +
         "\ncoast_share = " + list(r.coast_share) + "\ncoast_events = " + list(ce) + "\n";
    o += "full_cycle_lock_delay_s = " + list(r.full_cycle_lock_delay_s.q) + "\n";
    o += fmt::format("noise_samples = {}\nnoise_cn0_min_dbhz = {}\nnoise_cn0_max_dbhz = {}\n", r.noise_samples,
                     num(r.noise_cn0_min_dbhz), num(r.noise_cn0_max_dbhz));
    o += fmt::format("code_sigma_a_m2hz = {}\ncode_sigma_b_m2hz2 = {}\n", num(r.code_m.a), num(r.code_m.b));
    o += fmt::format("phase_sigma_a_cyc2hz = {}\nphase_sigma_b_cyc2hz2 = {}\n", num(r.phase_cyc.a), num(r.phase_cyc.b));
    std::vector<double> lo, hi, ex, n;
    for (const auto& b : r.slips) {
      lo.push_back(b.cn0_lo_dbhz);
      hi.push_back(b.cn0_hi_dbhz);
      ex.push_back(b.exposure_s);
      n.push_back(b.slips);
    }
    o += "slip_cn0_lo_dbhz = " + list(lo) + "\nslip_cn0_hi_dbhz = " + list(hi) + "\nslip_exposure_s = " + list(ex) +
         "\nslip_count = " + list(n) + "\n";
    o += fmt::format("half_cycle_slip_share = {}\n", num(r.half_cycle_slip_share));
    if (!r.slip_flag_delay_s.q.empty())
      o += "slip_flag_delay_s = " + list(r.slip_flag_delay_s.q) +
           fmt::format("\nslip_flag_tail_share = {}\nslip_flag_events = {}\nslip_flag_censored = {}\n", num(r.slip_flag_tail_share),
                       r.slip_flag_events, r.slip_flag_censored);
  }
  return o;
}

bool pilot_tracked(SignalKind f) { return f == SignalKind::kGalE1 || f == SignalKind::kGpsL2C; }

FamilyCalibration derive_wipeoff_row(const FamilyCalibration& m, double integration_wipeoff_s) {
  FamilyCalibration r = m;
  r.wipeoff = WipeoffMode::kData;
  r.source = CalibrationSource::kTheory;
  r.integration_s = integration_wipeoff_s;
  const double k = m.integration_s / integration_wipeoff_s;
  r.code_m.b = m.code_m.b * k;
  const bool pilot = pilot_tracked(m.family);
  if (!pilot) {
    r.phase_cyc.b = 0;
    r.half_cycle_s.q.assign(std::max<size_t>(2, m.half_cycle_s.q.size()), 0.0);
    r.full_cycle_lock_delay_s = m.code_lock_delay_s;
    r.half_cycle_slip_share = 0;
    // Equal phase jitter, equal slip rate: the derived sigma at C/N0 x equals the measured one at
    // x - g; the measured sigma falls with C/N0, so g in [0, 20] dB is found by bisection.
    for (auto& b : r.slips) {
      const double x = 0.5 * (b.cn0_lo_dbhz + b.cn0_hi_dbhz);
      const double target = r.phase_cyc.sigma(x);
      double lo = 0, hi = 20;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        (m.phase_cyc.sigma(x - mid) > target ? hi : lo) = mid;
      }
      b.slips = m.slip_rate_per_s(x - lo) * b.exposure_s;
    }
  }
  r.note = pilot ? fmt::format("theory: the measured {} row unchanged but for the code b term x {:.3g} (integration {:.3g} -> {:.3g} s): "
                               "the carrier is tracked on the pilot with or without wipeoff",
                               to_string(m.family), k, m.integration_s, integration_wipeoff_s)
                 : fmt::format("theory: from the measured {} row (Costas, integration {:.3g} s) with the symbols wiped off at "
                               "{:.3g} s: phase b = 0 (no squaring loss, a pure PLL), code b x {:.3g} (coherent-integration "
                               "gain), no half-cycle state, slip rates at equal phase jitter; not measured (no rover wipeoff yet)",
                               to_string(m.family), m.integration_s, integration_wipeoff_s, k);
  return r;
}

}  // namespace ldrn::sim
