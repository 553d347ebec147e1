// ldrn_bench_stations: the "1000 stations on one server" load run (a program, not a test).
//
// N synthetic stations (tests/dds/bench/synthetic_epoch.hpp: 20 GPS satellites x L1 C/A + L2C =
// 40 signals) publish one epoch each at every epoch boundary (rate_hz) over Cyclone DDS on
// loopback, from W observation writers in this process (station s uses writer s % W; W = N gives
// every station its own reliable KEEP_ALL writer, as N station processes would have), through
// the real ldrn_server process (validation, registry, ArchiveWriter into SQLite, assistance
// republish), to R rovers in this process. The server writes each station's assistance epochs in
// its partition "assist/<ID>" (proto/dds.hpp); each rover, as `ldrn_rover live` does, reads the
// partitions of K stations only (rover r: stations (r * N / R + j) mod N, j < K), each rover in a
// participant of its own (the server matches, sends to and is acknowledged by each rover's readers
// as by R rover hosts; all in this one process, so they share its Cyclone domain threads and one
// unicast socket: R processes would cost R times Cyclone's threads on 2 cores). --monitor adds one
// reader of every station ("assist/*", the old all-stations reader), reported beside the rovers.
// Before the measured epochs every station publishes one warm-up epoch (seq 0) and the run waits
// until every rover (and the monitor) matched the server's per-station writers, which the server
// creates on a station's first epoch.
//
// Figures (one line on stdout, `key=value` pairs, and the same as JSON with --json FILE):
//   intended (stations x epochs), published (dds_write succeeded), archived (the server's
//   epochs_archived_this_run), lost = intended + warm-up - archived - rejected (a failed write is
//   lost); per rover: received, missing (per (station, seq) of its K stations: every published
//   epoch must reach it), foreign (epochs of stations it did not subscribe to: 0), latency
//   station -> server -> rover (receipt wall time minus the station's publish_wall_ns, same host
//   clock; the first warmup_s not counted): pooled p50/p99/max over the rovers and the worst
//   rover's p99 (rover_p99_max_ms); rover_missing = the rovers' sum, rover_missing_max the worst
//   rover's; monitor_* the same for --monitor; server_assist_default_copy / _v1_copy: the
//   server's status at the end (false: it wrote no copies, no reader needed them);
//   archive_behind_s: from the last publish until the archive held every published epoch (the
//   server's status polled every 20 ms); writer_max_queued: the archive queue's high-water mark;
//   server CPU (utime + stime of the server process over the publishing window, % of one core)
//   and its peak RSS; the time the server's threads (and this process's) waited on a run queue
//   for a CPU (schedstat: CPU starvation on a loaded machine); this process's CPU; /proc/loadavg at the start and the end; bytes per
//   observation of the archive file after the server stopped.
//
// Bounded: duration_s <= 3600; the run stops by itself after duration_s, the drain waits at most
// drain_timeout_s, and the server gets SIGTERM then SIGKILL. Refuses to start without
// CYCLONEDDS_URI (deploy/dds/loopback.xml pins Cyclone to lo).
#include <CLI/CLI.hpp>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>
#include <vector>

#include "tests/dds/bench/synthetic_epoch.hpp"

// Eigen before httplib.h: <resolv.h> (via httplib) defines a macro _res that Eigen uses as a name.
#include "common/metrics/percentile.hpp"
#include "proto/dds.hpp"

#include <httplib.h>
#include <nlohmann/json.hpp>

extern char** environ;

namespace {

using namespace ldrn;
using namespace ldrn::proto;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

struct Config {
  int stations = 1000;
  double rate_hz = 5;
  int signals = 40;
  double duration_s = 60;
  int writers = 1;
  uint32_t domain = 47;
  std::string server_bin = "build/bin/ldrn_server";
  std::string workdir = "/tmp";
  double warmup_s = 2.0;
  double drain_timeout_s = 60;
  std::string json_out;
  bool keep_archive = false;
  double max_rss_mb = 4000;  // stop publishing when the server or this process grows beyond it
  int rovers = 50;
  int stations_per_rover = 2;
  bool monitor = false;
};

// One rover: a participant, a reader per station partition, what it received.
struct Rover {
  Participant part;
  std::vector<int> stations;
  std::vector<ObservationReaderV2> readers;
  std::vector<double> lat_ms;
  std::vector<std::vector<bool>> got;  // [station j][seq]
  uint64_t received = 0, foreign = 0;
};

// What a reader's samples tell: (station, seq) seen, latencies counted from count_from_ns.
// slot(s): the index of station s in `got`, or -1 (a station this reader did not subscribe to).
template <class Slot>
void take_epochs(ObservationReaderV2& r, int n_epochs, int64_t count_from_ns, const Slot& slot,
                 std::vector<std::vector<bool>>& got, std::vector<double>& lat_ms, uint64_t& received,
                 uint64_t& foreign) {
  r.take(
      [&](Decoded<ObservationMsg>&& d) {
        const int64_t now = wall_now_ns();
        if (!d.ok()) return;
        ++received;
        const int s = std::atoi(d.value->source_id.c_str() + 2);
        const int i = slot(s);
        if (i < 0 || d.value->seq > static_cast<uint32_t>(n_epochs)) return void(++foreign);
        got[static_cast<size_t>(i)][d.value->seq] = true;
        if (d.value->seq > 0 && d.value->publish_wall_ns >= count_from_ns)
          lat_ms.push_back(static_cast<double>(now - d.value->publish_wall_ns) * 1e-6);
      },
      100000);
}
uint64_t missing_of(const std::vector<std::vector<bool>>& got) {  // seq 1..n (0: the warm-up)
  uint64_t m = 0;
  for (const auto& v : got)
    for (size_t k = 1; k < v.size(); ++k) m += !v[k];
  return m;
}

pid_t spawn(const std::vector<std::string>& argv, const std::string& log) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = -1;
  if (posix_spawn(&pid, args[0], &fa, nullptr, args.data(), environ) != 0) pid = -1;
  posix_spawn_file_actions_destroy(&fa);
  return pid;
}

std::string slurp(const std::string& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// utime + stime of a process (s), from /proc/<pid>/stat fields 14 and 15.
double proc_cpu_s(pid_t pid) {
  const std::string s = slurp(fmt::format("/proc/{}/stat", pid));
  const auto rp = s.rfind(')');
  if (rp == std::string::npos) return 0;
  std::istringstream in(s.substr(rp + 2));
  std::string f;
  double ut = 0, st = 0;
  for (int i = 3; i <= 15 && in >> f; ++i) {
    if (i == 14) ut = std::stod(f);
    if (i == 15) st = std::stod(f);
  }
  return (ut + st) / static_cast<double>(sysconf(_SC_CLK_TCK));
}
// Time the process's threads spent running and waiting on a run queue for a CPU (s), summed
// over its threads (/proc/<pid>/task/*/schedstat: run ns, wait ns, timeslices): on a loaded
// machine the wait says how much of the latency is CPU starvation.
std::pair<double, double> proc_sched_s(pid_t pid) {
  double run = 0, wait = 0;
  std::error_code ec;
  for (const auto& t : std::filesystem::directory_iterator(fmt::format("/proc/{}/task", pid), ec)) {
    std::istringstream in(slurp(t.path().string() + "/schedstat"));
    double r = 0, w = 0;
    if (in >> r >> w) run += r * 1e-9, wait += w * 1e-9;
  }
  return {run, wait};
}
double proc_rss_mb(pid_t pid) {
  std::istringstream in(slurp(fmt::format("/proc/{}/status", pid)));
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return 0;
}
double proc_peak_rss_mb(pid_t pid) {
  std::istringstream in(slurp(fmt::format("/proc/{}/status", pid)));
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return 0;
}
double self_cpu_s() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}
std::string loadavg() {
  std::istringstream in(slurp("/proc/loadavg"));
  std::string a, b, c;
  in >> a >> b >> c;
  return a + "/" + b + "/" + c;
}

struct Status {
  uint64_t archived = 0, rejected = 0, queued = 0, max_queued = 0, observations = 0;
  int64_t size_bytes = 0;
  bool default_copy = false, v1_copy = false;
};
std::optional<Status> get_status(httplib::Client& http) {
  auto res = http.Get("/api/status");
  if (!res || res->status != 200) return std::nullopt;
  auto j = nlohmann::json::parse(res->body, nullptr, false);
  if (j.is_discarded()) return std::nullopt;
  Status s;
  s.archived = j["archive"]["epochs_archived_this_run"].get<uint64_t>();
  s.rejected = j["rejected_total"].get<uint64_t>();
  s.queued = j["archive"]["writer_queued"].get<uint64_t>();
  s.max_queued = j["archive"]["writer_max_queued"].get<uint64_t>();
  s.observations = j["archive"]["observations"].get<uint64_t>();
  s.size_bytes = j["archive"]["size_bytes"].get<int64_t>();
  s.default_copy = j.value("assist_default_copy", false);  // (a server older than the partitions: absent)
  s.v1_copy = j.value("assist_v1_copy", false);
  return s;
}

int run(const Config& c) {
  if (!std::getenv("CYCLONEDDS_URI")) {
    fmt::print(stderr, "error: set CYCLONEDDS_URI (e.g. file://$PWD/deploy/dds/loopback.xml): never run Cyclone unpinned\n");
    return 2;
  }
  const std::string db = c.workdir + fmt::format("/ldrn_bench_stations_{}.sqlite", ::getpid());
  const std::string port_file = db + ".port";
  for (const char* ext : {"", "-wal", "-shm", ".port"}) std::filesystem::remove(db + ext);
  const std::string load_start = loadavg();
  const pid_t srv = spawn({c.server_bin, "--domain", std::to_string(c.domain), "--archive", db, "--http-port", "0",
                           "--port-file", port_file, "--quiet"},
                          db + ".log");
  if (srv <= 0) return fmt::print(stderr, "error: cannot start {}\n", c.server_bin), 2;
  double server_peak_rss_mb = 0;
  auto stop_server = [&] {
    server_peak_rss_mb = proc_peak_rss_mb(srv);
    ::kill(srv, SIGTERM);
    int st = 0;
    for (int i = 0; i < 300 && ::waitpid(srv, &st, WNOHANG) == 0; ++i) std::this_thread::sleep_for(100ms);
    if (::waitpid(srv, &st, WNOHANG) == 0) {
      ::kill(srv, SIGKILL);
      ::waitpid(srv, &st, 0);
    }
  };
  auto fail = [&](const std::string& e) {
    stop_server();
    fmt::print(stderr, "error: {}\n", e);
    return 1;
  };
  auto p = Participant::create(c.domain);
  if (!p) return fail(p.error().message());
  auto info = MsgWriter<StationInfoMsg>::create(*p, topics::kStationInfo, QosProfile::kState);
  // As the product's nodes: stations write v2; each rover reads v2 in its stations' partitions
  // (ldrn_rover live once it saw the server's first v2 epoch there: its v1 reader is closed).
  std::vector<ObservationWriterV2> obs;
  for (int w = 0; w < std::max(1, c.writers); ++w) {
    auto ow = ObservationWriterV2::create(*p, topics::kObservationV2, QosProfile::kArchive);
    if (!ow) return fail(ow.error().message());
    obs.push_back(std::move(*ow));
  }
  if (!info) return fail("DDS setup failed");
  for (auto& ow : obs)
    if (ow.wait_matched(1, 30s) < 1) return fail("the server did not match an observation writer within 30 s");
  const int n_epochs = static_cast<int>(c.duration_s * c.rate_hz);
  const size_t n_seq = static_cast<size_t>(n_epochs) + 1;  // seq 0: the warm-up epoch
  // The rovers and the monitor.
  std::vector<Rover> rovers;
  for (int r = 0; r < c.rovers; ++r) {
    auto rp = Participant::create(c.domain);
    if (!rp) return fail(rp.error().message());
    Rover rv{std::move(*rp), {}, {}, {}, {}, 0, 0};
    for (int j = 0; j < std::min(c.stations_per_rover, c.stations); ++j) {
      const int s = static_cast<int>((static_cast<int64_t>(r) * c.stations / c.rovers + j) % c.stations);
      auto rd = ObservationReaderV2::create(rv.part, topics::kAssistObservationV2, QosProfile::kAssist,
                                            {partitions::assist(fmt::format("st{:04d}", s))});
      if (!rd) return fail(rd.error().message());
      rv.stations.push_back(s);
      rv.readers.push_back(std::move(*rd));
      rv.got.emplace_back(n_seq);
    }
    rv.lat_ms.reserve(rv.stations.size() * n_seq);
    rovers.push_back(std::move(rv));
  }
  std::optional<Participant> mon_part;
  std::optional<ObservationReaderV2> monitor;
  std::vector<double> mon_lat_ms;
  std::vector<std::vector<bool>> mon_got;
  uint64_t mon_received = 0, mon_foreign = 0;
  if (c.monitor) {
    auto mp = Participant::create(c.domain);
    if (!mp) return fail(mp.error().message());
    mon_part = std::move(*mp);
    auto mr = ObservationReaderV2::create(*mon_part, topics::kAssistObservationV2, QosProfile::kAssist,
                                          {partitions::kAllAssist});
    if (!mr) return fail(mr.error().message());
    monitor = std::move(*mr);
    mon_got.assign(static_cast<size_t>(c.stations), std::vector<bool>(n_seq));
    mon_lat_ms.reserve(static_cast<size_t>(c.stations) * n_seq);
  }
  for (int s = 0; s < c.stations; ++s) {
    StationInfoMsg si;
    si.station_id = fmt::format("st{:04d}", s);
    si.arp_ecef_m = {-3817680.0 + 10.0 * s, 3562839.0, 3650159.0};
    (void)info->write(si);
  }
  std::this_thread::sleep_for(2s);
  int port = 0;
  for (int i = 0; i < 100 && port == 0; ++i, std::this_thread::sleep_for(100ms)) port = std::atoi(slurp(port_file).c_str());
  if (port == 0) return fail("no HTTP port from the server");
  httplib::Client http("127.0.0.1", port);

  // The warm-up epoch (seq 0) of every station: the server creates its per-station writers, the
  // rovers' and the monitor's readers match them (a server older than the partitions writes in the
  // default partition only: nothing matches, the run goes on after 30 s and the rovers miss all).
  const gnss::GpsTime g0 = gnss::GpsTime::from_week_tow(2320, 100000.0);
  uint64_t warm_published = 0;
  for (int s = 0; s < c.stations; ++s) {
    auto m = bench::synthetic_epoch(s, 0, g0, c.signals);
    m.publish_wall_ns = wall_now_ns();
    warm_published += obs[static_cast<size_t>(s) % obs.size()].write(m).ok();
  }
  const auto all_matched = [&] {
    for (const auto& rv : rovers)
      for (const auto& rd : rv.readers)
        if (rd.matched() < 1) return false;
    return !monitor || monitor->matched() >= c.stations;
  };
  const auto match_t0 = Clock::now();
  while (!all_matched() && Clock::now() - match_t0 < 30s) std::this_thread::sleep_for(50ms);
  const double match_wait_s = std::chrono::duration<double>(Clock::now() - match_t0).count();
  std::this_thread::sleep_for(500ms);

  // Receivers: the rovers polled every millisecond in one thread, the monitor in another.
  std::atomic<bool> done{false};
  std::atomic<int64_t> count_from_ns{0};
  std::thread rx([&] {
    while (!done.load()) {
      const int64_t from = count_from_ns.load();
      for (auto& rv : rovers)
        for (auto& rd : rv.readers)
          take_epochs(rd, n_epochs, from,
                      [&](int s) {
                        for (size_t j = 0; j < rv.stations.size(); ++j)
                          if (rv.stations[j] == s) return static_cast<int>(j);
                        return -1;
                      },
                      rv.got, rv.lat_ms, rv.received, rv.foreign);
      std::this_thread::sleep_for(1ms);
    }
  });
  std::thread mrx([&] {
    if (!monitor) return;
    auto ws = WaitSet::create(*mon_part);
    if (!ws || !ws->attach(monitor->handle())) return;
    while (!done.load()) {
      ws->wait(10ms);
      take_epochs(*monitor, n_epochs, count_from_ns.load(), [&](int s) { return s >= 0 && s < c.stations ? s : -1; },
                  mon_got, mon_lat_ms, mon_received, mon_foreign);
    }
  });
  // Archive queue sampled once a second while publishing.
  uint64_t writer_max_queued = 0;
  std::atomic<bool> memory_abort{false};
  std::thread mon([&] {
    httplib::Client h("127.0.0.1", port);
    while (!done.load()) {
      if (auto s = get_status(h)) writer_max_queued = std::max(writer_max_queued, s->max_queued);
      // Unacknowledged samples pile up in the writers' histories when the server falls behind:
      // a bounded run stops publishing before it takes the machine's memory.
      if (proc_rss_mb(srv) > c.max_rss_mb || proc_rss_mb(::getpid()) > c.max_rss_mb) memory_abort = true;
      for (int i = 0; i < 10 && !done.load(); ++i) std::this_thread::sleep_for(100ms);
    }
  });

  uint64_t published = 0, write_errors = 0;
  const double srv_cpu0 = proc_cpu_s(srv), self_cpu0 = self_cpu_s();
  const auto sched0 = proc_sched_s(srv), self_sched0 = proc_sched_s(::getpid());
  const auto t0 = Clock::now();
  count_from_ns = wall_now_ns() + static_cast<int64_t>(c.warmup_s * 1e9);
  double late_max_s = 0;  // how late the generator started an epoch (it must keep pace)
  int epochs_sent = 0;
  for (int k = 0; k < n_epochs && !memory_abort.load(); ++k, ++epochs_sent) {
    const auto due = t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(k / c.rate_hz));
    std::this_thread::sleep_until(due);
    late_max_s = std::max(late_max_s, std::chrono::duration<double>(Clock::now() - due).count());
    const gnss::GpsTime t = g0 + (k + 1) / c.rate_hz;
    for (int s = 0; s < c.stations; ++s) {
      auto m = bench::synthetic_epoch(s, static_cast<uint32_t>(k + 1), t, c.signals);
      m.publish_wall_ns = wall_now_ns();
      if (obs[static_cast<size_t>(s) % obs.size()].write(m)) ++published;
      else ++write_errors;
    }
  }
  const auto t_end = Clock::now();
  const double elapsed_s = std::chrono::duration<double>(t_end - t0).count();
  const double srv_cpu = proc_cpu_s(srv) - srv_cpu0, self_cpu = self_cpu_s() - self_cpu0;
  const auto sched1 = proc_sched_s(srv), self_sched1 = proc_sched_s(::getpid());
  (void)epochs_sent;
  // Drain: until the archive holds every published epoch.
  Status last;
  double behind_s = -1;
  while (std::chrono::duration<double>(Clock::now() - t_end).count() < c.drain_timeout_s) {
    if (auto s = get_status(http)) {
      last = *s;
      if (s->archived + s->rejected >= published + warm_published) {
        behind_s = std::chrono::duration<double>(Clock::now() - t_end).count();
        break;
      }
    }
    std::this_thread::sleep_for(20ms);
  }
  std::this_thread::sleep_for(1s);  // the last assistance samples
  const double srv_cpu_all = proc_cpu_s(srv) - srv_cpu0;  // publishing window + drain
  done = true;
  rx.join();
  mrx.join();
  mon.join();
  const auto end_status = get_status(http);
  const std::string load_end = loadavg();
  stop_server();
  const auto pct = [](const std::vector<double>& v, double q) { return metrics::percentile_linear(v, q).value_or(0); };
  const auto max_of = [](const std::vector<double>& v) { return v.empty() ? 0 : *std::max_element(v.begin(), v.end()); };
  std::vector<double> lat_ms;
  uint64_t missing = 0, missing_max = 0, received = 0, foreign = 0;
  int rovers_missing = 0;
  double p99_max = 0;
  for (const auto& rv : rovers) {
    const uint64_t m = missing_of(rv.got);
    missing += m, missing_max = std::max(missing_max, m), rovers_missing += m > 0;
    received += rv.received, foreign += rv.foreign;
    p99_max = std::max(p99_max, pct(rv.lat_ms, 99));
    lat_ms.insert(lat_ms.end(), rv.lat_ms.begin(), rv.lat_ms.end());
  }
  const double p50 = pct(lat_ms, 50), p99 = pct(lat_ms, 99), mx = max_of(lat_ms);
  std::error_code ec;
  const auto file_bytes = static_cast<double>(std::filesystem::file_size(db, ec));
  // Lost: every epoch the stations were to send and the archive does not hold (a dds_write that
  // failed counts: the station could not send it).
  const int64_t intended = static_cast<int64_t>(c.stations) * n_epochs;
  const int64_t lost = intended + c.stations - static_cast<int64_t>(last.archived + last.rejected);
  nlohmann::json j{{"stations", c.stations},
                   {"rate_hz", c.rate_hz},
                   {"signals", c.signals},
                   {"duration_s", c.duration_s},
                   {"writers", obs.size()},
                   {"elapsed_s", elapsed_s},
                   {"generator_late_max_s", late_max_s},
                   {"intended", intended},
                   {"published", published},
                   {"write_errors", write_errors},
                   {"archived", last.archived},
                   {"rejected", last.rejected},
                   {"lost", lost},
                   {"rovers", rovers.size()},
                   {"stations_per_rover", c.stations_per_rover},
                   {"match_wait_s", match_wait_s},
                   {"rover_received", received},
                   {"rover_missing", missing},
                   {"rover_missing_max", missing_max},
                   {"rovers_with_missing", rovers_missing},
                   {"rover_foreign", foreign},
                   {"latency_p50_ms", p50},
                   {"latency_p99_ms", p99},
                   {"latency_max_ms", mx},
                   {"rover_p99_max_ms", p99_max},
                   {"monitor", c.monitor},
                   {"monitor_received", mon_received},
                   {"monitor_missing", c.monitor ? missing_of(mon_got) : 0},
                   {"monitor_latency_p50_ms", pct(mon_lat_ms, 50)},
                   {"monitor_latency_p99_ms", pct(mon_lat_ms, 99)},
                   {"monitor_latency_max_ms", max_of(mon_lat_ms)},
                   {"server_assist_default_copy", end_status && end_status->default_copy},
                   {"server_assist_v1_copy", end_status && end_status->v1_copy},
                   {"archive_behind_s", behind_s},
                   {"writer_max_queued", writer_max_queued},
                   {"server_cpu_pct_of_one_core", 100.0 * srv_cpu / elapsed_s},
                   {"server_cpu_us_per_epoch", 1e6 * srv_cpu_all / static_cast<double>(std::max<uint64_t>(last.archived, 1))},
                   {"aborted_memory", memory_abort.load()},
                   {"server_peak_rss_mb", server_peak_rss_mb},
                   {"server_runqueue_wait_s", sched1.second - sched0.second},
                   {"server_run_s", sched1.first - sched0.first},
                   {"generator_runqueue_wait_s", self_sched1.second - self_sched0.second},
                   {"generator_cpu_pct_of_one_core", 100.0 * self_cpu / elapsed_s},
                   {"loadavg_start", load_start},
                   {"loadavg_end", load_end},
                   {"archive_mb", file_bytes / 1e6},
                   {"archive_bytes_per_obs", last.observations ? file_bytes / static_cast<double>(last.observations) : 0.0}};
  std::string line;
  for (auto it = j.begin(); it != j.end(); ++it) {
    std::string v = it.value().is_string() ? it.value().get<std::string>()
                    : it.value().is_number_float() ? fmt::format("{:.3g}", it.value().get<double>())
                                                   : it.value().dump();
    line += (line.empty() ? "" : " ") + it.key() + "=" + v;
  }
  fmt::print("stations: {}\n", line);
  if (!c.json_out.empty()) std::ofstream(c.json_out) << j.dump(2) << "\n";
  if (!c.keep_archive)
    for (const char* ext : {"", "-wal", "-shm", ".port"}) std::filesystem::remove(db + ext);
  // The pass criteria are the rovers'; the monitor's figures are beside them.
  return (c.rovers > 0 && lost == 0 && missing == 0 && foreign == 0 && behind_s >= 0 && behind_s <= 1.0 && p99 <= 100.0) ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ldrn_bench_stations: N stations x rate x signals over DDS (loopback) through ldrn_server"};
  Config c;
  app.add_option("--stations", c.stations, "stations")->check(CLI::Range(1, 5000));
  app.add_option("--rate-hz", c.rate_hz, "epochs per second per station")->check(CLI::Range(0.1, 20.0));
  app.add_option("--signals", c.signals, "signals per epoch (2 per GPS satellite, <= 64)")->check(CLI::Range(2, 64));
  app.add_option("--duration-s", c.duration_s, "publishing time")->check(CLI::Range(1.0, 3600.0));
  app.add_option("--writers", c.writers, "observation writers (stations spread over them)")->check(CLI::Range(1, 5000));
  app.add_option("--domain", c.domain, "DDS domain id")->check(CLI::Range(0, 230));
  app.add_option("--server", c.server_bin, "ldrn_server binary")->check(CLI::ExistingFile);
  app.add_option("--workdir", c.workdir, "directory of the archive file");
  app.add_option("--warmup-s", c.warmup_s, "latencies of the first seconds not counted");
  app.add_option("--drain-timeout-s", c.drain_timeout_s, "longest wait for the archive after the run")
      ->check(CLI::Range(1.0, 600.0));
  app.add_option("--json", c.json_out, "also write the figures as JSON here");
  app.add_flag("--keep-archive", c.keep_archive, "keep the archive file");
  app.add_option("--max-rss-mb", c.max_rss_mb, "stop publishing when the server or this process exceeds it")
      ->check(CLI::Range(100.0, 16000.0));
  app.add_option("--rovers", c.rovers, "rovers, each its own participant")->check(CLI::Range(0, 1000));
  app.add_option("--stations-per-rover", c.stations_per_rover, "station partitions each rover reads")
      ->check(CLI::Range(1, 16));
  app.add_flag("--monitor", c.monitor, "also one reader of every station (partition assist/*), reported apart");
  CLI11_PARSE(app, argc, argv);
  return run(c);
}
