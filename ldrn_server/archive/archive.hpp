#pragma once
// The LDRN archive: SQLite 3 in WAL mode (the only SQLite user in the project).
//
// Schema (version 2; table schema_version holds it; a version 1 file or a newer one is refused
// with a message saying what to do, a file that is not an LDRN archive too):
//   schema_version(version)
//   stations(station PK, name, x_m, y_m, z_m, antenna_type, receiver_type, signals, updated_wall_ns)
//   epochs(rowid, station, gps_ns, seq, flag, rx_clock_s, n_signals, publish_wall_ns, recv_wall_ns,
//       obs BLOB): one row per station-epoch; obs is the packed record of its signals
//       (obs_codec.hpp: resolutions 1 mm, 1e-4 cycle, 1 mHz, 1e-3 dB-Hz, 1e-3 lock; LLI and a
//       receiver's tracking flags exact: record codec 2 when an epoch has tracking flags, codec
//       1 otherwise, both read; the flags need no column, so the schema stays 2).
//       UNIQUE INDEX epochs_by_station(station, gps_ns); INDEX epochs_by_time(gps_ns, station)
//   observations: a VIEW with the version 1 table's columns (station, gps_ns, sat, signal,
//       pseudorange_m, carrier_cyc, doppler_hz, cn0_dbhz, lock_stat, lli; not the tracking
//       flags, which read_epochs returns), one row per signal,
//       through the table-valued function obs_signals(obs) (obs_sql.hpp; the sqlite3 shell needs
//       `.load build/lib/libldrn_obs_sql`).
//   totals(name PK, n): the row counts of ArchiveCounts, written at every commit (O(1) counts at
//       open; `ldrn_server check` recounts and compares)
//   ephemerides(sat, kind, toe_ns, iode, source, toc_ns, record, recv_wall_ns)
//       PRIMARY KEY (sat, kind, toe_ns, iode): each broadcast set once, whichever station sent it
//       first; `record` is the RINEX 3.04 navigation record text (nav::format_nav)
//   bitstreams(source, sat, signal, t_first_ns, kind, symbol_period_ns, n_symbols, packed, sources,
//       n_agree) PRIMARY KEY (source, sat, signal, t_first_ns, kind)
//   solutions(rover, gps_ns, x_m, y_m, z_m, fix, n_dd, n_sats, test_statistic, ratio,
//       age_of_data_s, reference_station) PRIMARY KEY (rover, gps_ns)
//   heartbeats(node, wall_ns, kind, seq, health, detail) PRIMARY KEY (node, wall_ns)
// Size (bench_archive BM_Size, file size / signal observations, 16 KiB pages): 12.0 bytes for a
// real station's data (tests/data/matrtklib_static/base.obs; the packed records alone 10.2), 12.5
// for the load benchmark's synthetic epochs; version 1 stored 67 bytes.
// gps_ns: nanoseconds since the GPS epoch (gnss::gps_ns). Times of day are GPST.
//
// Writes are batched: the first write opens a transaction, commit() ends it. In the server an
// ArchiveWriter (archive_writer.hpp) owns the Archive and does every write on its own thread,
// committing every commit_period. An Archive is not thread-safe: one thread at a time.
// The file is held with locking_mode=EXCLUSIVE: a second server on the same file fails at open
// with a clear "locked" error. A read-only Archive refuses every write with an error.
//
// Opening is cheap whatever the file size (OpenCheck::kCheap): SQLite's header, the schema
// version and objects, PRAGMA quick_check of the small tables (schema_version, stations, totals),
// and a decode of the newest epoch record. A full PRAGMA quick_check reads the whole file (7.7 s
// cold on 550 MB): ask for it with OpenCheck::kQuickCheck, or run `ldrn_server check`
// (Archive::check).
//
// Write throughput (bench_archive): the observation inserts go to 500 places of one B-tree (one
// per station), so the connection's page cache must hold those leaf pages (cache_size_mib, 64 MiB
// by default; SQLite's 2 MiB made every insert a pread) and fewer, larger WAL checkpoints help
// (wal_autocheckpoint_pages). Neither changes the file format.
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/gnss/result.hpp"
#include "proto/messages.hpp"

namespace ldrn::server {

inline constexpr int kArchiveSchemaVersion = 2;

enum class OpenCheck { kCheap, kQuickCheck };
std::string to_string(OpenCheck c);

struct ArchiveOptions {
  bool read_only = false;
  int busy_timeout_ms = 0;  // wait for a lock at open (0: fail at once)
  // Page cache of the connection (PRAGMA cache_size; 0: SQLite's default of 2 MiB). 500 stations
  // append at 500 places of the observations B-tree: their leaf pages must stay cached.
  int cache_size_mib = 64;
  // WAL pages after which a commit checkpoints (PRAGMA wal_autocheckpoint; 0: SQLite's 1000).
  int wal_autocheckpoint_pages = 2000;  // 32 MiB of 16 KiB pages
  OpenCheck check = OpenCheck::kCheap;
  // Page size of a new file (PRAGMA page_size; an existing file keeps its own). Epoch rows are
  // ~0.4-1 kB: on 4 KiB pages a page holds 4-9 of them and the unused tail costs ~1.5 bytes per
  // observation; on 16 KiB pages a few tenths (bench_archive BM_Size).
  int page_size_bytes = 16384;
};



// observations: signal observations (the sum of epochs.n_signals).
struct ArchiveCounts {
  int64_t stations = 0, epochs = 0, observations = 0, ephemerides = 0, bitstreams = 0, solutions = 0;
  bool operator==(const ArchiveCounts&) const = default;
};

// Archive::check: what a full check found.
struct ArchiveCheckReport {
  std::string integrity = "ok";     // PRAGMA integrity_check (or quick_check): "ok" or the problems
  int64_t epochs_decoded = 0;       // epoch records that decoded
  int64_t epochs_bad = 0;           // ... that did not (first_bad names the first)
  std::string first_bad;
  ArchiveCounts counted, recorded;  // counted by scanning vs the totals table
  bool ok() const;
};

class Archive {
 public:
  static gnss::Result<Archive> open(const std::string& path, const ArchiveOptions& opt = {});
  Archive(Archive&&) noexcept;
  Archive& operator=(Archive&&) noexcept;
  ~Archive();  // commits the open transaction

  gnss::Status put_station(const proto::StationInfoMsg& s, int64_t wall_ns);
  // false: (station, time) already archived (nothing written).
  gnss::Result<bool> put_epoch(const proto::ObservationMsg& m, int64_t recv_wall_ns);
  // false: this ephemeris set is archived already.
  gnss::Result<bool> put_ephemeris(const proto::EphemerisMsg& m, int64_t recv_wall_ns);
  gnss::Result<bool> put_bitstream(const proto::BitStreamMsg& m);
  gnss::Result<bool> put_solution(const proto::SolutionMsg& m);
  gnss::Status put_heartbeat(const proto::HeartbeatMsg& m);
  gnss::Status commit();
  // Deletes epochs, observations, bit streams and solutions older than gps_ns_limit.
  gnss::Result<int64_t> delete_before(int64_t gps_ns_limit);

  ArchiveCounts counts() const;  // counts rows: a full scan of each table (observations: of epochs)
  // The totals table as of open, kept up to date by this connection's own inserts and deletes
  // (and written back at every commit): O(1). For a writer that is the file's only user (the
  // server holds it exclusively).
  ArchiveCounts tracked_counts();
  int64_t size_bytes() const;  // database + WAL file
  std::string integrity_check() const;  // "ok" or the first problem
  // Full check (`ldrn_server check`): PRAGMA integrity_check (quick_check when !full), every epoch
  // record decoded, totals recounted. Reads the whole file.
  ArchiveCheckReport check(bool full) const;

  // Reading (replay): every station, ephemerides, and epochs with from <= time <= to in time order.
  gnss::Result<std::vector<proto::StationInfoMsg>> read_stations() const;
  gnss::Result<std::vector<proto::EphemerisMsg>> read_ephemerides() const;
  gnss::Status read_epochs(int64_t from_gps_ns, int64_t to_gps_ns,
                           const std::function<bool(proto::ObservationMsg&&)>& fn) const;
  // One station's epochs with from <= time <= to in time order (index epochs_by_station).
  gnss::Status read_station_epochs(const std::string& station, int64_t from_gps_ns, int64_t to_gps_ns,
                                   const std::function<bool(proto::ObservationMsg&&)>& fn) const;
  // Latest archived epoch time (gps_ns) of each station.
  std::map<std::string, int64_t> latest_epoch_times() const;
  // Sequence numbers archived for a station (tests: completeness).
  std::vector<uint32_t> seqs_of(const std::string& station) const;

  struct Impl;

 private:
  explicit Archive(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace ldrn::server
