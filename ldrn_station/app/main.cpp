// ldrn_station: a reference station over DDS: the software receiver on IF samples or a RINEX replay
// (see app/station_node.hpp and [source] in config/station_config.hpp).
#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>

#include "ldrn_station/app/station_node.hpp"

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ldrn_station: LDRN reference station (software receiver on IF samples, or RINEX replay) over DDS"};
  ldrn::station::StationArgs a;
  double sync_wall = 0;
  uint32_t domain = 0;
  size_t max_epochs = 0;
  app.add_option("--config", a.config_path, "station TOML configuration")->required()->check(CLI::ExistingFile);
  app.add_option("--rinex", a.rinex_path, "RINEX observation file to replay ([source] kind = \"rinex\", the default)")
      ->check(CLI::ExistingFile);
  app.add_option("--nav", a.nav_paths, "RINEX navigation file(s): ephemerides to publish")->check(CLI::ExistingFile);
  app.add_option("--symbols", a.symbols_path, "navigation symbol log to publish observed symbols from (overrides [symbols] log)")
      ->check(CLI::ExistingFile);
  app.add_option("--speed", a.speed, "replay speed factor (1 = real time; receiver source: publication pace with --start/--sync-wall*)")->check(CLI::Range(0.001, 1000.0));
  app.add_option("--start", a.start, "start at: seconds from the file start, GPST 'YYYY/MM/DD HH:MM:SS' or WEEK:TOW (receiver source: GPST of "
                 "the first published epoch; earlier ones are warm-up)");
  auto* sw = app.add_option("--sync-wall", sync_wall, "UNIX time (s) at which the first replayed epoch plays");
  auto* dm = app.add_option("--domain", domain, "DDS domain id (overrides [dds] domain_id)")->check(CLI::Range(0, 230));
  auto* me = app.add_option("--max-epochs", max_epochs, "stop after this many epochs");
  app.add_option("--sync-wall-file", a.sync_wall_file,
                 "receiver source: read the UNIX time at which the --start epoch is due from this file, waiting "
                 "for it once the receiver is warm");
  app.add_option("--ready-file", a.ready_file,
                 "receiver source: write this file when the first epoch at or after --start is formed");
  app.add_flag("--loop", a.loop, "start over at the end of the file");
  app.add_flag("--quiet", a.quiet, "only errors on stderr");
  CLI11_PARSE(app, argc, argv);
  if (sw->count()) a.sync_wall_s = sync_wall;
  if (dm->count()) a.domain_id = domain;
  if (me->count()) a.max_epochs = max_epochs;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  return ldrn::station::run_station(a, g_stop);
}
