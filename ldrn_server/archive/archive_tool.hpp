#pragma once
// The archive subcommands of ldrn_server (app/main.cpp parses the arguments):
//   ldrn_server export  --archive F --station S --from T --to T --out F.obs   RINEX 3.04 (export_rinex.hpp)
//   ldrn_server check   --archive F [--full]   PRAGMA quick_check (integrity_check with --full), every
//                       epoch record decoded, totals recounted; exit 0 only when all is well
//   ldrn_server migrate --from V1.sqlite --to NEW.sqlite   schema 1 (row per signal) -> schema 2
// Times T: GPST "YYYY/MM/DD HH:MM:SS[.f]", "YYYY-MM-DDTHH:MM:SS[.f]" or "WEEK:TOW" (inclusive).
// Each prints one summary line on stdout and returns the process exit code (0 ok, 1 problems
// found, 2 bad arguments or unreadable archive).
#include <cstdint>
#include <string>

#include "common/gnss/result.hpp"

namespace ldrn::server {

struct ExportArgs {
  std::string archive, station, from, to, out;
};
int run_export(const ExportArgs& a);

struct CheckArgs {
  std::string archive;
  bool full = false;
};
int run_check(const CheckArgs& a);

struct MigrateReport {
  int64_t epochs = 0, observations = 0, skipped_signals = 0;
};
// Copies stations, ephemerides, bit streams, solutions and heartbeats as they are and packs each
// epoch's observation rows into a record. `to` must not exist. Signal rows whose satellite or
// code does not parse are skipped and counted.
gnss::Result<MigrateReport> migrate_v1(const std::string& from, const std::string& to);
struct MigrateArgs {
  std::string from, to;
};
int run_migrate(const MigrateArgs& a);

}  // namespace ldrn::server
