#include "tools/receiver_truth/trace_scoring.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "sim/receiver_model/receiver_behaviour.hpp"
#include "sim/run/run.hpp"

namespace ldrn::receiver_truth {
namespace {

// The simulated signal an observed one is part of (E1X = E1 B+C, G2X = L2 CM+CL).
gnss::Signal simulated(const gnss::Signal& s) {
  if (s.sys == gnss::System::Gps && s.band == '2') return gnss::signals::kGpsL2CML;
  if (s.sys == gnss::System::Galileo && s.band == '1') return gnss::signals::kGalE1BC;
  return s;
}

using Key = std::pair<gnss::SatId, gnss::Signal>;  // observed signal

struct TruthCell {  // the direct path at one instant
  bool visible = false;
  double phase_cyc = 0;
};

struct Trace {
  gnss::GpsTime start;
  std::set<int64_t> grid_ms;                            // trace instants, ms since sample 0
  std::map<Key, std::map<int64_t, RecoveryRx>> rows;    // by instant (ms)
};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> f;
  std::stringstream ss(line);
  std::string x;
  while (std::getline(ss, x, ',')) f.push_back(x);
  if (!line.empty() && line.back() == ',') f.emplace_back();
  return f;
}

gnss::Result<Trace> read_trace(const std::string& path) {
  std::ifstream in(path);
  if (!in) return gnss::Error{path, "cannot open the trace"};
  Trace t;
  bool have_start = false;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string where = fmt::format("{}:{}", path, line_no);
    if (line.rfind("#", 0) == 0) {
      int week = 0;
      double tow = 0;
      const auto p = line.find("GPS week ");
      if (p != std::string::npos && std::sscanf(line.c_str() + p, "GPS week %d tow %lf", &week, &tow) == 2) {
        t.start = gnss::GpsTime::from_week_tow(week, tow);
        have_start = true;
      }
      continue;
    }
    if (line.rfind("band,", 0) == 0 || line.empty()) continue;
    const auto f = split(line);
    if (f.size() != 14 && f.size() != 15) return gnss::Error{where, fmt::format("expected 14 or 15 fields, found {}", f.size())};
    const auto sat = gnss::SatId::parse(f[2]);
    if (!sat || f[3].size() != 2) return gnss::Error{where + ".sat", "\"" + f[2] + " " + f[3] + "\" is not a satellite signal"};
    const gnss::Signal sig{sat->sys, f[3][0], f[3][1]};
    try {
      const int64_t ms = std::llround(std::stod(f[1]) * 1e3);
      RecoveryRx r;
      r.serial = std::stoll(f[4]);
      r.tracking = f[5] == "tracking";
      r.phase_cyc = std::stod(f[6]);
      if (!f[7].empty()) r.lock_stat = std::stod(f[7]);
      r.half_cycle_resolved = f[9] == "1";
      if (f.size() == 15) r.dated = f[14] == "1";
      t.grid_ms.insert(ms);
      t.rows[{*sat, sig}][ms] = r;
    } catch (const std::exception&) {
      return gnss::Error{where, "a number field does not parse"};
    }
  }
  if (!have_start) return gnss::Error{path, "no \"GPS week W tow T\" in the header: the IF had no start time"};
  return t;
}

// The direct path of every simulated signal at the trace instants.
}  // namespace

int run_trace_scoring(const TraceScoringArgs& a) {
  auto fail = [](const std::string& m) {
    std::fprintf(stderr, "ldrn_receiver_truth: %s\n", m.c_str());
    return 1;
  };
  auto trace = read_trace(a.trace);
  if (!trace) return fail(trace.error().message());
  auto sc = sim::load_scenario(a.scenario, a.length == "full" ? sim::LengthMode::kFull : sim::LengthMode::kShort);
  if (!sc) return fail(sc.error().message());
  sc->receiver.model = sim::ReceiverModelKind::kIdeal;
  auto w = sim::build_world(*sc, a.seed);
  if (!w) return fail(w.error().message());
  const sim::World& cw = **w;
  std::optional<sim::ReceiverModel> model;
  if (a.receiver == "rover") model = cw.rover_model();
  for (const auto& s : cw.stations)
    if (s.spec.id == a.receiver) model = cw.station_model(s);
  if (!model) return fail("--rx " + a.receiver + ": not a receiver of " + cw.sc.name);
  sim::ScenarioChannelSource src(*cw.geo, cw.sc, *model, [&cw](const gnss::GpsTime& t, gnss::Vec3& p, gnss::Vec3& v) {
    const sim::RouteState s = cw.rover_at(std::max(0.0, t - cw.sc.start_time));
    p = s.p_enu_m;
    v = s.v_enu_mps;
  });
  const double thr = a.visible_cn0_dbhz.value_or(cw.sc.channel.track_threshold_dbhz);
  // The truth at every instant; the signals scored: every traced one and every simulated one of
  // a traced signal type (a signal the receiver never tracked is scored too: its returns are
  // censored or re-acquisitions).
  std::set<gnss::Signal> traced_types;
  for (const auto& [k, rows] : trace->rows) traced_types.insert(k.second);
  std::vector<std::map<Key, TruthCell>> truth_at;
  truth_at.reserve(trace->grid_ms.size());
  std::set<Key> keys;
  for (const auto& [k, rows] : trace->rows) keys.insert(k);
  for (const int64_t ms : trace->grid_ms) {
    std::map<Key, TruthCell> truth;
    for (const auto& c : src.channels_at(trace->start + 1e-3 * static_cast<double>(ms))) {
      TruthCell t;
      t.visible = c.state == sim::PathState::kLineOfSight && c.cn0_dbhz >= thr && !c.paths.empty();
      if (t.visible) t.phase_cyc = c.paths[0].carrier_phase_cyc;
      truth[{c.sat, c.sig}] = t;
      if (traced_types.count(c.sig)) keys.insert({c.sat, c.sig});
    }
    truth_at.push_back(std::move(truth));
  }
  std::map<Key, std::vector<RecoveryInstant>> series;
  for (const auto& k : keys) {
    auto& v = series[k];
    v.reserve(trace->grid_ms.size());
    const auto rows_it = trace->rows.find(k);
    size_t i = 0;
    for (const int64_t ms : trace->grid_ms) {
      RecoveryInstant x;
      x.t_s = 1e-3 * static_cast<double>(ms);
      const auto& truth = truth_at[i++];
      const auto it = truth.find({k.first, simulated(k.second)});
      if (it != truth.end()) x.visible = it->second.visible, x.true_phase_cyc = it->second.phase_cyc;
      if (rows_it != trace->rows.end())
        if (const auto r = rows_it->second.find(ms); r != rows_it->second.end()) x.rx = r->second;
      v.push_back(x);
    }
  }
  {  // what the truth holds: visible share and blockages (≥ min_blockage_s) per signal
    int blockages = 0;
    double visible_s = 0, traced_s = 0;
    for (const auto& [k, v] : series)
      for (size_t i = 1; i < v.size(); ++i) {
        traced_s += v[i].t_s - v[i - 1].t_s;
        if (v[i].visible) visible_s += v[i].t_s - v[i - 1].t_s;
        blockages += v[i - 1].visible && !v[i].visible;
      }
    std::fprintf(stderr, "ldrn_receiver_truth: %zu traced signals over %zu instants: direct path visible %.0f of %.0f s, %d losses of it\n",
                 series.size(), trace->grid_ms.size(), visible_s, traced_s, blockages);
  }
  std::map<sim::SignalKind, std::vector<const std::vector<RecoveryInstant>*>> by_family;
  for (const auto& [k, v] : series) by_family[sim::family_of(simulated(k.second))].push_back(&v);
  std::filesystem::create_directories(a.out_dir);
  std::ofstream ev(a.out_dir + "/recovery_events.csv"), sl(a.out_dir + "/slips.csv"), sm(a.out_dir + "/recovery_summary.csv"),
      he(a.out_dir + "/half_cycle_errors.csv");
  he << "label,sat,signal,family,t_s,serial,error_cyc,since_first_claim_s\n";
  ev << "label,sat,signal,family,t_return_s,blocked_s,present_s,kept,recovery_s\n";
  sl << "label,sat,signal,family,t_s,delta_cyc,after_gap\n";
  sm << "label,family,offset_cyc,returns,recovered,censored,kept,recovery_p50_ms,recovery_p90_ms,recovery_max_ms,"
        "kept_p50_ms,reacquired_p50_ms,exposure_h,cycle_slips,half_cycle_slips,quarter_jumps,outage_jumps,half_cycle_errors,wrong_half_s,"
        "slips_per_h,half_cycle_errors_per_h\n";
  std::printf("%-10s %-6s %7s %7s %7s %5s %8s %8s %8s | %7s %5s %5s %5s %5s %5s %7s\n", "label", "family", "returns", "recov", "cens",
              "kept", "p50 ms", "p90 ms", "max ms", "hours", "slip", "half", "qtr", "outg", "herr", "slip/h");
  for (const auto& [fam, ss] : by_family) {
    const auto c = phase_offset_cyc(ss, a.recovery);
    if (!c) continue;
    std::vector<double> rec, rec_kept, rec_lost;
    int returns = 0, censored = 0, kept = 0;
    SlipCounts tot;
    for (const auto& [k, v] : series) {
      if (sim::family_of(simulated(k.second)) != fam) continue;
      for (const auto& e : recovery_events(v, *c, a.recovery)) {
        ++returns;
        kept += e.kept;
        if (e.recovery_s) {
          rec.push_back(*e.recovery_s);
          (e.kept ? rec_kept : rec_lost).push_back(*e.recovery_s);
        } else {
          ++censored;
        }
        ev << fmt::format("{},{},{},{},{:.3f},{:.3f},{:.3f},{},{}\n", a.label, k.first.to_string(), k.second.code(), to_string(fam),
                          e.t_return_s, e.blocked_s, e.present_s, e.kept ? 1 : 0,
                          e.recovery_s ? fmt::format("{:.3f}", *e.recovery_s) : "");
      }
      const SlipCounts s = slip_counts(v, *c, a.recovery);
      tot.cycle_slips += s.cycle_slips;
      tot.half_cycle_slips += s.half_cycle_slips;
      tot.quarter_jumps += s.quarter_jumps;
      tot.outage_jumps += s.outage_jumps;
      tot.half_cycle_errors += s.half_cycle_errors;
      tot.exposure_s += s.exposure_s;
      tot.wrong_half_s += s.wrong_half_s;
      for (const auto& we : s.wrong_entries)
        he << fmt::format("{},{},{},{},{:.3f},{},{:.3f},{:.3f}\n", a.label, k.first.to_string(), k.second.code(), to_string(fam), we.t_s,
                          we.serial, we.error_cyc, we.since_first_claim_s);
      for (const auto& j : s.jumps)
        sl << fmt::format("{},{},{},{},{:.3f},{:.3f},{}\n", a.label, k.first.to_string(), k.second.code(), to_string(fam), j.t_s,
                          j.delta_cyc, j.after_gap ? 1 : 0);
    }
    auto ms = [](const std::optional<double>& x) { return x ? fmt::format("{:.0f}", *x * 1e3) : std::string(); };
    const double h = tot.exposure_s / 3600.0;
    const int slips = tot.cycle_slips + tot.half_cycle_slips + tot.quarter_jumps;
    auto per_h = [&](double n) { return h > 0 ? fmt::format("{:.1f}", n / h) : std::string(); };
    sm << fmt::format("{},{},{:.3f},{},{},{},{},{},{},{},{},{},{:.4f},{},{},{},{},{},{:.2f},{},{}\n", a.label, to_string(fam), *c, returns,
                      rec.size(), censored, kept, ms(quantile(rec, 0.5)), ms(quantile(rec, 0.9)), ms(quantile(rec, 1.0)),
                      ms(quantile(rec_kept, 0.5)), ms(quantile(rec_lost, 0.5)), h, tot.cycle_slips, tot.half_cycle_slips,
                      tot.quarter_jumps, tot.outage_jumps, tot.half_cycle_errors, tot.wrong_half_s, per_h(slips),
                      per_h(tot.half_cycle_errors));
    std::printf("%-10s %-6s %7d %7zu %7d %5d %8s %8s %8s | %7.4f %5d %5d %5d %5d %5d %7s\n", a.label.c_str(), to_string(fam).c_str(),
                returns, rec.size(), censored, kept, ms(quantile(rec, 0.5)).c_str(), ms(quantile(rec, 0.9)).c_str(),
                ms(quantile(rec, 1.0)).c_str(), h, tot.cycle_slips, tot.half_cycle_slips, tot.quarter_jumps, tot.outage_jumps,
                tot.half_cycle_errors,
                per_h(slips).c_str());
  }
  return 0;
}

}  // namespace ldrn::receiver_truth
