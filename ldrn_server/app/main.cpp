// ldrn_server: aggregates stations, archives to SQLite, republishes assistance (app/server_node.hpp).
#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>

#include "ldrn_server/app/server_node.hpp"

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ldrn_server: LDRN network server (archive, assistance, station selection, status API)"};
  ldrn::server::ServerArgs a;
  uint32_t domain = 0;
  int port = 0, age = 0, ntrip_port = 0;
  std::string archive;
  std::vector<std::string> replay;
  double sync_wall = 0;
  app.add_option("--config", a.config_path, "server TOML configuration")->check(CLI::ExistingFile);
  auto* dm = app.add_option("--domain", domain, "DDS domain id (overrides [dds] domain_id)")->check(CLI::Range(0, 230));
  auto* ap = app.add_option("--archive", archive, "SQLite archive file (overrides [archive] path)");
  auto* hp = app.add_option("--http-port", port, "HTTP status port (overrides [http] port; 0 = any)")->check(CLI::Range(0, 65535));
  auto* np = app.add_option("--ntrip-port", ntrip_port, "NTRIP caster port (overrides [ntrip] port; 0 = off)")
                 ->check(CLI::Range(0, 65535));
  auto* ag = app.add_option("--age-ms", age, "added age of data, ms (overrides [assist] age_of_data_ms)")->check(CLI::Range(0, 1000));
  app.add_option("--replay", replay, "replay the archived range FROM TO (GPST 'YYYY/MM/DD HH:MM:SS' or WEEK:TOW)")
      ->expected(2);
  app.add_option("--speed", a.speed, "replay speed factor")->check(CLI::Range(0.001, 1000.0));
  auto* sw = app.add_option("--sync-wall", sync_wall, "replay: UNIX time (s) at which FROM plays");
  app.add_option("--port-file", a.port_file, "write the HTTP port to this file once listening");
  app.add_flag("--quiet", a.quiet, "only errors on stderr");
  CLI11_PARSE(app, argc, argv);
  if (dm->count()) a.domain_id = domain;
  if (ap->count()) a.archive_path = archive;
  if (hp->count()) a.http_port = port;
  if (ag->count()) a.age_of_data_ms = age;
  if (np->count()) a.ntrip_port = ntrip_port;
  if (sw->count()) a.sync_wall_s = sync_wall;
  if (replay.size() == 2) a.replay_from = replay[0], a.replay_to = replay[1];
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  return ldrn::server::run_server(a, g_stop);
}
