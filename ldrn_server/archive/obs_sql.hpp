#pragma once
// obs_signals(blob): an SQLite table-valued function that unpacks an archive observation record
// (obs_codec.hpp) into one row per signal, so the compact archive stays queryable in SQL.
//
//   columns: sat TEXT ("G05"), signal TEXT ("1C"), pseudorange_m REAL, carrier_cyc REAL,
//            doppler_hz REAL, cn0_dbhz REAL, lock_stat REAL, lli INTEGER (absent values NULL)
//   SELECT e.station, e.gps_ns, s.* FROM epochs e, obs_signals(e.obs) s WHERE e.station = 'st0001';
//
// The archive schema defines the view
//   observations(station, gps_ns, sat, signal, pseudorange_m, carrier_cyc, doppler_hz, cn0_dbhz,
//                lock_stat, lli)
// over it (the version 1 table's columns). The Archive registers the function on its own
// connections; for the sqlite3 shell load the extension built as build/lib/libldrn_obs_sql.so:
//   sqlite3 -cmd '.load build/lib/libldrn_obs_sql' archive.sqlite 'SELECT * FROM observations LIMIT 5'
// Without it a query of the view fails with "no such table: main.obs_signals"; everything else in
// the file reads as usual. A malformed record is an SQL error naming the decoding problem.
struct sqlite3;

namespace ldrn::server {

// Registers obs_signals on db; returns an SQLite result code (SQLITE_OK = 0).
int register_obs_signals(sqlite3* db);

}  // namespace ldrn::server
