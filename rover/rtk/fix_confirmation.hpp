#pragma once
// Confirmed carried fixes (RtkOptions ambiguity_mode = confirmed; engine.hpp "Confirmed carried
// fixes"): which of two engines' solutions of one epoch to publish.
//
// The epoch engine (one epoch of integers, fix probation) and a persistent-mode engine run side by
// side on the same data. The persistent engine fixes more (its float ambiguities carry across
// epochs) but its wrong fixes persist: a carried wrong set keeps re-validating itself. The epoch
// engine's fixes rest on one epoch each. So a persistent fix is taken only where an epoch fix has
// vouched for the persistent engine's current run:
//   - a confirmation: both engines fixed at the same epoch, positions within tolerance_m;
//   - the persistent engine's fix is published at an epoch the epoch engine leaves unfixed when
//     it has been fixed at every epoch since the last confirmation, and that confirmation is at
//     most window_s old if it closed a run of ≥ 2 consecutive confirmations, window_single_s if
//     it stood alone (a first fix of the epoch engine's run, not yet borne out by the next epoch);
//   - the run ends at the first epoch the persistent engine is not fixed, or both are fixed and
//     disagree.
// Where the epoch engine is fixed its solution is published: this adds fixes, it never replaces one.
//
// Units: metres, seconds. Pure: no state but the confirmation's.
#include <optional>

#include "common/gnss/frames.hpp"
#include "common/gnss/time.hpp"

namespace ldrn::rtk {

struct FixConfirmationOptions {
  double tolerance_m = 0.05;
  double window_s = 30.0;
  double window_single_s = 1.0;
};

class FixConfirmation {
 public:
  explicit FixConfirmation(FixConfirmationOptions o) : o_(o) {}
  // One epoch, in time order: true when the persistent engine's solution is to be published.
  bool take_carried(const gnss::GpsTime& t, bool epoch_fixed, const gnss::Vec3& r_epoch, bool carried_fixed,
                    const gnss::Vec3& r_carried);
  // Consecutive confirmations up to the last one (0: none in force).
  int strength() const { return confirmed_at_ ? strength_ : 0; }

 private:
  FixConfirmationOptions o_;
  std::optional<gnss::GpsTime> confirmed_at_;
  int agreeing_ = 0;  // consecutive epochs up to this one on which both were fixed and agreed
  int strength_ = 0;  // agreeing_ at the last confirmation
};

}  // namespace ldrn::rtk
