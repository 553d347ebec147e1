// The receiver calibration (sim/receiver_model): the file's reader and writer, its statistics,
// and the simulator's receiver drawn from it reproducing the file's distributions within
// tolerances derived from the sample size (Dvoretzky-Kiefer-Wolfowitz for distributions, the
// binomial / chi-square spread for rates and variances).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <random>

#include "sim/receiver_model/calibration_stats.hpp"
#include "sim/receiver_model/receiver_behaviour.hpp"
#include "sim/receiver_model/receiver_calibration.hpp"

namespace ldrn::sim {
namespace {

// DKW: P(sup |F_n - F| > eps) <= 2 exp(-2 n eps^2); eps for a false-failure probability alpha.
double dkw_eps(size_t n, double alpha = 1e-4) { return std::sqrt(std::log(2.0 / alpha) / (2.0 * static_cast<double>(n))); }

FamilyCalibration sample_row() {
  FamilyCalibration r;
  r.family = SignalKind::kGpsL1CA;
  r.note = "test row";
  r.integration_s = 0.01;
  r.reacq_events = 12;
  r.reacq_censored = 3;
  r.reacq_tail_share = 0.2;
  r.reacq_horizon_s = 9.4;
  r.code_lock_delay_s.q = {0.2, 0.4, 1.0, 2.6, 7.2};
  r.half_cycle_s.q = {0, 0, 0.6, 1.2, 6.0};
  r.coast_blocked_lo_s = {0, 1, 3};
  r.coast_blocked_hi_s = {1, 3, 1e6};
  r.coast_share = {0.8, 0.3, 0};
  r.coast_events = {10, 10, 5};
  r.full_cycle_lock_delay_s.q = {0.2, 0.8, 1.6, 3.0, 9.0};
  r.noise_samples = 5000;
  r.noise_cn0_min_dbhz = 35;
  r.noise_cn0_max_dbhz = 49;
  r.code_m = {4200, 1.5e6};
  r.phase_cyc = {0.25, 30};
  r.slips = {{25, 35, 100, 3}, {35, 45, 900, 2}, {45, 60, 2000, 1}};
  r.half_cycle_slip_share = 0.5;
  return r;
}

ReceiverCalibration sample_calibration() {
  ReceiverCalibration c;
  c.scenario = "urban-core-drive";
  c.receiver = "rover:7";
  c.made_with = "a test";
  c.rows.push_back(sample_row());
  c.rows.push_back(derive_wipeoff_row(c.rows.back(), 0.01));
  return c;
}

TEST(ReceiverCalibrationFile, RoundTrips) {
  const ReceiverCalibration c = sample_calibration();
  const std::string text = format_receiver_calibration(c, {"header line", "", "units"});
  EXPECT_EQ(text.rfind("# header line\n#\n# units\n", 0), 0u);
  auto back = parse_receiver_calibration(text, "cal.toml");
  ASSERT_TRUE(back.ok()) << back.error().message();
  ASSERT_EQ(back->rows.size(), 2u);
  const FamilyCalibration& a = c.rows[0];
  const FamilyCalibration* b = back->find(SignalKind::kGpsL1CA, WipeoffMode::kNone);
  ASSERT_NE(b, nullptr);
  EXPECT_EQ(b->code_lock_delay_s.q, a.code_lock_delay_s.q);
  EXPECT_EQ(b->half_cycle_s.q, a.half_cycle_s.q);
  EXPECT_DOUBLE_EQ(b->code_m.a, a.code_m.a);
  EXPECT_DOUBLE_EQ(b->phase_cyc.b, a.phase_cyc.b);
  EXPECT_DOUBLE_EQ(b->reacq_tail_share, a.reacq_tail_share);
  ASSERT_EQ(b->slips.size(), 3u);
  EXPECT_DOUBLE_EQ(b->slips[1].exposure_s, 900);
  EXPECT_EQ(b->note, "test row");
  EXPECT_EQ(b->coast_share, a.coast_share);
  EXPECT_EQ(b->coast_events, a.coast_events);
  const FamilyCalibration* d = back->find(SignalKind::kGpsL1CA, WipeoffMode::kData);
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->source, CalibrationSource::kTheory);
}

// Rows of the Table-1 receiver switches (carrier loop, L2C components) read back under their own
// key; a file without the keys reads as the station channel (scalar_fixed, cm_cl); l2c is part of
// the key of gps_l2c rows only; a duplicate key and an l2c on another family are errors.
TEST(ReceiverCalibrationFile, RowsKeyedByCarrierAndL2c) {
  ReceiverCalibration c = sample_calibration();
  FamilyCalibration v = sample_row();
  v.wipeoff = WipeoffMode::kData;
  v.carrier = CarrierTracking::kVectorAdaptive;
  v.note = "vector";
  c.rows.push_back(v);
  FamilyCalibration l2 = sample_row();
  l2.family = SignalKind::kGpsL2C;
  l2.wipeoff = WipeoffMode::kData;
  l2.carrier = CarrierTracking::kVectorAdaptive;
  l2.note = "l2 joint";
  c.rows.push_back(l2);
  l2.l2c = L2cTracking::kPilotOnly;
  l2.note = "l2 cl";
  c.rows.push_back(l2);
  const std::string text = format_receiver_calibration(c, {});
  auto back = parse_receiver_calibration(text, "cal.toml");
  ASSERT_TRUE(back.ok()) << back.error().message();
  const ReceiverMode base{WipeoffMode::kData, CarrierTracking::kVectorAdaptive, L2cTracking::kJoint};
  ReceiverMode cl = base;
  cl.l2c = L2cTracking::kPilotOnly;
  ASSERT_NE(back->find(SignalKind::kGpsL1CA, base), nullptr);
  EXPECT_EQ(back->find(SignalKind::kGpsL1CA, base)->note, "vector");
  EXPECT_EQ(back->find(SignalKind::kGpsL1CA, cl)->note, "vector");  // l2c: gps_l2c rows only
  EXPECT_EQ(back->find(SignalKind::kGpsL2C, base)->note, "l2 joint");
  EXPECT_EQ(back->find(SignalKind::kGpsL2C, cl)->note, "l2 cl");
  EXPECT_EQ(back->find(SignalKind::kGpsL1CA, WipeoffMode::kNone)->note, "test row");  // no keys: scalar_fixed
  EXPECT_EQ(back->find(SignalKind::kGpsL1CA, ReceiverMode{WipeoffMode::kNone, CarrierTracking::kScalarAdaptive}), nullptr);
  EXPECT_EQ(text.find("carrier = \"scalar_fixed\""), std::string::npos);  // defaults not written
  auto b = ReceiverBehaviour::calibrated(std::make_shared<const ReceiverCalibration>(*back), cl,
                                         {SignalKind::kGpsL1CA, SignalKind::kGpsL2C}, "cal.toml");
  ASSERT_TRUE(b.ok()) << b.error().message();
  EXPECT_EQ(b->row(SignalKind::kGpsL2C)->note, "l2 cl");
  auto missing = ReceiverBehaviour::calibrated(std::make_shared<const ReceiverCalibration>(*back), cl,
                                               {SignalKind::kSbasL1}, "cal.toml");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message().find("sbas_l1 with wipeoff data, carrier vector_adaptive, l2c cl"), std::string::npos)
      << missing.error().message();
  // errors
  std::string dup = text;
  const auto p = dup.find("note = \"l2 cl\"");
  ASSERT_NE(p, std::string::npos);
  const auto q = dup.rfind("l2c = \"cl\"\n", p);
  ASSERT_NE(q, std::string::npos);
  dup.erase(q, std::string("l2c = \"cl\"\n").size());
  auto r = parse_receiver_calibration(dup, "cal.toml");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("appears twice"), std::string::npos) << r.error().message();
  std::string other = text;
  const auto v1 = other.find("carrier = \"vector_adaptive\"\n");
  other.insert(v1, "l2c = \"cl\"\n");  // on the gps_l1ca vector row
  r = parse_receiver_calibration(other, "cal.toml");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("only gps_l2c rows"), std::string::npos) << r.error().message();
}

// Rows measured on the static stations alone (site = "station") serve the stations; the rover, and
// a station without such a row for its family, take the row without a site.
TEST(ReceiverCalibrationFile, StationSiteRowsServeTheStationsOnly) {
  ReceiverCalibration c = sample_calibration();
  FamilyCalibration st = sample_row();
  st.site = CalibrationSite::kStation;
  st.note = "station row";
  st.slips = {{25, 60, 1500, 0}};
  st.half_cycle_slip_share = 0;
  c.rows.push_back(st);
  FamilyCalibration sbas = sample_row();
  sbas.family = SignalKind::kSbasL1;
  sbas.note = "sbas any";
  c.rows.push_back(sbas);
  const std::string text = format_receiver_calibration(c, {});
  EXPECT_NE(text.find("site = \"station\"\n"), std::string::npos);
  EXPECT_EQ(text.find("site = \"any\""), std::string::npos);  // the default is not written
  auto back = parse_receiver_calibration(text, "cal.toml");
  ASSERT_TRUE(back.ok()) << back.error().message();
  const ReceiverMode none{WipeoffMode::kNone};
  EXPECT_EQ(back->find(SignalKind::kGpsL1CA, none)->note, "test row");
  EXPECT_EQ(back->find(SignalKind::kGpsL1CA, none, CalibrationSite::kStation)->note, "station row");
  EXPECT_EQ(back->find(SignalKind::kSbasL1, none, CalibrationSite::kStation)->note, "sbas any");  // fallback
  EXPECT_EQ(back->find(SignalKind::kGpsL1CA, ReceiverMode{WipeoffMode::kData}, CalibrationSite::kStation)->note,
            back->find(SignalKind::kGpsL1CA, ReceiverMode{WipeoffMode::kData})->note);
  const auto cal = std::make_shared<const ReceiverCalibration>(*back);
  auto station = ReceiverBehaviour::calibrated(cal, none, {SignalKind::kGpsL1CA, SignalKind::kSbasL1}, "cal.toml",
                                               CalibrationSite::kStation);
  auto rover = ReceiverBehaviour::calibrated(cal, none, {SignalKind::kGpsL1CA, SignalKind::kSbasL1}, "cal.toml");
  ASSERT_TRUE(station.ok() && rover.ok());
  EXPECT_EQ(station->slip_probability(SignalKind::kGpsL1CA, 50, 1.0), 0.0);
  EXPECT_GT(rover->slip_probability(SignalKind::kGpsL1CA, 50, 1.0), 0.0);
  EXPECT_EQ(station->row(SignalKind::kSbasL1)->note, "sbas any");
  // a second station row of the same key is an error; an unknown site too
  std::string dup = text;
  const auto p = dup.find("note = \"sbas any\"");
  dup.insert(dup.rfind("source = ", p), "site = \"station\"\n");
  const auto q = dup.find("family = \"sbas_l1\"");
  dup.replace(q, std::string("family = \"sbas_l1\"").size(), "family = \"gps_l1ca\"");
  auto r = parse_receiver_calibration(dup, "cal.toml");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("site station appears twice"), std::string::npos) << r.error().message();
  std::string bad = text;
  bad.replace(bad.find("site = \"station\""), std::string("site = \"station\"").size(), "site = \"roof\"");
  r = parse_receiver_calibration(bad, "cal.toml");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("site"), std::string::npos) << r.error().message();
}

// Each broken field is reported as file:line:row[i].key.
TEST(ReceiverCalibrationFile, ErrorsNameFileLineAndField) {
  const std::string good = format_receiver_calibration(sample_calibration(), {});
  struct Case {
    std::string from, to, where, what;
  };
  const std::vector<Case> cases{
      {"code_lock_delay_s = [0.2, 0.4, 1, 2.6, 7.2]", "code_lock_delay_s = [0.2, 0.4, 0.3, 2.6, 7.2]", "row[0].code_lock_delay_s",
       "below quantile"},
      {"family = \"gps_l1ca\"", "family = \"gps_l5\"", "row[0].family", "expected"},
      {"reacq_tail_share = 0.2", "reacq_tail_share = 1.5", "row[0].reacq_tail_share", ""},
      {"slip_count = [3, 2, 1]", "slip_count = [3, 2]", "row[0].slip_count", "entries"},
      {"coast_share = [0.8, 0.3, 0]", "coast_share = [0.8, 1.3, 0]", "row[0].coast_share", "bin 1"},
      {"format_version = 1", "format_version = 2", "format_version", "version 2"},
      {"half_cycle_slip_share = 0.5", "half_cycle_slip_shar = 0.5", "row[0].half_cycle_slip_shar", "unknown"},
  };
  for (const auto& c : cases) {
    std::string text = good;
    const auto p = text.find(c.from);
    ASSERT_NE(p, std::string::npos) << c.from;
    text.replace(p, c.from.size(), c.to);
    // the line of the broken field
    const long line = 1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(p), '\n');
    auto r = parse_receiver_calibration(text, "cal.toml");
    ASSERT_FALSE(r.ok()) << c.to;
    const std::string m = r.error().message();
    EXPECT_NE(m.find("cal.toml:" + std::to_string(line) + ":" + c.where), std::string::npos) << m;
    EXPECT_NE(m.find(c.what), std::string::npos) << m;
  }
}

// The scenario's [receiver] table: defaults (calibrated, the rover's receiver of ldrn_rover live:
// wipeoff, vector adaptive; the committed file) and
// errors naming the key.
TEST(ScenarioReceiver, DefaultsAndErrors) {
  const std::string route = "[route]\nwaypoints_ij = [[0,0],[1,0]]\n";
  auto r = parse_scenario(route, "t.toml", LengthMode::kShort);
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_EQ(r->receiver.model, ReceiverModelKind::kCalibrated);
  EXPECT_EQ(r->receiver.rover_wipeoff, WipeoffMode::kData);
  EXPECT_NE(r->receiver.calibration_file.find("sim/data/receiver_calibration.toml"), std::string::npos);
  EXPECT_TRUE(r->channel.diffraction_errors);
  auto ideal = parse_scenario(route + "[receiver]\nmodel = \"ideal\"\nrover_wipeoff = \"data\"\n", "t.toml", LengthMode::kShort);
  ASSERT_TRUE(ideal.ok()) << ideal.error().message();
  EXPECT_EQ(ideal->receiver.model, ReceiverModelKind::kIdeal);
  EXPECT_EQ(ideal->receiver.rover_wipeoff, WipeoffMode::kData);
  auto bad = parse_scenario(route + "[receiver]\nmodel = \"perfect\"\n", "t.toml", LengthMode::kShort);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message().find("receiver.model"), std::string::npos) << bad.error().message();
  EXPECT_EQ(r->receiver.rover_carrier, CarrierTracking::kVectorAdaptive);
  EXPECT_EQ(r->receiver.rover_l2c, L2cTracking::kJoint);
  auto table1 = parse_scenario(route + "[receiver]\nrover_wipeoff = \"data\"\nrover_carrier = \"vector_adaptive\"\n"
                                       "rover_l2c = \"cl\"\n", "t.toml", LengthMode::kShort);
  ASSERT_TRUE(table1.ok()) << table1.error().message();
  EXPECT_EQ(table1->receiver.rover_mode(), (ReceiverMode{WipeoffMode::kData, CarrierTracking::kVectorAdaptive,
                                                         L2cTracking::kPilotOnly}));
  EXPECT_EQ(table1->receiver.station_mode(), ReceiverMode{});
  auto bad_carrier = parse_scenario(route + "[receiver]\nrover_carrier = \"vector\"\n", "t.toml", LengthMode::kShort);
  ASSERT_FALSE(bad_carrier.ok());
  EXPECT_NE(bad_carrier.error().message().find("receiver.rover_carrier"), std::string::npos) << bad_carrier.error().message();
  auto unknown = parse_scenario(route + "[receiver]\nwipeoff = \"data\"\n", "t.toml", LengthMode::kShort);
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().message().find("t.toml:4:receiver.wipeoff"), std::string::npos) << unknown.error().message();
}

TEST(KaplanMeier, EmpiricalWithoutCensoringAndTextbookWithIt) {
  // no censoring: quantiles are the empirical ones
  auto km = kaplan_meier({{1, true}, {2, true}, {3, true}, {4, true}});
  EXPECT_DOUBLE_EQ(km.survival.back(), 0.0);
  double tail = -1;
  const auto q = km_quantiles(km, 5, tail);
  EXPECT_EQ(tail, 0.0);
  EXPECT_EQ(q.q, (std::vector<double>{1, 1, 2, 3, 4}));
  // censored at 2 (after the event at 2) and 5: S = 3/4 at 1, 3/4 * 2/3 at 2, * 0 ... then tail
  km = kaplan_meier({{1, true}, {2, true}, {2, false}, {3, true}, {5, false}});
  ASSERT_EQ(km.t.size(), 3u);
  EXPECT_NEAR(km.survival[0], 0.8, 1e-12);                  // 4/5
  EXPECT_NEAR(km.survival[1], 0.8 * 3.0 / 4.0, 1e-12);      // at risk 4
  EXPECT_NEAR(km.survival[2], 0.6 * 1.0 / 2.0, 1e-12);      // at risk 2 (3 and 5)
  km_quantiles(km, 5, tail);
  EXPECT_NEAR(tail, 0.3, 1e-12);  // the largest time (5) is censored
  EXPECT_EQ(km.events, 3);
  EXPECT_EQ(km.censored, 2);
}

TEST(NoiseFit, RecoversTheThermalShape) {
  const uint64_t seed = 20261217;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> N(0, 1);
  const NoiseFit truth{0.25 / (4 * M_PI * M_PI), 20.0 / (4 * M_PI * M_PI)};  // 10 Hz PLL, Costas at 25 ms, in cycles
  std::vector<std::pair<double, double>> cv;
  for (double cn0 = 30; cn0 < 50; cn0 += 0.01)
    for (int k = 0; k < 3; ++k) cv.emplace_back(cn0, truth.sigma(cn0) * N(rng));
  const auto bins = noise_bins(cv, 2, 40);
  ASSERT_EQ(bins.size(), 10u);
  const NoiseFit f = fit_noise(bins);
  // each bin's robust sigma from ~600 samples is good to ~1.5/sqrt(2 n) ~ 4 %
  for (double cn0 : {32.0, 40.0, 48.0}) EXPECT_NEAR(f.sigma(cn0) / truth.sigma(cn0), 1.0, 0.05) << cn0;
  EXPECT_GE(f.a, 0);
  EXPECT_GE(f.b, 0);
}

TEST(DeriveWipeoff, TheoryRowOfACostasFamily) {
  const FamilyCalibration m = sample_row();
  const FamilyCalibration d = derive_wipeoff_row(m, 0.02);
  EXPECT_EQ(d.wipeoff, WipeoffMode::kData);
  EXPECT_EQ(d.source, CalibrationSource::kTheory);
  EXPECT_EQ(d.phase_cyc.b, 0.0);
  EXPECT_EQ(d.phase_cyc.a, m.phase_cyc.a);
  EXPECT_DOUBLE_EQ(d.code_m.b, m.code_m.b * 0.5);
  EXPECT_EQ(d.half_cycle_s.q.back(), 0.0);
  EXPECT_EQ(d.full_cycle_lock_delay_s.q, m.code_lock_delay_s.q);
  for (size_t i = 0; i < m.slips.size(); ++i) EXPECT_LE(d.slips[i].slips, m.slips[i].slips + 1e-12);
  EXPECT_NE(d.note.find("theory"), std::string::npos);
}

// The simulator's receiver draws reproduce the file: re-acquisition delays (with the tail share
// beyond the horizon) and half-cycle times by the DKW bound of the draw count.
TEST(ReceiverBehaviour, DrawsReproduceTheFileDistributions) {
  auto cal = std::make_shared<const ReceiverCalibration>(sample_calibration());
  auto b = ReceiverBehaviour::calibrated(cal, WipeoffMode::kNone, {SignalKind::kGpsL1CA}, "cal.toml");
  ASSERT_TRUE(b.ok()) << b.error().message();
  const FamilyCalibration& r = cal->rows[0];
  const uint64_t seed = 4242;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0, 1);
  const size_t n = 20000;
  std::vector<double> delay, half;
  size_t beyond = 0;
  for (size_t i = 0; i < n; ++i) {
    const double inf = std::numeric_limits<double>::infinity();  // first appearances: never coasted
    const auto d = b->draw_reacquisition(SignalKind::kGpsL1CA, inf, U(rng), U(rng), U(rng), U(rng));
    if (d.code_lock_s > r.reacq_horizon_s) ++beyond;
    else delay.push_back(d.code_lock_s);
    half.push_back(d.half_cycle_s);
  }
  const double eps = dkw_eps(n);
  // the tail share: binomial, within eps too (DKW at the horizon)
  EXPECT_NEAR(static_cast<double>(beyond) / n, r.reacq_tail_share, eps);
  // conditional delays: KS distance against the file's piecewise-linear CDF
  auto ks = [](std::vector<double> v, const QuantileTable& q) {
    std::sort(v.begin(), v.end());
    double d = 0;
    const double m = static_cast<double>(v.size());
    for (size_t i = 0; i < v.size(); ++i) {
      const double f = q.cdf(v[i]);
      d = std::max({d, std::abs(f - static_cast<double>(i) / m), std::abs(f - static_cast<double>(i + 1) / m)});
    }
    return d;
  };
  EXPECT_LT(ks(delay, r.code_lock_delay_s), dkw_eps(delay.size()));
  // returns after short blockages: the coasted share comes out at once (no delay, no half cycle)
  for (const auto& [blocked, share] : {std::pair{0.4, 0.8}, std::pair{2.0, 0.3}, std::pair{30.0, 0.0}}) {
    size_t at_once = 0;
    for (size_t i = 0; i < n; ++i) at_once += b->draw_reacquisition(SignalKind::kGpsL1CA, blocked, U(rng), U(rng), U(rng), U(rng)).code_lock_s == 0;
    EXPECT_NEAR(static_cast<double>(at_once) / n, share, eps) << blocked;
  }
  // half-cycle times have an atom at 0 (a quarter of the mass): compare the CDF above it
  std::sort(half.begin(), half.end());
  const double at0 = static_cast<double>(std::count(half.begin(), half.end(), 0.0)) / n;
  EXPECT_NEAR(at0, r.half_cycle_s.cdf(0.0), eps);
  for (double x : {0.3, 0.6, 1.0, 3.0}) {
    const double f = static_cast<double>(std::upper_bound(half.begin(), half.end(), x) - half.begin()) / n;
    EXPECT_NEAR(f, r.half_cycle_s.cdf(x), eps) << x;
  }
}

TEST(ReceiverBehaviour, NoiseAndSlipsFollowTheFile) {
  auto cal = std::make_shared<const ReceiverCalibration>(sample_calibration());
  auto b = ReceiverBehaviour::calibrated(cal, WipeoffMode::kNone, {SignalKind::kGpsL1CA}, "cal.toml");
  ASSERT_TRUE(b.ok());
  const FamilyCalibration& r = cal->rows[0];
  EXPECT_DOUBLE_EQ(b->code_sigma_m(gnss::signals::kGpsL1CA, 40), r.code_m.sigma(40));
  EXPECT_DOUBLE_EQ(b->phase_sigma_cyc(gnss::signals::kGpsL1CA, 33), r.phase_cyc.sigma(33));
  // slips per 0.2 s epoch at 30 dB-Hz: Poisson rate 0.03/s; the count over n epochs within 5 sigma
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(0, 1);
  const long n = 200000;
  long slips = 0;
  for (long i = 0; i < n; ++i) slips += U(rng) < b->slip_probability(SignalKind::kGpsL1CA, 30, 0.2);
  const double expect = 0.03 * 0.2 * n;
  EXPECT_NEAR(static_cast<double>(slips), expect, 5 * std::sqrt(expect));
  // a family without a row is an error naming the file, the family and the mode
  auto missing = ReceiverBehaviour::calibrated(cal, WipeoffMode::kNone, {SignalKind::kSbasL1}, "cal.toml");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message().find("sbas_l1"), std::string::npos);
  EXPECT_NE(missing.error().message().find("cal.toml"), std::string::npos);
}

// The receiver's later flag of an unflagged slip (slip_flag_*): round trip through the file; a
// file without the keys (every file before the half-cycle check) never flags (the old behaviour);
// draws follow the flagged share and the quantiles; the statistics from steps are Kaplan-Meier
// with the arc's end censoring.
TEST(ReceiverBehaviour, SlipFlagDelayFollowsTheFileAndIsOptional) {
  ReceiverCalibration c = sample_calibration();
  const std::string old_text = format_receiver_calibration(c, {});
  EXPECT_EQ(old_text.find("slip_flag"), std::string::npos);
  auto old = parse_receiver_calibration(old_text, "old.toml");
  ASSERT_TRUE(old.ok()) << old.error().message();
  auto old_cal = std::make_shared<const ReceiverCalibration>(*old);
  auto bo = ReceiverBehaviour::calibrated(old_cal, WipeoffMode::kNone, {SignalKind::kGpsL1CA}, "old.toml");
  ASSERT_TRUE(bo.ok());
  for (double u : {0.0, 0.3, 0.99}) EXPECT_FALSE(bo->slip_flag_delay_s(SignalKind::kGpsL1CA, u).has_value());

  c.rows[0].slip_flag_delay_s.q = {0.2, 0.2, 0.4, 1.0, 6.0};
  c.rows[0].slip_flag_tail_share = 0.25;
  c.rows[0].slip_flag_events = 6;
  c.rows[0].slip_flag_censored = 2;
  auto back = parse_receiver_calibration(format_receiver_calibration(c, {}), "new.toml");
  ASSERT_TRUE(back.ok()) << back.error().message();
  const FamilyCalibration* r = back->find(SignalKind::kGpsL1CA, WipeoffMode::kNone);
  ASSERT_NE(r, nullptr);
  EXPECT_EQ(r->slip_flag_delay_s.q, c.rows[0].slip_flag_delay_s.q);
  EXPECT_DOUBLE_EQ(r->slip_flag_tail_share, 0.25);
  EXPECT_EQ(r->slip_flag_events, 6);
  EXPECT_EQ(r->slip_flag_censored, 2);
  auto cal = std::make_shared<const ReceiverCalibration>(*back);
  auto b = ReceiverBehaviour::calibrated(cal, WipeoffMode::kNone, {SignalKind::kGpsL1CA}, "new.toml");
  ASSERT_TRUE(b.ok());
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(0, 1);
  const size_t n = 40000;
  std::vector<double> d;
  for (size_t i = 0; i < n; ++i)
    if (const auto x = b->slip_flag_delay_s(SignalKind::kGpsL1CA, U(rng))) d.push_back(*x);
  const double eps = dkw_eps(n);
  EXPECT_NEAR(static_cast<double>(d.size()) / n, 0.75, eps);
  std::sort(d.begin(), d.end());
  for (double x : {0.3, 0.7, 2.0}) {
    const double f = static_cast<double>(std::upper_bound(d.begin(), d.end(), x) - d.begin()) / static_cast<double>(d.size());
    EXPECT_NEAR(f, r->slip_flag_delay_s.cdf(x), dkw_eps(d.size())) << x;
  }

  // From steps: 4 slips, flagged after 0.2 s and 0.6 s, censored at 1 s and 3 s (their arcs ended).
  CalibrationInput in;
  for (const auto& [t, flagged] : std::vector<std::pair<double, bool>>{{0.2, true}, {0.6, true}, {1.0, false}, {3.0, false}}) {
    PhaseStep s{SignalKind::kGpsL1CA, 40, 0.2, true, false};
    s.flag_s = t;
    s.flagged = flagged;
    in.steps.push_back(s);
  }
  in.steps.push_back({SignalKind::kGpsL1CA, 40, 0.2, false, false});  // not a slip: not in the flag statistics
  const FamilyCalibration m = calibrate_family(SignalKind::kGpsL1CA, in, CalibrationOptions{}, 0.01);
  EXPECT_EQ(m.slip_flag_events, 2);
  EXPECT_EQ(m.slip_flag_censored, 2);
  EXPECT_DOUBLE_EQ(m.slip_flag_tail_share, 0.5);  // KM: S = (1 - 1/4)(1 - 1/3) = 0.5, the last time censored
  EXPECT_DOUBLE_EQ(m.slip_flag_delay_s.q.front(), 0.2);
  EXPECT_DOUBLE_EQ(m.slip_flag_delay_s.q.back(), 0.6);
}

TEST(ReceiverBehaviour, IdealIsThePerfectReceiver) {
  NoiseOptions n;
  const auto b = ReceiverBehaviour::ideal(n, 0.2);
  EXPECT_TRUE(b.is_ideal());
  const auto d = b.draw_reacquisition(SignalKind::kSbasL1, 1.0, 0.9, 0.9, 0.9, 0.9);
  EXPECT_EQ(d.code_lock_s, 0.2);
  EXPECT_EQ(d.half_cycle_s, 0.0);
  EXPECT_EQ(b.slip_probability(SignalKind::kGpsL1CA, 30, 0.2), 0.0);
  // 20 ms everywhere, SBAS too: the [noise] formulas
  EXPECT_DOUBLE_EQ(b.phase_sigma_cyc(gnss::signals::kSbasL1, 40), b.phase_sigma_cyc(gnss::signals::kGpsL1CA, 40));
}

}  // namespace
}  // namespace ldrn::sim
