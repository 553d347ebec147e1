// obs_signals virtual table (obs_sql.hpp). Compiled twice: into the archive library (sqlite3.h)
// and, with LDRN_OBS_SQL_LOADABLE, as a loadable extension for the sqlite3 shell (sqlite3ext.h
// routes every sqlite3_* call through the API table the shell hands over).
#ifdef LDRN_OBS_SQL_LOADABLE
#include <sqlite3ext.h>
SQLITE_EXTENSION_INIT1
#else
#include <sqlite3.h>
#endif

#include <cstring>
#include <new>
#include <string>
#include <vector>

#include "ldrn_server/archive/obs_codec.hpp"
#include "ldrn_server/archive/obs_sql.hpp"

namespace ldrn::server {

namespace {

enum Col { kSat = 0, kSignal, kPr, kPh, kDop, kCn0, kLock, kLli, kObs /* hidden: the argument */ };

struct Row {
  std::string sat, signal;
  gnss::SignalObs o;
};

struct Cursor {
  sqlite3_vtab_cursor base;  // first member (SQLite casts)
  std::vector<Row> rows;
  size_t i = 0;
};

int x_connect(sqlite3* db, void*, int, const char* const*, sqlite3_vtab** out, char**) {
  const int rc = sqlite3_declare_vtab(db,
                                      "CREATE TABLE x(sat TEXT, signal TEXT, pseudorange_m REAL, carrier_cyc REAL, "
                                      "doppler_hz REAL, cn0_dbhz REAL, lock_stat REAL, lli INTEGER, obs HIDDEN)");
  if (rc != SQLITE_OK) return rc;
  auto* v = static_cast<sqlite3_vtab*>(sqlite3_malloc(sizeof(sqlite3_vtab)));
  if (!v) return SQLITE_NOMEM;
  std::memset(v, 0, sizeof *v);
  sqlite3_vtab_config(db, SQLITE_VTAB_INNOCUOUS);
  *out = v;
  return SQLITE_OK;
}
int x_disconnect(sqlite3_vtab* v) {
  sqlite3_free(v);
  return SQLITE_OK;
}
// The argument (obs = ?) must be given: a table-valued function without it has no rows to offer.
int x_best_index(sqlite3_vtab*, sqlite3_index_info* info) {
  int arg = -1;
  for (int i = 0; i < info->nConstraint; ++i) {
    const auto& c = info->aConstraint[i];
    if (c.iColumn == kObs && c.op == SQLITE_INDEX_CONSTRAINT_EQ) {
      if (!c.usable) return SQLITE_CONSTRAINT;
      arg = i;
    }
  }
  if (arg < 0) return SQLITE_CONSTRAINT;
  info->aConstraintUsage[arg].argvIndex = 1;
  info->aConstraintUsage[arg].omit = 1;
  info->estimatedCost = 40;
  info->estimatedRows = 40;
  return SQLITE_OK;
}
int x_open(sqlite3_vtab*, sqlite3_vtab_cursor** out) {
  auto* c = new (std::nothrow) Cursor{};
  if (!c) return SQLITE_NOMEM;
  *out = &c->base;
  return SQLITE_OK;
}
int x_close(sqlite3_vtab_cursor* c) {
  delete reinterpret_cast<Cursor*>(c);
  return SQLITE_OK;
}
int x_filter(sqlite3_vtab_cursor* vc, int, const char*, int argc, sqlite3_value** argv) {
  auto* c = reinterpret_cast<Cursor*>(vc);
  c->rows.clear();
  c->i = 0;
  if (argc < 1 || sqlite3_value_type(argv[0]) == SQLITE_NULL) return SQLITE_OK;
  const auto* p = static_cast<const uint8_t*>(sqlite3_value_blob(argv[0]));
  const auto n = static_cast<size_t>(sqlite3_value_bytes(argv[0]));
  auto sats = obs_codec::decode(p, n, "obs_signals");
  if (!sats) {
    sqlite3_free(vc->pVtab->zErrMsg);
    vc->pVtab->zErrMsg = sqlite3_mprintf("%s", sats.error().message().c_str());
    return SQLITE_ERROR;
  }
  for (const auto& s : *sats)
    for (const auto& o : s.signals) c->rows.push_back({s.sat.to_string(), o.sig.code(), o});
  return SQLITE_OK;
}
int x_next(sqlite3_vtab_cursor* vc) {
  ++reinterpret_cast<Cursor*>(vc)->i;
  return SQLITE_OK;
}
int x_eof(sqlite3_vtab_cursor* vc) {
  const auto* c = reinterpret_cast<Cursor*>(vc);
  return c->i >= c->rows.size();
}
void result_opt(sqlite3_context* ctx, const std::optional<double>& v) {
  if (v) sqlite3_result_double(ctx, *v);
  else sqlite3_result_null(ctx);
}
int x_column(sqlite3_vtab_cursor* vc, sqlite3_context* ctx, int col) {
  const auto& r = reinterpret_cast<Cursor*>(vc)->rows[reinterpret_cast<Cursor*>(vc)->i];
  switch (col) {
    case kSat: sqlite3_result_text(ctx, r.sat.c_str(), -1, SQLITE_TRANSIENT); break;
    case kSignal: sqlite3_result_text(ctx, r.signal.c_str(), -1, SQLITE_TRANSIENT); break;
    case kPr: result_opt(ctx, r.o.pseudorange_m); break;
    case kPh: result_opt(ctx, r.o.carrier_cyc); break;
    case kDop: result_opt(ctx, r.o.doppler_hz); break;
    case kCn0: result_opt(ctx, r.o.cn0_dbhz); break;
    case kLock: result_opt(ctx, r.o.lock_stat); break;
    case kLli: sqlite3_result_int(ctx, r.o.lli); break;
    default: sqlite3_result_null(ctx); break;
  }
  return SQLITE_OK;
}
int x_rowid(sqlite3_vtab_cursor* vc, sqlite_int64* id) {
  *id = static_cast<sqlite_int64>(reinterpret_cast<Cursor*>(vc)->i);
  return SQLITE_OK;
}

sqlite3_module make_module() {
  sqlite3_module m{};
  m.iVersion = 0;
  m.xCreate = nullptr;  // eponymous-only: used as obs_signals(blob), never CREATE VIRTUAL TABLE
  m.xConnect = x_connect;
  m.xBestIndex = x_best_index;
  m.xDisconnect = x_disconnect;
  m.xOpen = x_open;
  m.xClose = x_close;
  m.xFilter = x_filter;
  m.xNext = x_next;
  m.xEof = x_eof;
  m.xColumn = x_column;
  m.xRowid = x_rowid;
  return m;
}
const sqlite3_module kModule = make_module();

}  // namespace

int register_obs_signals(sqlite3* db) { return sqlite3_create_module(db, "obs_signals", &kModule, nullptr); }

}  // namespace ldrn::server

#ifdef LDRN_OBS_SQL_LOADABLE
// sqlite3 shell: .load libldrn_obs_sql (entry point named after the file: sqlite3_ldrnobssql_init).
extern "C" __attribute__((visibility("default"))) int sqlite3_ldrnobssql_init(sqlite3* db, char**,
                                                                              const sqlite3_api_routines* api) {
  SQLITE_EXTENSION_INIT2(api);
  return ldrn::server::register_obs_signals(db);
}
#endif
