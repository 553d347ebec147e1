#include "ldrn_server/archive/archive.hpp"

#include <sqlite3.h>

#include <filesystem>
#include <fmt/format.h>
#include <map>

#include "common/nav/rinex_nav.hpp"
#include "ldrn_server/archive/obs_codec.hpp"
#include "ldrn_server/archive/obs_sql.hpp"
#include "proto/convert.hpp"

namespace ldrn::server {

namespace {

// Version 2. The epochs table is a rowid table: rows arrive in time order and are appended at
// the right end of its B-tree (pages filled completely); the unique index makes (station, time)
// unique and serves station/time-window reads, the time index serves replay.
const char* kSchema = R"SQL(
CREATE TABLE IF NOT EXISTS schema_version(version INTEGER NOT NULL);
CREATE TABLE IF NOT EXISTS stations(
  station TEXT PRIMARY KEY, name TEXT, x_m REAL, y_m REAL, z_m REAL,
  antenna_type TEXT, receiver_type TEXT, signals TEXT, updated_wall_ns INTEGER);
CREATE TABLE IF NOT EXISTS epochs(
  station TEXT NOT NULL, gps_ns INTEGER NOT NULL, seq INTEGER, flag INTEGER, rx_clock_s REAL,
  n_signals INTEGER NOT NULL, publish_wall_ns INTEGER, recv_wall_ns INTEGER, obs BLOB NOT NULL);
CREATE UNIQUE INDEX IF NOT EXISTS epochs_by_station ON epochs(station, gps_ns);
CREATE INDEX IF NOT EXISTS epochs_by_time ON epochs(gps_ns, station);
CREATE VIEW IF NOT EXISTS observations AS
  SELECT e.station AS station, e.gps_ns AS gps_ns, s.sat AS sat, s.signal AS signal,
         s.pseudorange_m AS pseudorange_m, s.carrier_cyc AS carrier_cyc, s.doppler_hz AS doppler_hz,
         s.cn0_dbhz AS cn0_dbhz, s.lock_stat AS lock_stat, s.lli AS lli
  FROM epochs e, obs_signals(e.obs) s;
CREATE TABLE IF NOT EXISTS totals(name TEXT PRIMARY KEY, n INTEGER NOT NULL) WITHOUT ROWID;
CREATE TABLE IF NOT EXISTS ephemerides(
  sat TEXT NOT NULL, kind INTEGER NOT NULL, toe_ns INTEGER NOT NULL, iode INTEGER NOT NULL,
  source TEXT, toc_ns INTEGER, record TEXT, recv_wall_ns INTEGER,
  PRIMARY KEY(sat, kind, toe_ns, iode)) WITHOUT ROWID;
CREATE TABLE IF NOT EXISTS bitstreams(
  source TEXT NOT NULL, sat TEXT NOT NULL, signal TEXT NOT NULL, t_first_ns INTEGER NOT NULL,
  kind INTEGER NOT NULL, symbol_period_ns INTEGER, n_symbols INTEGER, packed BLOB, sources TEXT,
  n_agree INTEGER, PRIMARY KEY(source, sat, signal, t_first_ns, kind)) WITHOUT ROWID;
CREATE TABLE IF NOT EXISTS solutions(
  rover TEXT NOT NULL, gps_ns INTEGER NOT NULL, x_m REAL, y_m REAL, z_m REAL, fix INTEGER,
  n_dd INTEGER, n_sats INTEGER, test_statistic REAL, ratio REAL, age_of_data_s REAL,
  reference_station TEXT, PRIMARY KEY(rover, gps_ns)) WITHOUT ROWID;
CREATE TABLE IF NOT EXISTS heartbeats(
  node TEXT NOT NULL, wall_ns INTEGER NOT NULL, kind INTEGER, seq INTEGER, health INTEGER, detail TEXT,
  PRIMARY KEY(node, wall_ns)) WITHOUT ROWID;
)SQL";

// What a version 2 file must hold (the cheap check at open).
const char* const kRequiredObjects[] = {"schema_version", "stations",    "epochs",    "epochs_by_station",
                                        "epochs_by_time", "observations", "totals",    "ephemerides",
                                        "bitstreams",     "solutions",    "heartbeats"};
// The totals rows, in ArchiveCounts order.
struct TotalName {
  const char* name;
  int64_t ArchiveCounts::*count;
};
const TotalName kTotals[] = {{"stations", &ArchiveCounts::stations},       {"epochs", &ArchiveCounts::epochs},
                             {"observations", &ArchiveCounts::observations}, {"ephemerides", &ArchiveCounts::ephemerides},
                             {"bitstreams", &ArchiveCounts::bitstreams},   {"solutions", &ArchiveCounts::solutions}};

struct StmtDeleter {
  void operator()(sqlite3_stmt* s) const { sqlite3_finalize(s); }
};
using Stmt = std::unique_ptr<sqlite3_stmt, StmtDeleter>;

void bind_opt(sqlite3_stmt* s, int i, const std::optional<double>& v) {
  if (v) sqlite3_bind_double(s, i, *v);
  else sqlite3_bind_null(s, i);
}
void bind_text(sqlite3_stmt* s, int i, const std::string& v) {
  sqlite3_bind_text(s, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
}
// The text must outlive the next sqlite3_step (the hot observation insert: no copy).
void bind_static(sqlite3_stmt* s, int i, const char* p, size_t n) {
  sqlite3_bind_text(s, i, p, static_cast<int>(n), SQLITE_STATIC);
}
std::string col_text(sqlite3_stmt* s, int i) {
  const auto* p = sqlite3_column_text(s, i);
  return p ? reinterpret_cast<const char*>(p) : "";
}
std::optional<double> col_opt(sqlite3_stmt* s, int i) {
  if (sqlite3_column_type(s, i) == SQLITE_NULL) return std::nullopt;
  return sqlite3_column_double(s, i);
}

std::string signals_text(const std::vector<gnss::Signal>& v) {
  std::string out;
  for (const auto& s : v) {  // appended piecewise: GCC 12 -O3 reports a false -Wrestrict on "a" + b
    if (!out.empty()) out += ' ';
    out += s.to_string();
  }
  return out;
}
std::vector<gnss::Signal> parse_signals(const std::string& t) {
  std::vector<gnss::Signal> out;
  for (size_t i = 0; i + 3 <= t.size(); i += 4)
    if (auto sys = gnss::system_from_rinex_char(t[i])) out.push_back(gnss::Signal{*sys, t[i + 1], t[i + 2]});
  return out;
}

}  // namespace

struct Archive::Impl {
  sqlite3* db = nullptr;
  std::string path;
  bool in_txn = false;
  bool read_only = false;
  std::optional<ArchiveCounts> tracked;  // see tracked_counts()
  bool totals_dirty = false;
  Stmt ins_station, ins_epoch, ins_eph, ins_bits, ins_sol, ins_hb, upd_total;

  ~Impl() {
    if (db) {
      if (in_txn) {
        write_totals();
        sqlite3_exec(db, "COMMIT", nullptr, nullptr, nullptr);
      }
      ins_station.reset(), ins_epoch.reset(), ins_eph.reset(), ins_bits.reset(), ins_sol.reset(), ins_hb.reset(),
          upd_total.reset();
      sqlite3_close(db);
    }
  }
  gnss::Error err(const std::string& what) const { return gnss::Error{path, what + ": " + sqlite3_errmsg(db)}; }
  gnss::Status exec(const char* sql) {
    char* msg = nullptr;
    if (sqlite3_exec(db, sql, nullptr, nullptr, &msg) != SQLITE_OK) {
      std::string m = msg ? msg : "?";
      sqlite3_free(msg);
      return gnss::Error{path, m};
    }
    return {};
  }
  gnss::Result<Stmt> prepare(const char* sql) const {
    sqlite3_stmt* s = nullptr;
    if (sqlite3_prepare_v3(db, sql, -1, SQLITE_PREPARE_PERSISTENT, &s, nullptr) != SQLITE_OK) return err("prepare");
    return Stmt(s);
  }
  gnss::Status begin() {
    if (in_txn) return {};
    if (read_only) return gnss::Error{path, "the archive is open read-only"};
    if (auto s = exec("BEGIN"); !s) return s;
    in_txn = true;
    return {};
  }
  // The tracked counts into the totals table (inside the open transaction).
  gnss::Status write_totals() {
    if (!totals_dirty || !tracked || !upd_total) return {};
    for (const auto& t : kTotals) {
      auto* q = upd_total.get();
      sqlite3_bind_text(q, 1, t.name, -1, SQLITE_STATIC);
      sqlite3_bind_int64(q, 2, (*tracked).*t.count);
      const int rc = sqlite3_step(q);
      sqlite3_reset(q);
      if (rc != SQLITE_DONE) return err("totals");
    }
    totals_dirty = false;
    return {};
  }
  void add(int64_t ArchiveCounts::*count, int64_t n) {
    if (!tracked) return;
    (*tracked).*count += n;
    totals_dirty = true;
  }
  // Runs a bound insert; returns whether a row was inserted. Every parameter of the inserts is
  // bound before each step (absent values as NULL), so no sqlite3_clear_bindings is needed.
  gnss::Result<bool> step(sqlite3_stmt* s, int64_t ArchiveCounts::*count = nullptr) {
    const int rc = sqlite3_step(s);
    sqlite3_reset(s);
    if (rc != SQLITE_DONE) return err("insert");
    const bool inserted = sqlite3_changes(db) > 0;
    if (inserted && count) add(count, 1);
    return inserted;
  }
  int64_t scalar(const char* sql) const {
    sqlite3_stmt* s = nullptr;
    int64_t v = 0;
    if (sqlite3_prepare_v2(db, sql, -1, &s, nullptr) == SQLITE_OK && sqlite3_step(s) == SQLITE_ROW)
      v = sqlite3_column_int64(s, 0);
    sqlite3_finalize(s);
    return v;
  }
  std::string text(const char* sql) const {
    sqlite3_stmt* s = nullptr;
    std::string r;
    if (sqlite3_prepare_v2(db, sql, -1, &s, nullptr) == SQLITE_OK && sqlite3_step(s) == SQLITE_ROW)
      r = col_text(s, 0);
    else
      r = sqlite3_errmsg(db);
    sqlite3_finalize(s);
    return r;
  }
  // All rows of a one-column PRAGMA check joined ("ok" when fine).
  std::string check_pragma(const char* sql) const {
    sqlite3_stmt* s = nullptr;
    std::string r;
    if (sqlite3_prepare_v2(db, sql, -1, &s, nullptr) != SQLITE_OK) return sqlite3_errmsg(db);
    int rc;
    while ((rc = sqlite3_step(s)) == SQLITE_ROW) r += (r.empty() ? "" : "; ") + col_text(s, 0);
    if (rc != SQLITE_DONE) r += (r.empty() ? "" : "; ") + std::string(sqlite3_errmsg(db));
    sqlite3_finalize(s);
    return r;
  }
  bool has_object(const std::string& name) const {
    sqlite3_stmt* s = nullptr;
    bool found = false;
    if (sqlite3_prepare_v2(db, "SELECT 1 FROM sqlite_master WHERE name = ?", -1, &s, nullptr) == SQLITE_OK) {
      sqlite3_bind_text(s, 1, name.c_str(), -1, SQLITE_TRANSIENT);
      found = sqlite3_step(s) == SQLITE_ROW;
    }
    sqlite3_finalize(s);
    return found;
  }
  // The version of an existing file (nullopt: no LDRN schema_version table).
  std::optional<int64_t> file_version() const {
    if (!has_object("schema_version")) return std::nullopt;
    return scalar("SELECT max(version) FROM schema_version");
  }
  ArchiveCounts read_totals() const {
    ArchiveCounts c;
    sqlite3_stmt* s = nullptr;
    if (sqlite3_prepare_v2(db, "SELECT n FROM totals WHERE name = ?", -1, &s, nullptr) != SQLITE_OK) return c;
    for (const auto& t : kTotals) {
      sqlite3_bind_text(s, 1, t.name, -1, SQLITE_STATIC);
      if (sqlite3_step(s) == SQLITE_ROW) c.*t.count = sqlite3_column_int64(s, 0);
      sqlite3_reset(s);
    }
    sqlite3_finalize(s);
    return c;
  }
  gnss::Result<proto::ObservationMsg> epoch_from_row(sqlite3_stmt* e) const;
  gnss::Status cheap_check() const;
};

namespace {
// Columns of every epoch read, in epoch_from_row's order.
constexpr const char* kEpochCols = "station,gps_ns,seq,flag,rx_clock_s,publish_wall_ns,obs";

gnss::Error locked(const std::string& path) {
  return gnss::Error{path, "archive is locked by another process (another ldrn_server?)"};
}
bool busy(sqlite3* db) {
  const int ec = sqlite3_errcode(db);
  return ec == SQLITE_BUSY || ec == SQLITE_LOCKED;
}
gnss::Error version_error(const std::string& path, int64_t v) {
  if (v == 1)
    return gnss::Error{path,
                       "archive schema version 1 (one row per signal, ~67 bytes per observation): this server "
                       "reads version 2 (packed epoch records). Convert it with `ldrn_server migrate --from " +
                           path + " --to NEW.sqlite`, or start a new archive"};
  return gnss::Error{path, fmt::format("archive schema version {} (this server reads version {})", v, kArchiveSchemaVersion)};
}
}  // namespace

gnss::Result<proto::ObservationMsg> Archive::Impl::epoch_from_row(sqlite3_stmt* e) const {
  proto::ObservationMsg m;
  m.source_id = col_text(e, 0);
  const int64_t t = sqlite3_column_int64(e, 1);
  m.epoch.time = gnss::gps_from_ns(t);
  m.seq = static_cast<uint32_t>(sqlite3_column_int64(e, 2));
  m.epoch.flag = sqlite3_column_int(e, 3);
  m.epoch.rx_clock_offset_s = col_opt(e, 4);
  m.publish_wall_ns = sqlite3_column_int64(e, 5);
  const auto* blob = static_cast<const uint8_t*>(sqlite3_column_blob(e, 6));
  const auto n = static_cast<size_t>(sqlite3_column_bytes(e, 6));
  auto sats = obs_codec::decode(blob, n, fmt::format("{}:epochs({}, {})", path, m.source_id, t));
  if (!sats) return sats.error();
  m.epoch.sats = std::move(*sats);
  return m;
}

// Schema objects present, quick_check of the small tables, the newest epoch record decodes.
gnss::Status Archive::Impl::cheap_check() const {
  for (const char* o : kRequiredObjects)
    if (!has_object(o)) return gnss::Error{path, fmt::format("archive schema version 2 but {} is missing", o)};
  for (const char* t : {"schema_version", "stations", "totals"}) {
    const std::string r = check_pragma(fmt::format("PRAGMA quick_check({})", t).c_str());
    if (r != "ok") return gnss::Error{path, fmt::format("archive failed PRAGMA quick_check({}): {}", t, r)};
  }
  auto q = prepare(fmt::format("SELECT {} FROM epochs ORDER BY rowid DESC LIMIT 1", kEpochCols).c_str());
  if (!q) return q.error();
  const int rc = sqlite3_step(q->get());
  if (rc == SQLITE_ROW) {
    if (auto m = epoch_from_row(q->get()); !m) return gnss::Error{path, "the newest epoch record: " + m.error().message()};
  } else if (rc != SQLITE_DONE) {
    return err("archive is corrupt (reading the newest epoch)");
  }
  return {};
}

Archive::Archive(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Archive::Archive(Archive&&) noexcept = default;
Archive& Archive::operator=(Archive&&) noexcept = default;
Archive::~Archive() = default;

std::string to_string(OpenCheck c) { return c == OpenCheck::kCheap ? "cheap" : "quick_check"; }

bool ArchiveCheckReport::ok() const { return integrity == "ok" && epochs_bad == 0 && counted == recorded; }

gnss::Result<Archive> Archive::open(const std::string& path, const ArchiveOptions& opt) {
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->read_only = opt.read_only;
  const int flags = opt.read_only ? SQLITE_OPEN_READONLY : (SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  if (sqlite3_open_v2(path.c_str(), &impl->db, flags, nullptr) != SQLITE_OK) {
    std::string m = impl->db ? sqlite3_errmsg(impl->db) : "cannot open";
    return gnss::Error{path, "cannot open archive: " + m};
  }
  sqlite3_busy_timeout(impl->db, opt.busy_timeout_ms);
  auto& I = *impl;
  if (register_obs_signals(I.db) != SQLITE_OK) return I.err("cannot register obs_signals");
  // The first statement reading the file detects "file is not a database".
  const int64_t n_objects = I.scalar("SELECT count(*) FROM sqlite_master");
  if (sqlite3_errcode(I.db) == SQLITE_NOTADB || sqlite3_errcode(I.db) == SQLITE_CORRUPT)
    return gnss::Error{path, std::string("archive is corrupt or not an SQLite database: ") + sqlite3_errmsg(I.db)};
  if (busy(I.db)) return locked(path);
  if (!opt.read_only) {
    const std::string pragmas =
        (n_objects == 0 && opt.page_size_bytes > 0 ? fmt::format("PRAGMA page_size={};", opt.page_size_bytes)
                                                   : std::string()) +
        "PRAGMA locking_mode=EXCLUSIVE; PRAGMA journal_mode=WAL; PRAGMA synchronous=NORMAL;" +
        (opt.cache_size_mib > 0 ? fmt::format(" PRAGMA cache_size=-{};", opt.cache_size_mib * 1024) : std::string()) +
        (opt.wal_autocheckpoint_pages > 0 ? fmt::format(" PRAGMA wal_autocheckpoint={};", opt.wal_autocheckpoint_pages)
                                          : std::string());
    if (auto s = I.exec(pragmas.c_str()); !s) {
      if (busy(I.db)) return locked(path);
      return gnss::Error{path, "cannot set WAL mode: " + s.error().what};
    }
    // Take the exclusive lock now (a write transaction), so a second server fails here.
    if (auto s = I.exec("BEGIN IMMEDIATE"); !s) {
      if (busy(I.db)) return locked(path);
      return gnss::Error{path, "cannot lock the archive: " + s.error().what};
    }
    if (n_objects == 0) {  // a new file
      if (auto s = I.exec(kSchema); !s) {
        I.exec("ROLLBACK");
        return gnss::Error{path, "cannot create the schema: " + s.error().what};
      }
      std::string init = fmt::format("INSERT INTO schema_version VALUES({});", kArchiveSchemaVersion);
      for (const auto& t : kTotals) init += fmt::format("INSERT INTO totals VALUES('{}', 0);", t.name);
      if (auto s = I.exec(init.c_str()); !s) {
        I.exec("ROLLBACK");
        return s.error();
      }
    }
    if (auto s = I.exec("COMMIT"); !s) return s.error();
  }
  const auto ver = I.file_version();
  if (!ver) {
    if (n_objects == 0) return gnss::Error{path, "archive is empty (not created by ldrn_server)"};
    return gnss::Error{path, "not an LDRN archive (no schema_version table)"};
  }
  if (*ver != kArchiveSchemaVersion) return version_error(path, *ver);
  if (auto s = I.cheap_check(); !s) return s.error();
  if (opt.check == OpenCheck::kQuickCheck) {
    const std::string qc = I.check_pragma("PRAGMA quick_check");
    if (qc != "ok") return gnss::Error{path, "archive failed PRAGMA quick_check: " + qc};
  }
  if (!opt.read_only) {
    struct P {
      Stmt* dst;
      const char* sql;
    };
    const P ps[] = {
        {&I.ins_station, "INSERT OR REPLACE INTO stations VALUES(?,?,?,?,?,?,?,?,?)"},
        {&I.ins_epoch,
         "INSERT OR IGNORE INTO epochs(station,gps_ns,seq,flag,rx_clock_s,n_signals,publish_wall_ns,recv_wall_ns,obs) "
         "VALUES(?,?,?,?,?,?,?,?,?)"},
        {&I.ins_eph, "INSERT OR IGNORE INTO ephemerides VALUES(?,?,?,?,?,?,?,?)"},
        {&I.ins_bits, "INSERT OR IGNORE INTO bitstreams VALUES(?,?,?,?,?,?,?,?,?,?)"},
        {&I.ins_sol, "INSERT OR IGNORE INTO solutions VALUES(?,?,?,?,?,?,?,?,?,?,?,?)"},
        {&I.ins_hb, "INSERT OR IGNORE INTO heartbeats VALUES(?,?,?,?,?,?)"},
        {&I.upd_total, "INSERT OR REPLACE INTO totals VALUES(?,?)"},
    };
    for (const auto& p : ps) {
      auto s = I.prepare(p.sql);
      if (!s) return s.error();
      *p.dst = std::move(*s);
    }
    I.tracked = I.read_totals();
  }
  return Archive(std::move(impl));
}

gnss::Status Archive::put_station(const proto::StationInfoMsg& s, int64_t wall_ns) {
  auto& I = *impl_;
  if (auto st = I.begin(); !st) return st;
  auto* q = I.ins_station.get();
  bind_text(q, 1, s.station_id);
  bind_text(q, 2, s.name);
  sqlite3_bind_double(q, 3, s.arp_ecef_m.x());
  sqlite3_bind_double(q, 4, s.arp_ecef_m.y());
  sqlite3_bind_double(q, 5, s.arp_ecef_m.z());
  bind_text(q, 6, s.antenna_type);
  bind_text(q, 7, s.receiver_type);
  bind_text(q, 8, signals_text(s.signals));
  sqlite3_bind_int64(q, 9, wall_ns);
  auto r = I.step(q);
  if (!r) return r.error();
  if (I.tracked) I.tracked->stations = I.scalar("SELECT count(*) FROM stations"), I.totals_dirty = true;  // REPLACE
  return {};
}

gnss::Result<bool> Archive::put_epoch(const proto::ObservationMsg& m, int64_t recv_wall_ns) {
  auto& I = *impl_;
  if (auto st = I.begin(); !st) return st.error();
  const int64_t t = gnss::gps_ns(m.epoch.time);
  auto blob = obs_codec::encode(m.epoch.sats, "ObservationEpoch(" + m.source_id + ")");
  if (!blob) return blob.error();
  int64_t n = 0;
  for (const auto& s : m.epoch.sats) n += static_cast<int64_t>(s.signals.size());
  auto* q = I.ins_epoch.get();
  bind_static(q, 1, m.source_id.data(), m.source_id.size());
  sqlite3_bind_int64(q, 2, t);
  sqlite3_bind_int64(q, 3, m.seq);
  sqlite3_bind_int(q, 4, m.epoch.flag);
  bind_opt(q, 5, m.epoch.rx_clock_offset_s);
  sqlite3_bind_int64(q, 6, n);
  sqlite3_bind_int64(q, 7, m.publish_wall_ns);
  sqlite3_bind_int64(q, 8, recv_wall_ns);
  sqlite3_bind_blob(q, 9, blob->data(), static_cast<int>(blob->size()), SQLITE_STATIC);
  auto r = I.step(q, &ArchiveCounts::epochs);
  sqlite3_clear_bindings(q);  // the station text and the blob are not copied
  if (r && *r) I.add(&ArchiveCounts::observations, n);
  return r;
}

gnss::Result<bool> Archive::put_ephemeris(const proto::EphemerisMsg& m, int64_t recv_wall_ns) {
  auto& I = *impl_;
  if (auto st = I.begin(); !st) return st.error();
  nav::NavFile nf;
  nf.ephemerides.push_back(m.eph);
  auto text = nav::format_nav(nf);
  if (!text) return text.error();
  std::string sat;
  int64_t toe = 0, toc = 0;
  int iode = 0;
  if (const auto* k = std::get_if<nav::KeplerEph>(&m.eph)) {
    sat = k->sat.to_string(), toe = gnss::gps_ns(k->toe), toc = gnss::gps_ns(k->toc), iode = k->iode;
  } else {
    const auto& s = std::get<nav::SbasGeoEph>(m.eph);
    sat = s.sat.to_string(), toe = toc = gnss::gps_ns(s.t0), iode = s.iodn;
  }
  auto* q = I.ins_eph.get();
  bind_text(q, 1, sat);
  sqlite3_bind_int(q, 2, static_cast<int>(proto::eph_kind(m.eph)));
  sqlite3_bind_int64(q, 3, toe);
  sqlite3_bind_int(q, 4, iode);
  bind_text(q, 5, m.source_id);
  sqlite3_bind_int64(q, 6, toc);
  bind_text(q, 7, *text);
  sqlite3_bind_int64(q, 8, recv_wall_ns);
  return I.step(q, &ArchiveCounts::ephemerides);
}

gnss::Result<bool> Archive::put_bitstream(const proto::BitStreamMsg& m) {
  auto& I = *impl_;
  if (auto st = I.begin(); !st) return st.error();
  auto* q = I.ins_bits.get();
  const nav::SymbolStream& st = m.stream;
  const auto packed = proto::pack_symbols(st.symbols());
  std::string srcs;
  for (const auto& s : m.sources) srcs += (srcs.empty() ? "" : " ") + s;
  bind_text(q, 1, m.source_id);
  bind_text(q, 2, st.sat().to_string());
  bind_text(q, 3, st.sig().code());
  sqlite3_bind_int64(q, 4, st.t_first_ns());
  sqlite3_bind_int(q, 5, static_cast<int>(st.kind()));
  sqlite3_bind_int64(q, 6, st.symbol_period_ns());
  sqlite3_bind_int64(q, 7, static_cast<int64_t>(st.size()));
  sqlite3_bind_blob(q, 8, packed.data(), static_cast<int>(packed.size()), SQLITE_TRANSIENT);
  bind_text(q, 9, srcs);
  sqlite3_bind_int(q, 10, m.n_agree);
  return I.step(q, &ArchiveCounts::bitstreams);
}

gnss::Result<bool> Archive::put_solution(const proto::SolutionMsg& m) {
  auto& I = *impl_;
  if (auto st = I.begin(); !st) return st.error();
  auto* q = I.ins_sol.get();
  bind_text(q, 1, m.rover_id);
  sqlite3_bind_int64(q, 2, gnss::gps_ns(m.time));
  sqlite3_bind_double(q, 3, m.r_ecef_m.x());
  sqlite3_bind_double(q, 4, m.r_ecef_m.y());
  sqlite3_bind_double(q, 5, m.r_ecef_m.z());
  sqlite3_bind_int(q, 6, static_cast<int>(m.fix));
  sqlite3_bind_int(q, 7, m.n_dd);
  sqlite3_bind_int(q, 8, m.n_sats);
  sqlite3_bind_double(q, 9, m.test_statistic);
  sqlite3_bind_double(q, 10, m.ratio);
  sqlite3_bind_double(q, 11, m.age_of_data_s);
  bind_text(q, 12, m.reference_station);
  return I.step(q, &ArchiveCounts::solutions);
}

gnss::Status Archive::put_heartbeat(const proto::HeartbeatMsg& m) {
  auto& I = *impl_;
  if (auto st = I.begin(); !st) return st;
  auto* q = I.ins_hb.get();
  bind_text(q, 1, m.node_id);
  sqlite3_bind_int64(q, 2, m.wall_ns);
  sqlite3_bind_int(q, 3, static_cast<int>(m.kind));
  sqlite3_bind_int64(q, 4, m.seq);
  sqlite3_bind_int(q, 5, static_cast<int>(m.health));
  bind_text(q, 6, m.detail);
  auto r = I.step(q);
  if (!r) return r.error();
  return {};
}

gnss::Status Archive::commit() {
  auto& I = *impl_;
  if (!I.in_txn) return {};
  if (auto s = I.write_totals(); !s) return s;
  I.in_txn = false;
  return I.exec("COMMIT");
}

gnss::Result<int64_t> Archive::delete_before(int64_t lim) {
  auto& I = *impl_;
  if (auto st = I.begin(); !st) return st.error();
  int64_t n = 0;
  {
    sqlite3_stmt* s = nullptr;
    if (sqlite3_prepare_v2(I.db, "SELECT count(*), total(n_signals) FROM epochs WHERE gps_ns < ?", -1, &s, nullptr) !=
        SQLITE_OK)
      return I.err("prepare");
    sqlite3_bind_int64(s, 1, lim);
    if (sqlite3_step(s) == SQLITE_ROW) I.add(&ArchiveCounts::observations, -sqlite3_column_int64(s, 1));
    sqlite3_finalize(s);
  }
  struct D {
    const char* sql;
    int64_t ArchiveCounts::*count;
  };
  for (const D& d : {D{"DELETE FROM epochs WHERE gps_ns < ?", &ArchiveCounts::epochs},
                     D{"DELETE FROM bitstreams WHERE t_first_ns < ?", &ArchiveCounts::bitstreams},
                     D{"DELETE FROM solutions WHERE gps_ns < ?", &ArchiveCounts::solutions}}) {
    sqlite3_stmt* s = nullptr;
    if (sqlite3_prepare_v2(I.db, d.sql, -1, &s, nullptr) != SQLITE_OK) return I.err("prepare");
    sqlite3_bind_int64(s, 1, lim);
    const int rc = sqlite3_step(s);
    sqlite3_finalize(s);
    if (rc != SQLITE_DONE) return I.err("delete");
    const int64_t k = sqlite3_changes64(I.db);
    n += k;
    I.add(d.count, -k);
  }
  return n;
}

ArchiveCounts Archive::counts() const {
  ArchiveCounts c;
  c.stations = impl_->scalar("SELECT count(*) FROM stations");
  c.epochs = impl_->scalar("SELECT count(*) FROM epochs");
  c.observations = impl_->scalar("SELECT total(n_signals) FROM epochs");
  c.ephemerides = impl_->scalar("SELECT count(*) FROM ephemerides");
  c.bitstreams = impl_->scalar("SELECT count(*) FROM bitstreams");
  c.solutions = impl_->scalar("SELECT count(*) FROM solutions");
  return c;
}

ArchiveCounts Archive::tracked_counts() {
  if (!impl_->tracked) return impl_->read_totals();  // read-only
  return *impl_->tracked;
}

int64_t Archive::size_bytes() const {
  std::error_code ec;
  int64_t n = 0;
  for (const std::string& p : {impl_->path, impl_->path + "-wal"}) {
    const auto s = std::filesystem::file_size(p, ec);
    if (!ec) n += static_cast<int64_t>(s);
  }
  return n;
}

std::string Archive::integrity_check() const { return impl_->check_pragma("PRAGMA integrity_check"); }

ArchiveCheckReport Archive::check(bool full) const {
  auto& I = *impl_;
  ArchiveCheckReport r;
  r.integrity = I.check_pragma(full ? "PRAGMA integrity_check" : "PRAGMA quick_check");
  r.recorded = I.read_totals();
  r.counted = counts();
  sqlite3_stmt* s = nullptr;
  if (sqlite3_prepare_v2(I.db, fmt::format("SELECT {} FROM epochs", kEpochCols).c_str(), -1, &s, nullptr) != SQLITE_OK) {
    r.first_bad = sqlite3_errmsg(I.db);
    ++r.epochs_bad;
    return r;
  }
  int rc;
  while ((rc = sqlite3_step(s)) == SQLITE_ROW) {
    if (auto m = I.epoch_from_row(s)) {
      ++r.epochs_decoded;
    } else {
      if (r.epochs_bad++ == 0) r.first_bad = m.error().message();
    }
  }
  if (rc != SQLITE_DONE && r.epochs_bad++ == 0) r.first_bad = sqlite3_errmsg(I.db);
  sqlite3_finalize(s);
  return r;
}

gnss::Result<std::vector<proto::StationInfoMsg>> Archive::read_stations() const {
  sqlite3_stmt* s = nullptr;
  if (sqlite3_prepare_v2(impl_->db, "SELECT station,name,x_m,y_m,z_m,antenna_type,receiver_type,signals FROM stations",
                         -1, &s, nullptr) != SQLITE_OK)
    return impl_->err("read stations");
  std::vector<proto::StationInfoMsg> out;
  while (sqlite3_step(s) == SQLITE_ROW) {
    proto::StationInfoMsg m;
    m.station_id = col_text(s, 0);
    m.name = col_text(s, 1);
    m.arp_ecef_m = {sqlite3_column_double(s, 2), sqlite3_column_double(s, 3), sqlite3_column_double(s, 4)};
    m.antenna_type = col_text(s, 5);
    m.receiver_type = col_text(s, 6);
    m.signals = parse_signals(col_text(s, 7));
    out.push_back(std::move(m));
  }
  sqlite3_finalize(s);
  return out;
}

gnss::Result<std::vector<proto::EphemerisMsg>> Archive::read_ephemerides() const {
  sqlite3_stmt* s = nullptr;
  if (sqlite3_prepare_v2(impl_->db, "SELECT source, record FROM ephemerides ORDER BY toe_ns", -1, &s, nullptr) != SQLITE_OK)
    return impl_->err("read ephemerides");
  std::vector<proto::EphemerisMsg> out;
  while (sqlite3_step(s) == SQLITE_ROW) {
    auto nf = nav::read_nav_string(col_text(s, 1), impl_->path + ":ephemerides");
    if (!nf) continue;
    for (auto& e : nf->ephemerides) out.push_back(proto::EphemerisMsg{col_text(s, 0), std::move(e)});
  }
  sqlite3_finalize(s);
  return out;
}

namespace {
// Runs a bound epoch query, handing each decoded epoch to fn until it returns false.
gnss::Status for_each_epoch(const Archive::Impl& I, sqlite3_stmt* e,
                            const std::function<bool(proto::ObservationMsg&&)>& fn) {
  int rc;
  while ((rc = sqlite3_step(e)) == SQLITE_ROW) {
    auto m = I.epoch_from_row(e);
    if (!m) return m.error();
    if (!fn(std::move(*m))) return {};
  }
  if (rc != SQLITE_DONE) return I.err("read epochs");
  return {};
}
}  // namespace

gnss::Status Archive::read_epochs(int64_t from, int64_t to, const std::function<bool(proto::ObservationMsg&&)>& fn) const {
  auto q = impl_->prepare(
      fmt::format("SELECT {} FROM epochs WHERE gps_ns BETWEEN ? AND ? ORDER BY gps_ns, station", kEpochCols).c_str());
  if (!q) return q.error();
  sqlite3_bind_int64(q->get(), 1, from);
  sqlite3_bind_int64(q->get(), 2, to);
  return for_each_epoch(*impl_, q->get(), fn);
}

gnss::Status Archive::read_station_epochs(const std::string& station, int64_t from, int64_t to,
                                          const std::function<bool(proto::ObservationMsg&&)>& fn) const {
  auto q = impl_->prepare(
      fmt::format("SELECT {} FROM epochs WHERE station = ? AND gps_ns BETWEEN ? AND ? ORDER BY gps_ns", kEpochCols)
          .c_str());
  if (!q) return q.error();
  bind_text(q->get(), 1, station);
  sqlite3_bind_int64(q->get(), 2, from);
  sqlite3_bind_int64(q->get(), 3, to);
  return for_each_epoch(*impl_, q->get(), fn);
}

// One index seek per station (the next station after the last, then its max time): O(stations
// log n), not a scan of the index as GROUP BY would be.
std::map<std::string, int64_t> Archive::latest_epoch_times() const {
  std::map<std::string, int64_t> out;
  auto next = impl_->prepare("SELECT station FROM epochs WHERE station > ? ORDER BY station LIMIT 1");
  auto last = impl_->prepare("SELECT max(gps_ns) FROM epochs WHERE station = ?");
  if (!next || !last) return out;
  std::string st;
  for (;;) {
    bind_text(next->get(), 1, st);
    if (sqlite3_step(next->get()) != SQLITE_ROW) break;
    st = col_text(next->get(), 0);
    sqlite3_reset(next->get());
    bind_text(last->get(), 1, st);
    if (sqlite3_step(last->get()) == SQLITE_ROW) out[st] = sqlite3_column_int64(last->get(), 0);
    sqlite3_reset(last->get());
  }
  return out;
}

std::vector<uint32_t> Archive::seqs_of(const std::string& station) const {
  std::vector<uint32_t> out;
  sqlite3_stmt* s = nullptr;
  if (sqlite3_prepare_v2(impl_->db, "SELECT seq FROM epochs WHERE station = ? ORDER BY gps_ns", -1, &s, nullptr) == SQLITE_OK) {
    sqlite3_bind_text(s, 1, station.c_str(), -1, SQLITE_TRANSIENT);
    while (sqlite3_step(s) == SQLITE_ROW) out.push_back(static_cast<uint32_t>(sqlite3_column_int64(s, 0)));
  }
  sqlite3_finalize(s);
  return out;
}

}  // namespace ldrn::server
