#include "ldrn_server/archive/archive_writer.hpp"

#include <pthread.h>

#include <chrono>
#include <future>

namespace ldrn::server {

namespace {
using Clock = std::chrono::steady_clock;
constexpr size_t kMaxKeptErrors = 100;
const gnss::Error kStopped{"archive writer", "stopped (the archive is closed)"};
}  // namespace

ArchiveWriter::ArchiveWriter(Archive ar, ArchiveWriterOptions opt) : ar_(std::move(ar)), opt_(opt) {
  if (opt_.max_queued == 0) opt_.max_queued = 1;
  if (opt_.max_txn_epochs == 0) opt_.max_txn_epochs = 1;
  thread_ = std::thread([this] { run(); });
}

ArchiveWriter::~ArchiveWriter() { stop(); }

void ArchiveWriter::stop() {
  {
    std::lock_guard<std::mutex> l(mu_);
    stopping_ = true;
  }
  cv_work_.notify_all();
  if (thread_.joinable()) thread_.join();
}

gnss::Status ArchiveWriter::enqueue(Item it) {
  std::unique_lock<std::mutex> l(mu_);
  if (stopping_) return kStopped;
  if (queue_.size() >= opt_.max_queued) {
    const auto t0 = Clock::now();
    ++stats_.blocked_pushes;
    cv_room_.wait(l, [&] { return queue_.size() < opt_.max_queued || stopping_; });
    stats_.blocked_s += std::chrono::duration<double>(Clock::now() - t0).count();
    if (stopping_) return kStopped;
  }
  queue_.push_back(std::move(it));
  stats_.queued = queue_.size();
  if (queue_.size() > stats_.max_queued_seen) stats_.max_queued_seen = queue_.size();
  // The writer takes the whole queue at once: only the first item after it did needs a wake-up
  // (a futex wake and a context switch per epoch cost more than the insert at 5000 epochs/s).
  const bool first = queue_.size() == 1;
  l.unlock();
  if (first) cv_work_.notify_one();
  return {};
}

template <class R>
R ArchiveWriter::call(std::function<R(Archive&)> fn) {
  auto p = std::make_shared<std::promise<R>>();
  auto f = p->get_future();
  auto st = enqueue(Task([this, p, fn = std::move(fn)](Archive& a) {
    R r = fn(a);
    publish();  // the caller sees the stats with its call's effect
    p->set_value(std::move(r));
    return gnss::Status{};
  }));
  if (!st) return st.error();
  return f.get();
}

gnss::Status ArchiveWriter::push_epoch(proto::ObservationMsg m, int64_t recv_wall_ns) {
  return enqueue(EpochItem{std::move(m), recv_wall_ns});
}

gnss::Status ArchiveWriter::put_station(const proto::StationInfoMsg& s, int64_t wall_ns) {
  return enqueue(Task([s, wall_ns](Archive& a) { return a.put_station(s, wall_ns); }));
}

gnss::Result<bool> ArchiveWriter::put_bitstream(const proto::BitStreamMsg& m) {
  auto st = enqueue(Task([m](Archive& a) {
    auto r = a.put_bitstream(m);
    return r ? gnss::Status{} : gnss::Status{r.error()};
  }));
  if (!st) return st.error();
  return true;
}

gnss::Result<bool> ArchiveWriter::put_solution(const proto::SolutionMsg& m) {
  auto st = enqueue(Task([m](Archive& a) {
    auto r = a.put_solution(m);
    return r ? gnss::Status{} : gnss::Status{r.error()};
  }));
  if (!st) return st.error();
  return true;
}

gnss::Status ArchiveWriter::put_heartbeat(const proto::HeartbeatMsg& m) {
  return enqueue(Task([m](Archive& a) { return a.put_heartbeat(m); }));
}

gnss::Status ArchiveWriter::delete_before(int64_t lim) {
  return enqueue(Task([lim](Archive& a) {
    auto r = a.delete_before(lim);
    return r ? gnss::Status{} : gnss::Status{r.error()};
  }));
}

gnss::Status ArchiveWriter::push_ephemeris(proto::EphemerisMsg m, int64_t recv_wall_ns) {
  return enqueue(Task([this, m = std::move(m), recv_wall_ns](Archive& a) {
    auto r = a.put_ephemeris(m, recv_wall_ns);
    if (!r) return gnss::Status{r.error()};
    if (*r) {
      std::lock_guard<std::mutex> l(mu_);
      new_eph_.push_back(m);
    }
    return gnss::Status{};
  }));
}

std::vector<proto::EphemerisMsg> ArchiveWriter::take_new_ephemerides() {
  std::lock_guard<std::mutex> l(mu_);
  return std::exchange(new_eph_, {});
}

gnss::Result<bool> ArchiveWriter::put_epoch(const proto::ObservationMsg& m, int64_t recv_wall_ns) {
  return call<gnss::Result<bool>>([this, &m, recv_wall_ns](Archive& a) {
    auto r = a.put_epoch(m, recv_wall_ns);
    if (r) ++(*r ? archived_ : duplicate_);
    return r;
  });
}

gnss::Result<bool> ArchiveWriter::put_ephemeris(const proto::EphemerisMsg& m, int64_t recv_wall_ns) {
  return call<gnss::Result<bool>>([&m, recv_wall_ns](Archive& a) { return a.put_ephemeris(m, recv_wall_ns); });
}

gnss::Status ArchiveWriter::commit() {
  auto r = call<gnss::Result<bool>>([](Archive& a) -> gnss::Result<bool> {
    auto s = a.commit();
    if (!s) return s.error();
    return true;
  });
  if (!r) return r.error();
  return {};
}

std::map<std::string, int64_t> ArchiveWriter::latest_epoch_times() {
  auto r = call<gnss::Result<std::map<std::string, int64_t>>>(
      [](Archive& a) -> gnss::Result<std::map<std::string, int64_t>> { return a.latest_epoch_times(); });
  return r ? std::move(*r) : std::map<std::string, int64_t>{};
}

ArchiveWriterStats ArchiveWriter::stats() const {
  std::lock_guard<std::mutex> l(mu_);
  return stats_;
}

std::vector<gnss::Error> ArchiveWriter::take_errors(uint64_t* not_kept) {
  std::lock_guard<std::mutex> l(mu_);
  const uint64_t n = std::exchange(errors_not_kept_, 0);
  if (not_kept) *not_kept = n;
  return std::exchange(errors_, {});
}

void ArchiveWriter::publish() {
  const auto c = ar_.tracked_counts();
  const auto sz = commits_ ? ar_.size_bytes() : int64_t{-1};
  std::lock_guard<std::mutex> l(mu_);
  stats_.epochs_archived += std::exchange(archived_, 0);
  stats_.epochs_duplicate += std::exchange(duplicate_, 0);
  stats_.commits += std::exchange(commits_, 0);
  stats_.counts = c;
  if (sz >= 0) stats_.size_bytes = sz;
}

void ArchiveWriter::fail(const gnss::Error& e) {
  std::lock_guard<std::mutex> l(mu_);
  ++stats_.errors;
  if (errors_.size() < kMaxKeptErrors) errors_.push_back(e);
  else ++errors_not_kept_;
}

// The writer thread: takes everything queued at once, writes it, commits when due.
void ArchiveWriter::run() {
  pthread_setname_np(pthread_self(), "ldrn_archive");  // visible in top -H, /proc/<pid>/task
  const auto period = std::chrono::milliseconds(std::max(1, opt_.commit_period_ms));
  bool in_txn = false;
  size_t txn_epochs = 0;
  Clock::time_point txn_start{};
  auto do_commit = [&] {
    if (auto s = ar_.commit(); !s) fail(s.error());
    ++commits_;
    in_txn = false;
    txn_epochs = 0;
  };
  {
    const auto c = ar_.tracked_counts();  // the first count scans the tables: off the DDS thread
    const auto sz = ar_.size_bytes();
    std::lock_guard<std::mutex> l(mu_);
    stats_.counts = c;
    stats_.size_bytes = sz;
  }
  std::deque<Item> batch;
  for (;;) {
    bool stop_now = false;
    {
      std::unique_lock<std::mutex> l(mu_);
      auto ready = [&] { return !queue_.empty() || stopping_; };
      if (in_txn) cv_work_.wait_until(l, txn_start + period, ready);
      else cv_work_.wait(l, ready);
      batch.swap(queue_);
      stats_.queued = 0;
      stop_now = stopping_ && batch.empty();
    }
    cv_room_.notify_all();
    for (auto& it : batch) {
      if (!in_txn) in_txn = true, txn_start = Clock::now();
      if (auto* e = std::get_if<EpochItem>(&it)) {
        auto r = ar_.put_epoch(e->m, e->recv_wall_ns);
        if (!r) fail(r.error());
        else ++(*r ? archived_ : duplicate_);
        if (++txn_epochs >= opt_.max_txn_epochs || (txn_epochs % 64 == 0 && Clock::now() - txn_start >= period))
          do_commit();
      } else if (auto s = std::get<Task>(it)(ar_); !s) {
        fail(s.error());
      }
    }
    batch.clear();
    if (in_txn && (stop_now || Clock::now() - txn_start >= period)) do_commit();
    publish();
    if (stop_now) break;
  }
  cv_room_.notify_all();
}

}  // namespace ldrn::server
