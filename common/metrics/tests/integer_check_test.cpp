#include "common/metrics/integer_check.hpp"

#include <gtest/gtest.h>

namespace ldrn::metrics {
namespace {

using gnss::GpsTime;
using gnss::SatId;

const GpsTime kT0 = GpsTime::from_week_tow(2320, 116400.0);
const SatId kG1{gnss::System::Gps, 1}, kG2{gnss::System::Gps, 2}, kG3{gnss::System::Gps, 3};

// Rover and base lock G1, G2, G3 on L1 at t0; the rover re-locks G2 at t0 + 2 s (new integer)
// and G3 goes reflected-only at t0 + 3 s.
AmbiguityTruth truth() {
  std::vector<LockRow> r = {
      {"ROVR", kT0, kG1, '1', 100, true}, {"ROVR", kT0, kG2, '1', 200, true}, {"ROVR", kT0, kG3, '1', 300, true},
      {"MAST", kT0, kG1, '1', 10, true},  {"MAST", kT0, kG2, '1', 20, true},  {"MAST", kT0, kG3, '1', 30, true},
      {"ROVR", kT0 + 2.0, kG2, '1', 250, true}, {"ROVR", kT0 + 3.0, kG3, '1', 301, false}};
  return AmbiguityTruth(r);
}

TEST(IntegerTruth, DoubleDifferenceOverLockEvents) {
  const auto t = truth();
  // (G2 - G1): (200 - 100) - (20 - 10) = 90, then (250 - 100) - 10 = 140 after the re-lock.
  EXPECT_EQ(t.dd("ROVR", "MAST", kG2, kG1, '1', kT0 + 1.0, 0.02), 90);
  EXPECT_EQ(t.dd("ROVR", "MAST", kG2, kG1, '1', kT0 + 2.0, 0.02), 140);
  EXPECT_EQ(t.dd("ROVR", "MAST", kG2, kG1, '1', kT0 + 1.99, 0.02), 140);  // within the tolerance of the event
  EXPECT_FALSE(t.dd("ROVR", "MAST", kG2, kG1, '1', kT0 - 1.0, 0.02));     // before any lock
  EXPECT_FALSE(t.dd("ROVR", "MAST", kG3, kG1, '1', kT0 + 3.0, 0.02));     // reflected-only: no true integer
  EXPECT_EQ(t.dd("ROVR", "MAST", kG3, kG1, '1', kT0 + 2.5, 0.02), (300 - 100) - (30 - 10));
  EXPECT_FALSE(t.dd("ROVR", "MAST", kG2, kG1, '2', kT0 + 1.0, 0.02));     // band never locked
  EXPECT_FALSE(t.dd("ROVR", "ALTM", kG2, kG1, '1', kT0 + 1.0, 0.02));     // unknown base
}

// Four fixed epochs: right integers; one DD off by one cycle with a 3 cm error (a proxy
// success, an integer failure); only unknown DDs; no rows at all.
TEST(IntegerScore, WrongIntegerInsideTheThresholdIsAFailure) {
  Score s;
  s.epochs = 5;
  for (int i = 0; i < 5; ++i) {
    EpochResult e;
    e.t = kT0 + 0.5 + static_cast<double>(i) * 0.2;
    e.state = i == 4 ? EpochState::kFloat : EpochState::kSuccess;
    s.per_epoch.push_back(e);
  }
  const double dt = 0.005;  // the rover's rows 5 ms off the epochs: matched within the tolerance
  const std::vector<FixedDdRow> fixed = {
      {kT0 + 0.5 + dt, kG2, kG1, '1', 90}, {kT0 + 0.5 + dt, kG3, kG1, '1', 180},  // right
      {kT0 + 0.7 + dt, kG2, kG1, '1', 91}, {kT0 + 0.7 + dt, kG3, kG1, '1', 180},  // one wrong
      {kT0 + 0.9 + dt, kG2, kG1, '2', 7},                                          // unknown
      {kT0 + 1.3 + dt, kG2, kG1, '1', 0}};                                          // float epoch: ignored
  const auto r = score_integers(s, fixed, truth(), "ROVR", "MAST", 0.02);
  EXPECT_EQ(r.fixed_checked, 2u);
  EXPECT_EQ(r.fixed_unchecked, 2u);
  EXPECT_EQ(r.failures, 1u);
  EXPECT_EQ(r.failures_within_threshold, 1u);
  EXPECT_EQ(r.dd_judged, 4u);
  EXPECT_EQ(r.dd_wrong, 1u);
  EXPECT_EQ(r.dd_unknown, 1u);
  ASSERT_TRUE(r.p_f_integer.has_value());
  EXPECT_DOUBLE_EQ(*r.p_f_integer, 0.2);
}

}  // namespace
}  // namespace ldrn::metrics
