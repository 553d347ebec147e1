// Reading speed of the RINEX observation reader on the matrtklib_static rover file
// (3.5 MB, 301 epochs, ~57 satellites). Skips when the shared data are absent.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "common/rinex/obs.hpp"

namespace {

std::string data_path(const char* rel) {
  const char* env = std::getenv("LDRN_SHARED_DATA");
  return std::string(env != nullptr ? env : LDRN_SHARED_DATA_DIR) + "/" + rel;
}

void BM_ReadObsFile(benchmark::State& state) {
  const std::string path = data_path("matrtklib_static/rover.obs");
  if (!std::filesystem::exists(path)) {
    state.SkipWithError("shared data absent");
    return;
  }
  std::size_t bytes = std::filesystem::file_size(path);
  for (auto _ : state) {
    auto r = ldrn::rinex::read_obs(path);
    if (!r) {
      state.SkipWithError(r.error().message().c_str());
      return;
    }
    benchmark::DoNotOptimize(r->data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * bytes));
}
BENCHMARK(BM_ReadObsFile)->Unit(benchmark::kMillisecond);

void BM_ReadObsMemory(benchmark::State& state) {
  const std::string path = data_path("matrtklib_static/rover.obs");
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    state.SkipWithError("shared data absent");
    return;
  }
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string content = ss.str();
  for (auto _ : state) {
    auto r = ldrn::rinex::read_obs_string(content, "rover.obs");
    benchmark::DoNotOptimize(r.ok());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * content.size()));
}
BENCHMARK(BM_ReadObsMemory)->Unit(benchmark::kMillisecond);

void BM_FormatObs(benchmark::State& state) {
  ldrn::rinex::ObsHeader h;
  auto r = ldrn::rinex::read_obs(data_path("matrtklib_static/rover.obs"), &h);
  if (!r) {
    state.SkipWithError("shared data absent");
    return;
  }
  for (auto _ : state) {
    const std::string s = ldrn::rinex::format_obs(h, *r);
    benchmark::DoNotOptimize(s.data());
  }
}
BENCHMARK(BM_FormatObs)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
