#include "common/sdr/io/align.hpp"

#include <gtest/gtest.h>

#include "common/sdr/io/tests/io_test_util.hpp"

namespace ldrn::sdr::io {
namespace {
using gnss::GpsTime;

std::string write_band(const std::filesystem::path& dir, const std::string& name, double rate_hz, double tow_s,
                       std::int64_t samples) {
  auto j = testutil::meta_json(SampleType::kCi8, rate_hz);
  j["global"]["ldrn:start_gpst_week"] = 2269;
  j["global"]["ldrn:start_gpst_tow_s"] = tow_s;
  return testutil::write_sigmf(dir / name, j, samples);
}

TEST(Align, L1AndL2StartAtTheSameInstant) {
  const auto dir = testutil::scratch_dir();
  auto l1 = open_sigmf(write_band(dir, "l1", 4000.0, 100.0, 4000));   // 100.00 .. 101.00 s
  auto l2 = open_sigmf(write_band(dir, "l2", 4000.0, 100.25, 4000));  // 100.25 .. 101.25 s
  ASSERT_TRUE(l1.ok() && l2.ok());
  auto plan = plan_alignment({*timing_of(*l1), *timing_of(*l2)});
  ASSERT_TRUE(plan.ok()) << plan.error().message();
  EXPECT_EQ(plan->common_start_gpst, GpsTime::from_week_tow(2269, 100.25));
  EXPECT_EQ(plan->skip_samples, (std::vector<std::int64_t>{1000, 0}));
  EXPECT_NEAR(plan->residual_s[0], 0.0, 1e-12);
  ASSERT_TRUE(apply_alignment(*plan, {l1->source.get(), l2->source.get()}).ok());
  std::vector<SampleI16> b1, b2;
  auto r1 = l1->source->next_block(10, b1);
  auto r2 = l2->source->next_block(10, b2);
  ASSERT_TRUE(r1.ok() && r1->has_value() && r2.ok() && r2->has_value());
  EXPECT_EQ((*r1)->first_sample_index, 1000);  // the index stays the stream's own time base
  EXPECT_EQ((*r2)->first_sample_index, 0);
  EXPECT_EQ(b1[0].real(), testutil::expected_i(SampleType::kCi8, 1000));
  EXPECT_EQ(b2[0].real(), testutil::expected_i(SampleType::kCi8, 0));
}

TEST(Align, DifferentRatesRoundToTheNearestSample) {
  std::vector<StreamTiming> s{{"a", GpsTime::from_week_tow(2269, 10.0), 3e6, {}},
                              {"b", GpsTime::from_week_tow(2269, 10.0000005), 5e6, {}}};
  auto plan = plan_alignment(s);
  ASSERT_TRUE(plan.ok());
  EXPECT_EQ(plan->skip_samples, (std::vector<std::int64_t>{2, 0}));  // 1.5 samples rounds to 2
  EXPECT_NEAR(plan->residual_s[0], 2 / 3e6 - 0.5e-6, 1e-12);
  EXPECT_LE(std::abs(plan->residual_s[0]), 0.5 / 3e6 + 1e-12);
}

TEST(Align, StreamsThatDoNotOverlapAreAnError) {
  std::vector<StreamTiming> s{{"l1.sigmf-data", GpsTime::from_week_tow(2269, 10.0), 4e6, 4'000'000},
                              {"l2.sigmf-data", GpsTime::from_week_tow(2269, 11.0), 4e6, 4'000'000}};
  auto plan = plan_alignment(s);
  ASSERT_FALSE(plan.ok());
  EXPECT_NE(plan.error().message().find("l1.sigmf-data"), std::string::npos) << plan.error().message();
  EXPECT_NE(plan.error().message().find("l2.sigmf-data"), std::string::npos);
  s[1].start_gpst = GpsTime::from_week_tow(2269, 10.9);  // now 0.1 s overlap
  EXPECT_TRUE(plan_alignment(s).ok());
  EXPECT_FALSE(plan_alignment({}).ok());
}

TEST(Align, StartFromDatetimeWhenNoProjectKeys) {
  const auto dir = testutil::scratch_dir();
  auto j = testutil::meta_json(SampleType::kCi8, 1000.0);
  j["captures"][0]["core:datetime"] = "2021-12-02T08:47:00.500Z";
  auto a = open_sigmf(testutil::write_sigmf(dir / "a", j, 2000));
  j["captures"][0]["core:datetime"] = "2021-12-02T08:47:01.000Z";
  auto b = open_sigmf(testutil::write_sigmf(dir / "b", j, 2000));
  ASSERT_TRUE(a.ok() && b.ok());
  auto plan = plan_alignment({*timing_of(*a), *timing_of(*b)});
  ASSERT_TRUE(plan.ok());
  EXPECT_EQ(plan->skip_samples, (std::vector<std::int64_t>{500, 0}));
}

TEST(Align, ApplyChecksTheSourcesAreFresh) {
  const auto dir = testutil::scratch_dir();
  auto l1 = open_sigmf(write_band(dir, "l1", 1000.0, 0.0, 100));
  ASSERT_TRUE(l1.ok());
  ASSERT_TRUE(l1->source->skip(1).ok());
  AlignmentPlan plan{GpsTime::from_week_tow(2269, 0.0), {0}, {0.0}};
  EXPECT_FALSE(apply_alignment(plan, {l1->source.get()}).ok());
  EXPECT_FALSE(apply_alignment(plan, {}).ok());
}

}  // namespace
}  // namespace ldrn::sdr::io
