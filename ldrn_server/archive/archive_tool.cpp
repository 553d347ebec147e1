#include "ldrn_server/archive/archive_tool.hpp"

#include <sqlite3.h>

#include <chrono>
#include <filesystem>
#include <fmt/format.h>

#include "ldrn_server/archive/archive.hpp"
#include "ldrn_server/archive/export_rinex.hpp"
#include "ldrn_server/archive/obs_codec.hpp"

namespace ldrn::server {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string counts_text(const ArchiveCounts& c) {
  return fmt::format("stations={} epochs={} observations={} ephemerides={} bitstreams={} solutions={}", c.stations,
                     c.epochs, c.observations, c.ephemerides, c.bitstreams, c.solutions);
}

struct Db {
  sqlite3* db = nullptr;
  ~Db() { sqlite3_close(db); }
  gnss::Status exec(const std::string& sql, const std::string& where) {
    char* msg = nullptr;
    if (sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &msg) != SQLITE_OK) {
      std::string m = msg ? msg : sqlite3_errmsg(db);
      sqlite3_free(msg);
      return gnss::Error{where, m};
    }
    return {};
  }
};

}  // namespace

int run_export(const ExportArgs& a) {
  auto from = gnss::parse_gps_time(a.from);
  auto to = gnss::parse_gps_time(a.to);
  if (!from || !to) {
    fmt::print(stderr, "error: {}\n", (!from ? from.error() : to.error()).message());
    return 2;
  }
  auto ar = Archive::open(a.archive, ArchiveOptions{true, 0});
  if (!ar) {
    fmt::print(stderr, "error: {}\n", ar.error().message());
    return 2;
  }
  ExportOptions o;
  o.station = a.station;
  o.from_gps_ns = gnss::gps_ns(*from);
  o.to_gps_ns = gnss::gps_ns(*to);
  o.out_path = a.out;
  auto r = export_rinex(*ar, o);
  if (!r) {
    fmt::print(stderr, "error: {}\n", r.error().message());
    return 1;
  }
  fmt::print("export: station={} epochs={} signals={} out={}\n", a.station, r->epochs, r->signals, a.out);
  return 0;
}

int run_check(const CheckArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  auto ar = Archive::open(a.archive, ArchiveOptions{true, 0});
  if (!ar) {
    fmt::print(stderr, "error: {}\n", ar.error().message());
    return 2;
  }
  const double open_s = seconds_since(t0);
  const auto r = ar->check(a.full);
  fmt::print("check: {}={} epochs_decoded={} epochs_bad={}{} totals={} counted: {} open_s={:.3f} total_s={:.1f}\n",
             a.full ? "integrity_check" : "quick_check", r.integrity, r.epochs_decoded, r.epochs_bad,
             r.first_bad.empty() ? "" : " (first: " + r.first_bad + ")",
             r.counted == r.recorded ? "match" : "MISMATCH (recorded: " + counts_text(r.recorded) + ")",
             counts_text(r.counted), open_s, seconds_since(t0));
  return r.ok() ? 0 : 1;
}

gnss::Result<MigrateReport> migrate_v1(const std::string& from, const std::string& to) {
  if (std::filesystem::exists(to)) return gnss::Error{to, "exists already (migrate writes a new file)"};
  Db old;
  if (sqlite3_open_v2(from.c_str(), &old.db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK)
    return gnss::Error{from, "cannot open"};
  {
    sqlite3_stmt* s = nullptr;
    int64_t v = -1;
    if (sqlite3_prepare_v2(old.db, "SELECT max(version) FROM schema_version", -1, &s, nullptr) == SQLITE_OK &&
        sqlite3_step(s) == SQLITE_ROW)
      v = sqlite3_column_int64(s, 0);
    sqlite3_finalize(s);
    if (v != 1) return gnss::Error{from, fmt::format("schema version {}: migrate reads version 1 only", v)};
  }
  {  // the new file with the version 2 schema
    auto a = Archive::open(to);
    if (!a) return a.error();
  }
  Db db;
  if (sqlite3_open(to.c_str(), &db.db) != SQLITE_OK) return gnss::Error{to, "cannot open"};
  std::string esc;
  for (char c : from) esc += c == '\'' ? std::string("''") : std::string(1, c);
  if (auto s = db.exec("PRAGMA journal_mode=WAL; ATTACH '" + esc + "' AS v1; BEGIN;", to); !s) return s.error();
  for (const char* t : {"stations", "ephemerides", "bitstreams", "solutions", "heartbeats"})
    if (auto s = db.exec(fmt::format("INSERT OR IGNORE INTO main.{0} SELECT * FROM v1.{0}", t), to); !s) return s.error();
  sqlite3_stmt* e = nullptr;
  sqlite3_stmt* o = nullptr;
  sqlite3_stmt* ins = nullptr;
  auto fin = [&] {
    sqlite3_finalize(e), sqlite3_finalize(o), sqlite3_finalize(ins);
  };
  if (sqlite3_prepare_v2(db.db,
                         "SELECT station,gps_ns,seq,flag,rx_clock_s,publish_wall_ns,recv_wall_ns FROM v1.epochs "
                         "ORDER BY gps_ns, station",
                         -1, &e, nullptr) != SQLITE_OK ||
      sqlite3_prepare_v2(db.db,
                         "SELECT sat,signal,pseudorange_m,carrier_cyc,doppler_hz,cn0_dbhz,lock_stat,lli FROM "
                         "v1.observations WHERE station = ? AND gps_ns = ? ORDER BY sat, signal",
                         -1, &o, nullptr) != SQLITE_OK ||
      sqlite3_prepare_v2(db.db,
                         "INSERT OR IGNORE INTO main.epochs(station,gps_ns,seq,flag,rx_clock_s,n_signals,"
                         "publish_wall_ns,recv_wall_ns,obs) VALUES(?,?,?,?,?,?,?,?,?)",
                         -1, &ins, nullptr) != SQLITE_OK) {
    gnss::Error err{to, std::string("prepare: ") + sqlite3_errmsg(db.db)};
    fin();
    return err;
  }
  MigrateReport rep;
  auto opt = [](sqlite3_stmt* s, int i) -> std::optional<double> {
    if (sqlite3_column_type(s, i) == SQLITE_NULL) return std::nullopt;
    return sqlite3_column_double(s, i);
  };
  int rc;
  while ((rc = sqlite3_step(e)) == SQLITE_ROW) {
    const std::string station = reinterpret_cast<const char*>(sqlite3_column_text(e, 0));
    const int64_t t = sqlite3_column_int64(e, 1);
    sqlite3_bind_text(o, 1, station.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_int64(o, 2, t);
    std::vector<gnss::SatObs> sats;
    int64_t n = 0;
    while (sqlite3_step(o) == SQLITE_ROW) {
      const auto* st = sqlite3_column_text(o, 0);
      const auto* sg = sqlite3_column_text(o, 1);
      auto sat = st ? gnss::SatId::parse(reinterpret_cast<const char*>(st)) : std::nullopt;
      const std::string code = sg ? reinterpret_cast<const char*>(sg) : "";
      if (!sat || code.size() != 2) {
        ++rep.skipped_signals;
        continue;
      }
      gnss::SignalObs so;
      so.sig = gnss::Signal{sat->sys, code[0], code[1]};
      so.pseudorange_m = opt(o, 2), so.carrier_cyc = opt(o, 3), so.doppler_hz = opt(o, 4);
      so.cn0_dbhz = opt(o, 5), so.lock_stat = opt(o, 6);
      so.lli = static_cast<uint8_t>(sqlite3_column_int(o, 7));
      if (sats.empty() || sats.back().sat != *sat) sats.push_back({*sat, {}});
      sats.back().signals.push_back(so);
      ++n;
    }
    sqlite3_reset(o);
    auto blob = obs_codec::encode(sats, fmt::format("{}:epochs({}, {})", from, station, t));
    if (!blob) {
      fin();
      return blob.error();
    }
    sqlite3_bind_text(ins, 1, station.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_int64(ins, 2, t);
    for (int c : {2, 3}) sqlite3_bind_value(ins, c + 1, sqlite3_column_value(e, c));
    sqlite3_bind_value(ins, 5, sqlite3_column_value(e, 4));
    sqlite3_bind_int64(ins, 6, n);
    sqlite3_bind_value(ins, 7, sqlite3_column_value(e, 5));
    sqlite3_bind_value(ins, 8, sqlite3_column_value(e, 6));
    sqlite3_bind_blob(ins, 9, blob->data(), static_cast<int>(blob->size()), SQLITE_TRANSIENT);
    if (sqlite3_step(ins) != SQLITE_DONE) {
      gnss::Error err{to, std::string("insert: ") + sqlite3_errmsg(db.db)};
      fin();
      return err;
    }
    sqlite3_reset(ins);
    ++rep.epochs, rep.observations += n;
  }
  fin();
  if (rc != SQLITE_DONE) return gnss::Error{from, std::string("reading epochs: ") + sqlite3_errmsg(db.db)};
  const std::string totals =
      "UPDATE totals SET n = CASE name "
      "WHEN 'stations' THEN (SELECT count(*) FROM main.stations) "
      "WHEN 'epochs' THEN (SELECT count(*) FROM main.epochs) "
      "WHEN 'observations' THEN (SELECT total(n_signals) FROM main.epochs) "
      "WHEN 'ephemerides' THEN (SELECT count(*) FROM main.ephemerides) "
      "WHEN 'bitstreams' THEN (SELECT count(*) FROM main.bitstreams) "
      "WHEN 'solutions' THEN (SELECT count(*) FROM main.solutions) ELSE n END; COMMIT; DETACH v1;";
  if (auto s = db.exec(totals, to); !s) return s.error();
  return rep;
}

int run_migrate(const MigrateArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  auto r = migrate_v1(a.from, a.to);
  if (!r) {
    fmt::print(stderr, "error: {}\n", r.error().message());
    return 1;
  }
  fmt::print("migrate: epochs={} observations={} skipped_signals={} from={} to={} s={:.1f}\n", r->epochs,
             r->observations, r->skipped_signals, a.from, a.to, seconds_since(t0));
  return 0;
}

}  // namespace ldrn::server
