#pragma once
// `ldrn_receiver_truth --scenario S --rx ID=RINEX ... --calibration-out FILE`: the I/O edge of
// the receiver calibration (sim/receiver_model). The receivers' RINEX (ldrn_receiver on
// `ldrn_sim if S --receiver ID`) against the scenario's own truth (ScenarioChannelSource: the
// direct path of every line-of-sight signal, the path state and C/N0 of every signal at every
// epoch), turned into the samples of sim/receiver_model/calibration_stats.hpp:
//   * re-acquisition events: a signal present again (line of sight or reflected, C/N0 >= the
//     scenario's track threshold) after at least min_blockage_s absent, at an epoch where the
//     receiver has no pseudorange of it (it lost it; if it still has one the event is "coasted"
//     and only counted), at least warmup_s after the receiver's first epoch (no cold start);
//     the delays to the first pseudorange and to the first phase without LLI bit 1, censored at
//     the end of the presence run (or of the receiver's consecutive output for the half cycle);
//   * noise: residuals of line-of-sight signals with no reflection in the channel (no multipath:
//     the thermal and dynamic noise alone), settle_s after the arc's start, arcs without slips,
//     half cycle resolved;
//   * phase steps: consecutive epochs of an arc (both line of sight), slip = step above 1/4 cycle
//     (a run of such steps is one slip);
//   noise and steps only from epochs with at least min_signals line-of-sight residuals (the
//   receiver clock of the residuals is a median over the epoch's signals).
// Then one measured row per family, keyed by the receiver mode the options describe
// (receiver_mode_of: wipeoff.enabled, vector + channel.carrier_adaptive, G2L among the signals),
// and, for a receiver without wipeoff, one theory row per family for the same receiver with data
// wipeoff (derive_wipeoff_row), written with a header saying how the file was made. Files of
// several receiver modes are merged by deploy/experiments/merge_receiver_calibrations.py.
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/gnss/result.hpp"
#include "common/sdr/config/receiver_config.hpp"
#include "sim/scenario/scenario.hpp"

namespace ldrn::receiver_truth {

struct ScenarioCalibrationArgs {
  std::string scenario;   // path of the scenario TOML
  std::string length = "short";
  struct Input {
    std::string receiver;           // "rover" or a station id ("MAST")
    std::optional<uint64_t> seed;   // the scenario seed of this run (default: the scenario's)
    std::string rinex;
  };
  std::vector<Input> inputs;
  std::string out_file;   // the calibration (TOML)
  std::string out_dir;    // events.csv, noise_bins.csv (optional)
  std::string made_with;  // the command lines, for the header
  double settle_s = 5, min_blockage_s = 0.2, warmup_s = 10;
  int min_signals = 5;  // epochs with fewer line-of-sight residuals are left out (the clock solve needs them)
  double wipeoff_integration_s = 0.01;  // T_a of the wiped data signals (issue 10: 10 ms)
};

// The receiver mode (Table-1 switches) of the IF receiver's options; an error for a combination no
// calibration row describes (vector tracking with a fixed B_theta; G2L and G2X together).
gnss::Result<sim::ReceiverMode> receiver_mode_of(const sdr::ReceiverOptions& rx);

// Prints a summary; returns the process exit code.
int run_scenario_calibration(const ScenarioCalibrationArgs& a, const sdr::ReceiverOptions& rx);

}  // namespace ldrn::receiver_truth
