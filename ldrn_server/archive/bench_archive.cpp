// bench_archive: archive write throughput in observation rows/s (a program, not a test).
//
// The workload is the load benchmark's: S stations x E epochs of 40 signals (20 GPS satellites x
// L1C/L2L), written in time order (all stations' epoch k, then k+1, ...) to a new file in /tmp,
// with a commit every C epochs. BM_PutEpoch calls Archive::put_epoch on the calling thread (the
// server's path before the writer thread); BM_Writer pushes the same epochs into an ArchiveWriter
// and includes stop() (drain + final commit) in the time.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <optional>
#include <fmt/format.h>

#include "ldrn_server/archive/archive.hpp"
#include "ldrn_server/archive/archive_writer.hpp"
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

}  // namespace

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

BENCHMARK_MAIN();
