#include "common/metrics/percentile.hpp"

#include <gtest/gtest.h>

namespace ldrn::metrics {
namespace {

std::vector<double> one_to(int n) {
  std::vector<double> v;
  for (int i = n; i >= 1; --i) v.push_back(i);  // unsorted on purpose
  return v;
}

TEST(Percentile, NearestRank) {
  EXPECT_EQ(percentile_nearest_rank(one_to(20), 95), 19.0);   // ceil(19.0) = 19, not 20
  EXPECT_EQ(percentile_nearest_rank(one_to(100), 95), 95.0);
  EXPECT_EQ(percentile_nearest_rank(one_to(301), 95), 286.0);  // ceil(285.95)
  EXPECT_EQ(percentile_nearest_rank(one_to(4), 50), 2.0);
  EXPECT_EQ(percentile_nearest_rank(one_to(7), 100), 7.0);
  EXPECT_EQ(percentile_nearest_rank(one_to(7), 0), 1.0);
  EXPECT_EQ(percentile_nearest_rank({5.0}, 95), 5.0);
  EXPECT_FALSE(percentile_nearest_rank({}, 95).has_value());
}

TEST(Percentile, LinearLikeNumpy) {
  EXPECT_DOUBLE_EQ(*percentile_linear(one_to(4), 50), 2.5);
  EXPECT_DOUBLE_EQ(*percentile_linear(one_to(20), 95), 19.05);   // numpy.percentile(1..20, 95)
  EXPECT_DOUBLE_EQ(*percentile_linear(one_to(301), 95), 286.0);  // 1 + 300 * 0.95
  EXPECT_FALSE(percentile_linear({}, 50).has_value());
}

TEST(RunLengths, MaximalRuns) {
  EXPECT_EQ(run_lengths({true, true, false, true, false, false, true, true, true}),
            (std::vector<std::size_t>{2, 1, 3}));
  EXPECT_TRUE(run_lengths({false, false}).empty());
  EXPECT_TRUE(run_lengths({}).empty());
  EXPECT_EQ(run_lengths({true}), (std::vector<std::size_t>{1}));
}

}  // namespace
}  // namespace ldrn::metrics
