#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "common/rinex/obs.hpp"
#include "ldrn_server/archive/obs_codec.hpp"

namespace ldrn::server::obs_codec {
namespace {

std::vector<gnss::ObsEpoch> real_epochs() {
  auto e = rinex::read_obs("tests/data/matrtklib_static/base.obs");
  EXPECT_TRUE(e.ok()) << (e.ok() ? "" : e.error().message());
  return e.ok() ? std::move(*e) : std::vector<gnss::ObsEpoch>{};
}

// Bit-equal doubles (or both absent).
void expect_same(const std::optional<double>& a, const std::optional<double>& b, const std::string& what) {
  ASSERT_EQ(a.has_value(), b.has_value()) << what;
  if (a) {
    EXPECT_EQ(*a, *b) << what;
  }
}
void expect_same(const std::vector<gnss::SatObs>& a, const std::vector<gnss::SatObs>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].sat, b[i].sat);
    ASSERT_EQ(a[i].signals.size(), b[i].signals.size()) << a[i].sat.to_string();
    for (size_t k = 0; k < a[i].signals.size(); ++k) {
      const auto& x = a[i].signals[k];
      const auto& y = b[i].signals[k];
      const std::string w = a[i].sat.to_string() + " " + x.sig.code();
      ASSERT_EQ(x.sig, y.sig) << w;
      expect_same(x.pseudorange_m, y.pseudorange_m, w + " pr");
      expect_same(x.carrier_cyc, y.carrier_cyc, w + " phase");
      expect_same(x.doppler_hz, y.doppler_hz, w + " doppler");
      expect_same(x.cn0_dbhz, y.cn0_dbhz, w + " cn0");
      expect_same(x.lock_stat, y.lock_stat, w + " lock");
      EXPECT_EQ(x.lli, y.lli) << w;
      EXPECT_EQ(x.tracking, y.tracking) << w;
    }
  }
}

// A real multi-GNSS station file (GPS, GLONASS, Galileo, BeiDou, QZSS, 1-3 bands): every value is
// on the RINEX F14.3 grid, so the archive gives back the very doubles that were parsed (lossless:
// only the order becomes canonical), and the RINEX text written from them is identical.
TEST(ObsCodec, RealRinexRoundTripIsBitExact) {
  const auto epochs = real_epochs();
  ASSERT_GT(epochs.size(), 100u);
  size_t bytes = 0, signals = 0;
  std::vector<gnss::ObsEpoch> back;
  for (const auto& ep : epochs) {
    auto blob = encode(ep.sats);
    ASSERT_TRUE(blob.ok()) << blob.error().message();
    auto dec = decode(blob->data(), blob->size());
    ASSERT_TRUE(dec.ok()) << dec.error().message();
    const auto want = canonical(ep.sats);
    expect_same(*dec, want);
    // canonical() changed only the order of RINEX-grid data: compare with the input sorted.
    for (const auto& s : want)
      for (const auto& o : s.signals) {
        const auto* in_sat = ep.find(s.sat);
        ASSERT_NE(in_sat, nullptr);
        const auto* in = in_sat->find(o.sig);
        ASSERT_NE(in, nullptr);
        expect_same(o.carrier_cyc, in->carrier_cyc, s.sat.to_string() + o.sig.code() + " phase vs input");
        expect_same(o.pseudorange_m, in->pseudorange_m, "pr vs input");
        expect_same(o.doppler_hz, in->doppler_hz, "doppler vs input");
        expect_same(o.cn0_dbhz, in->cn0_dbhz, "cn0 vs input");
      }
    bytes += blob->size();
    for (const auto& s : ep.sats) signals += s.signals.size();
    gnss::ObsEpoch e2 = ep;
    e2.sats = std::move(*dec);
    back.push_back(std::move(e2));
  }
  std::vector<gnss::ObsEpoch> sorted_in = epochs;
  for (auto& e : sorted_in) e.sats = canonical(e.sats);
  rinex::ObsHeader h;
  EXPECT_EQ(rinex::format_obs(h, back), rinex::format_obs(h, sorted_in));
  const double per_signal = static_cast<double>(bytes) / static_cast<double>(signals);
  std::printf("real data: %zu epochs, %zu signals, %.2f bytes per signal in the packed records\n", epochs.size(),
              signals, per_signal);
  EXPECT_LT(per_signal, 12.0);
}

// The receiver's tracking flags (issue 8): kept exactly; a record without any is written as
// version 1 (what builds before the flags read), one with some as version 2, and the cost of the
// flags on the real station's data is printed (every signal flagged alike, and mixed).
TEST(ObsCodec, TrackingFlagsRoundTripAndCost) {
  const auto epochs = real_epochs();
  ASSERT_GT(epochs.size(), 100u);
  size_t plain = 0, alike = 0, mixed = 0, signals = 0;
  std::mt19937 rng(11);
  for (const auto& ep : epochs) {
    auto b0 = encode(ep.sats);
    ASSERT_TRUE(b0.ok());
    EXPECT_EQ((*b0)[0], kCodecVersionNoTracking);
    auto same = ep.sats, mix = ep.sats;
    for (auto& s : same)
      for (auto& o : s.signals) o.tracking = gnss::TrackingFlags{true, gnss::Wipeoff::kNone};
    int k = 0;
    for (auto& s : mix)
      for (auto& o : s.signals) {
        const int c = static_cast<int>(rng() % 9);  // 8 flag values, and sometimes none
        if (c < 8) o.tracking = gnss::TrackingFlags{(c & 1) != 0, static_cast<gnss::Wipeoff>(c >> 1)};
        ++k;
      }
    for (const auto* v : {&same, &mix}) {
      auto b = encode(*v);
      ASSERT_TRUE(b.ok()) << b.error().message();
      EXPECT_EQ((*b)[0], kCodecVersion);
      auto d = decode(b->data(), b->size());
      ASSERT_TRUE(d.ok()) << d.error().message();
      expect_same(*d, canonical(*v));
      (v == &same ? alike : mixed) += b->size();
    }
    plain += b0->size();
    signals += static_cast<size_t>(k);
  }
  const double n = static_cast<double>(signals);
  std::printf("tracking flags: %.2f bytes per signal without, %.2f all alike (+%.2f), %.2f mixed (+%.2f)\n",
              static_cast<double>(plain) / n, static_cast<double>(alike) / n,
              static_cast<double>(alike - plain) / n, static_cast<double>(mixed) / n,
              static_cast<double>(mixed - plain) / n);
  EXPECT_LT(static_cast<double>(alike - plain) / n, 0.3);
  EXPECT_LT(static_cast<double>(mixed - plain) / n, 0.6);
}

TEST(ObsCodec, BadTrackingCodeAndUnknownVersionAreErrors) {
  gnss::SatObs s{{gnss::System::Gps, 5}, {}};
  gnss::SignalObs o;
  o.sig = gnss::signals::kGpsL1CA;
  o.pseudorange_m = 2.1e7;
  o.tracking = gnss::TrackingFlags{true, gnss::Wipeoff::kObserved};
  s.signals.push_back(o);
  auto b = encode({s});
  ASSERT_TRUE(b.ok());
  auto v = *b;
  v[0] = 3;
  auto d = decode(v.data(), v.size());
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.error().message().find("codec version 3"), std::string::npos) << d.error().message();
  // Every truncation of a version 2 record is an error (the tracking stream comes last).
  for (size_t n = 0; n < b->size(); ++n) EXPECT_FALSE(decode(b->data(), n).ok()) << n;
}

// Random epochs with full-precision values: every decoded value is within half a resolution step
// of the input, and equals canonical() exactly.
TEST(ObsCodec, RandomEpochsWithinHalfAResolutionStep) {
  const unsigned seed = std::random_device{}();
  std::printf("seed %u\n", seed);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  const std::vector<gnss::Signal> sigs = {gnss::signals::kGpsL1CA, gnss::signals::kGpsL2CL, {gnss::System::Gps, '5', 'Q'},
                                          gnss::signals::kGalE1C,  {gnss::System::Galileo, '7', 'Q'},
                                          {gnss::System::Glonass, '1', 'C'}, {gnss::System::Beidou, '2', 'I'},
                                          {gnss::System::Gps, '9', 'Z'} /* no wavelength: no predictor */};
  for (int trial = 0; trial < 500; ++trial) {
    std::vector<gnss::SatObs> sats;
    const int nsat = static_cast<int>(u(rng) * 30);
    for (int i = 0; i < nsat; ++i) {
      gnss::SatObs so;
      so.sat = {static_cast<gnss::System>(static_cast<int>(u(rng) * gnss::kNumSystems)),
                1 + static_cast<int>(u(rng) * 200)};
      bool dup = false;
      for (const auto& s : sats) dup = dup || s.sat == so.sat;
      if (dup) continue;
      const double range_m = 1.9e7 + u(rng) * 2e7;
      for (const auto& sg : sigs) {
        if (u(rng) < 0.4) continue;
        gnss::SignalObs o;
        o.sig = gnss::Signal{so.sat.sys, sg.band, sg.attr};
        if (so.find(o.sig)) continue;  // the list has 1C twice (GPS and Galileo)
        const double lambda = o.sig.wavelength_m(0) > 0 ? o.sig.wavelength_m(0) : 0.2;
        if (u(rng) < 0.9) o.pseudorange_m = range_m + (u(rng) - 0.5) * 40;
        // Phase: near the range (a real receiver) or anywhere (an arbitrary start).
        if (u(rng) < 0.9) o.carrier_cyc = u(rng) < 0.8 ? range_m / lambda + (u(rng) - 0.5) * 500 : (u(rng) - 0.5) * 2e9;
        if (u(rng) < 0.9) o.doppler_hz = (u(rng) - 0.5) * 9000;
        if (u(rng) < 0.9) o.cn0_dbhz = 20 + u(rng) * 35;
        if (u(rng) < 0.7) o.lock_stat = u(rng) * 2 - 1;
        o.lli = u(rng) < 0.1 ? static_cast<uint8_t>(u(rng) * 8) : 0;
        so.signals.push_back(o);
      }
      sats.push_back(so);
    }
    auto blob = encode(sats);
    ASSERT_TRUE(blob.ok()) << blob.error().message();
    auto dec = decode(blob->data(), blob->size());
    ASSERT_TRUE(dec.ok()) << dec.error().message();
    const auto want = canonical(sats);
    expect_same(*dec, want);
    for (const auto& s : *dec)
      for (const auto& o : s.signals) {
        const auto* in = [&]() -> const gnss::SignalObs* {
          for (const auto& x : sats)
            if (x.sat == s.sat) return x.find(o.sig);
          return nullptr;
        }();
        ASSERT_NE(in, nullptr);
        auto near = [](const std::optional<double>& a, const std::optional<double>& b, double res) {
          if (!a) return !b;
          return b && std::abs(*a - *b) <= res / 2 * (1 + 1e-6) + std::abs(*b) * 1e-15;
        };
        EXPECT_TRUE(near(o.pseudorange_m, in->pseudorange_m, kPseudorangeRes_m));
        EXPECT_TRUE(near(o.carrier_cyc, in->carrier_cyc, kCarrierRes_cyc));
        EXPECT_TRUE(near(o.doppler_hz, in->doppler_hz, kDopplerRes_hz));
        EXPECT_TRUE(near(o.cn0_dbhz, in->cn0_dbhz, kCn0Res_dbhz));
        EXPECT_TRUE(near(o.lock_stat, in->lock_stat, kLockStatRes));
        EXPECT_EQ(o.lli, in->lli);
      }
  }
}

// Phases on the 1e-4 cycle grid (finer than RINEX) come back as the same doubles.
TEST(ObsCodec, PhaseOnTheTenthMillicycleGridIsExact) {
  std::mt19937_64 rng(7);
  gnss::SatObs so{{gnss::System::Gps, 5}, {}};
  for (int i = 0; i < 1000; ++i) {
    gnss::SignalObs o;
    o.sig = gnss::signals::kGpsL1CA;
    const int64_t n = static_cast<int64_t>(rng() % 20000000000000ULL) - 10000000000000LL;  // +-1e9 cycles
    o.carrier_cyc = static_cast<double>(n) / 1e4;
    o.pseudorange_m = 2.1e7;
    so.signals = {o};
    auto blob = encode({so});
    ASSERT_TRUE(blob.ok());
    auto dec = decode(blob->data(), blob->size());
    ASSERT_TRUE(dec.ok());
    ASSERT_EQ(*(*dec)[0].signals[0].carrier_cyc, *o.carrier_cyc) << n;
  }
}

TEST(ObsCodec, BadValuesAreErrorsNamingTheField) {
  gnss::SatObs so{{gnss::System::Gps, 5}, {}};
  gnss::SignalObs o;
  o.sig = gnss::signals::kGpsL1CA;
  o.carrier_cyc = std::nan("");
  so.signals = {o};
  auto r = encode({so}, "ObservationEpoch(A)");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("G05.1C.carrier_cyc"), std::string::npos) << r.error().message();
  so.signals[0].carrier_cyc = 1e13;  // 1e17 steps: beyond 2^52
  EXPECT_FALSE(encode({so}).ok());
  so.signals[0].carrier_cyc = 1.0;
  so.signals.push_back(so.signals[0]);
  r = encode({so});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("twice"), std::string::npos);
  gnss::SatObs big{{gnss::System::Sbas, 300}, {o}};
  EXPECT_FALSE(encode({big}).ok());
}

// Every truncation of a record is an error; bit flips never read past the blob (ASan in the
// fuzz build) and either decode or fail.
TEST(ObsCodec, TruncatedAndFlippedRecords) {
  const auto epochs = real_epochs();
  ASSERT_FALSE(epochs.empty());
  auto blob = encode(epochs[5].sats);
  ASSERT_TRUE(blob.ok());
  for (size_t n = 0; n < blob->size(); ++n) EXPECT_FALSE(decode(blob->data(), n).ok()) << n;
  size_t failed = 0;
  for (size_t bit = 0; bit < blob->size() * 8; ++bit) {
    auto b = *blob;
    b[bit / 8] ^= static_cast<uint8_t>(1u << (bit % 8));
    failed += decode(b.data(), b.size()).ok() ? 0 : 1;
  }
  EXPECT_GT(failed, 0u);
  const uint8_t wrong_version[] = {99, 0, 0};
  auto r = decode(wrong_version, 3);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("codec version 99"), std::string::npos);
}

TEST(ObsCodec, EmptyEpochAndEmptySatellites) {
  auto blob = encode({});
  ASSERT_TRUE(blob.ok());
  auto dec = decode(blob->data(), blob->size());
  ASSERT_TRUE(dec.ok());
  EXPECT_TRUE(dec->empty());
  blob = encode({gnss::SatObs{{gnss::System::Gps, 1}, {}}});
  ASSERT_TRUE(blob.ok());
  dec = decode(blob->data(), blob->size());
  ASSERT_TRUE(dec.ok());
  EXPECT_TRUE(dec->empty());  // satellites without signals are not stored
}

}  // namespace
}  // namespace ldrn::server::obs_codec
