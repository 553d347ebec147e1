#include "tests/dds/bench/bench_common.hpp"

#include "tests/dds/bench/synthetic_epoch.hpp"

// Eigen before httplib.h: <resolv.h> (via httplib) defines a macro _res that Eigen uses as a name.
#include "common/metrics/percentile.hpp"
#include "proto/dds.hpp"

#include <dds/security/dds_security_api_defs.h>
#include <sys/resource.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <httplib.h>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

extern char** environ;

namespace ldrn::bench {

namespace {

using namespace proto;
using namespace std::chrono_literals;

pid_t spawn(const std::vector<std::string>& argv, const std::string& log, const std::vector<std::string>& env) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  std::vector<char*> envp;
  for (const auto& e : env) envp.push_back(const_cast<char*>(e.c_str()));
  envp.push_back(nullptr);
  pid_t pid = -1;
  if (posix_spawn(&pid, args[0], &fa, nullptr, args.data(), envp.data()) != 0) pid = -1;
  posix_spawn_file_actions_destroy(&fa);
  return pid;
}

std::string slurp(const std::string& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

ObservationMsg make_epoch(int station, uint32_t seq, const gnss::GpsTime& t, int signals) {
  return synthetic_epoch(station, seq, t, signals);
}

std::string station_id(int s) { return fmt::format("st{:04d}", s); }

// CPU time (user + system) of a process from /proc/PID/stat (fields 14, 15), s.
double proc_cpu_s(pid_t pid) {
  const std::string st = slurp(fmt::format("/proc/{}/stat", pid));
  const auto rp = st.rfind(')');
  if (rp == std::string::npos) return 0;
  std::istringstream in(st.substr(rp + 2));
  std::vector<std::string> f;
  for (std::string x; in >> x;) f.push_back(x);
  if (f.size() < 13) return 0;  // f[0] is field 3 (state)
  return static_cast<double>(std::stoll(f[11]) + std::stoll(f[12])) / static_cast<double>(::sysconf(_SC_CLK_TCK));
}

// Peak resident set of a process (VmHWM of /proc/PID/status), MB.
double proc_hwm_mb(pid_t pid) {
  std::istringstream in(slurp(fmt::format("/proc/{}/status", pid)));
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return 0;
}

// DDS Security properties of the identity `node` of a make-pki.sh directory (what secure.xml
// gives a process, here per participant).
QosPtr security_qos(const std::string& pki, const std::string& node) {
  QosPtr q(dds_create_qos());
  auto file = [&](const std::string& f) { return "file:" + pki + "/" + f; };
  const std::pair<const char*, std::string> props[] = {
      {DDS_SEC_PROP_AUTH_LIBRARY_PATH, "dds_security_auth"},
      {DDS_SEC_PROP_AUTH_LIBRARY_INIT, "init_authentication"},
      {DDS_SEC_PROP_AUTH_LIBRARY_FINALIZE, "finalize_authentication"},
      {DDS_SEC_PROP_AUTH_IDENTITY_CA, file("identity_ca.pem")},
      {DDS_SEC_PROP_AUTH_IDENTITY_CERT, file(node + ".pem")},
      {DDS_SEC_PROP_AUTH_PRIV_KEY, file(node + ".key")},
      {ORG_ECLIPSE_CYCLONEDDS_SEC_AUTH_CRL, file("crl.pem")},
      {DDS_SEC_PROP_ACCESS_LIBRARY_PATH, "dds_security_ac"},
      {DDS_SEC_PROP_ACCESS_LIBRARY_INIT, "init_access_control"},
      {DDS_SEC_PROP_ACCESS_LIBRARY_FINALIZE, "finalize_access_control"},
      {DDS_SEC_PROP_ACCESS_PERMISSIONS_CA, file("permissions_ca.pem")},
      {DDS_SEC_PROP_ACCESS_GOVERNANCE, file("governance.p7s")},
      {DDS_SEC_PROP_ACCESS_PERMISSIONS, file("permissions_" + node + ".p7s")},
      {DDS_SEC_PROP_CRYPTO_LIBRARY_PATH, "dds_security_crypto"},
      {DDS_SEC_PROP_CRYPTO_LIBRARY_INIT, "init_crypto"},
      {DDS_SEC_PROP_CRYPTO_LIBRARY_FINALIZE, "finalize_crypto"}};
  for (const auto& [k, v] : props) dds_qset_prop(q.get(), k, v.c_str());
  return q;
}

// The environment of the server process: ours, secured as node "server" when pki is set.
std::vector<std::string> server_env(const BenchConfig& c) {
  std::vector<std::string> env;
  for (char** e = environ; *e; ++e) {
    const std::string kv = *e;
    if (!c.pki.empty() && (kv.rfind("CYCLONEDDS_URI=", 0) == 0 || kv.rfind("LDRN_PKI=", 0) == 0 || kv.rfind("LDRN_NODE=", 0) == 0))
      continue;
    env.push_back(kv);
  }
  if (!c.pki.empty()) {
    const char* uri = std::getenv("CYCLONEDDS_URI");
    env.push_back(fmt::format("CYCLONEDDS_URI={},file://{}", uri ? uri : "",
                              std::filesystem::absolute(c.secure_xml).string()));
    env.push_back("LDRN_PKI=" + std::filesystem::absolute(c.pki).string());
    env.push_back("LDRN_NODE=server");
  }
  return env;
}

// A station with a participant of its own (StationLayout::kParticipantPerStation).
struct OwnStation {
  Participant p;
  MsgWriter<StationInfoMsg> info;
  ObservationWriterV2 obs;
};

}  // namespace

BenchResult run_bench(const BenchConfig& c) {
  BenchResult r;
  const std::string db = c.workdir + fmt::format("/ldrn_bench_{}_{}.sqlite", ::getpid(), c.stations);
  const std::string port_file = db + ".port";
  for (const char* ext : {"", "-wal", "-shm", ".port"}) std::filesystem::remove(db + ext);
  const pid_t srv = spawn({c.server_bin, "--domain", std::to_string(c.domain), "--archive", db, "--http-port", "0",
                           "--port-file", port_file, "--quiet"},
                          db + ".log", server_env(c));
  if (srv <= 0) {
    r.error = "cannot start " + c.server_bin;
    return r;
  }
  auto stop_server = [&] {
    ::kill(srv, SIGTERM);
    int st = 0;
    for (int i = 0; i < 100 && ::waitpid(srv, &st, WNOHANG) == 0; ++i) std::this_thread::sleep_for(100ms);
    if (::waitpid(srv, &st, WNOHANG) == 0) {
      ::kill(srv, SIGKILL);
      ::waitpid(srv, &st, 0);
    }
  };
  if (!c.pki.empty() && c.layout != StationLayout::kParticipantPerStation) {
    r.error = "--pki needs the participant-per-station layout";
    stop_server();
    return r;
  }
  const auto t_disc = std::chrono::steady_clock::now();
  const double srv_cpu0 = proc_cpu_s(srv);
  // Secured, every participant of this process is the node "bench" (make-pki.sh --bench): Cyclone
  // 0.10's access control holds one permissions document per process.
  auto p = c.pki.empty() ? Participant::create(c.domain) : Participant::create(c.domain, security_qos(c.pki, "bench").get());
  if (!p) {
    r.error = p.error().message();
    stop_server();
    return r;
  }
  // kOneParticipant: the writers of every station on p.
  std::optional<MsgWriter<StationInfoMsg>> info;
  std::optional<ObservationWriterV2> obs;  // v2, as ldrn_station
  std::vector<OwnStation> own;  // kParticipantPerStation
  const Partitions assist_parts = c.assist_default_partition ? Partitions{} : Partitions{partitions::kAllAssist};
  auto assist = ObservationReaderV2::create(*p, topics::kAssistObservationV2, QosProfile::kAssist, assist_parts);
  auto ws = WaitSet::create(*p);
  if (!assist || !ws) {
    r.error = "DDS setup failed: " + (!assist ? assist.error().message() : ws.error().message());
    stop_server();
    return r;
  }
  if (c.layout == StationLayout::kOneParticipant) {
    auto i = MsgWriter<StationInfoMsg>::create(*p, topics::kStationInfo, QosProfile::kState);
    auto o = ObservationWriterV2::create(*p, topics::kObservationV2, QosProfile::kArchive);
    if (!i || !o) {
      r.error = "DDS setup failed (station writers)";
      stop_server();
      return r;
    }
    info.emplace(std::move(*i));
    obs.emplace(std::move(*o));
  } else {
    own.reserve(static_cast<size_t>(c.stations));
    for (int s = 0; s < c.stations; ++s) {
      const std::string id = station_id(s);
      auto sp = c.pki.empty() ? Participant::create(c.domain)
                              : Participant::create(c.domain, security_qos(c.pki, "bench").get());
      if (!sp) {
        r.error = id + ": " + sp.error().message();
        stop_server();
        return r;
      }
      const Partitions part{partitions::station(id)};
      auto i = MsgWriter<StationInfoMsg>::create(*sp, topics::kStationInfo, QosProfile::kState, part);
      auto o = ObservationWriterV2::create(*sp, topics::kObservationV2, QosProfile::kArchive, part);
      if (!i || !o) {
        r.error = id + ": " + (!i ? i.error().message() : o.error().message());
        stop_server();
        return r;
      }
      own.push_back(OwnStation{std::move(*sp), std::move(*i), std::move(*o)});
    }
  }
  // Discovery: every station's observation writer matched by the server, and (default partition)
  // the server's assistance writer matched by our reader. The per-station assistance writers
  // exist only once the server has the stations' StationInfo: waited for below.
  auto all_matched = [&] {
    if (c.assist_default_partition && assist->matched() < 1) return false;
    if (obs) return obs->matched() >= 1;
    for (const auto& st : own)
      if (st.obs.matched() < 1) return false;
    return true;
  };
  const auto disc_deadline = t_disc + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                          std::chrono::duration<double>(c.discovery_timeout_s));
  while (!all_matched() && std::chrono::steady_clock::now() < disc_deadline) std::this_thread::sleep_for(5ms);
  r.discovery_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_disc).count();
  r.server_cpu_discovery_s = proc_cpu_s(srv) - srv_cpu0;
  if (!all_matched()) {
    size_t n = 0;
    for (const auto& st : own) n += st.obs.matched() >= 1;
    r.error = fmt::format("discovery incomplete after {:.0f} s: {} of {} station writers matched, assistance {}",
                          r.discovery_s, obs ? static_cast<size_t>(obs->matched() >= 1) : n,
                          obs ? 1 : own.size(), assist->matched());
    stop_server();
    return r;
  }
  ws->attach(assist->handle());
  // The server's assistance writer must have matched our reader before timing starts.
  std::this_thread::sleep_for(500ms);
  for (int s = 0; s < c.stations; ++s) {
    StationInfoMsg si;
    si.station_id = station_id(s);
    si.arp_ecef_m = {-3817680.0 + 10.0 * s, 3562839.0, 3650159.0};
    (void)(obs ? info->write(si) : own[static_cast<size_t>(s)].info.write(si));
  }
  std::this_thread::sleep_for(1s);
  const int assist_writers = c.assist_default_partition ? 1 : c.stations;
  while (assist->matched() < assist_writers && std::chrono::steady_clock::now() < disc_deadline)
    std::this_thread::sleep_for(5ms);
  if (assist->matched() < assist_writers) {
    r.error = fmt::format("discovery incomplete: {} of {} assistance writers matched the rover reader",
                          assist->matched(), assist_writers);
    stop_server();
    return r;
  }
  const double srv_cpu1 = proc_cpu_s(srv);

  std::atomic<bool> done{false};
  std::atomic<int64_t> t_count_from_ns{0};
  std::vector<double> lat_ms;
  std::mutex mu;
  uint64_t received = 0;
  std::thread rx([&] {
    while (!done.load()) {
      ws->wait(10ms);
      assist->take(
          [&](Decoded<ObservationMsg>&& d) {
            const int64_t now = wall_now_ns();
            if (!d.ok()) return;
            std::lock_guard<std::mutex> l(mu);
            ++received;
            if (d.value->publish_wall_ns >= t_count_from_ns.load())
              lat_ms.push_back(static_cast<double>(now - d.value->publish_wall_ns) * 1e-6);
          },
          100000);
    }
  });
  const auto t0 = std::chrono::steady_clock::now();
  t_count_from_ns = wall_now_ns() + static_cast<int64_t>(c.warmup_s * 1e9);
  const gnss::GpsTime g0 = gnss::GpsTime::from_week_tow(2320, 100000.0);
  const int n_epochs = static_cast<int>(c.duration_s * c.rate_hz);
  for (int k = 0; k < n_epochs; ++k) {
    std::this_thread::sleep_until(t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                           std::chrono::duration<double>(k / c.rate_hz)));
    const gnss::GpsTime t = g0 + k / c.rate_hz;
    for (int s = 0; s < c.stations; ++s) {
      auto m = make_epoch(s, static_cast<uint32_t>(k), t, c.signals);
      m.publish_wall_ns = wall_now_ns();
      if ((obs ? obs->write(m) : own[static_cast<size_t>(s)].obs.write(m))) ++r.published;
      else ++r.write_errors;
    }
  }
  r.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // Drain: wait until the server has archived everything (or 120 s); the time it took is the
  // archive's backlog at the end of the run.
  const int port = std::atoi(slurp(port_file).c_str());
  httplib::Client http("127.0.0.1", port);
  const auto t_drain = std::chrono::steady_clock::now();
  for (int i = 0; i < 1200; ++i) {
    auto res = http.Get("/api/status");
    if (res && res->status == 200) {
      auto j = nlohmann::json::parse(res->body, nullptr, false);
      if (!j.is_discarded()) {
        r.archived = j["archive"]["epochs_archived_this_run"].get<uint64_t>();
        r.rejected = j["rejected_total"].get<uint64_t>();
        r.archive_mb = static_cast<double>(j["archive"]["size_bytes"].get<int64_t>()) / 1e6;
        if (r.archived + r.rejected >= r.published) break;
      }
    }
    std::this_thread::sleep_for(100ms);
  }
  r.drain_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_drain).count();
  std::this_thread::sleep_for(500ms);
  done = true;
  rx.join();
  {
    std::lock_guard<std::mutex> l(mu);
    r.received = received;
    r.p50_ms = metrics::percentile_linear(lat_ms, 50).value_or(0);
    r.p90_ms = metrics::percentile_linear(lat_ms, 90).value_or(0);
    r.p99_ms = metrics::percentile_linear(lat_ms, 99).value_or(0);
    r.max_ms = lat_ms.empty() ? 0 : *std::max_element(lat_ms.begin(), lat_ms.end());
  }
  r.server_cpu_run_s = proc_cpu_s(srv) - srv_cpu1;
  r.server_rss_mb = proc_hwm_mb(srv);
  rusage ru{};
  ::getrusage(RUSAGE_SELF, &ru);
  r.bench_cpu_s = static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
                  static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) * 1e-6;
  r.bench_rss_mb = static_cast<double>(ru.ru_maxrss) / 1024.0;
  stop_server();
  for (const char* ext : {"", "-wal", "-shm", ".port"}) std::filesystem::remove(db + ext);
  return r;
}

std::string to_string(StationLayout l) {
  switch (l) {
    case StationLayout::kOneParticipant: return "one-participant";
    case StationLayout::kParticipantPerStation: return "participant-per-station";
  }
  return "?";
}

std::string format_result(const BenchConfig& c, const BenchResult& r) {
  if (!r.error.empty()) return fmt::format("{:4d} stations: error: {}", c.stations, r.error);
  const std::string head = fmt::format(
      "{:4d} stations ({}, {}, rover reads {}): discovery {:.2f} s (server CPU {:.2f} s); server CPU during the run {:.2f} s, "
      "peak RSS {:.1f} MB; bench process CPU {:.2f} s, peak RSS {:.1f} MB\n",
      c.stations, to_string(c.layout), c.pki.empty() ? "plain" : "secured",
      c.assist_default_partition ? "the default partition" : "assist/*", r.discovery_s, r.server_cpu_discovery_s,
      r.server_cpu_run_s, r.server_rss_mb, r.bench_cpu_s, r.bench_rss_mb);
  return head + fmt::format(
      "{:4d} stations x {:.0f} Hz x {} signals, {:.1f} s: published {} ({} write errors), archived {} "
      "({} rejected, lost {}), rover received {}; latency station->server->rover p50 {:.2f} ms, p90 {:.2f} ms, "
      "p99 {:.2f} ms, max {:.1f} ms; archive {:.1f} MB; archive drain after the run {:.1f} s",
      c.stations, c.rate_hz, c.signals, r.elapsed_s, r.published, r.write_errors, r.archived, r.rejected,
      static_cast<int64_t>(r.published) - static_cast<int64_t>(r.archived + r.rejected), r.received, r.p50_ms,
      r.p90_ms, r.p99_ms, r.max_ms, r.archive_mb, r.drain_s);
}

}  // namespace ldrn::bench
