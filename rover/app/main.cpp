// ldrn_rover: the LDRN rover. Subcommands:
//   rtk     post-processing from RINEX files (like rnx2rtkp)
//   config  print every RTK option with its default (a documented TOML file)
#include <CLI/CLI.hpp>
#include <cstdio>
#include <fmt/format.h>

#include "common/gnss/constants.hpp"
#include "rover/app/rtk_postprocess.hpp"
#include "rover/config/rtk_config.hpp"

namespace {

std::optional<ldrn::gnss::Vec3> parse_triplet(const std::string& s) {
  double a = 0, b = 0, c = 0;
  char tail = 0;
  if (std::sscanf(s.c_str(), "%lf,%lf,%lf%c", &a, &b, &c, &tail) != 3) return std::nullopt;
  return ldrn::gnss::Vec3(a, b, c);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ldrn_rover: LDRN rover (RTK engine)"};
  app.require_subcommand(1);

  ldrn::rover::PostprocessArgs args;
  std::string config_path, base_ecef, base_llh;
  std::vector<std::string> sets;
  bool xyz = false, no_progress = false;
  auto* rtk = app.add_subcommand("rtk", "RTK post-processing from RINEX observation and navigation files");
  rtk->add_option("--rover", args.rover_obs, "rover RINEX observation file")->required()->check(CLI::ExistingFile);
  rtk->add_option("--base", args.base_obs, "base (reference station) RINEX observation file")
      ->required()
      ->check(CLI::ExistingFile);
  rtk->add_option("--nav", args.nav_files, "RINEX navigation file(s)")->required()->check(CLI::ExistingFile);
  auto* oe = rtk->add_option("--base-ecef", base_ecef, "base antenna position X,Y,Z (m, ECEF)");
  rtk->add_option("--base-llh", base_llh, "base antenna position LAT,LON,H (deg, deg, m ellipsoidal)")->excludes(oe);
  rtk->add_option("--config", config_path, "TOML configuration ([rtk] table)")->check(CLI::ExistingFile);
  rtk->add_option("--set", sets, "override one option: key=value (repeatable)");
  rtk->add_option("--out", args.out_pos, "output solution (.pos, RTKLIB format)")->required();
  rtk->add_option("--diag", args.out_diag, "per-epoch diagnostics CSV (default <out>.diag.csv)");
  rtk->add_flag("--xyz", xyz, "write ECEF X/Y/Z instead of latitude/longitude/height");
  rtk->add_flag("--no-progress", no_progress, "no progress bar");
  rtk->add_flag("--quiet", args.quiet, "only errors on stderr");

  auto* cfg = app.add_subcommand("config", "print every [rtk] option with its default value and meaning");
  std::vector<std::string> cfg_sets;
  std::string cfg_path;
  cfg->add_option("--config", cfg_path, "start from this TOML file")->check(CLI::ExistingFile);
  cfg->add_option("--set", cfg_sets, "override: key=value");

  CLI11_PARSE(app, argc, argv);

  if (cfg->parsed()) {
    auto o = ldrn::rover::load_rtk_options(cfg_path, cfg_sets);
    if (!o) {
      fmt::print(stderr, "error: {}\n", o.error().message());
      return 2;
    }
    fmt::print("{}", ldrn::rover::dump_toml(*o));
    return 0;
  }

  auto o = ldrn::rover::load_rtk_options(config_path, sets);
  if (!o) {
    fmt::print(stderr, "error: {}\n", o.error().message());
    return 2;
  }
  args.options = *o;
  args.config_desc = config_path.empty() ? "defaults" : config_path;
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
