// ldrn_sim: the urban scenario and GNSS signal simulator (observation level; IF via sim/ifgen).
//   ldrn_sim run SCENARIO --out DIR [--seed N] [--length short|full] [--obs] [--if] [--static-session-s S]
//                [--receiver-model calibrated|ideal] [--rover-wipeoff none|data]
//                [--rover-carrier scalar_fixed|scalar_adaptive|vector_adaptive] [--rover-l2c cm_cl|cl]
//                [--nav-symbols gps_l1ca,sbas_l1,...] [--rover-cn0-zenith DBHZ] [--rover-phase-min-cn0 DBHZ]
//   ldrn_sim stats SCENARIO [--length short|full] [--seed N] [--receiver-model calibrated|ideal] [--rover-... as run]
//   ldrn_sim if SCENARIO --receiver ID [--out -|BASE] [--from-s F] [--seconds S] [--rate-hz R] [--signals G1C,S1C]
// SCENARIO is a name (sim/scenarios/NAME.toml) or a path to a TOML file.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "sim/run/run.hpp"
#ifdef LDRN_SIM_HAVE_IFGEN
#include "sim/app/if_run.hpp"
#endif

#ifndef LDRN_SIM_SCENARIO_DIR
#define LDRN_SIM_SCENARIO_DIR "sim/scenarios"
#endif

namespace {

std::string scenario_path(const std::string& name) {
  const char* env = std::getenv("LDRN_SIM_SCENARIOS");
  const std::string dir = env && *env ? env : LDRN_SIM_SCENARIO_DIR;
  std::string p = ldrn::sim::resolve_scenario_path(name, dir);
  if (!std::filesystem::exists(p)) {
    const std::string local = ldrn::sim::resolve_scenario_path(name, "sim/scenarios");
    if (std::filesystem::exists(local)) return local;
  }
  return p;
}

// Command-line overrides of the scenario's [receiver] (the rover receiver's Table-1 switches) and
// [output] nav_symbols; empty = the scenario's value.
struct Overrides {
  std::string rover_wipeoff, rover_carrier, rover_l2c, nav_symbols;
  std::optional<double> rover_cn0_zenith, rover_phase_min_cn0;
  void add(CLI::App* c) {
    c->add_option("--rover-cn0-zenith", rover_cn0_zenith, "overrides [antenna] rover_cn0_zenith_dbhz (a patch antenna: lower)")
        ->check(CLI::Range(10.0, 70.0));
    c->add_option("--rover-phase-min-cn0", rover_phase_min_cn0,
                  "overrides [receiver] rover_phase_min_cn0_dbhz: no rover carrier phase below this C/N0 (u-blox F9P-class)")
        ->check(CLI::Range(0.0, 80.0));
    c->add_option("--rover-wipeoff", rover_wipeoff, "overrides [receiver] rover_wipeoff: none or data")
        ->check(CLI::IsMember({"none", "data"}));
    c->add_option("--rover-carrier", rover_carrier, "overrides [receiver] rover_carrier")
        ->check(CLI::IsMember({"scalar_fixed", "scalar_adaptive", "vector_adaptive"}));
    c->add_option("--rover-l2c", rover_l2c, "overrides [receiver] rover_l2c: cm_cl or cl")->check(CLI::IsMember({"cm_cl", "cl"}));
  }
  bool apply(ldrn::sim::Scenario& sc) const {
    using namespace ldrn::sim;
    if (!rover_wipeoff.empty()) sc.receiver.rover_wipeoff = rover_wipeoff == "data" ? WipeoffMode::kData : WipeoffMode::kNone;
    for (auto c : {CarrierTracking::kScalarFixed, CarrierTracking::kScalarAdaptive, CarrierTracking::kVectorAdaptive})
      if (rover_carrier == to_string(c)) sc.receiver.rover_carrier = c;
    if (!rover_l2c.empty()) sc.receiver.rover_l2c = rover_l2c == "cl" ? L2cTracking::kPilotOnly : L2cTracking::kJoint;
    if (rover_cn0_zenith) sc.antenna.rover_cn0_zenith_dbhz = *rover_cn0_zenith;
    if (rover_phase_min_cn0) sc.receiver.rover_phase_min_cn0_dbhz = *rover_phase_min_cn0;
    if (!nav_symbols.empty()) {
      std::vector<SignalKind> kinds;
      for (size_t p = 0; p <= nav_symbols.size();) {
        const size_t q = std::min(nav_symbols.find(',', p), nav_symbols.size());
        const std::string k = nav_symbols.substr(p, q - p);
        bool ok = false;
        for (auto f : sc.sky.signals)
          if (to_string(f) == k) kinds.push_back(f), ok = true;
        if (!ok) {
          std::fprintf(stderr, "ldrn_sim: --nav-symbols: %s is not among the scenario's sky.signals\n", k.c_str());
          return false;
        }
        p = q + 1;
      }
      sc.output.nav_symbols = kinds;
    }
    return true;
  }
};

// receiver_model: overrides [receiver] model ("ideal" / "calibrated"); the IF needs none.
std::unique_ptr<ldrn::sim::World> load(const std::string& name, const std::string& length, std::optional<uint64_t> seed,
                                       std::optional<double> static_session_s = std::nullopt,
                                       const std::string& receiver_model = "", const Overrides& ov = {}) {
  const auto mode = length == "full" ? ldrn::sim::LengthMode::kFull : ldrn::sim::LengthMode::kShort;
  auto sc = ldrn::sim::load_scenario(scenario_path(name), mode);
  if (!sc) {
    std::fprintf(stderr, "ldrn_sim: %s\n", sc.error().message().c_str());
    return nullptr;
  }
  if (static_session_s) ldrn::sim::make_static_session(*sc, *static_session_s);
  if (receiver_model == "ideal") sc->receiver.model = ldrn::sim::ReceiverModelKind::kIdeal;
  if (receiver_model == "calibrated") sc->receiver.model = ldrn::sim::ReceiverModelKind::kCalibrated;
  if (!ov.apply(*sc)) return nullptr;
  auto w = ldrn::sim::build_world(*sc, seed);
  if (!w) {
    std::fprintf(stderr, "ldrn_sim: %s\n", w.error().message().c_str());
    return nullptr;
  }
  return std::move(*w);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ldrn_sim: urban scenario and GNSS simulator"};
  app.require_subcommand(1);
  std::string scenario, out_dir, length = "short";
  std::optional<uint64_t> seed;
  bool obs = false, iff = false, progress = false;
  auto* run = app.add_subcommand("run", "simulate a scenario and write its files and manifest.json");
  run->add_option("scenario", scenario, "scenario name (sim/scenarios/NAME.toml) or TOML path")->required();
  run->add_option("--out", out_dir, "output directory")->required();
  run->add_option("--seed", seed, "random seed (default: the scenario's)");
  run->add_option("--length", length, "short (CI) or full (paper-like)")->check(CLI::IsMember({"short", "full"}));
  run->add_flag("--obs", obs, "observation level: RINEX for rover and stations (default when --if is not given)");
  run->add_flag("--if", iff, "IF recordings (SigMF) for rover and stations");
  run->add_flag("--progress", progress, "progress on stderr");
  std::optional<double> static_session_s;
  run->add_option("--static-session-s", static_session_s,
                  "instead of the route: the rover parked in open sky (city removed) at grid [0, 0] for S seconds, "
                  "for ldrn_rover calibrate-pcv")
      ->check(CLI::PositiveNumber);
  std::string receiver_model;
  run->add_option("--receiver-model", receiver_model,
                  "overrides the scenario's [receiver] model: calibrated (the IF receiver's measured behaviour) or ideal")
      ->check(CLI::IsMember({"ideal", "calibrated"}));
  Overrides run_ov;
  run_ov.add(run);
  run->add_option("--nav-symbols", run_ov.nav_symbols,
                  "overrides [output] nav_symbols: the signals whose transmitted symbols go to nav_symbols.txt, e.g. "
                  "gps_l1ca,sbas_l1");
  double if_seconds = 10, if_rate_hz = 5e6;
  run->add_option("--if-seconds", if_seconds, "IF: recorded span from the start, s (default 10)")->check(CLI::PositiveNumber);
  run->add_option("--if-rate-hz", if_rate_hz, "IF: complex sample rate, Hz (multiple of 1 kHz, default 5e6)")
      ->check(CLI::PositiveNumber);
  std::string s_scenario, s_length = "short";
  std::optional<uint64_t> s_seed;
  auto* stats = app.add_subcommand("stats", "route statistics: N_DD, low-N_DD share, blockage intervals");
  stats->add_option("scenario", s_scenario, "scenario name or TOML path")->required();
  stats->add_option("--length", s_length, "short or full")->check(CLI::IsMember({"short", "full"}));
  stats->add_option("--seed", s_seed, "random seed (default: the scenario's)");
  std::string s_receiver_model;
  stats->add_option("--receiver-model", s_receiver_model, "overrides [receiver] model: calibrated or ideal")
      ->check(CLI::IsMember({"ideal", "calibrated"}));
  Overrides stats_ov;
  stats_ov.add(stats);
#ifdef LDRN_SIM_HAVE_IFGEN
  // One receiver's IF of one band, streamed to stdout (a station's receiver on a pipe) or to SigMF.
  ldrn::sim::IfStreamOptions is;
  std::string i_scenario, i_length = "short", i_signals, i_band = "L1", i_format = "ci8";
  std::optional<uint64_t> i_seed;
  auto* ifc = app.add_subcommand("if", "stream one receiver's IF (raw I/Q to stdout, or a SigMF recording)");
  ifc->add_option("scenario", i_scenario, "scenario name or TOML path")->required();
  ifc->add_option("--length", i_length, "short or full")->check(CLI::IsMember({"short", "full"}));
  ifc->add_option("--seed", i_seed, "random seed (default: the scenario's; the same as the run it goes with)");
  ifc->add_option("--receiver", is.receiver_id, "station id (MAST, ALTM, NW01..) or rover")->required();
  ifc->add_option("--out", is.out, "'-' = raw interleaved I/Q to stdout (default), else a SigMF base path");
  ifc->add_option("--from-s", is.from_s, "first sample at scenario start + this, s (negative: a pre-roll)");
  ifc->add_option("--seconds", is.seconds, "span, s (default: to the scenario's end)")->check(CLI::PositiveNumber);
  ifc->add_option("--rate-hz", is.sample_rate_hz, "complex sample rate, Hz (multiple of 1 kHz, default 2e6)")
      ->check(CLI::PositiveNumber);
  ifc->add_option("--bandwidth-hz", is.filter_bandwidth_hz, "two-sided filter pass band, Hz (default min(4e6, 0.8 rate))")
      ->check(CLI::PositiveNumber);
  ifc->add_option("--band", i_band, "L1 or L2")->check(CLI::IsMember({"L1", "L2"}));
  ifc->add_option("--signals", i_signals, "signals kept, e.g. G1C,S1C (default: every simulated one of the band)");
  ifc->add_option("--format", i_format, "ci8 or ci16")->check(CLI::IsMember({"ci8", "ci16"}));
  double geometry_step_ms = 20;
  ifc->add_option("--geometry-step-ms", geometry_step_ms,
                  "scenario geometry every this many ms, interpolated in between (1 = every 1 ms block, exact; default 20)")
      ->check(CLI::Range(1.0, 1000.0));
#endif
  CLI11_PARSE(app, argc, argv);

#ifdef LDRN_SIM_HAVE_IFGEN
  if (ifc->parsed()) {
    if (!i_signals.empty()) {
      auto sigs = ldrn::sim::parse_signal_list(i_signals);
      if (!sigs) {
        std::fprintf(stderr, "ldrn_sim: %s\n", sigs.error().message().c_str());
        return 2;
      }
      is.signals = *sigs;
    }
    is.l2 = i_band == "L2";
    is.geometry_step_s = geometry_step_ms * 1e-3;
    is.format = i_format == "ci16" ? ldrn::sim::SampleFormat::kCi16 : ldrn::sim::SampleFormat::kCi8;
    auto w = load(i_scenario, i_length, i_seed, std::nullopt, "ideal");  // the IF plays no observation-level receiver
    if (!w) return 2;
    auto r = ldrn::sim::stream_if(*w, is);
    if (!r) {
      std::fprintf(stderr, "ldrn_sim: IF: %s\n", r.error().message().c_str());
      return 1;
    }
    std::fprintf(stderr, "ldrn_sim: IF of %s: %lld samples, up to %d signals, %lld clipped\n", is.receiver_id.c_str(),
                 static_cast<long long>(r->samples), r->max_signals, static_cast<long long>(r->clipped_samples));
    return 0;
  }
#endif

  if (run->parsed()) {
#ifndef LDRN_SIM_HAVE_IFGEN
    if (iff) {
      std::fprintf(stderr, "ldrn_sim: IF generation not available in this build\n");
      return 3;
    }
    (void)if_seconds;
    (void)if_rate_hz;
#endif
    auto w = load(scenario, length, seed, static_session_s, receiver_model, run_ov);
    if (!w) return 2;
    ldrn::sim::RunOptions ro;
    ro.out_dir = out_dir;
    ro.obs = obs || !iff;  // --if alone: IF recordings (plus nav, truth) without RINEX
    ro.progress = progress;
    auto files = ldrn::sim::run_observations(*w, ro);
    if (!files) {
      std::fprintf(stderr, "ldrn_sim: %s\n", files.error().message().c_str());
      return 1;
    }
#ifdef LDRN_SIM_HAVE_IFGEN
    if (iff) {
      ldrn::sim::IfRunOptions io;
      io.out_dir = out_dir;
      io.seconds = if_seconds;
      io.sample_rate_hz = if_rate_hz;
      auto f = ldrn::sim::run_if(*w, io);
      if (!f) {
        std::fprintf(stderr, "ldrn_sim: IF: %s\n", f.error().message().c_str());
        return 1;
      }
      files->insert(files->end(), f->begin(), f->end());
    }
#endif
    if (auto st = ldrn::sim::write_manifest(*w, out_dir, *files); !st) {
      std::fprintf(stderr, "ldrn_sim: %s\n", st.error().message().c_str());
      return 1;
    }
    std::printf("ldrn_sim: %s (%s, seed %llu): %ld epochs, %.1f s -> %s\n", w->sc.name.c_str(), length.c_str(),
                static_cast<unsigned long long>(w->seed), w->epochs, w->duration_s, out_dir.c_str());
    return 0;
  }
  auto w = load(s_scenario, s_length, s_seed, std::nullopt, s_receiver_model, stats_ov);
  if (!w) return 2;
  std::fputs(ldrn::sim::format_stats(ldrn::sim::compute_stats(*w)).c_str(), stdout);
  return 0;
}
