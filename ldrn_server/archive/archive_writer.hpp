#pragma once
// ArchiveWriter: the server's archive writer thread. It owns the Archive (the SQLite connection)
// from construction to stop(): every write, commit and delete runs on its thread, in the order it
// was handed over. The DDS thread only queues.
//
// - push_epoch and the put_* marked "queued" return at once (after queueing); their errors are
//   collected (take_errors) and counted. While the queue holds max_queued items, they block until
//   there is room (counted in stats().blocked_pushes / blocked_s): nothing is dropped, and a
//   blocked DDS thread back-pressures reliable KEEP_ALL writers.
// - put_epoch / put_ephemeris / commit / latest_epoch_times are synchronous: they wait until every item queued before
//   them is written, then return the archive's answer (put_epoch false: (station, time) already
//   archived; put_ephemeris false: that set is archived already).
// - The writer commits one transaction when it has been open commit_period_ms, when it holds
//   max_txn_epochs epochs, and at stop(). stop() (and the destructor) writes everything still
//   queued, commits and joins; later calls fail with an error.
// - stats() is a snapshot, refreshed by the writer after every batch it takes from the queue;
//   stats().counts are Archive::tracked_counts (no table scans after the first).
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <thread>
#include <variant>
#include <vector>

#include "ldrn_server/archive/archive.hpp"

namespace ldrn::server {

struct ArchiveWriterOptions {
  size_t max_queued = 10000;     // items waiting (an epoch is one item; ~4 s of 500 stations at 5 Hz)
  int commit_period_ms = 100;    // a transaction is committed at most this long after its first write
  size_t max_txn_epochs = 5000;  // ... or once it holds this many epochs
};

struct ArchiveWriterStats {
  uint64_t epochs_archived = 0;    // put_epoch returned true (queued or synchronous)
  uint64_t epochs_duplicate = 0;   // put_epoch returned false (already archived)
  uint64_t errors = 0;             // failed queued operations (see take_errors)
  uint64_t commits = 0;
  uint64_t blocked_pushes = 0;     // pushes that found the queue full and waited
  double blocked_s = 0;            // total time they waited
  size_t queued = 0;               // items waiting now
  size_t max_queued_seen = 0;      // high-water mark
  ArchiveCounts counts;
  int64_t size_bytes = 0;          // database + WAL, after the last commit
};

class ArchiveWriter {
 public:
  explicit ArchiveWriter(Archive ar, ArchiveWriterOptions opt = {});
  ArchiveWriter(const ArchiveWriter&) = delete;
  ArchiveWriter& operator=(const ArchiveWriter&) = delete;
  ~ArchiveWriter();  // stop()

  // Queued.
  gnss::Status push_epoch(proto::ObservationMsg m, int64_t recv_wall_ns);
  gnss::Status put_station(const proto::StationInfoMsg& s, int64_t wall_ns);
  gnss::Result<bool> put_bitstream(const proto::BitStreamMsg& m);  // true: queued
  gnss::Result<bool> put_solution(const proto::SolutionMsg& m);    // true: queued
  gnss::Status put_heartbeat(const proto::HeartbeatMsg& m);
  gnss::Status delete_before(int64_t gps_ns_limit);
  // The archive decides as in put_ephemeris; the sets it had not archived yet come back from
  // take_new_ephemerides (the server republishes those). Stations resend their ephemerides all
  // the time: a synchronous put_ephemeris per message would hold the DDS thread.
  gnss::Status push_ephemeris(proto::EphemerisMsg m, int64_t recv_wall_ns);
  std::vector<proto::EphemerisMsg> take_new_ephemerides();

  // Synchronous (after everything queued before).
  gnss::Result<bool> put_epoch(const proto::ObservationMsg& m, int64_t recv_wall_ns);
  gnss::Result<bool> put_ephemeris(const proto::EphemerisMsg& m, int64_t recv_wall_ns);
  gnss::Status commit();
  std::map<std::string, int64_t> latest_epoch_times();  // Archive::latest_epoch_times

  void stop();
  ArchiveWriterStats stats() const;
  // Errors of queued operations since the last call: the first 100 of them, and in *not_kept the
  // number of further ones (all are counted in stats().errors).
  std::vector<gnss::Error> take_errors(uint64_t* not_kept = nullptr);

 private:
  struct EpochItem {
    proto::ObservationMsg m;
    int64_t recv_wall_ns;
  };
  using Task = std::function<gnss::Status(Archive&)>;
  using Item = std::variant<EpochItem, Task>;

  gnss::Status enqueue(Item it);
  template <class R>
  R call(std::function<R(Archive&)> fn);
  void run();
  void fail(const gnss::Error& e);
  void publish();  // writer thread: pending counters and counts into stats_

  // Writer thread only.
  uint64_t archived_ = 0, duplicate_ = 0, commits_ = 0;

  Archive ar_;
  ArchiveWriterOptions opt_;
  mutable std::mutex mu_;
  std::condition_variable cv_work_, cv_room_;
  std::deque<Item> queue_;
  bool stopping_ = false;
  ArchiveWriterStats stats_;  // guarded by mu_
  std::vector<gnss::Error> errors_;
  std::vector<proto::EphemerisMsg> new_eph_;
  uint64_t errors_not_kept_ = 0;
  std::thread thread_;
};

}  // namespace ldrn::server
