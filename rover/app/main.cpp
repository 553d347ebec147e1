// ldrn_rover: the LDRN rover. Subcommands:
//   rtk     post-processing from RINEX files (like rnx2rtkp)
//   config  print every RTK option with its default (a documented TOML file)
//   calibrate-pcv, calibrate-noise  rover antenna PCV / code and phase noise model from a static session
//   consistency  empirical distributions of the engine's test statistics on fixed-correct epochs
//   live    the rover on the network: runs the ldrn_rover_live binary beside this one (below)
// --profile NAME (rtk, config, calibrate-pcv; live: rover/app/live_cmd.cpp) names the starting options
// (rover/config/rtk_profiles.hpp);
// --config and --set apply on top of it.
//
// Why `live` is a separate binary: the network rover needs Cyclone DDS (with iceoryx and OpenSSL),
// and its receiver Highway and FFTW. Loading those cost a process about 9 ms before main (libhwy
// 1.0.3's static initialiser alone measures its timer for 3 ms), which is a fifth of a 60-epoch
// post-processing run. So ldrn_rover links none of them and `ldrn_rover live ARGS` replaces itself
// (execv: same process id, stdio and signals) with `ldrn_rover_live ARGS`.
#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <unistd.h>
#include <vector>
#include <fmt/format.h>

#include "common/gnss/constants.hpp"
#include "rover/app/rtk_postprocess.hpp"
#include "rover/config/rtk_config.hpp"
#include "rover/config/rtk_profiles.hpp"
#include "rover/rtk/pcv_calibration.hpp"

namespace ldrn::rover {
CLI::App* add_calibrate_noise_command(CLI::App& app);  // rover/app/calibrate_noise_cmd.cpp
int run_calibrate_noise_command();
CLI::App* add_consistency_command(CLI::App& app);  // rover/app/consistency_cmd.cpp
int run_consistency_command();
}  // namespace ldrn::rover

namespace {

// `ldrn_rover live ARGS` -> execv("<dir of this binary>/ldrn_rover_live", ARGS). Returns only on failure.
int exec_live(int argc, char** argv) {
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  const auto path = (ec ? std::filesystem::path(argv[0]) : self).parent_path() / "ldrn_rover_live";
  std::vector<char*> av;
  std::string a0 = path.string();
  av.push_back(a0.data());
  for (int i = 2; i < argc; ++i) av.push_back(argv[i]);
  av.push_back(nullptr);
  ::execv(a0.c_str(), av.data());
  fmt::print(stderr, "error: ldrn_rover live: cannot run {}: {} (it is built beside ldrn_rover: "
                     "cmake --build BUILD --target ldrn_rover_live_bin)\n", a0, std::strerror(errno));
  return 127;
}

std::optional<ldrn::gnss::Vec3> parse_triplet(const std::string& s) {
  double a = 0, b = 0, c = 0;
  char tail = 0;
  if (std::sscanf(s.c_str(), "%lf,%lf,%lf%c", &a, &b, &c, &tail) != 3) return std::nullopt;
  return ldrn::gnss::Vec3(a, b, c);
}

// --profile NAME: the starting options, as the `profile=NAME` override the config loader resolves first.
void add_profile_option(CLI::App* cmd, std::string& profile) {
  std::vector<std::string> names;
  for (const auto& p : ldrn::rover::rtk_profiles()) names.push_back(p.name);
  cmd->add_option("--profile", profile, "starting options: " + ldrn::rover::rtk_profile_names() +
                                            " (default: default); --config/--set apply on top")
      ->check(CLI::IsMember(names));
}
std::vector<std::string> with_profile(const std::string& profile, std::vector<std::string> sets) {
  if (!profile.empty()) sets.insert(sets.begin(), std::string(ldrn::rover::kProfileKey) + "=" + profile);
  return sets;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && std::strcmp(argv[1], "live") == 0) return exec_live(argc, argv);
  CLI::App app{"ldrn_rover: LDRN rover (RTK engine)"};
  app.require_subcommand(1);

  ldrn::rover::PostprocessArgs args;
  std::string config_path, base_ecef, base_llh, profile, cfg_profile, cal_profile;
  std::vector<std::string> sets;
  bool xyz = false, no_progress = false;
  auto* rtk = app.add_subcommand("rtk", "RTK post-processing from RINEX observation and navigation files");
  rtk->add_option("--rover", args.rover_obs, "rover RINEX observation file")->required()->check(CLI::ExistingFile);
  rtk->add_option("--base", args.base_obs, "base (reference station) RINEX observation file")
      ->required()
      ->check(CLI::ExistingFile);
  rtk->add_option("--nav", args.nav_files, "RINEX navigation file(s)")->required()->check(CLI::ExistingFile);
  auto* oe = rtk->add_option("--base-ecef", base_ecef, "base marker position X,Y,Z (m, ECEF; + the header's antenna delta)");
  rtk->add_option("--base-llh", base_llh, "base marker position LAT,LON,H (deg, deg, m ellipsoidal)")->excludes(oe);
  rtk->add_option("--config", config_path, "TOML configuration ([rtk] table)")->check(CLI::ExistingFile);
  rtk->add_option("--set", sets, "override one option: key=value (repeatable)");
  add_profile_option(rtk, profile);
  rtk->add_option("--out", args.out_pos, "output solution (.pos, RTKLIB format)")->required();
  rtk->add_option("--diag", args.out_diag, "per-epoch diagnostics CSV (default <out>.diag.csv)");
  rtk->add_option("--nmea", args.out_nmea, "NMEA GGA output (default <out>.nmea)");
  rtk->add_flag("--xyz", xyz, "write ECEF X/Y/Z instead of latitude/longitude/height");
  rtk->add_flag("--no-progress", no_progress, "no progress bar");
  rtk->add_flag("--quiet", args.quiet, "only errors on stderr");
  rtk->add_option("--added-age-s", args.added_age_s,
                  "age of data added to the base: each rover epoch t gets the newest base epoch at or before t - this "
                  "(as a live rover whose base data arrive this late; Table 1 rows 6-9)")
      ->check(CLI::Range(0.0, 30.0));

  auto* cfg = app.add_subcommand("config", "print every [rtk] option with its default value and meaning");
  std::vector<std::string> cfg_sets;
  std::string cfg_path;
  cfg->add_option("--config", cfg_path, "start from this TOML file")->check(CLI::ExistingFile);
  cfg->add_option("--set", cfg_sets, "override: key=value");
  add_profile_option(cfg, cfg_profile);

  // calibrate-pcv: the rtk options plus the rover's surveyed position.
  auto* cal = app.add_subcommand("calibrate-pcv",
                                 "calibrate the rover antenna's elevation PCV against the base from a static "
                                 "open-sky session with a surveyed rover position; writes the rover_pcv_file CSV");
  ldrn::rover::PostprocessArgs cargs;
  std::string cal_rover_ecef, cal_rover_llh, cal_base_ecef, cal_base_llh, cal_out, cal_config;
  std::vector<std::string> cal_sets;
  cal->add_option("--rover", cargs.rover_obs, "rover RINEX observation file")->required()->check(CLI::ExistingFile);
  cal->add_option("--base", cargs.base_obs, "base RINEX observation file")->required()->check(CLI::ExistingFile);
  cal->add_option("--nav", cargs.nav_files, "RINEX navigation file(s)")->required()->check(CLI::ExistingFile);
  auto* cbe = cal->add_option("--base-ecef", cal_base_ecef, "base position X,Y,Z (m)");
  cal->add_option("--base-llh", cal_base_llh, "base position LAT,LON,H")->excludes(cbe);
  auto* cre = cal->add_option("--rover-ecef", cal_rover_ecef, "surveyed rover antenna position X,Y,Z (m)");
  cal->add_option("--rover-llh", cal_rover_llh, "surveyed rover antenna position LAT,LON,H")->excludes(cre);
  cal->add_option("--config", cal_config, "TOML configuration ([rtk] table)")->check(CLI::ExistingFile);
  cal->add_option("--set", cal_sets, "override one option: key=value");
  add_profile_option(cal, cal_profile);
  cal->add_option("--out", cal_out, "output CSV (el_deg,l1_m,l2_m,...)")->required();

  // Listed for --help only: main() hands `live` to ldrn_rover_live before parsing.
  app.add_subcommand("live", "rover on the network: DDS assistance, RTK epoch by epoch (ldrn_rover live --help)");
  auto* noise = ldrn::rover::add_calibrate_noise_command(app);
  auto* consistency = ldrn::rover::add_consistency_command(app);

  CLI11_PARSE(app, argc, argv);
  if (noise->parsed()) return ldrn::rover::run_calibrate_noise_command();
  if (consistency->parsed()) return ldrn::rover::run_consistency_command();

  auto position = [](const std::string& ecef, const std::string& llh, const char* what) -> std::optional<ldrn::gnss::Vec3> {
    if (!ecef.empty()) {
      auto v = parse_triplet(ecef);
      if (!v) fmt::print(stderr, "error: --{}-ecef: expected X,Y,Z in metres, got '{}'\n", what, ecef);
      return v;
    }
    if (!llh.empty()) {
      const auto v = parse_triplet(llh);
      if (!v || std::abs(v->x()) > 90 || std::abs(v->y()) > 360) {
        fmt::print(stderr, "error: --{}-llh: expected LAT,LON,H (deg, deg, m), got '{}'\n", what, llh);
        return std::nullopt;
      }
      return ldrn::gnss::ecef_from_geodetic({v->x() * ldrn::gnss::kDegToRad, v->y() * ldrn::gnss::kDegToRad, v->z()});
    }
    return std::nullopt;
  };

  if (cal->parsed()) {
    auto o = ldrn::rover::load_rtk_options(cal_config, with_profile(cal_profile, cal_sets));
    if (!o) {
      fmt::print(stderr, "error: {}\n", o.error().message());
      return 2;
    }
    o->antenna_calibration = false;  // calibrate from scratch, against the base's antenna as it is
    cargs.options = *o;
    cargs.base_ecef_m = position(cal_base_ecef, cal_base_llh, "base");
    const auto known = position(cal_rover_ecef, cal_rover_llh, "rover");
    if (!known) {
      fmt::print(stderr, "error: calibrate-pcv needs the surveyed rover position (--rover-ecef or --rover-llh)\n");
      return 2;
    }
    cargs.out_pos = cal_out + ".pos";
    cargs.progress = false;
    std::vector<ldrn::rtk::DdResidual> residuals;
    cargs.on_epoch = [&](const ldrn::rtk::EpochSolution& s) {
      if (s.status != ldrn::rtk::FixStatus::kFixed) return;
      const auto r = ldrn::rtk::residuals_at(s, *known);
      residuals.insert(residuals.end(), r.begin(), r.end());
    };
    if (const int rc = ldrn::rover::run_rtk_postprocess(cargs); rc != 0) return rc;
    const auto c = ldrn::rtk::calibrate_pcv(residuals);
    if (c.by_band.empty()) {
      fmt::print(stderr, "error: no fixed epochs to calibrate from\n");
      return 2;
    }
    std::FILE* f = std::fopen(cal_out.c_str(), "w");
    if (!f) {
      fmt::print(stderr, "error: {}: cannot open for writing\n", cal_out);
      return 2;
    }
    fmt::print(f, "# rover PCV relative to the base antenna, from {} DD residuals ({} rejected); RMS {:.2f} -> {:.2f} mm\n",
               c.residuals_used, c.residuals_rejected, 1e3 * c.rms_before_m, 1e3 * c.rms_after_m);
    fmt::print(f, "el_deg");
    for (const auto& [band, t] : c.by_band) fmt::print(f, ",l{}_m", band);
    fmt::print(f, "\n");
    const auto& first = c.by_band.begin()->second;
    for (size_t i = 0; i < first.el_deg.size(); ++i) {
      fmt::print(f, "{:.1f}", first.el_deg[i]);
      for (const auto& [band, t] : c.by_band) fmt::print(f, ",{:.5f}", t.pcv_m[i]);
      fmt::print(f, "\n");
    }
    std::fclose(f);
    fmt::print(stderr, "calibrated {} band(s) from {} residuals: RMS {:.2f} -> {:.2f} mm -> {}\n", c.by_band.size(),
               c.residuals_used, 1e3 * c.rms_before_m, 1e3 * c.rms_after_m, cal_out);
    return 0;
  }

  if (cfg->parsed()) {
    auto o = ldrn::rover::load_rtk_options(cfg_path, with_profile(cfg_profile, cfg_sets));
    if (!o) {
      fmt::print(stderr, "error: {}\n", o.error().message());
      return 2;
    }
    const auto p = ldrn::rover::find_rtk_profile(cfg_profile.empty() ? "default" : cfg_profile);
    std::string then = cfg_path.empty() ? "" : ", then " + cfg_path;
    for (const auto& kv : cfg_sets) then += ", then --set " + kv;
    fmt::print("# ldrn_rover [rtk] options: profile '{}' ({}){}\n", p->name, p->summary, then);
    fmt::print("{}", ldrn::rover::dump_toml(*o));
    return 0;
  }

  auto o = ldrn::rover::load_rtk_options(config_path, with_profile(profile, sets));
  if (!o) {
    fmt::print(stderr, "error: {}\n", o.error().message());
    return 2;
  }
  args.options = *o;
  args.config_desc = profile.empty() ? "" : "profile " + profile;
  if (!config_path.empty()) args.config_desc += (profile.empty() ? "" : " + ") + config_path;
  if (args.config_desc.empty()) args.config_desc = "defaults";
  for (const auto& s : sets) args.config_desc += " " + s;
  if (!base_ecef.empty()) {
    args.base_ecef_m = parse_triplet(base_ecef);
    if (!args.base_ecef_m) {
      fmt::print(stderr, "error: --base-ecef: expected X,Y,Z in metres, got '{}'\n", base_ecef);
      return 2;
    }
  } else if (!base_llh.empty()) {
    const auto v = parse_triplet(base_llh);
    if (!v || std::abs(v->x()) > 90 || std::abs(v->y()) > 360) {
      fmt::print(stderr, "error: --base-llh: expected LAT,LON,H (deg, deg, m), got '{}'\n", base_llh);
      return 2;
    }
    args.base_ecef_m = ldrn::gnss::ecef_from_geodetic(
        {v->x() * ldrn::gnss::kDegToRad, v->y() * ldrn::gnss::kDegToRad, v->z()});
  }
  args.llh = !xyz;
  args.progress = !no_progress;
  return ldrn::rover::run_rtk_postprocess(args);
}
