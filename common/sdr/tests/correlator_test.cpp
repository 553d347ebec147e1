// Property tests of the fast correlator against the double-precision reference, with a bound
// derived from the fast kernel's fixed-point formats (correlator.hpp):
//   |fast - ref|_{t,k} <= eps_c sum_n |x_n| + sum_{n ambiguous} 2 |x_n| (1 + eps_c) + 1e-9 sum_n |x_n|
// eps_c = carrier_error_bound() (per-sample phasor error, amplitude rounding + half a bin);
// "ambiguous" = samples whose exact slot position lies within kCodePositionErrorSlots of a slot
// boundary (the only ones whose code index may differ); the last term covers double rounding.
// Each case also checks that a wrong kernel would fail: the reference with a tap one slot off, or
// with the carrier sign flipped, lies outside the bound in (nearly) every case.
#include "common/sdr/correlator.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <stdexcept>

#include <hwy/targets.h>

#include "common/gnss/constants.hpp"

namespace ldrn::sdr {
namespace {
namespace sig = gnss::signals;
using cs16 = std::complex<int16_t>;

uint64_t test_seed() {
  if (const char* s = std::getenv("LDRN_TEST_SEED")) return std::strtoull(s, nullptr, 10);
  return static_cast<uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count());
}

SignalSpec spec(gnss::System s, int prn, const gnss::Signal& g) { return *signal_spec({s, prn}, g); }

struct Case {
  std::vector<cs16> x;
  NcoSegment nco;
  std::vector<const CodeTable*> tables;
  std::vector<double> taps;
};

// Signal (the tables at amplitude amp on the given NCO, plus noise), rounded and clamped to int16.
std::vector<cs16> synth(size_t n, const NcoSegment& nco, const std::vector<const CodeTable*>& tables, double amp,
                        double noise_sigma, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<cs16> x(n);
  for (size_t i = 0; i < n; ++i) {
    const double nd = static_cast<double>(i);
    double v = 0;
    for (const auto* t : tables) {
      const auto len = static_cast<int64_t>(t->slots.size());
      const auto k = static_cast<int64_t>(std::floor(nco.code_phase_slots + nd * nco.code_step_slots));
      v += t->slots[static_cast<size_t>(((k % len) + len) % len)];
    }
    const std::complex<double> s =
        amp * v * std::polar(1.0, 2 * gnss::kPi * (nco.carrier_phase_cyc + nd * nco.carrier_step_cyc)) +
        noise_sigma * std::complex<double>(g(rng), g(rng));
    const auto clamp = [](double a) { return static_cast<int16_t>(std::clamp(std::lround(a), -2048L, 2048L)); };
    x[i] = cs16(clamp(s.real()), clamp(s.imag()));
  }
  return x;
}

// The bound above, per output.
std::vector<double> bounds(const Case& c) {
  const double eps = carrier_error_bound();
  double sum_abs = 0;
  for (auto v : c.x) sum_abs += std::abs(std::complex<double>(v.real(), v.imag()));
  std::vector<double> b(c.tables.size() * c.taps.size(), (eps + 1e-9) * sum_abs);
  for (size_t k = 0; k < c.taps.size(); ++k) {
    double amb = 0;
    for (size_t i = 0; i < c.x.size(); ++i) {
      const double u = c.nco.code_phase_slots + c.taps[k] + static_cast<double>(i) * c.nco.code_step_slots;
      if (std::abs(u - std::round(u)) < kCodePositionErrorSlots + 1e-9)
        amb += 2 * (1 + eps) * std::abs(std::complex<double>(c.x[i].real(), c.x[i].imag()));
    }
    for (size_t t = 0; t < c.tables.size(); ++t) b[t * c.taps.size() + k] += amb;
  }
  return b;
}

std::vector<std::complex<double>> run(const Case& c, bool fast) {
  std::vector<std::complex<double>> out(c.tables.size() * c.taps.size());
  (fast ? correlate : correlate_reference)(c.x, c.nco, c.tables, c.taps, out);
  return out;
}

bool within(const std::vector<std::complex<double>>& a, const std::vector<std::complex<double>>& b,
            const std::vector<double>& bound) {
  for (size_t i = 0; i < a.size(); ++i)
    if (!(std::abs(a[i] - b[i]) <= bound[i])) return false;
  return true;
}

// Run for every Highway target compiled in and supported by this CPU (AVX3 16 lanes, AVX2 8,
// SSE4 4, ...): the lane count decides between the in-register and the gather code lookup.
class CorrelatorTargets : public ::testing::TestWithParam<int64_t> {
 protected:
  void SetUp() override { hwy::SetSupportedTargetsForTest(GetParam()); }
  void TearDown() override { hwy::SetSupportedTargetsForTest(0); }
};

TEST_P(CorrelatorTargets, FastMatchesReferenceWithinQuantisationBound) {
  const uint64_t seed = test_seed();
  std::printf("target %s, seed %llu (set LDRN_TEST_SEED to repeat)\n", hwy::TargetName(GetParam()),
              static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const std::vector<SignalSpec> specs = {
      spec(gnss::System::Gps, 3, sig::kGpsL1CA),    spec(gnss::System::Sbas, 133, sig::kSbasL1),
      spec(gnss::System::Galileo, 7, sig::kGalE1BC), spec(gnss::System::Gps, 12, sig::kGpsL2CML),
      spec(gnss::System::Gps, 9, sig::kGpsL2CL),    spec(gnss::System::Galileo, 2, sig::kGalE1C)};
  const int cases = 150;
  int tap_caught = 0, sign_caught = 0;
  for (int ci = 0; ci < cases; ++ci) {
    const auto& s = specs[static_cast<size_t>(ci) % specs.size()];
    const double fs = 2e6 + 18e6 * u01(rng);
    const double doppler = -10e3 + 20e3 * u01(rng);
    const double f_if = u01(rng) < 0.5 ? 0.0 : (-0.25 + 0.5 * u01(rng)) * fs;
    Case c;
    for (const auto& comp : s.components) c.tables.push_back(&comp.table);
    const auto longest = static_cast<double>(s.longest_table_slots());
    c.nco.carrier_phase_cyc = -3 + 6 * u01(rng);
    c.nco.carrier_step_cyc = (f_if + doppler) / fs;
    c.nco.code_phase_slots = -longest + 3 * longest * u01(rng);
    c.nco.code_step_slots = s.slot_rate_hz * (1 + doppler / s.carrier_hz) / fs;
    const double chip = s.slots_per_chip;  // slots per chip
    const double d = 0.5 * chip * (0.2 + 1.8 * u01(rng));
    c.taps = s.slots_per_chip > 1 && s.signal.sys == gnss::System::Galileo
                 ? std::vector<double>{2 * d, d, 0.0, -d, -2 * d}
                 : std::vector<double>{d, 0.0, -d};
    const double period_samples = s.code_period_s * fs;
    const auto n = static_cast<size_t>(1 + std::floor(u01(rng) * std::min(period_samples, 40000.0)));
    const double amp = 50 + 450 * u01(rng);
    const double noise = 300 * u01(rng);
    c.x = synth(n, c.nco, c.tables, amp, noise, rng);
    const auto ref = run(c, false);
    const auto fast = run(c, true);
    const auto b = bounds(c);
    for (size_t i = 0; i < ref.size(); ++i)
      ASSERT_LE(std::abs(fast[i] - ref[i]), b[i])
          << "case " << ci << " " << s.signal.to_string() << " fs " << fs << " n " << n << " output " << i
          << " ref " << ref[i] << " fast " << fast[i] << " (seed " << seed << ")";
    // a tap one slot off, or the carrier conjugated, must not pass the same bound
    Case off = c;
    for (auto& t : off.taps) t += 1;
    if (!within(fast, run(off, false), b)) ++tap_caught;
    Case flip = c;
    flip.nco.carrier_phase_cyc = -c.nco.carrier_phase_cyc, flip.nco.carrier_step_cyc = -c.nco.carrier_step_cyc;
    if (!within(fast, run(flip, false), b)) ++sign_caught;
  }
  std::printf("wrong-kernel detection: tap+1 %d/%d, carrier sign %d/%d\n", tap_caught, cases, sign_caught, cases);
  EXPECT_GE(tap_caught, cases * 95 / 100);
  EXPECT_GE(sign_caught, cases * 95 / 100);
}

// Code steps just below one slot per sample (E1 B+C at 2.05-2.3 Msps, as the network stations'
// 2.1 Msps): where a vector's taps together span more slots than lanes but each tap's do not (the
// kernel's per-tap window loads), and just above (gathers).
TEST_P(CorrelatorTargets, FastMatchesReferenceNearOneSlotPerSample) {
  const uint64_t seed = test_seed();
  std::printf("target %s, seed %llu (set LDRN_TEST_SEED to repeat)\n", hwy::TargetName(GetParam()),
              static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const auto s = spec(gnss::System::Galileo, 11, sig::kGalE1BC);
  for (int ci = 0; ci < 40; ++ci) {
    const double fs = 1.9e6 + 0.4e6 * u01(rng);
    const double doppler = -5e3 + 10e3 * u01(rng);
    Case c;
    for (const auto& comp : s.components) c.tables.push_back(&comp.table);
    c.nco.carrier_phase_cyc = u01(rng);
    c.nco.carrier_step_cyc = doppler / fs;
    c.nco.code_phase_slots = static_cast<double>(s.longest_table_slots()) * u01(rng);
    c.nco.code_step_slots = s.slot_rate_hz * (1 + doppler / s.carrier_hz) / fs;
    const double d = 0.1 + 0.2 * u01(rng);  // slots
    c.taps = {d, 0.0, -d};
    const auto n = static_cast<size_t>(s.code_period_s * fs);
    c.x = synth(n, c.nco, c.tables, 100 + 300 * u01(rng), 200 * u01(rng), rng);
    const auto ref = run(c, false);
    const auto fast = run(c, true);
    const auto b = bounds(c);
    for (size_t i = 0; i < ref.size(); ++i)
      ASSERT_LE(std::abs(fast[i] - ref[i]), b[i]) << "case " << ci << " fs " << fs << " output " << i << " (seed " << seed << ")";
  }
}

INSTANTIATE_TEST_SUITE_P(Highway, CorrelatorTargets, ::testing::ValuesIn(hwy::SupportedAndGeneratedTargets()),
                         [](const ::testing::TestParamInfo<int64_t>& i) { return std::string(hwy::TargetName(i.param)); });

// A clean synthetic C/A signal at the NCO: |prompt| = N A within the quantisation loss
// (carrier eps_c per sample and the rounding of x to integers, |dx| <= sqrt(2)/2).
TEST(Correlator, PromptOfCleanSignalIsNTimesAmplitude) {
  for (const auto& [g, sat, fs] : {std::tuple{sig::kGpsL1CA, 5, 4e6}, std::tuple{sig::kGpsL1CA, 17, 10e6},
                                   std::tuple{sig::kGpsL2CML, 26, 5e6}}) {
    const auto s = spec(gnss::System::Gps, sat, g);
    std::mt19937_64 rng(1);
    Case c;
    for (const auto& comp : s.components) c.tables.push_back(&comp.table);
    c.nco = {0.3, 1234.5 / fs, 100.25, s.slot_rate_hz * (1 + 1234.5 / s.carrier_hz) / fs};
    c.taps = {1.0, 0.0, -1.0};
    const double amp = 1000;
    c.x = synth(static_cast<size_t>(s.code_period_s * fs), c.nco, c.tables, amp, 0.0, rng);
    const auto out = run(c, true);
    const double n = static_cast<double>(c.x.size());
    // the summed tables' mean square: 1 for C/A; CM + CL fill every slot once -> 1 per table pair,
    // each table's own prompt carries half of it
    const double share = static_cast<double>(c.tables.size() == 1 ? 1.0 : 0.5);
    const double tol = n * (amp * carrier_error_bound() + std::sqrt(0.5)) + 2 * amp * 2;  // + table edge slots
    for (size_t t = 0; t < c.tables.size(); ++t) {
      const double p = std::abs(out[t * 3 + 1]);
      std::printf("%s fs %.0f table %zu: |P| %.1f, N A share %.1f, loss %.2e\n", g.to_string().c_str(), fs, t, p,
                  n * amp * share, 1 - p / (n * amp * share));
      EXPECT_NEAR(p, n * amp * share, tol * share + 2 * amp);
      // early/late one slot off on BPSK: the code's autocorrelation, near zero
      if (g == sig::kGpsL1CA) {
        EXPECT_LT(std::abs(out[0]), 65.5 / 1023 * n * amp);  // Gold code off-peak <= 65/1023
      }
    }
  }
}

// A segment longer than the kernel's 2^21 samples (1.1 s of CL at 2 Msps) is correlated in parts
// with the NCO advanced; same bound as above.
TEST(Correlator, LongSegmentWithinBound) {
  const auto s = spec(gnss::System::Gps, 9, sig::kGpsL2CL);
  std::mt19937_64 rng(7);
  Case c;
  c.tables = {&s.components[0].table};
  const double fs = 2e6, fd = -2345.6;
  c.nco = {0.7, fd / fs, 1234567.89, s.slot_rate_hz * (1 + fd / s.carrier_hz) / fs};
  c.taps = {0.5, 0.0, -0.5};
  c.x = synth(2'200'000, c.nco, c.tables, 200, 100, rng);
  const auto ref = run(c, false);
  const auto fast = run(c, true);
  const auto b = bounds(c);
  for (size_t i = 0; i < ref.size(); ++i) EXPECT_LE(std::abs(fast[i] - ref[i]), b[i]) << i;
  EXPECT_GT(std::abs(ref[1]), 0.4 * 200 * 2.2e6);  // the prompt: half the slots are CL
}

TEST(Correlator, PreconditionsAreChecked) {
  const auto s = spec(gnss::System::Gps, 1, sig::kGpsL1CA);
  std::vector<const CodeTable*> tables{&s.components[0].table};
  std::vector<double> taps{0.0};
  std::vector<std::complex<double>> out(1), out2(2);
  std::vector<cs16> x(100, cs16(10, -10));
  NcoSegment nco{0, 0.01, 0, 0.25};
  EXPECT_NO_THROW(correlate(x, nco, tables, taps, out));
  EXPECT_THROW(correlate(x, nco, tables, taps, out2), std::invalid_argument);
  x[50] = cs16(0, -2049);
  EXPECT_THROW(correlate(x, nco, tables, taps, out), std::invalid_argument);
  x[50] = cs16(0, 0);
  NcoSegment bad = nco;
  bad.code_step_slots = 0;
  EXPECT_THROW(correlate_reference(x, bad, tables, taps, out), std::invalid_argument);
  bad = nco;
  bad.carrier_step_cyc = 0.5;
  EXPECT_THROW(correlate(x, bad, tables, taps, out), std::invalid_argument);
  std::vector<double> wide{-20.0, 20.0};
  EXPECT_THROW(correlate(x, nco, tables, wide, out2), std::invalid_argument);
}

TEST(Correlator, EmptySegmentGivesZeros) {
  const auto s = spec(gnss::System::Gps, 1, sig::kGpsL1CA);
  std::vector<const CodeTable*> tables{&s.components[0].table};
  std::vector<double> taps{0.5, 0.0, -0.5};
  std::vector<std::complex<double>> out(3, {1.0, 1.0});
  correlate({}, NcoSegment{0, 0, 0, 0.25}, tables, taps, out);
  for (auto v : out) EXPECT_EQ(v, std::complex<double>(0.0, 0.0));
}

}  // namespace
}  // namespace ldrn::sdr
