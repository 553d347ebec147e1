// ldrn_receiver: the software receiver on recorded or streamed IF samples (docs/receiver.md).
//
//   ldrn_receiver --if L1.sigmf-meta [--if L2.sigmf-meta] --rinex OUT.obs [--json SUMMARY.json]
//                 [--config F] [--set key=value ...] [--position X,Y,Z | --approx-position X,Y,Z] [--nav NAV] [--realtime]
//   ldrn_receiver --raw FILE --datatype ci8 --rate 4e6 --frequency 1575.42e6 ...   (headerless)
//
// --wipeoff-symbols LOG (a navigation symbol log, common/nav/codecs/symbol_log.hpp: `ldrn_sim if`
// writes the simulator's transmitted symbols as BASE.navsym.txt) is the wipeoff source as the
// network supplies it (rover/assist/wipeoff_symbols.hpp, streams of kind "fused"): GPS symbols as
// LNAV predictions (known ahead), SBAS symbols as observed by the network, each known only once
// the newest sample's time is past its end + 0.14 s (an upper bound of a GEO's travel time) +
// --wipeoff-sbas-latency-s (station and network; the receiver's sbas_lag_s must cover it).
// --wipeoff-sbas-late-fraction F [--wipeoff-sbas-late-span-s S] plays the network's late fused
// streams: of every PRN's spans of S s of symbols (default 0.05, the stations' batches) a fraction
// F, drawn by a fixed hash of (PRN, span), never arrives in time (the channel falls back to Costas
// for them; docs/binaries/network.md "SBAS observations lost with SBAS wipeoff").
// Needs `--set wipeoff.enabled=true` and a SigMF start time (the sample clock = GPS time).
// --trace CSV writes every channel's replica (TrackingChannel::snapshot_at) every
// --trace-interval-s of samples: state, carrier phase, s_θ, half cycle, wipeoff, carrier tier, dated
// (for tools/receiver_truth --trace: recovery after blockages, slips against the true phase).
//
// Reads the streams block by block (never a whole file), runs the receiver and writes RINEX 3.04
// observations; the summary JSON has signals_tracked (signals in lock at the end of the input),
// epochs, realtime_factor, wall_s and, with --realtime, latency_ms_p50/p99/max and overruns.
// --realtime paces the file (common/sdr/io/pacing). Epoch latency = the instant the epoch is
// returned by the receiver minus the instant its sample (band 0's index of the epoch time on the
// receiver clock) was due from the pacer. Behind the source, work is shed
// (common/sdr/receiver/realtime.hpp: searches first, then the lowest-C/N0 channels down to 4)
// and counted under "shedding". Every late block is attributed (overruns_by_cause: ours / source
// / platform, common/sdr/io/pacing.hpp); costliest_pushes has the pushes with the most thread CPU
// and their phases (Receiver::set_profile_clock). --pacing-only paces the input and pushes
// nothing: the platform's wake-up latencies and late blocks without any receiver work.
// --wipeoff-symbols FILE gives the receiver's data wipeoff (issue 10; `[wipeoff] enabled = true`)
// the symbols of a navigation symbol log (common/nav/codecs/symbol_log.hpp; `ldrn_sim run
// --nav-symbols gps_l1ca,sbas_l1` writes what the satellites sent): GPS as predicted, SBAS as
// observed — a network that knew every symbol on time (the SBAS lag still applies). For the
// receiver calibration of wipeoff (deploy/experiments/calibrate_receiver.sh), not for live use.
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <ctime>
#include <map>
#include <set>

#include "common/nav/codecs/symbol_log.hpp"
#include "common/nav/rinex_nav.hpp"
#include "common/rinex/obs.hpp"
#include "common/sdr/io/sample_format.hpp"
#include "common/sdr/receiver/realtime.hpp"
#include "common/sdr/receiver/receiver.hpp"
#include "common/sdr/receiver/streams.hpp"
#include "common/sdr/config/receiver_config.hpp"
#include "common/sdr/receiver/rinex_output.hpp"
#include "rover/assist/wipeoff_symbols.hpp"

namespace {

using namespace ldrn;
using Clock = std::chrono::steady_clock;

struct Args {
  std::vector<std::string> if_meta;
  std::string raw, datatype = "ci8";
  double rate_hz = 0, frequency_hz = 0;
  std::string rinex, json, config, nav, nav_out;
  std::vector<std::string> sets;
  std::vector<double> position;
  std::vector<double> approx_position;
  bool realtime = false;
  bool profile = false;
  bool pacing_only = false;
  double realtime_speed = 1.0;
  int64_t slice_points = sdr::LoadSheddingOptions{}.search_slice_points;
  double duration_s = 0;
  std::string marker = "LDRN";
  std::string wipeoff_symbols, trace;
  double wipeoff_sbas_latency_s = 0.05;
  double wipeoff_sbas_late_fraction = 0;
  double wipeoff_sbas_late_span_s = 0.05;
  double trace_interval_s = 0.01;
};

// The symbol log as the network's symbols: GPS known ahead (predictions), SBAS once observed.
class LogWipeoffSource final : public sdr::WipeoffSymbolSource {
 public:
  static constexpr double kGeoTravelMax_s = 0.14;
  LogWipeoffSource(const rover::NavBitStore& store, double sbas_latency_s, double late_fraction = 0, double late_span_s = 0.05)
      : src_(store), latency_s_(sbas_latency_s), late_fraction_(late_fraction), late_span_s_(late_span_s) {}
  void set_now(const gnss::GpsTime& t) { now_ = t; }
  std::optional<sdr::WipeoffSymbol> symbol_at(const gnss::SatId& sat, const gnss::Signal& sig,
                                              const gnss::GpsTime& t) const override {
    if (sat.sys == gnss::System::Sbas && !(now_ && *now_ - t >= 0.002 + kGeoTravelMax_s + latency_s_)) return std::nullopt;
    if (sat.sys == gnss::System::Sbas && late_fraction_ > 0 && late(sat, t)) return std::nullopt;
    return src_.symbol_at(sat, sig, t);
  }

 private:
  // The span of t is late: a fixed hash (splitmix64) of (PRN, span index) below the fraction.
  bool late(const gnss::SatId& sat, const gnss::GpsTime& t) const {
    const auto span = static_cast<uint64_t>(std::floor((static_cast<double>(t.week()) * 604800.0 + t.tow_s()) / late_span_s_));
    uint64_t z = span * 0x9E3779B97F4A7C15ULL + static_cast<uint64_t>(sat.prn) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * 0x1.0p-53 < late_fraction_;
  }
  rover::NavBitWipeoffSource src_;
  double latency_s_;
  double late_fraction_;
  double late_span_s_;
  std::optional<gnss::GpsTime> now_;
};

gnss::Result<int> load_symbol_log(const std::string& path, rover::NavBitStore& store) {
  auto r = nav::codecs::SymbolLogReader::open(path, nav::SymbolKind::kFused);
  if (!r) return r.error();
  int n = 0;
  while (auto st = r->next()) {
    store.add(std::move(*st));
    ++n;
  }
  if (r->bad_lines() > 0) return gnss::Error{path, r->first_errors().empty() ? "bad lines" : r->first_errors().front()};
  return n;
}

// Trace rows of every band at the instants k · interval (band sample indices) up to `until_s`.
struct Tracer {
  std::ofstream out;
  double interval_s = 0.01;
  std::vector<int64_t> next_k;
  void write(const sdr::Receiver& rx, const std::vector<sdr::BandConfig>& bands, size_t b, double until_s) {
    const double fs = bands[b].sample_rate_hz;
    for (; static_cast<double>(next_k[b]) * interval_s <= until_s; ++next_k[b]) {
      const double t_s = static_cast<double>(next_k[b]) * interval_s;
      for (const auto& r : rx.channel_snapshots(static_cast<int>(b), t_s * fs)) {
        const auto& s = r.snapshot;
        out << fmt::format("{},{:.3f},{},{},{},{},{:.5f},{},{},{},{},{},{},{:.2f},{}\n", b, t_s, r.sat.to_string(), r.signal.code(),
                           r.channel_serial, sdr::to_string(s.state), s.carrier_phase_cyc,
                           s.lock_stat ? fmt::format("{:.4f}", *s.lock_stat) : "",
                           s.cn0_dbhz ? fmt::format("{:.1f}", *s.cn0_dbhz) : "", s.half_cycle_resolved ? 1 : 0,
                           sdr::to_string(s.wipeoff), static_cast<int>(r.carrier_tier), r.doppler_aided ? 1 : 0, s.doppler_hz, r.dated ? 1 : 0);
      }
    }
  }
};

int fail(const std::string& msg) {
  std::fprintf(stderr, "ldrn_receiver: %s\n", msg.c_str());
  return 1;
}

// This thread's CPU time, s: beside a push's wall time it tells the receiver's own work from
// time the thread was not running (other processes, the host).
double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// The longest pushes (wall, thread CPU, s of samples, the receiver's phases on the monotonic
// clock: Receiver::set_profile_clock), longest first: by
// wall time (5) and by CPU time (8); and how many pushes took more than each budget of CPU.
struct PushTime {
  double wall_s = 0, cpu_s = 0, data_s = 0;
  sdr::PushProfile phases;
};
std::vector<PushTime> g_longest_pushes, g_costliest_pushes;
constexpr std::array<double, 5> kPushBudgets_ms{1, 2, 5, 10, 20};
std::array<int64_t, kPushBudgets_ms.size()> g_pushes_over{};
int64_t g_pushes = 0;
void keep_top(std::vector<PushTime>& v, size_t n, const PushTime& p, double PushTime::*key) {
  if (v.size() == n && p.*key <= v.back().*key) return;
  if (v.size() == n) v.pop_back();
  v.push_back(p);
  std::sort(v.begin(), v.end(), [&](const PushTime& a, const PushTime& b) { return a.*key > b.*key; });
}
void note_push(double wall_s, double cpu_s, double data_s, const sdr::PushProfile& phases) {
  const PushTime p{wall_s, cpu_s, data_s, phases};
  keep_top(g_longest_pushes, 5, p, &PushTime::wall_s);
  keep_top(g_costliest_pushes, 8, p, &PushTime::cpu_s);
  ++g_pushes;
  for (size_t i = 0; i < kPushBudgets_ms.size(); ++i) g_pushes_over[i] += cpu_s * 1e3 > kPushBudgets_ms[i];
}
nlohmann::json push_json(const PushTime& p) {
  nlohmann::json ph = nlohmann::json::object();
  for (int k = 0; k < sdr::kPushPhases; ++k)
    if (p.phases.phase_s[static_cast<size_t>(k)] >= 5e-5)
      ph[sdr::to_string(static_cast<sdr::PushPhase>(k))] = std::round(p.phases.phase_s[static_cast<size_t>(k)] * 1e5) / 100;
  return {{"data_s", std::round(p.data_s * 1000) / 1000}, {"wall_ms", std::round(p.wall_s * 1e5) / 100},
          {"cpu_ms", std::round(p.cpu_s * 1e5) / 100}, {"phases_ms", ph}};
}

nlohmann::json opt_json(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(); }

// The pacers' wake-up latencies: counts per bin ("0-50" µs, "50-100", ..., "500000-inf"), the
// bound of the 50/99/99.9 % quantiles, and those over 10 ms with their instant on the monotonic
// clock (the same time base in every process: two runs side by side compare).
nlohmann::json wakeups_json(const sdr::io::WakeupHistogram& h, const std::vector<std::pair<double, double>>& latest) {
  nlohmann::json bins = nlohmann::json::array();
  const auto& e = sdr::io::kWakeupBinEdges_us;
  for (size_t i = 0; i < h.counts.size(); ++i) {
    const std::string lo = i == 0 ? "0" : fmt::format("{:g}", e[i - 1]);
    const std::string hi = i < e.size() ? fmt::format("{:g}", e[i]) : "inf";
    bins.push_back({{"us", lo + "-" + hi}, {"count", h.counts[i]}});
  }
  nlohmann::json lw = nlohmann::json::array();
  for (const auto& [due_s, ms] : latest) lw.push_back({{"monotonic_s", std::round(due_s * 1e4) / 1e4}, {"late_ms", std::round(ms * 100) / 100}});
  return {{"sleeps", h.total()},
          {"bins", bins},
          {"p50_below_us", opt_json(h.quantile_bound_us(0.5))},
          {"p99_below_us", opt_json(h.quantile_bound_us(0.99))},
          {"p999_below_us", opt_json(h.quantile_bound_us(0.999))},
          {"late", lw}};
}

// --pacing-only: the streams read and paced exactly as a --realtime run reads them, nothing
// pushed: the platform's part (wake-ups, reads) without any receiver work.
int run_pacing_only(std::vector<sdr::ReceiverStream>& streams, int64_t max_samples, const std::string& json) {
  const double fs = streams.front().band.sample_rate_hz;
  const auto block = static_cast<size_t>(std::llround(fs * 0.002));
  std::vector<std::complex<int16_t>> k;
  int64_t done = 0;
  const auto t0 = Clock::now();
  for (bool end = false; !end && done < max_samples;)
    for (size_t i = 0; i < streams.size(); ++i) {
      auto r = sdr::read_block(streams[i], block, k);
      if (!r) return fail(r.error().message());
      if (!r->has_value()) {
        end = true;
        break;
      }
      if (i == 0) done = (*r)->first_sample_index + static_cast<int64_t>((*r)->samples);
    }
  const double wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  sdr::io::WakeupHistogram h;
  std::vector<std::pair<double, double>> latest;
  nlohmann::json j;
  int64_t late = 0, ours = 0, source = 0, platform = 0, blocks = 0;
  double max_read_ms = 0, max_lag_ms = 0;
  for (const auto& s : streams) {
    const auto& ps = s.paced->stats();
    for (size_t b = 0; b < h.counts.size(); ++b) h.counts[b] += ps.wakeups.counts[b];
    for (const auto& [due, l] : ps.late_wakeups)
      latest.emplace_back(std::chrono::duration<double>(due).count(), std::chrono::duration<double>(l).count() * 1e3);
    late += ps.blocks_late;
    ours += ps.blocks_late_ours;
    source += ps.blocks_late_source;
    platform += ps.blocks_late_platform;
    blocks += ps.blocks;
    max_read_ms = std::max(max_read_ms, std::chrono::duration<double>(ps.max_read).count() * 1e3);
    max_lag_ms = std::max(max_lag_ms, std::chrono::duration<double>(ps.max_lag).count() * 1e3);
  }
  std::sort(latest.begin(), latest.end());
  j["mode"] = "pacing_only";
  j["data_s"] = static_cast<double>(done) / fs;
  j["wall_s"] = wall_s;
  j["blocks"] = blocks;
  j["overruns"] = late;
  j["overruns_by_cause"] = {{"ours", ours}, {"source", source}, {"platform", platform}};
  j["max_source_lag_ms"] = max_lag_ms;
  j["max_read_ms"] = max_read_ms;
  j["wakeups"] = wakeups_json(h, latest);
  if (!json.empty()) {
    std::ofstream f(json);
    f << j.dump(2) << "\n";
    if (!f) return fail(json + ": cannot write");
  }
  double latest_ms = 0;
  for (const auto& [due_s, ms] : latest) latest_ms = std::max(latest_ms, ms);
  std::fprintf(stderr,
               "ldrn_receiver --pacing-only: %.2f s of samples in %.2f s, %lld blocks late (%lld platform, %lld source, %lld ours), "
               "%zu wake-ups over 10 ms (latest %.2f ms)\n",
               static_cast<double>(done) / fs, wall_s, static_cast<long long>(late), static_cast<long long>(platform),
               static_cast<long long>(source), static_cast<long long>(ours), latest.size(), latest_ms);
  return 0;
}

int run(const Args& a) {
  auto opt = sdr::receiver_options(a.config, a.sets);
  if (!opt) return fail(opt.error().message());
  if (!a.position.empty()) {
    if (a.position.size() != 3) return fail("--position: expected X,Y,Z (ECEF, m)");
    opt->position_ecef_m = gnss::Vec3(a.position[0], a.position[1], a.position[2]);
  }
  if (!a.approx_position.empty()) {
    if (a.approx_position.size() != 3) return fail("--approx-position: expected X,Y,Z (ECEF, m)");
    if (!a.position.empty()) return fail("--approx-position: not with --position (a known position assists already)");
    opt->approx_position_ecef_m = gnss::Vec3(a.approx_position[0], a.approx_position[1], a.approx_position[2]);
  }
  std::vector<sdr::StreamSpec> specs;
  for (const auto& m : a.if_meta) specs.push_back(sdr::sigmf_stream(m));
  if (!a.raw.empty()) {
    auto type = sdr::io::sample_type_from_string(a.datatype, "--datatype");
    if (!type) return fail(type.error().message());
    sdr::StreamSpec sp;
    sp.kind = a.raw == "-" ? sdr::StreamKind::kPipe : sdr::StreamKind::kRawFile;
    sp.path = a.raw;
    sp.type = *type;
    sp.sample_rate_hz = a.rate_hz;
    sp.center_frequency_hz = a.frequency_hz;
    specs.push_back(sp);
  }
  if (specs.empty()) return fail("no input: give --if FILE.sigmf-meta or --raw FILE");
  std::optional<sdr::StreamPacing> pacing;
  if (a.realtime) {
    if (!(a.realtime_speed > 0)) return fail("--realtime-speed: must be > 0");
    pacing.emplace();
    pacing->options.speed_factor = a.realtime_speed;
  }
  const auto pacing_clock = pacing ? pacing->clock : sdr::io::steady_pacing_clock();
  auto opened = sdr::open_streams(specs, pacing);
  if (!opened) return fail(opened.error().message());
  auto& streams = *opened;
  if (a.pacing_only) {
    if (!a.realtime) return fail("--pacing-only: needs --realtime");
    return run_pacing_only(streams, a.duration_s > 0 ? static_cast<int64_t>(a.duration_s * streams.front().band.sample_rate_hz) : INT64_MAX,
                           a.json);
  }
  std::vector<sdr::BandConfig> bands;
  for (const auto& s : streams) bands.push_back(s.band);
  auto rx = sdr::Receiver::create(bands, *opt);
  if (!rx) return fail(rx.error().message());
  if (a.realtime || a.profile)
    (*rx)->set_profile_clock([] { return std::chrono::duration<double>(Clock::now().time_since_epoch()).count(); });
  if (!a.nav.empty()) {
    auto file = nav::read_nav(a.nav);
    if (!file) return fail(file.error().message());
    nav::NavStore store;
    nav::load_into(store, *file);
    (*rx)->add_assistance(store);
  }
  rover::NavBitStore symbol_store(1e9);
  std::optional<LogWipeoffSource> wipeoff_source;
  if (!a.wipeoff_symbols.empty()) {
    if (!opt->wipeoff.enabled) return fail("--wipeoff-symbols: needs --set wipeoff.enabled=true");
    if (!bands.front().start_time) return fail("--wipeoff-symbols: the first stream has no start time (SigMF)");
    auto n = load_symbol_log(a.wipeoff_symbols, symbol_store);
    if (!n) return fail(n.error().message());
    if (!(a.wipeoff_sbas_late_fraction >= 0 && a.wipeoff_sbas_late_fraction <= 1))
      return fail("--wipeoff-sbas-late-fraction: must be in [0, 1]");
    if (!(a.wipeoff_sbas_late_span_s >= 0.002 && a.wipeoff_sbas_late_span_s <= 60))
      return fail("--wipeoff-sbas-late-span-s: must be in [0.002, 60]");
    wipeoff_source.emplace(symbol_store, a.wipeoff_sbas_latency_s, a.wipeoff_sbas_late_fraction, a.wipeoff_sbas_late_span_s);
    (*rx)->set_wipeoff_source(&*wipeoff_source);
    std::fprintf(stderr, "ldrn_receiver: %d symbol streams from %s\n", *n, a.wipeoff_symbols.c_str());
  }
  std::optional<Tracer> tracer;
  if (!a.trace.empty()) {
    if (!(a.trace_interval_s > 0)) return fail("--trace-interval-s: must be > 0");
    tracer.emplace();
    tracer->out.open(a.trace);
    if (!tracer->out) return fail(a.trace + ": cannot write");
    tracer->interval_s = a.trace_interval_s;
    tracer->next_k.assign(bands.size(), 0);
    const auto& t0 = bands.front().start_time;
    tracer->out << "# ldrn_receiver --trace; t_s: seconds of samples since sample 0";
    if (t0) tracer->out << fmt::format(" (GPS week {} tow {:.9f})", t0->week(), t0->tow_s());
    tracer->out << "; tier 0 nominal 1 reduced 2 open loop\n";
    tracer->out << "band,t_s,sat,signal,serial,state,phase_cyc,lock_stat,cn0_dbhz,half_cycle_resolved,wipeoff,tier,aided,doppler_hz,dated\n";
  }
  sdr::ReceiverDiagnostics diag;
  const double fs = bands.front().sample_rate_hz;
  const auto block = static_cast<size_t>(std::llround(fs * (a.realtime ? 0.002 : 0.02)));
  const auto max_samples = a.duration_s > 0 ? static_cast<int64_t>(a.duration_s * fs) : INT64_MAX;
  std::vector<std::complex<int16_t>> k;
  std::vector<gnss::ObsEpoch> all_epochs;
  sdr::RealtimeOptions rt_opt;
  rt_opt.shedding.max_channels = opt->max_channels_per_band;
  rt_opt.shedding.min_channels = std::min(rt_opt.shedding.min_channels, opt->max_channels_per_band);
  rt_opt.latency_window = 1u << 20;  // the whole run (5 Hz: 58 h)
  rt_opt.shedding.search_slice_points = a.slice_points;
  sdr::RealtimeMonitor monitor(rt_opt, pacing_clock);
  if (a.realtime) {
    if (!sdr::configure_realtime_memory()) std::fprintf(stderr, "ldrn_receiver: mallopt refused: searches may page-fault\n");
    (*rx)->prepare();                        // FFT plans before the first sample is due
    (*rx)->set_shedding(monitor.shedding());  // sliced searches from the first push
  }
  int64_t done = 0;
  double next_progress_s = 10;
  const auto t0 = Clock::now();
  bool end = false;
  while (!end && done < max_samples) {
    for (size_t i = 0; i < streams.size(); ++i) {
      auto r = sdr::read_block(streams[i], block, k);
      if (!r) return fail(r.error().message());
      if (!r->has_value()) {
        end = true;
        break;
      }
      if (wipeoff_source)
        wipeoff_source->set_now(*bands.front().start_time +
                                static_cast<double>((*r)->first_sample_index + static_cast<int64_t>((*r)->samples)) / streams[i].band.sample_rate_hz);
      const auto w0 = Clock::now();
      const double c0 = thread_cpu_s();
      if (auto st = (*rx)->push(static_cast<int>(i), (*r)->first_sample_index, k); !st.ok()) return fail(st.error().message());
      note_push(std::chrono::duration<double>(Clock::now() - w0).count(), thread_cpu_s() - c0, static_cast<double>(done) / fs,
                (*rx)->last_push_profile());
      if (i == 0) done = (*r)->first_sample_index + static_cast<int64_t>((*r)->samples);
    }
    // Traced 0.3 s behind the newest sample: every channel (SBAS lagged by sbas_lag_s < 0.5 s at
    // most) has passed it, and its 0.6 s of segments still hold it.
    if (tracer)
      for (size_t b = 0; b < bands.size(); ++b) tracer->write(**rx, bands, b, static_cast<double>(done) / fs - 0.3);
    auto eps = (*rx)->take_epochs();
    if (a.realtime) {
      // The epochs are out now; then the backlog, the busy share and what to shed.
      for (const auto& e : eps) monitor.epoch_out(monitor.due_of(**rx, streams, e.time));
      if (monitor.after_round(**rx, streams, done)) {
        const auto cap = monitor.shedding().channel_cap;
        std::fprintf(stderr, "ldrn_receiver: at %.3f s of samples, %.0f ms behind the source, busy %.0f %%: channel cap %s\n",
                     static_cast<double>(done) / fs, monitor.lag_s() * 1e3, monitor.busy() * 1e2,
                     cap ? std::to_string(*cap).c_str() : "lifted");
      }
    }
    for (auto& e : eps) all_epochs.push_back(std::move(e));
    const double data_s = static_cast<double>(done) / fs;
    if (data_s >= next_progress_s) {
      next_progress_s += 10;
      int tracking = 0;
      for (const auto& c : (*rx)->channels()) tracking += c.state == sdr::ChannelState::kTracking;
      const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
      std::fprintf(stderr, "ldrn_receiver: %.0f s of samples, %d channels tracking, %zu epochs, %.1fx real time\n", data_s,
                   tracking, all_epochs.size(), wall > 0 ? data_s / wall : 0.0);
    }
  }
  const double wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  const double data_s = static_cast<double>(done) / fs;
  diag = (*rx)->diagnostics();
  if (!a.rinex.empty()) {
    sdr::ReceiverRinexHeader h;
    h.marker = a.marker;
    h.position_ecef_m = opt->position_ecef_m;
    h.signals = opt->signals;
    h.interval_s = opt->epoch_interval_s;
    auto st = sdr::write_receiver_rinex(a.rinex, h, all_epochs);
    if (!st.ok()) return fail(st.error().message());
  }
  if (!a.nav_out.empty()) {  // the receiver's nav store: decoded from the air (plus any --nav assistance)
    nav::NavFile nf;
    for (const auto& sat : (*rx)->nav().satellites())
      for (const auto& e : (*rx)->nav().records(sat)) nf.ephemerides.push_back(e);
    nf.klobuchar = (*rx)->nav().klobuchar();
    if (auto st = nav::write_nav(a.nav_out, nf); !st.ok()) return fail(st.error().message());
  }
  nlohmann::json j;
  std::vector<std::string> tracked;
  nlohmann::json chans = nlohmann::json::array();
  for (const auto& c : (*rx)->channels()) {
    if (c.phase_locked) tracked.push_back(c.sat.to_string() + ":" + c.signal.code());
    chans.push_back({{"sat", c.sat.to_string()},
                     {"signal", c.signal.code()},
                     {"state", sdr::to_string(c.state)},
                     {"cn0_dbhz", c.cn0_dbhz ? nlohmann::json(std::round(*c.cn0_dbhz * 10) / 10) : nlohmann::json()},
                     {"lock_stat", c.lock_stat ? nlohmann::json(std::round(*c.lock_stat * 1000) / 1000) : nlohmann::json()},
                     {"doppler_hz", std::round(c.doppler_hz * 10) / 10},
                     {"transmit_time", c.has_transmit_time},
                     {"transmit_time_assisted", c.transmit_time_assisted}});
  }
  std::sort(tracked.begin(), tracked.end());
  // LNAV frame synchronisation per GPS satellite heard on L1 C/A (telemetry/lnav_decoder.hpp):
  // why a tracked satellite has no transmit time yet.
  nlohmann::json lnav = nlohmann::json::object();
  for (const auto& [sat, dec] : (*rx)->lnav_decoders()) {
    const auto& d = dec->sync().diagnostics();
    lnav[sat.to_string()] = {{"symbols", d.symbols},
                             {"preamble_matches", d.preamble_matches},
                             {"candidates", d.candidates},
                             {"candidates_unconfirmed", d.candidates_unconfirmed},
                             {"syncs", d.syncs},
                             {"syncs_time_assisted", d.syncs_time_assisted},
                             {"sync_losses", d.sync_losses},
                             {"subframes_ok", d.subframes_ok},
                             {"subframe_parity_failures", d.subframe_parity_failures},
                             {"tlm_how_misses", d.tlm_how_misses},
                             {"polarity_flips", d.polarity_flips},
                             {"resets", d.resets}};
  }
  j["signals_tracked"] = tracked;
  j["lnav_sync"] = lnav;
  j["channels"] = chans;
  j["epochs"] = all_epochs.size();
  j["samples"] = done;
  j["data_s"] = data_s;
  j["wall_s"] = wall_s;
  j["realtime_factor"] = wall_s > 0 ? data_s / wall_s : 0.0;
  j["searches"] = diag.searches;
  j["acquisitions"] = diag.acquisitions;
  j["losses"] = diag.losses;
  j["vector"] = {{"updates", diag.vector.updates},
                 {"initialisations", diag.vector.initialisations},
                 {"pseudoranges_used", diag.vector.pseudoranges_used},
                 {"dopplers_used", diag.vector.dopplers_used},
                 {"rejected", diag.vector.rejected},
                 {"aids_set", diag.vector.aids_set}};
  j["wipeoff"] = {{"queries", diag.wipeoff_queries},
                  {"query_misses", diag.wipeoff_query_misses},
                  {"wiped_intervals", diag.wipeoff_wiped_intervals},
                  {"fallback_intervals", diag.wipeoff_fallback_intervals},
                  {"symbols_missing", diag.wipeoff_symbols_missing},
                  {"symbols_contradicted", diag.wipeoff_symbols_contradicted},
                  {"contradicted_intervals", diag.wipeoff_contradicted_intervals}};
  int64_t hc_total = 0;
  for (const auto& [sig, n] : diag.half_cycle_detections_by_signal) hc_total += n;
  nlohmann::json hc_events = nlohmann::json::array();
  for (const auto& e : diag.half_cycle_events)
    hc_events.push_back({{"signal", e.signal}, {"delay_s", e.delay_s}, {"cn0_dbhz", e.cn0_dbhz}});
  j["half_cycle"] = {{"checked_intervals", diag.half_cycle_checked_intervals},
                     {"detections", hc_total},
                     {"detections_by_signal", diag.half_cycle_detections_by_signal},
                     {"events", hc_events}};
  j["assisted_anchor"] = {{"anchors", diag.assisted_anchors},
                          {"refusals", diag.assisted_anchor_refusals},
                          {"verified", diag.assisted_anchors_verified},
                          {"mismatches", diag.assisted_anchor_mismatches},
                          {"max_residual_s", diag.assisted_anchor_max_residual_s},
                          {"max_verified_error_s", diag.assisted_anchor_max_verified_error_s},
                          {"symbol_polarities", diag.symbol_polarities},
                          {"symbol_polarity_mismatches", diag.symbol_polarity_mismatches}};
  j["false_locks"] = {{"corrected", diag.false_locks}, {"by_signal", diag.false_locks_by_signal}};
  j["reacquisition"] = {{"losses_hot", diag.reacquisition.losses_hot},
                        {"searches", diag.reacquisition.searches},
                        {"acquisitions", diag.reacquisition.acquisitions},
                        {"code_window_misses", diag.reacquisition.code_window_misses},
                        {"narrow_searches", diag.reacquisition.narrow_searches},
                        {"narrow_acquisitions", diag.reacquisition.narrow_acquisitions},
                        {"no_prediction", diag.reacquisition.no_prediction},
                        {"predicted_dopplers", diag.reacquisition.predicted_dopplers},
                        {"predicted_symbol_edges", diag.reacquisition.predicted_symbol_edges},
                        {"doppler_rejections", diag.reacquisition.doppler_rejections},
                        {"doppler_watch_releases", diag.reacquisition.doppler_watch_releases},
                        {"velocity_fixes", diag.reacquisition.velocity_fixes}};
  j["loss_reasons"] = diag.loss_reasons;
  j["ephemerides_decoded"] = diag.ephemerides_decoded;
  j["clock_solutions"] = diag.clock_solutions;
  int64_t clipped = 0;
  for (const auto& s : streams) clipped += s.clipped;
  j["clipped_samples"] = clipped;
  if (a.realtime) {
    const auto c = monitor.counters(**rx, streams);
    j["latency_ms_p50"] = opt_json(c.latency_ms_p50);
    j["latency_ms_p99"] = opt_json(c.latency_ms_p99);
    j["latency_ms_max"] = opt_json(c.latency_ms_max);
    j["latency_epochs"] = c.epochs_measured;
    j["epochs_without_latency"] = c.epochs_without_due;
    j["realtime_speed"] = a.realtime_speed;
    j["processing_rtf"] = opt_json(c.processing_rtf);
    j["shedding"] = {{"order", "1 searches paused, 2 channel cap (lowest C/N0 released first)"},
                     {"search_pause_events", c.search_pause_events},
                     {"searches_paused_s", c.searches_paused_s},
                     {"search_rounds_skipped", c.search_rounds_skipped},
                     {"cap_steps", c.cap_steps},
                     {"lowest_channel_cap", c.lowest_channel_cap ? nlohmann::json(*c.lowest_channel_cap) : nlohmann::json()},
                     {"channels_released", c.channels_released},
                     {"max_backlog_ms", c.max_backlog_ms},
                     {"search_slice_points", a.slice_points},
                     {"search_slices", diag.search_slices},
                     {"searches_outlived", diag.searches_outlived},
                     {"shedding_at_end", c.shedding_now.searches_paused || c.shedding_now.channel_cap.has_value()}};
    j["overruns"] = c.overruns;  // blocks delivered > 10 ms after their due time (the receiver was behind)
    if (c.overruns_attributed)    // io/pacing.hpp: ours / the source's I/O / the platform not running us
      j["overruns_by_cause"] = {{"ours", c.overruns_ours}, {"source", c.overruns_source}, {"platform", c.overruns_platform},
                                {"max_lag_ours_ms", c.max_lag_ours_ms}};
    j["busy_share"] = c.busy_from_cpu ? "thread CPU time" : "1 - waited / elapsed";
    j["wakeups"] = wakeups_json(c.wakeups, c.late_wakeups);
    j["max_source_lag_ms"] = c.max_source_lag_ms;
    j["max_read_ms"] = c.max_read_ms;  // the source's own stalls (file I/O)
    j["reads_over_10ms"] = c.reads_over_late_threshold;
    j["max_oversleep_ms"] = c.max_oversleep_ms;  // woken late from the pacer's sleep (scheduling)
    nlohmann::json wl = nlohmann::json::array();
    for (const auto& [t, ms] : c.worst_lags) wl.push_back({{"data_s", std::round(t * 1000) / 1000}, {"backlog_ms", std::round(ms * 100) / 100}});
    j["worst_backlogs"] = wl;
  }
  if (a.realtime || a.profile) {
    nlohmann::json lp = nlohmann::json::array(), cp = nlohmann::json::array();
    for (const auto& p : g_longest_pushes) lp.push_back(push_json(p));
    for (const auto& p : g_costliest_pushes) cp.push_back(push_json(p));
    j["longest_pushes"] = lp;     // by wall time; wall >> cpu: the thread was not running (scheduling), not our work
    j["costliest_pushes"] = cp;   // by thread CPU time, with the receiver's phases
    nlohmann::json over = nlohmann::json::object();
    for (size_t i = 0; i < kPushBudgets_ms.size(); ++i) over[fmt::format("{:g}", kPushBudgets_ms[i])] = g_pushes_over[i];
    j["pushes"] = g_pushes;
    j["pushes_over_cpu_ms"] = over;
  }
  if (!a.json.empty()) {
    std::ofstream f(a.json);
    f << j.dump(2) << "\n";
    if (!f) return fail(a.json + ": cannot write");
  }
  std::fprintf(stderr, "ldrn_receiver: %.2f s of samples in %.2f s (%.1fx real time), %zu epochs, tracking %zu: %s\n", data_s,
               wall_s, wall_s > 0 ? data_s / wall_s : 0.0, all_epochs.size(), tracked.size(),
               fmt::format("{}", fmt::join(tracked, " ")).c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"LDRN software receiver: IF samples in, RINEX observations out"};
  Args a;
  app.add_option("--if", a.if_meta, "SigMF metadata of a stream (repeatable: one per band)");
  app.add_option("--raw", a.raw, "headerless interleaved I/Q file, FIFO or - for stdin (with --datatype, --rate, --frequency)");
  app.add_option("--datatype", a.datatype, "ci8 | ci16_le | cf32_le (with --raw)");
  app.add_option("--rate", a.rate_hz, "sample rate, Hz (with --raw)");
  app.add_option("--frequency", a.frequency_hz, "band centre frequency, Hz (with --raw)");
  app.add_option("--rinex", a.rinex, "RINEX 3.04 observation output");
  app.add_option("--json", a.json, "summary JSON output");
  app.add_option("--config", a.config, "receiver TOML configuration");
  app.add_option("--set", a.sets, "override one configuration key: key=value (repeatable)");
  app.add_option("--position", a.position, "known antenna position X,Y,Z (ECEF, m): clock-only solution")->delimiter(',');
  app.add_option("--approx-position", a.approx_position,
                 "rough position X,Y,Z (ECEF, m) for assisted acquisition only (with --nav: a rover joining the network); "
                 "the receiver still solves its own")
      ->delimiter(',');
  app.add_option("--nav", a.nav, "RINEX navigation file as assistance (ephemerides are decoded from the signals anyway)");
  app.add_option("--nav-out", a.nav_out, "RINEX 3 navigation output: the ephemerides the receiver holds at the end");
  app.add_flag("--realtime", a.realtime, "pace the input at its sample rate, as a front end delivers it");
  app.add_flag("--pacing-only", a.pacing_only,
               "with --realtime: read and pace the input, push nothing (the platform's wake-ups and reads alone)");
  app.add_flag("--profile", a.profile, "CPU time of every push by phase (on with --realtime): costliest_pushes in the JSON");
  app.add_option("--realtime-speed", a.realtime_speed, "with --realtime: pace at this multiple of the sample rate (tests of shedding)");
  app.add_option("--realtime-slice-points", a.slice_points,
                 "with --realtime: acquisition work per block, correlation points (default 160000; 0 = whole searches, "
                 "for comparison)");
  app.add_option("--duration", a.duration_s, "process at most this many seconds of samples");
  app.add_option("--marker", a.marker, "RINEX marker name");
  app.add_option("--wipeoff-symbols", a.wipeoff_symbols,
                 "navigation symbol log (ldrn_sim if's BASE.navsym.txt) as the network's wipeoff symbols: GPS predicted, SBAS "
                 "observed (needs --set wipeoff.enabled=true)");
  app.add_option("--wipeoff-sbas-latency-s", a.wipeoff_sbas_latency_s,
                 "with --wipeoff-symbols: an SBAS symbol is known this long after it reached the network (default 0.05)");
  app.add_option("--wipeoff-sbas-late-fraction", a.wipeoff_sbas_late_fraction,
                 "with --wipeoff-symbols: this fraction of every PRN's SBAS symbol spans never arrives in time (the network's "
                 "late fused streams; default 0)");
  app.add_option("--wipeoff-sbas-late-span-s", a.wipeoff_sbas_late_span_s,
                 "with --wipeoff-sbas-late-fraction: the span length, s (default 0.05: the stations' batches)");
  app.add_option("--trace", a.trace, "CSV: every channel's replica every --trace-interval-s (tools/receiver_truth --trace)");
  app.add_option("--trace-interval-s", a.trace_interval_s, "trace grid, s of samples (default 0.01)");
  CLI11_PARSE(app, argc, argv);
  return run(a);
}
