#pragma once
// `ldrn_receiver_truth --trace TRACE.csv --scenario S --rx ID[:SEED] [--label L] --out-dir DIR`:
// the I/O edge of phase_recovery.hpp. A receiver's channel trace (ldrn_receiver --trace on
// `ldrn_sim if S --receiver ID`, whose sample clock is GPS time: the trace header carries the
// first sample's GPS time) against the scenario's own truth (ScenarioChannelSource, evaluated at
// every trace instant: the direct path's state, C/N0 and carrier phase).
// Writes DIR/recovery_events.csv (one row per return: label, sat, signal, family, t_return_s,
// blocked_s, present_s, kept, recovery_s), DIR/slips.csv (every unflagged jump), and
// DIR/recovery_summary.csv (one row per family) and prints the summary.
#include <cstdint>
#include <optional>
#include <string>

#include "tools/receiver_truth/phase_recovery.hpp"

namespace ldrn::receiver_truth {

struct TraceScoringArgs {
  std::string trace, scenario, length = "short", receiver = "rover", label = "run", out_dir = ".";
  std::optional<uint64_t> seed;
  std::optional<double> visible_cn0_dbhz;  // default: the scenario's track threshold
  RecoveryOptions recovery;
};

int run_trace_scoring(const TraceScoringArgs& a);

}  // namespace ldrn::receiver_truth
