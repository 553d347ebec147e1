// bench_archive: archive write throughput in observation rows/s (a program, not a test).
//
// The workload is the load benchmark's: S stations x E epochs of 40 signals (20 GPS satellites x
// L1C/L2L), written in time order (all stations' epoch k, then k+1, ...) to a new file in /tmp,
// with a commit every C epochs. BM_PutEpoch calls Archive::put_epoch on the calling thread (the
// server's path before the writer thread); BM_Writer pushes the same epochs into an ArchiveWriter
// and includes stop() (drain + final commit) in the time. BM_Size writes S stations x E epochs and
// reports the file size per signal observation (bytes_per_obs = database bytes after the final
// checkpoint / observations) for the synthetic epochs and for a real station's epochs
// (tests/data/matrtklib_static/base.obs: GPS, GLONASS, Galileo, BeiDou, QZSS, 1-3 bands, cycled).
//
// Two modes besides the benchmarks (not timed by Google Benchmark):
//   bench_archive make PATH N_OBS        writes an archive of ~N_OBS real-data observations
//                                        (1000 stations, 5 Hz) for open-time measurements
//   bench_archive realtime S SECONDS     the server's ingest path without DDS: S stations' synthetic
//                                        epochs pushed into an ArchiveWriter at 5 Hz in real time;
//                                        prints lost, how far behind the archive was at the end
//                                        (last push -> every epoch archived), queue high-water
//                                        mark, CPU time and bytes per observation
//   bench_archive open PATH              Archive::open (read-write, as the server) + the first
//                                        tracked_counts + latest_epoch_times, wall and CPU time
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <chrono>
#include <thread>
#include <filesystem>
#include <optional>
#include <fmt/format.h>

#include "ldrn_server/archive/archive.hpp"
#include "ldrn_server/archive/archive_writer.hpp"
#include "common/rinex/obs.hpp"
#include <sys/resource.h>
#include "tests/dds/bench/synthetic_epoch.hpp"

namespace {

using namespace ldrn;

// 500 stations x 40 signals (20 GPS satellites on L1 C/A and L2C), as in ldrn_bench_load.
proto::ObservationMsg make_epoch(int station, uint32_t seq, const gnss::GpsTime& t) {
  auto m = bench::synthetic_epoch(station, seq, t, 40);
  m.publish_wall_ns = 1;
  return m;
}

std::string fresh_path() {
  const auto p = std::filesystem::temp_directory_path() / fmt::format("ldrn_bench_archive_{}.sqlite", ::getpid());
  for (const char* ext : {"", "-wal", "-shm"}) std::filesystem::remove(p.string() + ext);
  return p.string();
}
void remove_file(const std::string& p) {
  for (const char* ext : {"", "-wal", "-shm"}) std::filesystem::remove(p + ext);
}

// Epochs are made in advance (the server receives them ready-made): only archiving is timed.
std::vector<proto::ObservationMsg> make_round(int stations, int k) {
  const gnss::GpsTime g0 = gnss::GpsTime::from_week_tow(2320, 100000.0);
  std::vector<proto::ObservationMsg> v;
  v.reserve(static_cast<size_t>(stations));
  for (int s = 0; s < stations; ++s) v.push_back(make_epoch(s, static_cast<uint32_t>(k), g0 + k * 0.2));
  return v;
}
void shift_round(std::vector<proto::ObservationMsg>& v, int k) {
  const gnss::GpsTime g0 = gnss::GpsTime::from_week_tow(2320, 100000.0);
  for (auto& m : v) m.epoch.time = g0 + k * 0.2, m.seq = static_cast<uint32_t>(k);
}

// SQLite's defaults (cache_size 2 MiB, wal_autocheckpoint 1000 pages) or the archive's.
server::ArchiveOptions options(bool tuned) {
  server::ArchiveOptions o;
  if (!tuned) o.cache_size_mib = 0, o.wal_autocheckpoint_pages = 0;
  return o;
}

// A fresh archive at path, or nullopt with the benchmark marked as skipped.
std::optional<server::Archive> open_or_skip(benchmark::State& state, const std::string& path, bool tuned) {
  auto opened = server::Archive::open(path, options(tuned));
  if (!opened) {
    state.SkipWithError(opened.error().message().c_str());
    return std::nullopt;
  }
  return std::move(*opened);
}

// Args: stations, epochs per station, commit every N epochs, tuned PRAGMAs (0/1).
void BM_PutEpoch(benchmark::State& state) {
  const int stations = static_cast<int>(state.range(0)), rounds = static_cast<int>(state.range(1));
  const auto commit_every = static_cast<size_t>(state.range(2));
  const bool tuned = state.range(3) != 0;
  int64_t rows = 0;
  for (auto _ : state) {
    state.PauseTiming();
    const auto path = fresh_path();
    std::optional<server::Archive> ar = open_or_skip(state, path, tuned);
    if (!ar) return;
    auto round = make_round(stations, 0);
    state.ResumeTiming();
    size_t n = 0;
    for (int k = 0; k < rounds; ++k) {
      shift_round(round, k);
      for (const auto& m : round) {
        auto r = ar->put_epoch(m, 2);
        if (!r || !*r) {
          state.SkipWithError("put_epoch failed");
          return;
        }
        rows += 40;
        if (++n % commit_every == 0) (void)ar->commit();
      }
    }
    (void)ar->commit();
    state.PauseTiming();
    ar.reset();
    remove_file(path);
    state.ResumeTiming();
  }
  state.counters["rows_per_s"] = benchmark::Counter(static_cast<double>(rows), benchmark::Counter::kIsRate);
}

// Args: stations, epochs per station, commit period (ms), tuned PRAGMAs (0/1). The pushing thread
// copies each epoch (as the server does); rows/s is end to end up to the final commit in stop().
void BM_Writer(benchmark::State& state) {
  const int stations = static_cast<int>(state.range(0)), rounds = static_cast<int>(state.range(1));
  const int period_ms = static_cast<int>(state.range(2));
  const bool tuned = state.range(3) != 0;
  int64_t rows = 0;
  for (auto _ : state) {
    state.PauseTiming();
    const auto path = fresh_path();
    std::optional<server::Archive> opened = open_or_skip(state, path, tuned);
    if (!opened) return;
    auto round = make_round(stations, 0);
    state.ResumeTiming();
    server::ArchiveWriter w(std::move(*opened), server::ArchiveWriterOptions{10000, period_ms, 5000});
    for (int k = 0; k < rounds; ++k) {
      shift_round(round, k);
      for (const auto& m : round) {
        (void)w.push_epoch(m, 2);
        rows += 40;
      }
    }
    w.stop();
    const auto st = w.stats();
    state.counters["commits"] = static_cast<double>(st.commits);
    state.counters["blocked_s"] = st.blocked_s;
    if (st.epochs_archived != static_cast<uint64_t>(stations) * static_cast<uint64_t>(rounds))
      state.SkipWithError("epochs missing");
    state.PauseTiming();
    remove_file(path);
    state.ResumeTiming();
  }
  state.counters["rows_per_s"] = benchmark::Counter(static_cast<double>(rows), benchmark::Counter::kIsRate);
}

// The real station's epochs (read once), cycled over stations and time.
const std::vector<gnss::ObsEpoch>& real_epochs() {
  static const std::vector<gnss::ObsEpoch> e = [] {
    auto r = rinex::read_obs("tests/data/matrtklib_static/base.obs");
    return r ? std::move(*r) : std::vector<gnss::ObsEpoch>{};
  }();
  return e;
}
proto::ObservationMsg real_epoch(int station, int k) {
  const auto& src = real_epochs();
  proto::ObservationMsg m;
  m.source_id = fmt::format("st{:04d}", station);
  m.seq = static_cast<uint32_t>(k);
  m.epoch = src[static_cast<size_t>(k + station) % src.size()];
  m.epoch.time = gnss::GpsTime::from_week_tow(2320, 100000.0) + k * 0.2;
  m.publish_wall_ns = 1700000000000000000 + k * 200000000LL;
  return m;
}

int64_t file_size(const std::string& p) {
  std::error_code ec;
  const auto n = std::filesystem::file_size(p, ec);
  return ec ? 0 : static_cast<int64_t>(n);
}

// Args: stations, epochs per station, data (0 synthetic 40 signals, 1 real station).
void BM_Size(benchmark::State& state) {
  const int stations = static_cast<int>(state.range(0)), rounds = static_cast<int>(state.range(1));
  const bool real = state.range(2) != 0;
  if (real && real_epochs().empty()) return state.SkipWithError("tests/data/matrtklib_static/base.obs not found");
  int64_t obs = 0, bytes = 0;
  for (auto _ : state) {
    const auto path = fresh_path();
    {
      server::ArchiveWriter w(server::Archive::open(path).value(), server::ArchiveWriterOptions{});
      for (int k = 0; k < rounds; ++k)
        for (int s = 0; s < stations; ++s) {
          auto m = real ? real_epoch(s, k) : make_epoch(s, static_cast<uint32_t>(k), gnss::GpsTime::from_week_tow(2320, 100000.0) + k * 0.2);
          const int64_t recv_wall_ns = m.publish_wall_ns + 15000000;
          (void)w.push_epoch(std::move(m), recv_wall_ns);
        }
      w.stop();
      obs = w.stats().counts.observations;
    }  // closed: the WAL is checkpointed into the database file and removed
    bytes = file_size(path) + file_size(path + "-wal");
    remove_file(path);
  }
  state.counters["observations"] = static_cast<double>(obs);
  state.counters["file_MB"] = static_cast<double>(bytes) / 1e6;
  state.counters["bytes_per_obs"] = static_cast<double>(bytes) / static_cast<double>(std::max<int64_t>(obs, 1));
  state.counters["rows_per_s"] = benchmark::Counter(static_cast<double>(obs), benchmark::Counter::kIsRate);
}

double cpu_s() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

int make_archive(const std::string& path, int64_t n_obs) {
  if (real_epochs().empty()) return fmt::print(stderr, "tests/data/matrtklib_static/base.obs not found\n"), 2;
  auto opened = server::Archive::open(path);
  if (!opened) return fmt::print(stderr, "{}\n", opened.error().message()), 2;
  const int64_t have0 = opened->tracked_counts().observations;
  const int start_round = static_cast<int>(opened->tracked_counts().epochs / 1000);
  server::ArchiveCounts c;
  {
    server::ArchiveWriter w(std::move(*opened), server::ArchiveWriterOptions{});
    int64_t have = have0;
    for (int k = start_round; have < n_obs; ++k)
      for (int s = 0; s < 1000; ++s) {
        auto m = real_epoch(s, k);
        for (const auto& so : m.epoch.sats) have += static_cast<int64_t>(so.signals.size());
        (void)w.push_epoch(std::move(m), 1);
      }
    w.stop();
    c = w.stats().counts;
  }  // closed: checkpointed, the WAL removed
  fmt::print("make: {} epochs, {} observations, {:.1f} MB ({:.2f} bytes per observation)\n", c.epochs, c.observations,
             static_cast<double>(file_size(path) + file_size(path + "-wal")) / 1e6,
             static_cast<double>(file_size(path) + file_size(path + "-wal")) / static_cast<double>(c.observations));
  return 0;
}

int time_open(const std::string& path) {
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = cpu_s();
  auto a = server::Archive::open(path);
  if (!a) return fmt::print(stderr, "{}\n", a.error().message()), 2;
  const double t_open = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto c = a->tracked_counts();
  const auto latest = a->latest_epoch_times();
  const double t_all = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  fmt::print("open: {:.1f} MB, {} epochs, {} observations, {} stations: Archive::open {:.3f} s, + counts + "
             "latest_epoch_times {:.3f} s wall, {:.3f} s CPU\n",
             static_cast<double>(file_size(path)) / 1e6, c.epochs, c.observations, latest.size(), t_open, t_all,
             cpu_s() - c0);
  return 0;
}

int realtime(int stations, double seconds) {
  const auto path = fresh_path();
  auto opened = server::Archive::open(path);
  if (!opened) return fmt::print(stderr, "{}\n", opened.error().message()), 2;
  const int rounds = static_cast<int>(seconds * 5);
  uint64_t pushed = 0;
  double behind_s = -1, push_max_s = 0;
  const double c0 = cpu_s();
  server::ArchiveWriterStats st;
  {
    server::ArchiveWriter w(std::move(*opened), server::ArchiveWriterOptions{});
    const auto t0 = std::chrono::steady_clock::now();
    const gnss::GpsTime g0 = gnss::GpsTime::from_week_tow(2320, 100000.0);
    for (int k = 0; k < rounds; ++k) {
      std::this_thread::sleep_until(t0 + std::chrono::milliseconds(200 * k));
      for (int s = 0; s < stations; ++s) {
        auto m = make_epoch(s, static_cast<uint32_t>(k), g0 + k * 0.2);  // made as the DDS thread decodes it
        const auto p0 = std::chrono::steady_clock::now();
        (void)w.push_epoch(std::move(m), 2);
        push_max_s = std::max(push_max_s, std::chrono::duration<double>(std::chrono::steady_clock::now() - p0).count());
        ++pushed;
      }
    }
    const auto t_end = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() - t_end < std::chrono::seconds(120)) {
      if (w.stats().epochs_archived >= pushed) {
        behind_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_end).count();
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    w.stop();
    st = w.stats();
  }
  const double bytes = static_cast<double>(file_size(path));
  fmt::print("realtime: {} stations x 5 Hz x 40 signals for {:.0f} s through ArchiveWriter: pushed {}, archived {}, "
             "lost {}, archive behind at the end {:.3f} s (stats refresh after each batch), queue high-water {}, "
             "longest push {:.1f} ms, {} commits, CPU {:.1f} s ({:.1f} % of one core), {:.1f} MB, {:.2f} bytes/obs\n",
             stations, seconds, pushed, st.epochs_archived, static_cast<int64_t>(pushed) - static_cast<int64_t>(st.epochs_archived),
             behind_s, st.max_queued_seen, push_max_s * 1e3, st.commits, cpu_s() - c0, 100.0 * (cpu_s() - c0) / seconds,
             bytes / 1e6, bytes / static_cast<double>(std::max<int64_t>(st.counts.observations, 1)));
  remove_file(path);
  return 0;
}

}  // namespace

BENCHMARK(BM_Size)
    ->ArgNames({"stations", "epochs", "real"})
    ->Args({1000, 100, 0})
    ->Args({1000, 100, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

BENCHMARK(BM_Writer)
    ->ArgNames({"stations", "epochs", "commit_ms", "tuned"})
    ->Args({500, 100, 100, 1})
    ->Args({500, 100, 1000, 1})
    ->Args({500, 400, 100, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

BENCHMARK(BM_PutEpoch)
    ->ArgNames({"stations", "epochs", "commit_every", "tuned"})
    ->Args({500, 100, 250, 0})
    ->Args({500, 100, 250, 1})
    ->Args({500, 100, 2500, 0})
    ->Args({500, 100, 2500, 1})
    ->Args({500, 400, 250, 0})
    ->Args({500, 400, 250, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

int main(int argc, char** argv) {
  if (argc == 4 && std::string(argv[1]) == "make") return make_archive(argv[2], std::atoll(argv[3]));
  if (argc == 3 && std::string(argv[1]) == "open") return time_open(argv[2]);
  if (argc == 4 && std::string(argv[1]) == "realtime") return realtime(std::atoi(argv[2]), std::atof(argv[3]));
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
