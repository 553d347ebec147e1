#include "rover/live/solution_msg.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "proto/convert.hpp"
#include "rover/output/solution_output.hpp"

namespace ldrn::rover {
namespace {

TEST(SolutionMsg, SameReportedPositionAsThePosRecord) {
  rtk::EpochSolution s;
  s.time = gnss::GpsTime::from_week_tow(2320, 116400.0);
  s.status = rtk::FixStatus::kFixed;
  s.r_ecef_m = {-3817680.727, 3562839.5216, 3650159.2407};
  s.cov_r_m2 << 1e-4, 2e-5, 0, 0, 1e-4, 0, 0, 0, 4e-4;  // not symmetric: symmetrised on the wire
  s.n_sats = 14;
  s.ratio = std::numeric_limits<double>::infinity();
  s.diag.nis_per_dof = std::numeric_limits<double>::quiet_NaN();
  s.diag.n_dd = 22;
  s.diag.age_s = 1.0;
  const gnss::Vec3 d_hen{1.5, 0.0, 0.0};
  const auto rec = pos_record(s, d_hen);
  ASSERT_TRUE(rec);
  const auto m = solution_msg(s, reported_position(s, d_hen), "rover1", "base1");
  EXPECT_EQ(m.r_ecef_m, rec->r_ecef_m);
  EXPECT_EQ(m.fix, proto::FixKind::kFixed);
  EXPECT_EQ(m.n_dd, 22);
  EXPECT_DOUBLE_EQ(m.age_of_data_s, 1.0);
  EXPECT_DOUBLE_EQ(m.ratio, 0.0);           // non-finite -> 0
  EXPECT_DOUBLE_EQ(m.test_statistic, 0.0);  // NaN never crosses
  EXPECT_DOUBLE_EQ(m.cov_r_m2(0, 1), m.cov_r_m2(1, 0));
  const auto w = proto::to_wire(m);  // validates as the writer does
  EXPECT_TRUE(w.ok()) << w.error().message();
}

TEST(SolutionMsg, FixKindOfEachStatus) {
  EXPECT_EQ(fix_kind(rtk::FixStatus::kNone), proto::FixKind::kNone);
  EXPECT_EQ(fix_kind(rtk::FixStatus::kSingle), proto::FixKind::kSingle);
  EXPECT_EQ(fix_kind(rtk::FixStatus::kFloat), proto::FixKind::kFloat);
}

}  // namespace
}  // namespace ldrn::rover
