#pragma once
// `ldrn_sim run --if`: IF recordings (SigMF) of the rover and the written stations through the IF
// helper's generator (sim/ifgen, generate_if), fed by ScenarioChannelSource. Built only when the
// ldrn_ifgen target exists (LDRN_SIM_HAVE_IFGEN).
// `ldrn_sim if`: one receiver's IF of one band, streamed (raw interleaved I/Q to stdout, for a
// station's receiver on a pipe: deploy/network/network.sh) or written as a SigMF recording, over
// any span of the scenario, including a pre-roll before its start (a station that has been
// running before the rover arrives), with a chosen subset of the band's signals.
#include <optional>
#include <string>
#include <vector>

#include "common/gnss/ids.hpp"
#include "common/gnss/result.hpp"
#include "sim/ifgen/ifgen.hpp"
#include "sim/run/run.hpp"

namespace ldrn::sim {

struct IfRunOptions {
  std::string out_dir;
  double seconds = 10;        // recorded span from the scenario start (bounded by its duration)
  double sample_rate_hz = 5e6;
  bool l2 = true;             // also the L2 band (GPS L2C) when it is simulated
};

gnss::Result<std::vector<ManifestEntry>> run_if(World& w, const IfRunOptions& opt);

struct IfStreamOptions {
  std::string receiver_id;               // a station id of the scenario (MAST, NW01, ...) or "rover"
  double from_s = 0;                     // first sample at scenario start + from_s, s (< 0: pre-roll)
  std::optional<double> seconds;         // span, s (default: to the scenario's end)
  double sample_rate_hz = 2e6;           // complex samples per second, a multiple of 1 kHz
  std::optional<double> filter_bandwidth_hz;  // two-sided FIR pass band (default min(4 MHz, 0.8 x rate))
  bool l2 = false;                       // the L2 band instead of L1
  std::vector<gnss::Signal> signals;     // simulated signals kept (empty: every one of the band)
  SampleFormat format = SampleFormat::kCi8;
  // The scenario geometry is evaluated every geometry_step_s and interpolated in between for the
  // generator's 1 ms blocks (cubic Hermite on delay and carrier phase with the Doppler as slope;
  // a change of path state is taken exactly). <= 1 ms: every block, exactly.
  double geometry_step_s = 0.02;
  std::string out = "-";                 // "-": raw samples to stdout; else a SigMF base path
};

// Errors: an unknown receiver id, a span outside the scenario's navigation data, an I/O error
// (a closed pipe: the reader stopped).
gnss::Result<IfReport> stream_if(World& w, const IfStreamOptions& opt);

// "G1C,S1C" -> signals; errors name the bad entry.
gnss::Result<std::vector<gnss::Signal>> parse_signal_list(const std::string& text);

}  // namespace ldrn::sim
