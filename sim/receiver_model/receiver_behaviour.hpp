#pragma once
// What the observation-level simulator's receiver does with a signal (sim/obs/observer.cpp):
// how long after a signal's return the first pseudorange comes, how long the half cycle stays
// unresolved (RINEX LLI bit 1), the code and phase noise at a C/N0, the chance of an unflagged
// cycle slip. Two models ([receiver] model in the scenario):
//   * calibrated: drawn from a ReceiverCalibration (receiver_calibration.hpp), the row of the
//     signal's family and the receiver's mode (wipeoff, carrier loop, L2C components); delays by inverse CDF of the quantile
//     table (u < 1 - tail: at(u / (1 - tail)); else horizon (1 + E), E ~ Exp(1)), noise
//     sigma(C/N0) from the fits, slip probability rate(C/N0) dt (Poisson, one per epoch at most);
//   * ideal: the perfect receiver the simulator played before issue 10: output
//     channel.reacquisition_s after the return, never a half cycle, the thermal-noise formulas of
//     error_models.hpp with [noise] (20 ms integration for every signal), no slips.
// Pure: the caller passes uniform numbers in [0, 1), so the random streams stay its own.
#include <memory>
#include <optional>

#include "common/gnss/ids.hpp"
#include "common/gnss/result.hpp"
#include "sim/receiver_model/receiver_calibration.hpp"
#include "sim/scenario/scenario.hpp"

namespace ldrn::sim {

SignalKind family_of(const gnss::Signal& s);

struct ReacquisitionDraw {
  double code_lock_s = 0;   // from the return to the first output
  double half_cycle_s = 0;  // from the first output to the polarity's resolution (0: none)
};

class ReceiverBehaviour {
 public:
  // The ideal receiver of the scenario's [noise] and [channel].
  static ReceiverBehaviour ideal(const NoiseOptions& noise, double reacquisition_s);
  // Calibrated: every family in `families` must have a row for `mode` (at `site`, else the row
  // without a site: ReceiverCalibration::find), else an error naming the file, the family and the mode.
  static gnss::Result<ReceiverBehaviour> calibrated(std::shared_ptr<const ReceiverCalibration> cal, const ReceiverMode& mode,
                                                    const std::vector<SignalKind>& families, const std::string& file,
                                                    CalibrationSite site = CalibrationSite::kAny);
  static gnss::Result<ReceiverBehaviour> calibrated(std::shared_ptr<const ReceiverCalibration> cal, WipeoffMode wipeoff,
                                                    const std::vector<SignalKind>& families, const std::string& file) {
    return calibrated(std::move(cal), ReceiverMode{wipeoff}, families, file);
  }

  bool is_ideal() const { return !cal_; }
  WipeoffMode mode() const { return mode_.wipeoff; }
  const ReceiverMode& receiver_mode() const { return mode_; }
  // blocked_s: how long the signal was away (infinite for a first appearance); with the file's
  // coasted share for that length the receiver still has it (delay 0, no half cycle).
  ReacquisitionDraw draw_reacquisition(SignalKind f, double blocked_s, double u_coast, double u_delay, double u_exp,
                                       double u_half) const;
  double code_sigma_m(const gnss::Signal& s, double cn0_dbhz) const;
  double phase_sigma_cyc(const gnss::Signal& s, double cn0_dbhz) const;
  // Probability of a slip within dt at this C/N0, and the share of slips that are half cycles.
  double slip_probability(SignalKind f, double cn0_dbhz, double dt_s) const;
  double half_cycle_slip_share(SignalKind f) const;
  // When the receiver flags an unflagged slip later (LLI loss of lock, the phase back on a whole
  // cycle): the delay drawn from the row's slip_flag_* (u uniform in [0, 1)); none when the row
  // has none measured or u falls in the never-flagged tail.
  std::optional<double> slip_flag_delay_s(SignalKind f, double u) const;
  // The receiver's telemetry check of the data polarity (ReceiverOptions::half_cycle_polarity_flag):
  // a half-cycle slip at receiver time of week t_s inverts the data of every frame after it, and
  // the receiver flags it when the first whole frame after the slip is decoded:
  //   delay = (ceil(t / T) - t / T) T + T,  T = frame_period_s(f)
  // (the frame in progress holds both polarities). None when off or for the ideal receiver (no
  // slips). Deterministic: no draw, so the random streams are those of before.
  std::optional<double> polarity_flag_delay_s(SignalKind f, double t_s) const;
  // LNAV subframe 6 s (GPS L1 C/A), SBAS message 1 s, CNAV message 12 s (L2C), I/NAV page 2 s (E1).
  static double frame_period_s(SignalKind f);
  void set_polarity_flag(bool on) { polarity_flag_ = on; }
  const FamilyCalibration* row(SignalKind f) const;

 private:
  NoiseOptions noise_;
  double reacquisition_s_ = 0.2;
  std::shared_ptr<const ReceiverCalibration> cal_;
  ReceiverMode mode_;
  bool polarity_flag_ = false;
  const FamilyCalibration* rows_[4] = {nullptr, nullptr, nullptr, nullptr};
};

}  // namespace ldrn::sim
