#include "tests/dds/bench/bench_common.hpp"

#include "tests/dds/bench/synthetic_epoch.hpp"

// Eigen before httplib.h: <resolv.h> (via httplib) defines a macro _res that Eigen uses as a name.
#include "common/metrics/percentile.hpp"
#include "proto/dds.hpp"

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

ObservationMsg make_epoch(int station, uint32_t seq, const gnss::GpsTime& t, int signals) {
  return synthetic_epoch(station, seq, t, signals);
}

}  // namespace

BenchResult run_bench(const BenchConfig& c) {
  BenchResult r;
  const std::string db = c.workdir + fmt::format("/ldrn_bench_{}_{}.sqlite", ::getpid(), c.stations);
  const std::string port_file = db + ".port";
  for (const char* ext : {"", "-wal", "-shm", ".port"}) std::filesystem::remove(db + ext);
  const pid_t srv = spawn({c.server_bin, "--domain", std::to_string(c.domain), "--archive", db, "--http-port", "0",
                           "--port-file", port_file, "--quiet"},
                          db + ".log");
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
  auto p = Participant::create(c.domain);
  if (!p) {
    r.error = p.error().message();
    stop_server();
    return r;
  }
  auto info = MsgWriter<StationInfoMsg>::create(*p, topics::kStationInfo, QosProfile::kState);
  auto obs = ObservationWriterV2::create(*p, topics::kObservationV2, QosProfile::kArchive);  // as ldrn_station
  auto assist = ObservationReaderV2::create(*p, topics::kAssistObservationV2, QosProfile::kAssist);  // as ldrn_rover live
  auto ws = WaitSet::create(*p);
  if (!info || !obs || !assist || !ws || obs->wait_matched(1, 10s) < 1) {
    r.error = "DDS setup failed or the server did not match";
    stop_server();
    return r;
  }
  ws->attach(assist->handle());
  // The server's assistance writer must have matched our reader before timing starts.
  std::this_thread::sleep_for(500ms);
  for (int s = 0; s < c.stations; ++s) {
    StationInfoMsg si;
    si.station_id = fmt::format("st{:04d}", s);
    si.arp_ecef_m = {-3817680.0 + 10.0 * s, 3562839.0, 3650159.0};
    (void)info->write(si);
  }
  std::this_thread::sleep_for(1s);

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
      if (obs->write(m)) ++r.published;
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
  stop_server();
  for (const char* ext : {"", "-wal", "-shm", ".port"}) std::filesystem::remove(db + ext);
  return r;
}

std::string format_result(const BenchConfig& c, const BenchResult& r) {
  if (!r.error.empty()) return fmt::format("{:4d} stations: error: {}", c.stations, r.error);
  return fmt::format(
      "{:4d} stations x {:.0f} Hz x {} signals, {:.1f} s: published {} ({} write errors), archived {} "
      "({} rejected, lost {}), rover received {}; latency station->server->rover p50 {:.2f} ms, p90 {:.2f} ms, "
      "p99 {:.2f} ms, max {:.1f} ms; archive {:.1f} MB; archive drain after the run {:.1f} s",
      c.stations, c.rate_hz, c.signals, r.elapsed_s, r.published, r.write_errors, r.archived, r.rejected,
      static_cast<int64_t>(r.published) - static_cast<int64_t>(r.archived + r.rejected), r.received, r.p50_ms,
      r.p90_ms, r.p99_ms, r.max_ms, r.archive_mb, r.drain_s);
}

}  // namespace ldrn::bench
