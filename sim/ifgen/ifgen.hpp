#pragma once
// IF sample generator: complex baseband I/Q of one antenna and one band, from the channel states
// of a ChannelSource (sim/channel_state.hpp) and the navigation data of a NavStore.
//
// Signal model per satellite signal and path p (sampled every 1 ms block, linear in between):
//   s_p(t) = A 10^(cn0/20) a_p  c(t_tx,p) d(t_tx,p)  exp(j 2 pi [(f_sig - f_centre)(t - t0) - phi_p(t)])
//   t_tx,p = t_rx - delay_p            (code chip, subcarrier and data symbol)
//   phi_p  = carrier_phase_cyc (RINEX sign) so that d(phase)/dt of the baseband = Doppler
//   A^2 = N0 = 2 sigma^2 / fs: complex white Gaussian noise of variance sigma^2 per component at the
//   sample rate defines the noise density, so C/N0 is as given before the band-limiting filter.
// Signals (DESIGN §2):
//   GPS L1 C/A, SBAS L1: BPSK(1) Gold code x data (LNAV 50 sps / SBAS 500 sps)
//   Galileo E1 (signal 1X or 1B/1C): (e_B - e_C) sc / sqrt(2), sc = sign(sin(2 pi 1.023e6 t))
//     (BOC(1,1)), e_B = code_B x I/NAV (250 sps), e_C = code_C x CS25 secondary chip; 1/2 power each
//   GPS L2C (2X, 2S or 2L): CM (x CNAV 50 sps) and CL chips time-multiplexed at 1.023 Mcps
//     (CM chip first), only the selected component(s) sent when 2S/2L.
// The code tables (chips, subcarrier, secondary code, multiplex) and component amplitudes are the
// receiver's replica, common/sdr/replica.hpp signal_spec: s = A sum_k a_k d_k T_k per slot.
// Then a band-limiting FIR (windowed sinc, filter_bandwidth_hz two-sided), an AGC (gain updated
// per block so the output RMS tends to agc_target_rms) and rounding with saturation to int8/int16.
// Code and carrier use 32.32 / 0.32 fixed-point phase accumulators, per-block slot values and
// a 4096-entry sin/cos table (performance: see sim/ifgen/bench_ifgen.cpp); the per-sample path
// sum, the FIR and the quantiser are Highway kernels (ifgen_kernel.hpp, runtime dispatch) that
// give the plain loops' samples bit for bit (tests/ifgen_kernel_test.cpp).
// Channel states are taken at the start and end of each 1 ms block (paths matched by index; a path
// missing at the end is extrapolated with its Doppler), rendered ahead by the FIR group delay so
// that output sample k is the antenna signal at start + k/fs. ChannelState::t_tx is not used:
// each path's code and data come from t_rx - delay_s (delay_s = pseudorange / c).
// Code/symbol alignment counts from the start of the GPS week of the start time: runs crossing a
// week boundary are not supported.
#include <complex>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/gnss/constants.hpp"
#include "common/gnss/result.hpp"
#include "common/nav/nav_store.hpp"
#include "sim/channel_state.hpp"
#include "sim/navsym/nav_symbols.hpp"

namespace ldrn::sim {

enum class SampleFormat { kCi8, kCi16 };
std::string to_string(SampleFormat f);  // SigMF datatype: "ci8", "ci16_le"

struct IfOptions {
  double sample_rate_hz = 5e6;                  // multiple of 1 kHz
  double center_frequency_hz = gnss::kFreqL1_hz;  // L2 band: gnss::kFreqL2_hz
  SampleFormat format = SampleFormat::kCi8;
  double filter_bandwidth_hz = 4.0e6;  // two-sided FIR pass band; 0 = no filter
  int filter_taps = 15;                // odd
  bool noise = true;
  uint64_t noise_seed = 1;
  std::optional<double> agc_target_rms;  // default 24 (ci8) / 2000 (ci16)
  bool write_symbols = true;           // <out>.navsym.txt (not in streaming mode)
  NavDataOptions nav_data;             // LNAV UTC parameters and data upload (nav_symbols.hpp)
  std::string description;             // core:description
};

struct IfReport {
  int64_t samples = 0;
  int max_signals = 0;                          // most signals rendered in one block
  std::vector<std::string> signals;             // "G05 1C" ... seen at least once
  std::vector<std::string> warnings;            // symbol encoding problems
  double final_agc_gain = 0;
  int64_t clipped_samples = 0;
};

// Block-wise generator. Each call renders the next 1 ms (sample_rate/1000 complex samples).
class IfGenerator {
 public:
  // duration_s bounds the navigation symbols prepared per satellite.
  IfGenerator(const ChannelSource& src, const nav::NavStore& nav, const IfOptions& opt, const gnss::GpsTime& start,
              double duration_s);
  ~IfGenerator();
  IfGenerator(const IfGenerator&) = delete;
  IfGenerator& operator=(const IfGenerator&) = delete;

  int samples_per_block() const;
  // Renders the next block: interleaved I,Q, 2*samples_per_block() values.
  void next_block(std::vector<int8_t>& out);
  void next_block(std::vector<int16_t>& out);
  gnss::GpsTime next_block_time() const;
  const IfReport& report() const;
  std::vector<const nav::SymbolStream*> symbol_streams() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Generates duration_s of IF from start into out_base_path.sigmf-data (raw interleaved samples)
// and out_base_path.sigmf-meta (SigMF 1.0 JSON: core:datatype, core:sample_rate, captures with
// core:frequency and core:datetime (UTC), ldrn:start_gpst_week / ldrn:start_gpst_tow_s,
// ldrn:signals, ldrn:agc_target_rms), plus out_base_path.navsym.txt (nav_symbols.hpp format).
// out_base_path "-" streams the raw samples to stdout only (no metadata or symbol files).
gnss::Result<IfReport> generate_if(const ChannelSource& src, const nav::NavStore& nav, const IfOptions& opt,
                                   const gnss::GpsTime& start, double duration_s, const std::string& out_base_path);

// The SigMF metadata text for a recording (used by generate_if).
std::string sigmf_meta_json(const IfOptions& opt, const gnss::GpsTime& start, const IfReport& report);

}  // namespace ldrn::sim
