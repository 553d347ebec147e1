#include <gtest/gtest.h>

#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <unistd.h>

#include <sqlite3.h>

#include "common/nav/rinex_nav.hpp"
#include "common/rinex/obs.hpp"
#include "ldrn_server/archive/archive.hpp"
#include "ldrn_server/archive/archive_tool.hpp"
#include "ldrn_server/archive/export_rinex.hpp"
#include "ldrn_server/archive/obs_codec.hpp"
#include "ldrn_server/archive/obs_sql.hpp"
#include "ldrn_server/tests/archive_fixtures.hpp"
#include "proto/convert.hpp"

namespace ldrn::server {
namespace {

std::string tmp_path(const std::string& name) { return testing::tmp_archive_path("" + name); }
proto::ObservationMsg epoch(const std::string& st, int i) { return testing::test_epoch(st, i); }

TEST(Archive, EpochsOnceAndReadBack) {
  const auto path = tmp_path("a.sqlite");
  {
    auto a = Archive::open(path);
    ASSERT_TRUE(a.ok()) << a.error().message();
    proto::StationInfoMsg s;
    s.station_id = "A";
    s.arp_ecef_m = {-3817680.0, 3562839.0, 3650159.0};
    s.signals = {gnss::signals::kGpsL1CA, gnss::signals::kGalE1C};
    ASSERT_TRUE(a->put_station(s, 1).ok());
    for (int i = 0; i < 10; ++i) {
      auto r = a->put_epoch(epoch("A", i), 5);
      ASSERT_TRUE(r.ok());
      EXPECT_TRUE(*r);
    }
    auto dup = a->put_epoch(epoch("A", 3), 5);
    ASSERT_TRUE(dup.ok());
    EXPECT_FALSE(*dup);
    ASSERT_TRUE(a->commit().ok());
    const auto c = a->counts();
    EXPECT_EQ(c.epochs, 10);
    EXPECT_EQ(c.observations, 30);
    EXPECT_EQ(a->integrity_check(), "ok");
    EXPECT_EQ(a->seqs_of("A").size(), 10u);
  }
  auto a = Archive::open(path, {true, 0});
  ASSERT_TRUE(a.ok()) << a.error().message();
  auto st = a->read_stations();
  ASSERT_TRUE(st.ok());
  ASSERT_EQ(st->size(), 1u);
  EXPECT_EQ((*st)[0].signals.size(), 2u);
  std::vector<proto::ObservationMsg> got;
  ASSERT_TRUE(a->read_epochs(gnss::gps_ns(epoch("A", 2).epoch.time), gnss::gps_ns(epoch("A", 5).epoch.time),
                             [&](proto::ObservationMsg&& m) {
                               got.push_back(std::move(m));
                               return true;
                             })
                  .ok());
  ASSERT_EQ(got.size(), 4u);
  EXPECT_EQ(got[0].seq, 2u);
  ASSERT_EQ(got[0].epoch.sats.size(), 3u);
  EXPECT_DOUBLE_EQ(*got[0].epoch.sats[1].signals[0].pseudorange_m, 2e7 + 2 + 2);
  EXPECT_FALSE(got[0].epoch.sats[1].signals[0].doppler_hz.has_value());
}

TEST(Archive, EphemerisOnceAcrossStations) {
  const auto path = tmp_path("e.sqlite");
  auto nf = nav::read_nav("tests/data/matrtklib_static/base.nav");
  ASSERT_TRUE(nf.ok());
  auto a = Archive::open(path);
  ASSERT_TRUE(a.ok());
  size_t added = 0;
  for (const auto& e : nf->ephemerides) {
    auto r1 = a->put_ephemeris({"A", e}, 1);
    auto r2 = a->put_ephemeris({"B", e}, 2);
    ASSERT_TRUE(r1.ok() && r2.ok());
    added += *r1 ? 1 : 0;
    EXPECT_FALSE(*r2);
  }
  ASSERT_TRUE(a->commit().ok());
  auto back = a->read_ephemerides();
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->size(), added);
  EXPECT_GT(added, 10u);
}

TEST(Archive, CorruptFileIsAClearError) {
  const auto path = tmp_path("bad.sqlite");
  std::ofstream(path) << std::string(8192, 'x');
  auto a = Archive::open(path);
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.error().what.find("corrupt"), std::string::npos) << a.error().message();
}

TEST(Archive, LockedFileIsAClearError) {
  const auto path = tmp_path("lock.sqlite");
  auto a = Archive::open(path);
  ASSERT_TRUE(a.ok()) << a.error().message();
  ASSERT_TRUE(a->put_epoch(epoch("A", 0), 1).ok());
  ASSERT_TRUE(a->commit().ok());
  auto b = Archive::open(path);
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.error().what.find("locked"), std::string::npos) << b.error().message();
}

TEST(Archive, Retention) {
  const auto path = tmp_path("ret.sqlite");
  auto a = Archive::open(path);
  ASSERT_TRUE(a.ok());
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(a->put_epoch(epoch("A", i), 1).ok());
  auto n = a->delete_before(gnss::gps_ns(epoch("A", 5).epoch.time));
  ASSERT_TRUE(n.ok());
  ASSERT_TRUE(a->commit().ok());
  EXPECT_EQ(a->counts().epochs, 5);
  EXPECT_EQ(a->counts().observations, 15);
}


// Runs one SQL query on a plain connection (obs_signals registered) and returns the first row as text.
std::vector<std::string> sql_row(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  std::vector<std::string> out;
  EXPECT_EQ(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  EXPECT_EQ(register_obs_signals(db), SQLITE_OK);
  sqlite3_stmt* s = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &s, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
  if (s && sqlite3_step(s) == SQLITE_ROW)
    for (int i = 0; i < sqlite3_column_count(s); ++i) {
      const auto* t = sqlite3_column_text(s, i);
      out.push_back(t ? reinterpret_cast<const char*>(t) : "NULL");
    }
  sqlite3_finalize(s);
  sqlite3_close(db);
  return out;
}

void exec_raw(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  char* msg = nullptr;
  EXPECT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &msg), SQLITE_OK) << (msg ? msg : "");
  sqlite3_free(msg);
  sqlite3_close(db);
}

// The observations view gives one row per signal with the version 1 columns.
TEST(Archive, ObservationsViewAndTotals) {
  const auto path = tmp_path("view.sqlite");
  {
    auto a = Archive::open(path);
    ASSERT_TRUE(a.ok()) << a.error().message();
    for (int i = 0; i < 10; ++i) ASSERT_TRUE(a->put_epoch(epoch("A", i), 5).ok());
    for (int i = 0; i < 4; ++i) ASSERT_TRUE(a->put_epoch(epoch("B", i), 5).ok());
    ASSERT_TRUE(a->commit().ok());
    EXPECT_EQ(a->tracked_counts().observations, 42);
  }
  auto r = sql_row(path, "SELECT count(*), sum(pseudorange_m), min(sat), max(signal), count(doppler_hz) "
                         "FROM observations WHERE station = 'A'");
  ASSERT_EQ(r.size(), 5u);
  EXPECT_EQ(r[0], "30");
  EXPECT_EQ(std::stod(r[1]), 30 * 2e7 + 10 * (1 + 2 + 3) + 3 * 45);  // 2e7 + s + i
  EXPECT_EQ(r[2], "G01");
  EXPECT_EQ(r[3], "1C");
  EXPECT_EQ(r[4], "0");
  r = sql_row(path, "SELECT s.carrier_cyc FROM epochs e, obs_signals(e.obs) s WHERE e.station = 'B' AND s.sat = 'G02' LIMIT 1");
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(std::stod(r[0]), 1e8 + 2);
  auto a = Archive::open(path);
  ASSERT_TRUE(a.ok()) << a.error().message();
  EXPECT_EQ(a->tracked_counts(), a->counts());  // the totals table, written at commit
  EXPECT_EQ(a->tracked_counts().epochs, 14);
  const auto rep = a->check(true);
  EXPECT_TRUE(rep.ok()) << rep.integrity << " " << rep.first_bad;
  EXPECT_EQ(rep.epochs_decoded, 14);
  const auto latest = a->latest_epoch_times();
  ASSERT_EQ(latest.size(), 2u);
  EXPECT_EQ(latest.at("A"), gnss::gps_ns(epoch("A", 9).epoch.time));
  EXPECT_EQ(latest.at("B"), gnss::gps_ns(epoch("B", 3).epoch.time));
}

TEST(Archive, SchemaVersion1IsRefusedNamingTheMigrateCommand) {
  const auto path = tmp_path("v1.sqlite");
  exec_raw(path, "CREATE TABLE schema_version(version INTEGER NOT NULL); INSERT INTO schema_version VALUES(1);"
                 "CREATE TABLE observations(station TEXT, gps_ns INTEGER, sat TEXT, signal TEXT);");
  for (bool ro : {false, true}) {
    auto a = Archive::open(path, {ro, 0});
    ASSERT_FALSE(a.ok());
    EXPECT_NE(a.error().what.find("schema version 1"), std::string::npos) << a.error().message();
    EXPECT_NE(a.error().what.find("ldrn_server migrate"), std::string::npos) << a.error().message();
  }
  // Not touched: no version 2 objects were added.
  EXPECT_EQ(sql_row(path, "SELECT count(*) FROM sqlite_master WHERE name = 'epochs'")[0], "0");
  const auto other = tmp_path("other.sqlite");
  exec_raw(other, "CREATE TABLE t(x);");
  auto b = Archive::open(other);
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.error().what.find("not an LDRN archive"), std::string::npos) << b.error().message();
}

// A damaged newest epoch record is found at open (the cheap check), and by check().
TEST(Archive, CheapOpenCheckDecodesTheNewestRecord) {
  const auto path = tmp_path("badrec.sqlite");
  {
    auto a = Archive::open(path);
    ASSERT_TRUE(a.ok());
    for (int i = 0; i < 3; ++i) ASSERT_TRUE(a->put_epoch(epoch("A", i), 5).ok());
  }
  exec_raw(path, "UPDATE epochs SET obs = x'0107' WHERE rowid = (SELECT max(rowid) FROM epochs)");
  auto a = Archive::open(path, {true, 0});
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.error().what.find("newest epoch record"), std::string::npos) << a.error().message();
}

// Archive a real station file, export it as RINEX: every value comes back as it was.
TEST(Archive, ExportRinexOfARealStation) {
  rinex::ObsHeader hin;
  auto in = rinex::read_obs("tests/data/matrtklib_static/base.obs", &hin);
  ASSERT_TRUE(in.ok()) << in.error().message();
  const auto path = tmp_path("export.sqlite");
  const auto out = tmp_path("export.obs");
  {
    auto a = Archive::open(path);
    ASSERT_TRUE(a.ok());
    proto::StationInfoMsg s;
    s.station_id = "base";
    s.arp_ecef_m = hin.approx_position_ecef_m.value_or(gnss::Vec3{1, 2, 3});
    s.receiver_type = "TEST RX";
    ASSERT_TRUE(a->put_station(s, 1).ok());
    uint32_t seq = 0;
    for (const auto& e : *in) {
      proto::ObservationMsg m;
      m.source_id = "base";
      m.seq = seq++;
      m.epoch = e;
      ASSERT_TRUE(a->put_epoch(m, 1).ok());
    }
    // Another station in the same window is not exported.
    ASSERT_TRUE(a->put_epoch(epoch("other", 0), 1).ok());
  }
  auto a = Archive::open(path, {true, 0});
  ASSERT_TRUE(a.ok());
  ExportOptions o;
  o.station = "base";
  o.from_gps_ns = gnss::gps_ns(in->front().time);
  o.to_gps_ns = gnss::gps_ns(in->back().time);
  o.out_path = out;
  o.chunk_epochs = 7;  // several chunks
  auto rep = export_rinex(*a, o);
  ASSERT_TRUE(rep.ok()) << rep.error().message();
  EXPECT_EQ(rep->epochs, static_cast<int64_t>(in->size()));
  rinex::ObsHeader h;
  auto back = rinex::read_obs(out, &h);
  ASSERT_TRUE(back.ok()) << back.error().message();
  EXPECT_EQ(h.marker_name, "base");
  EXPECT_EQ(h.receiver_type, "TEST RX");
  ASSERT_EQ(back->size(), in->size());
  size_t compared = 0;
  for (size_t i = 0; i < in->size(); ++i) {
    EXPECT_EQ((*back)[i].time, (*in)[i].time);
    for (const auto& s : (*in)[i].sats) {
      const auto* bs = (*back)[i].find(s.sat);
      ASSERT_NE(bs, nullptr) << s.sat.to_string();
      for (const auto& x : s.signals) {
        const auto* y = bs->find(x.sig);
        ASSERT_NE(y, nullptr);
        EXPECT_EQ(x.pseudorange_m, y->pseudorange_m);
        EXPECT_EQ(x.carrier_cyc, y->carrier_cyc);
        EXPECT_EQ(x.doppler_hz, y->doppler_hz);
        EXPECT_EQ(x.cn0_dbhz, y->cn0_dbhz);
        EXPECT_EQ(x.lli, y->lli);
        ++compared;
      }
    }
  }
  EXPECT_GT(compared, 1000u);
  o.station = "nobody";
  EXPECT_FALSE(export_rinex(*a, o).ok());
}


// A schema 1 file (one row per signal) converts to schema 2 with the same epochs and values.
TEST(Archive, MigrateVersion1) {
  const auto v1 = tmp_path("mig_v1.sqlite");
  const auto v2 = tmp_path("mig_v2.sqlite");
  std::string sql =
      "CREATE TABLE schema_version(version INTEGER NOT NULL); INSERT INTO schema_version VALUES(1);"
      "CREATE TABLE stations(station TEXT PRIMARY KEY, name TEXT, x_m REAL, y_m REAL, z_m REAL, antenna_type TEXT, "
      "receiver_type TEXT, signals TEXT, updated_wall_ns INTEGER);"
      "CREATE TABLE epochs(station TEXT NOT NULL, gps_ns INTEGER NOT NULL, seq INTEGER, flag INTEGER, rx_clock_s REAL,"
      " n_signals INTEGER, publish_wall_ns INTEGER, recv_wall_ns INTEGER, PRIMARY KEY(station, gps_ns)) WITHOUT ROWID;"
      "CREATE TABLE observations(station TEXT NOT NULL, gps_ns INTEGER NOT NULL, sat TEXT NOT NULL, signal TEXT NOT "
      "NULL, pseudorange_m REAL, carrier_cyc REAL, doppler_hz REAL, cn0_dbhz REAL, lock_stat REAL, lli INTEGER, "
      "PRIMARY KEY(station, gps_ns, sat, signal)) WITHOUT ROWID;"
      "CREATE TABLE ephemerides(sat TEXT NOT NULL, kind INTEGER NOT NULL, toe_ns INTEGER NOT NULL, iode INTEGER NOT "
      "NULL, source TEXT, toc_ns INTEGER, record TEXT, recv_wall_ns INTEGER, PRIMARY KEY(sat, kind, toe_ns, iode)) "
      "WITHOUT ROWID;"
      "CREATE TABLE bitstreams(source TEXT NOT NULL, sat TEXT NOT NULL, signal TEXT NOT NULL, t_first_ns INTEGER NOT "
      "NULL, kind INTEGER NOT NULL, symbol_period_ns INTEGER, n_symbols INTEGER, packed BLOB, sources TEXT, n_agree "
      "INTEGER, PRIMARY KEY(source, sat, signal, t_first_ns, kind)) WITHOUT ROWID;"
      "CREATE TABLE solutions(rover TEXT NOT NULL, gps_ns INTEGER NOT NULL, x_m REAL, y_m REAL, z_m REAL, fix "
      "INTEGER, n_dd INTEGER, n_sats INTEGER, test_statistic REAL, ratio REAL, age_of_data_s REAL, reference_station "
      "TEXT, PRIMARY KEY(rover, gps_ns)) WITHOUT ROWID;"
      "CREATE TABLE heartbeats(node TEXT NOT NULL, wall_ns INTEGER NOT NULL, kind INTEGER, seq INTEGER, health "
      "INTEGER, detail TEXT, PRIMARY KEY(node, wall_ns)) WITHOUT ROWID;"
      "INSERT INTO stations VALUES('A','a',1,2,3,'ANT','RX','G1C',7);";
  for (int i = 0; i < 5; ++i) {
    const auto m = epoch("A", i);
    const int64_t t = gnss::gps_ns(m.epoch.time);
    sql += fmt::format("INSERT INTO epochs VALUES('A',{},{},0,NULL,3,11,12);", t, i);
    for (const auto& s : m.epoch.sats)
      for (const auto& o : s.signals)
        sql += fmt::format("INSERT INTO observations VALUES('A',{},'{}','{}',{:.3f},{:.3f},NULL,{:.3f},NULL,{});", t,
                           s.sat.to_string(), o.sig.code(), *o.pseudorange_m, *o.carrier_cyc, *o.cn0_dbhz, i % 2);
  }
  exec_raw(v1, sql);
  auto r = migrate_v1(v1, v2);
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_EQ(r->epochs, 5);
  EXPECT_EQ(r->observations, 15);
  auto a = Archive::open(v2, {true, 0});
  ASSERT_TRUE(a.ok()) << a.error().message();
  EXPECT_EQ(a->tracked_counts(), a->counts());
  EXPECT_EQ(a->counts().stations, 1);
  std::vector<proto::ObservationMsg> got;
  ASSERT_TRUE(a->read_station_epochs("A", 0, INT64_MAX, [&](proto::ObservationMsg&& m) {
                 got.push_back(std::move(m));
                 return true;
               }).ok());
  ASSERT_EQ(got.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    const auto want = epoch("A", i);
    EXPECT_EQ(got[static_cast<size_t>(i)].seq, static_cast<uint32_t>(i));
    EXPECT_EQ(got[static_cast<size_t>(i)].publish_wall_ns, 11);
    ASSERT_EQ(got[static_cast<size_t>(i)].epoch.sats.size(), 3u);
    const auto& o = got[static_cast<size_t>(i)].epoch.sats[2].signals.at(0);
    EXPECT_EQ(*o.pseudorange_m, *want.epoch.sats[2].signals[0].pseudorange_m);
    EXPECT_EQ(*o.carrier_cyc, *want.epoch.sats[2].signals[0].carrier_cyc);
    EXPECT_EQ(o.lli, i % 2);
  }
  EXPECT_FALSE(migrate_v1(v1, v2).ok());  // the target exists
}

}  // namespace
}  // namespace ldrn::server
