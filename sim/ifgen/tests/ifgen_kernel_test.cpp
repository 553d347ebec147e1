// The IF generator's Highway kernels (ifgen_kernel.hpp) against the plain loops they replace:
// bit-identical floats and integers on random inputs (property test, seed printed).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

#include "sim/ifgen/ifgen_kernel.hpp"

namespace ldrn::sim::detail {
namespace {

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

TEST(IfgenKernel, RenderPathMatchesThePlainLoopBitForBit) {
  const unsigned seed = 20261217;
  std::printf("seed %u\n", seed);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(-3.0f, 3.0f);
  const int kTrig = 1 << kTrigBits;
  std::vector<float> ct(kTrig), st(kTrig);
  for (size_t i = 0; i < ct.size(); ++i) {
    const double a = 2 * M_PI * (static_cast<double>(i) + 0.5) / kTrig;
    ct[i] = static_cast<float>(std::cos(a)), st[i] = static_cast<float>(std::sin(a));
  }
  for (int trial = 0; trial < 200; ++trial) {
    const size_t n = 1 + rng() % 5003;
    // units per sample from 0.2 to 1.4 (both kernel paths: in-register lookup below 1, gather above)
    const double ups = 0.2 + 1.2 * std::uniform_real_distribution<double>(0, 1)(rng);
    RenderArgs a;
    a.acc = rng() >> 32;
    a.step = static_cast<uint64_t>(ups * 4294967296.0);
    a.ph = static_cast<uint32_t>(rng());
    a.pstep = static_cast<uint32_t>(rng());
    const size_t count = static_cast<size_t>(((a.acc + a.step * n) >> 32) + 2);
    std::vector<float> vals(count + kMaxLanes, 0.0f);
    for (size_t k = 0; k < count; ++k) vals[k] = u(rng);
    std::vector<float> I0(n), Q0(n);
    for (size_t i = 0; i < n; ++i) I0[i] = u(rng), Q0[i] = u(rng);
    std::vector<float> I1 = I0, Q1 = Q0;
    uint64_t acc = a.acc;
    uint32_t ph = a.ph;
    for (size_t i = 0; i < n; ++i) {
      const float x = vals[acc >> 32];
      const uint32_t k = ph >> (32 - kTrigBits);
      I0[i] += x * ct[k];
      Q0[i] += x * st[k];
      acc += a.step;
      ph += a.pstep;
    }
    a.vals = vals.data(), a.cos_t = ct.data(), a.sin_t = st.data(), a.I = I1.data(), a.Q = Q1.data(), a.n = n;
    render_path(a);
    ASSERT_TRUE(same_bits(I0, I1) && same_bits(Q0, Q1)) << "trial " << trial << " n " << n << " units/sample " << ups;
  }
}

TEST(IfgenKernel, FirAndQuantiseMatchThePlainLoopsBitForBit) {
  const unsigned seed = 7;
  std::printf("seed %u\n", seed);
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.0f, 1.0f);
  for (int trial = 0; trial < 50; ++trial) {
    const size_t n = 1 + rng() % 5003, nt = 1 + 2 * (rng() % 12);
    std::vector<float> taps(nt), x(n + nt - 1);
    for (auto& t : taps) t = g(rng) * 0.2f;
    for (auto& v : x) v = g(rng);
    std::vector<float> want(n), got(n);
    for (size_t i = 0; i < n; ++i) {
      float s = 0;
      for (size_t k = 0; k < nt; ++k) s += taps[k] * x[i + nt - 1 - k];
      want[i] = s;
    }
    fir(x.data(), taps.data(), nt, got.data(), n);
    ASSERT_TRUE(same_bits(want, got)) << "trial " << trial;
    // gain so that some samples clip (|x| > 127) and some round at exact halves
    std::vector<float> fq(n);
    for (auto& v : fq) v = std::round(g(rng) * 60.0f) + (rng() % 2 ? 0.5f : 0.25f);
    const float gain = 40.0f, lim = 127.0f;
    std::vector<int32_t> q(2 * n);
    const int64_t clipped = quantise(got.data(), fq.data(), gain, lim, q.data(), n);
    int64_t want_clipped = 0;
    for (size_t i = 0; i < n; ++i) {
      const float a = got[i] * gain, b = fq[i] * gain;
      if (a > lim || a < -lim || b > lim || b < -lim) ++want_clipped;
      ASSERT_EQ(q[2 * i], static_cast<int32_t>(std::lrint(std::clamp(a, -lim, lim)))) << i;
      ASSERT_EQ(q[2 * i + 1], static_cast<int32_t>(std::lrint(std::clamp(b, -lim, lim)))) << i;
    }
    EXPECT_EQ(clipped, want_clipped);
    EXPECT_GT(want_clipped, 0);
  }
}

}  // namespace
}  // namespace ldrn::sim::detail
