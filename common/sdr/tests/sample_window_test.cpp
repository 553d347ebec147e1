// SampleWindow: what is addressable (first/end index, contents) follows the retention rule
// (trim to the retention once above 1.5x it; a gap restarts the window), whatever the buffer
// keeps physically. Checked against a direct model of the rule over random block sizes and gaps.
#include <gtest/gtest.h>

#include <deque>
#include <random>

#include "common/sdr/sample_window.hpp"

namespace ldrn::sdr {
namespace {

struct Model {  // the rule, with a deque of the addressable samples
  int64_t retain, first = 0;
  std::deque<SampleWindow::Sample> buf;
  int64_t end() const { return first + static_cast<int64_t>(buf.size()); }
  void append(int64_t first_index, const std::vector<SampleWindow::Sample>& block) {
    if (buf.empty() || first_index != end()) buf.clear(), first = first_index;
    const int64_t total = static_cast<int64_t>(buf.size() + block.size());
    if (total > retain + retain / 2) {
      const int64_t drop = std::min<int64_t>(total - retain, static_cast<int64_t>(buf.size()));
      buf.erase(buf.begin(), buf.begin() + drop);
      first += drop;
    }
    buf.insert(buf.end(), block.begin(), block.end());
  }
};

TEST(SampleWindow, AddressableSamplesFollowTheRetentionRule) {
  const unsigned seed = 20261217;
  std::mt19937 rng(seed);
  SCOPED_TRACE("seed " + std::to_string(seed));
  for (int64_t retain : {1, 7, 1000}) {
    SampleWindow w(retain);
    Model m{retain, 0, {}};
    int64_t next = 0;
    for (int b = 0; b < 3000; ++b) {
      const auto n = static_cast<size_t>(std::uniform_int_distribution<int>(0, static_cast<int>(retain) / 3 + 2)(rng));
      if (std::uniform_int_distribution<int>(0, 200)(rng) == 0) next += 5;  // a gap
      std::vector<SampleWindow::Sample> block(n);
      for (size_t i = 0; i < n; ++i) block[i] = {static_cast<int16_t>((next + static_cast<int64_t>(i)) % 30000), static_cast<int16_t>(b % 100)};
      w.append(next, block);
      m.append(next, block);
      next += static_cast<int64_t>(n);
      ASSERT_EQ(w.first_index(), m.first) << "block " << b;
      ASSERT_EQ(w.end_index(), m.end()) << "block " << b;
      ASSERT_TRUE(w.contains(m.first, m.end()));
      ASSERT_FALSE(w.contains(m.first - 1, m.end()));
      const auto v = w.view(m.first, m.end());
      ASSERT_TRUE(std::equal(v.begin(), v.end(), m.buf.begin(), m.buf.end())) << "block " << b;
    }
  }
}

}  // namespace
}  // namespace ldrn::sdr
