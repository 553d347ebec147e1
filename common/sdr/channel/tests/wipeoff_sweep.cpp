// Phase jitter and s_θ against C/N0 with and without data wipeoff (docs/receiver.md "Data
// wipeoff"): one GPS L1 C/A (or SBAS L1) channel pair on SyntheticIf, pulled in at 40 dB-Hz, then
// stepped down to the C/N0 under test; statistics from 1 s after the step. Prints CSV:
//   signal,cn0_dbhz,seed,mode,n,sd_half_deg,wrong_half,mean_lock,sd_full_deg,theory_deg,state,
//   polarity_set (the harness's telemetry resolved the polarity: 0 = the lane never locked on the
//   signal, e.g. a false lock after pull-in), doppler_err_hz (mean)
// Usage: sdr_channel_wipeoff_sweep [C|S] [seconds] [seeds] [cn0...]
// Blockages (GPS L1 C/A): sdr_channel_wipeoff_sweep B cn0 blockage_ms count seeds prints
//   seed,blockage,mode,phase_lock_ms,stat_lock_ms   (empty: not within the 1.5 s to the next one)
// the time from each blockage's end to full-cycle lock (harness recovery(): quarter cycle of the
// truth, then s_θ ≥ 0.5 from a window that began after the return).
#include <cstdio>
#include <cstdlib>
#include <string>

#include "common/sdr/channel/tests/wipeoff_harness.hpp"
#include "common/sdr/tracking/thermal_noise.hpp"

using namespace ldrn;
using namespace ldrn::sdr;

static int blockages(int argc, char** argv) {
  const double cn0 = argc > 2 ? std::atof(argv[2]) : 35.0;
  const double block_s = (argc > 3 ? std::atof(argv[3]) : 300.0) / 1000.0;
  const int count = argc > 4 ? std::atoi(argv[4]) : 10;
  const int seeds = argc > 5 ? std::atoi(argv[5]) : 1;
  const auto spec = signal_spec(gnss::SatId{gnss::System::Gps, 7}, gnss::signals::kGpsL1CA).value();
  constexpr double kFirst_s = 5.0, kEvery_s = 1.5;
  std::printf("seed,blockage,mode,phase_lock_ms,stat_lock_ms\n");
  for (int seed = 1; seed <= seeds; ++seed) {
    test::SyntheticIfOptions io;
    io.seed = static_cast<uint64_t>(seed) * 104729;
    io.step_s = 4.0;
    io.cn0_after_dbhz = cn0;
    for (int b = 0; b < count; ++b) io.blocked_s.emplace_back(kFirst_s + b * kEvery_s, kFirst_s + b * kEvery_s + block_s);
    test::SyntheticIf truth(spec, io, kFirst_s + count * kEvery_s + 1);
    ChannelOptions base;
    ChannelOptions wiped = base;
    wiped.wipeoff.enabled = true;
    test::Lane costas{base, std::nullopt};
    test::Lane wipe{wiped, test::SymbolFeed([&truth](int64_t k, double) { return std::optional<int>(truth.level_of_period(k)); })};
    test::HarnessOptions ho;
    ho.duration_s = kFirst_s + count * kEvery_s;
    const auto r = test::run_lanes(spec, io, {costas, wipe}, ho);
    const double lock_window_s = base.lock_intervals * base.accumulation_s;
    if (const char* tr = std::getenv("LDRN_TRACE_LANE"))
      for (const auto& x : r[static_cast<size_t>(std::atoi(tr))].samples)
        std::fprintf(stderr, "%.3f %s err %.3f df %.2f s %.3f cn0 %.1f %s\n", x.t_s, to_string(x.state), x.err_cyc,
                     x.doppler_err_hz, x.lock_stat.value_or(-9), x.cn0_dbhz.value_or(0), to_string(x.wipeoff));
    for (int b = 0; b < count; ++b) {
      const double t_ret = io.blocked_s[static_cast<size_t>(b)].second;
      for (int i = 0; i < 2; ++i) {
        const auto rec = test::recovery(r[static_cast<size_t>(i)], t_ret, t_ret + kEvery_s - block_s, 0.5, lock_window_s);
        std::printf("%d,%d,%s,", seed, b, i == 0 ? "costas" : "wiped");
        if (rec.phase_s) std::printf("%.0f", *rec.phase_s * 1e3);
        std::printf(",");
        if (rec.lock_s) std::printf("%.0f", *rec.lock_s * 1e3);
        std::printf("\n");
      }
    }
    std::fflush(stdout);
  }
  return 0;
}

int main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "B") return blockages(argc, argv);
  const bool sbas = argc > 1 && std::string(argv[1]) == "S";
  const double secs = argc > 2 ? std::atof(argv[2]) : 20.0;
  const int seeds = argc > 3 ? std::atoi(argv[3]) : 3;
  std::vector<double> cn0s;
  for (int i = 4; i < argc; ++i) cn0s.push_back(std::atof(argv[i]));
  if (cn0s.empty()) cn0s = {22, 24, 26, 28, 30, 34, 38};
  const gnss::SatId sat = sbas ? gnss::SatId{gnss::System::Sbas, 129} : gnss::SatId{gnss::System::Gps, 7};
  const auto spec = signal_spec(sat, sbas ? gnss::signals::kSbasL1 : gnss::signals::kGpsL1CA).value();
  std::printf("signal,cn0_dbhz,seed,mode,n,sd_half_deg,wrong_half,mean_lock,sd_full_deg,theory_deg,state,polarity_set,doppler_err_hz\n");
  for (double cn0 : cn0s)
    for (int seed = 1; seed <= seeds; ++seed) {
      test::SyntheticIfOptions io;
      io.seed = static_cast<uint64_t>(seed) * 7919 + static_cast<uint64_t>(cn0 * 10);
      io.step_s = 4.0;
      io.cn0_after_dbhz = cn0;
      test::SyntheticIf truth(spec, io, secs + 1);  // the same symbols as the harness's (same seed)
      ChannelOptions base;
      base.loss_cn0_dbhz = 10.0;
      base.loss_lock_min = -1.0;
      ChannelOptions wiped = base;
      wiped.wipeoff.enabled = true;
      test::Lane costas{base, std::nullopt};
      test::Lane wipe{wiped, test::SymbolFeed([&truth](int64_t k, double) { return std::optional<int>(truth.level_of_period(k)); })};
      test::HarnessOptions ho;
      ho.duration_s = secs;
      ho.polarity_period_s = sbas ? 1.0 : 6.0;
      const auto r = test::run_lanes(spec, io, {costas, wipe}, ho);
      for (int i = 0; i < 2; ++i) {
        const auto s = test::phase_stats(r[static_cast<size_t>(i)], 5.0);
        const double t_a = i == 0 ? (sbas ? 0.002 : 0.010) : 0.010;
        const double th = tracking::pll_thermal_jitter_rad(base.pll_bw_hz, cn0, t_a, i == 0) * 180 / M_PI;
        const auto& lr = r[static_cast<size_t>(i)];
        double df = 0;
        for (const auto& x : lr.samples) df += x.doppler_err_hz;
        if (!lr.samples.empty()) df /= static_cast<double>(lr.samples.size());
        std::printf("%s,%.1f,%d,%s,%zu,%.3f,%.4f,%.4f,%.3f,%.3f,%s,%d,%.2f\n", sbas ? "S1C" : "G1C", cn0, seed,
                    i == 0 ? "costas" : "wiped", s.n, s.sd_half_cyc * 360, s.wrong_half, s.mean_lock, s.sd_full_cyc * 360, th,
                    to_string(lr.state), lr.polarity_set ? 1 : 0, df);
      }
      std::fflush(stdout);
    }
  return 0;
}
