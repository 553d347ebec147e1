// `ldrn_rover live`: the command-line front of rover/live (run_rover_live). Compiled into the
// ldrn_rover_live library; the ldrn_rover_live binary (rover/live/live_main.cpp) is all of it, and
// `ldrn_rover live ARGS` execs that binary (rover/app/main.cpp).
#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>

#include "rover/config/rtk_config.hpp"
#include "rover/config/rtk_profiles.hpp"
#include "rover/live/rover_live.hpp"

namespace ldrn::rover {

namespace {
RoverLiveArgs g_args;
bool g_nearest = false;
uint32_t g_domain = 0;
double g_sync_wall = 0;
CLI::Option* g_domain_opt = nullptr;
CLI::Option* g_sync_opt = nullptr;
std::string g_station;
CLI::Option* g_station_opt = nullptr;
std::string g_profile;
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }
}  // namespace

// The live options, on the ldrn_rover_live binary's app.
CLI::App* add_live_options(CLI::App* cmd) {
  cmd->add_option("--config", g_args.config_path, "TOML configuration ([live], [dds], [rtk] tables)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--set", g_args.sets, "override one RTK option: key=value (repeatable)");
  std::vector<std::string> names;
  for (const auto& p : rtk_profiles()) names.push_back(p.name);
  cmd->add_option("--profile", g_profile, "starting RTK options: " + rtk_profile_names() +
                                              " (default: default); --config [rtk] and --set apply on top")
      ->check(CLI::IsMember(names));
  cmd->add_option("--rinex", g_args.rinex_path,
                  "rover RINEX observation file to replay (with [source] kind = \"rinex\", the default)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--nav", g_args.nav_paths, "RINEX navigation file(s) (with --rinex)")->check(CLI::ExistingFile);
  g_station_opt = cmd->add_option("--station", g_station, "use this reference station");
  cmd->add_flag("--nearest", g_nearest, "use the nearest live station (default)")->excludes(g_station_opt);
  cmd->add_option("--speed", g_args.speed, "replay speed factor (1 = real time)")->check(CLI::Range(0.001, 1000.0));
  cmd->add_option("--out", g_args.out_pos, "output solution (.pos, RTKLIB format)")->required();
  cmd->add_option("--diag", g_args.out_diag, "per-epoch diagnostics CSV (default <out>.diag.csv)");
  cmd->add_option("--nmea", g_args.out_nmea, "NMEA GGA output (default <out>.nmea)");
  cmd->add_option("--age-csv", g_args.out_age_csv, "per-epoch age of data used (default <out>.age.csv)");
  cmd->add_option("--bits-log", g_args.out_bits_log, "navigation symbols received (default <out>.navbits.txt)");
  g_domain_opt = cmd->add_option("--domain", g_domain, "DDS domain id (overrides [dds] domain_id)")->check(CLI::Range(0, 230));
  g_sync_opt = cmd->add_option("--sync-wall", g_sync_wall,
                               "UNIX time (s) at which the first rover epoch (receiver with --start: the epoch at --start) plays");
  cmd->add_option("--start", g_args.start,
                  "receiver source: GPS time of the first epoch used (earlier: warm-up), with --sync-wall or --sync-wall-file");
  cmd->add_option("--sync-wall-file", g_args.sync_wall_file,
                  "receiver source: read \"<UNIX s> [speed]\" from this file once the epoch at --start is formed");
  cmd->add_option("--ready-file", g_args.ready_file, "receiver source: written when the epoch at --start is formed");
  cmd->add_option("--rinex-out", g_args.out_rinex, "receiver source: its RINEX observations (default <out>.obs)");
  cmd->add_flag("--quiet", g_args.quiet, "only errors on stderr");
  return cmd;
}

int run_live_command() {
  if (g_station_opt && g_station_opt->count()) g_args.station = g_station;
  if (g_domain_opt && g_domain_opt->count()) g_args.domain_id = g_domain;
  if (g_sync_opt && g_sync_opt->count()) g_args.sync_wall_s = g_sync_wall;
  // The RTK option loader resolves a `profile=NAME` override before the file and the other overrides.
  if (!g_profile.empty()) g_args.sets.insert(g_args.sets.begin(), std::string(kProfileKey) + "=" + g_profile);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  return run_rover_live(g_args, g_stop, nullptr);
}

}  // namespace ldrn::rover
