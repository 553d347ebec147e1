// The station's SBAS symbol batches (pipeline/sbas_batches.hpp): the shared GPS-time grid, the
// latency bound, incomplete batches and late symbols, the counts, fault injection, corrected
// streams, the options' checks and the latency histogram.
#include "ldrn_station/pipeline/sbas_batches.hpp"

#include <gtest/gtest.h>

namespace ldrn::station {
namespace {

constexpr double kFs = 4e6;
constexpr int64_t kSamplesPerSymbol = 8000;  // 2 ms at 4 Msps
const gnss::SatId kGeo{gnss::System::Sbas, 131};
const gnss::GpsTime kT0 = gnss::GpsTime::from_week_tow(2269, 534600.0);

// Decision of symbol k after kT0 (its leading edge at kT0 + 2k ms), its end at sample
// offset + (k + 1) · 8000, bit = pattern(k).
sdr::SbasSymbolDecision decision(int64_t k, int64_t sample_offset = 0, bool timed = true) {
  sdr::SbasSymbolDecision d;
  d.sat = kGeo;
  d.end_sample = sample_offset + (k + 1) * kSamplesPerSymbol;
  d.bit = static_cast<uint8_t>((k * 7 + k / 3) % 2);
  d.polarity_known = timed;
  if (timed) d.t_transmit = kT0 + 0.002 * static_cast<double>(k);
  return d;
}

TEST(SbasBatches, CompleteBatchesLieOnTheSharedGridAndAreDueWhenTheLastSymbolArrives) {
  SbasSymbolBatcher b({}, "st01");
  std::vector<SymbolBatch> out;
  for (int64_t k = 0; k < 50; ++k) {
    b.add(decision(k));
    auto due = b.take_due(decision(k).end_sample, kFs);
    if (k == 24 || k == 49) {
      ASSERT_EQ(due.size(), 1u) << k;
    } else {
      EXPECT_TRUE(due.empty()) << k;
    }
    for (auto& x : due) out.push_back(std::move(x));
  }
  ASSERT_EQ(out.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    const auto& s = out[i].stream;
    EXPECT_EQ(s.sat(), kGeo);
    EXPECT_EQ(s.sig(), gnss::signals::kSbasL1);
    EXPECT_EQ(s.kind(), nav::SymbolKind::kObserved);
    EXPECT_EQ(s.symbol_period_ns(), 2'000'000);
    EXPECT_EQ(s.t_first_ns(), gnss::gps_ns(kT0 + 0.05 * static_cast<double>(i)));
    ASSERT_EQ(s.size(), 25u);
    ASSERT_EQ(out[i].end_samples.size(), 25u);
    for (size_t j = 0; j < 25; ++j) {
      const auto k = static_cast<int64_t>(25 * i + j);
      EXPECT_EQ(s.symbols()[j], decision(k).bit);
      EXPECT_EQ(out[i].end_samples[j], decision(k).end_sample);
    }
  }
  EXPECT_EQ(b.counts().batches, 2u);
  EXPECT_EQ(b.counts().symbols, 50u);
  EXPECT_EQ(b.counts().incomplete_batches, 0u);
}

TEST(SbasBatches, TwoStationsStartingApartPublishTheSameKeysOnceBothHaveWholeBatches) {
  SbasSymbolBatcher a({}, "st01"), c({}, "st02");
  std::vector<SymbolBatch> oa, oc;
  for (int64_t k = 0; k < 200; ++k) {
    a.add(decision(k));
    if (k >= 37) c.add(decision(k, 123));  // st02 starts mid-batch, its samples offset
    for (auto& x : a.take_due(decision(k).end_sample, kFs)) oa.push_back(std::move(x));
    for (auto& x : c.take_due(decision(k, 123).end_sample, kFs)) oc.push_back(std::move(x));
  }
  // st02's first batch (symbols 37..49) waits for max_latency_s, then goes as it is.
  ASSERT_FALSE(oc.empty());
  EXPECT_EQ(oc[0].stream.t_first_ns(), gnss::gps_ns(kT0 + 0.074));
  EXPECT_EQ(oc[0].stream.size(), 13u);
  EXPECT_EQ(c.counts().incomplete_batches, 1u);
  // Every later batch has a twin at st01: same first symbol time, length and symbols.
  size_t twins = 0;
  for (size_t i = 1; i < oc.size(); ++i)
    for (const auto& x : oa)
      if (x.stream.t_first() == oc[i].stream.t_first()) {
        EXPECT_EQ(x.stream, oc[i].stream);
        ++twins;
      }
  EXPECT_EQ(twins, oc.size() - 1);
  EXPECT_EQ(twins, 6u);
}

TEST(SbasBatches, AnIncompleteBatchGoesAsItsRunsAfterTheLatencyBoundAndLateSymbolsAreDropped) {
  SbasBatchOptions o;
  o.max_latency_s = 0.08;
  SbasSymbolBatcher b(o, "st01");
  for (int64_t k = 0; k < 20; ++k)
    if (k != 5 && k != 6) b.add(decision(k));
  // The oldest symbol ended at sample 8000: due at 8000 + 0.08 · fs.
  EXPECT_TRUE(b.take_due(8000 + 320000 - 1, kFs).empty());
  auto due = b.take_due(8000 + 320000, kFs);
  ASSERT_EQ(due.size(), 2u);
  EXPECT_EQ(due[0].stream.t_first_ns(), gnss::gps_ns(kT0));
  EXPECT_EQ(due[0].stream.size(), 5u);
  EXPECT_EQ(due[1].stream.t_first_ns(), gnss::gps_ns(kT0 + 0.014));
  EXPECT_EQ(due[1].stream.size(), 13u);
  EXPECT_EQ(b.counts().incomplete_batches, 2u);
  b.add(decision(21));  // its batch has gone
  EXPECT_EQ(b.counts().dropped_late, 1u);
  b.add(decision(25));  // the next batch is open
  EXPECT_EQ(b.counts().dropped_late, 1u);
  auto rest = b.take_all();
  ASSERT_EQ(rest.size(), 1u);
  EXPECT_EQ(rest[0].stream.t_first_ns(), gnss::gps_ns(kT0 + 0.05));
}

TEST(SbasBatches, ADueBatchClosesTheSatellitesEarlierOnes) {
  SbasSymbolBatcher b({}, "st01");
  for (int64_t k = 0; k < 50; ++k)
    if (k != 3) b.add(decision(k));
  const auto due = b.take_due(decision(49).end_sample, kFs);  // batch 1 complete; batch 0 lacks symbol 3
  ASSERT_EQ(due.size(), 3u);
  EXPECT_EQ(due[0].stream.t_first_ns(), gnss::gps_ns(kT0));
  EXPECT_EQ(due[1].stream.t_first_ns(), gnss::gps_ns(kT0 + 0.008));
  EXPECT_EQ(due[2].stream.t_first_ns(), gnss::gps_ns(kT0 + 0.05));
}

TEST(SbasBatches, DecisionsWithoutATransmitTimeAreCountedNotPublished) {
  SbasSymbolBatcher b({}, "st01");
  for (int64_t k = 0; k < 30; ++k) b.add(decision(k, 0, /*timed=*/false));
  b.add(decision(3));
  b.add(decision(3));
  EXPECT_EQ(b.counts().decisions, 32u);
  EXPECT_EQ(b.counts().dropped_before_time_known, 30u);
  EXPECT_EQ(b.counts().duplicates, 1u);
  const auto all = b.take_all();
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0].stream.size(), 1u);
}

TEST(SbasBatches, FaultInjectionFlipsAboutTheConfiguredFraction) {
  SbasBatchOptions o;
  o.extra_error_rate = 0.1;
  o.seed = 7;
  std::printf("seed %llu\n", static_cast<unsigned long long>(o.seed));
  SbasSymbolBatcher b(o, "st03");
  size_t wrong = 0, n = 0;
  for (int64_t k = 0; k < 20000; ++k) b.add(decision(k));
  for (const auto& x : b.take_all())
    for (size_t j = 0; j < x.stream.size(); ++j, ++n) {
      const auto k = static_cast<int64_t>(std::llround((x.stream.symbol_start(j) - kT0) / 0.002));
      wrong += x.stream.symbols()[j] != decision(k).bit;
    }
  EXPECT_EQ(n, 20000u);
  EXPECT_EQ(wrong, b.counts().symbols_flipped);
  EXPECT_NEAR(static_cast<double>(wrong) / static_cast<double>(n), 0.1, 0.01);
}

TEST(SbasBatches, CorrectedMessagesOnlyWhenAskedAndAtOnce) {
  sdr::SbasCorrectedSymbols c;
  c.sat = kGeo;
  c.t_first = kT0;
  c.symbols.assign(500, 1);
  c.start_sample = 0;
  c.end_sample = 500 * kSamplesPerSymbol;
  c.decided_sample = c.end_sample + 128 * kSamplesPerSymbol;
  SbasSymbolBatcher off({}, "st01");
  off.add(c);
  EXPECT_TRUE(off.take_due(c.decided_sample, kFs).empty());
  SbasBatchOptions o;
  o.corrected = true;
  SbasSymbolBatcher on(o, "st01");
  on.add(c);
  const auto due = on.take_due(c.decided_sample, kFs);
  ASSERT_EQ(due.size(), 1u);
  EXPECT_TRUE(due[0].corrected);
  EXPECT_EQ(due[0].stream.t_first_ns(), gnss::gps_ns(kT0));
  EXPECT_EQ(due[0].stream.size(), 500u);
  EXPECT_EQ(due[0].end_samples.front(), kSamplesPerSymbol);
  EXPECT_EQ(due[0].end_samples.back(), c.end_sample);
  EXPECT_EQ(on.counts().corrected_streams, 1u);
}

TEST(SbasBatches, OptionsOutOfRangeNameTheirKey) {
  SbasBatchOptions o;
  EXPECT_TRUE(validate(o).ok());
  o.batch_symbols = 30;  // does not divide 500
  ASSERT_FALSE(validate(o).ok());
  EXPECT_NE(validate(o).error().message().find("symbols.batch_symbols"), std::string::npos);
  o.batch_symbols = 50;
  o.max_latency_s = 0.05;  // shorter than a batch (0.1 s)
  ASSERT_FALSE(validate(o).ok());
  EXPECT_NE(validate(o).error().message().find("symbols.max_latency_s"), std::string::npos);
  o.max_latency_s = 0.1;
  EXPECT_TRUE(validate(o).ok());
  o.extra_error_rate = 0.6;
  EXPECT_FALSE(validate(o).ok());
}

TEST(SbasBatches, LatencyHistogramQuantiles) {
  LatencyHistogram h;
  EXPECT_FALSE(h.quantile_s(0.5));
  for (int i = 1; i <= 100; ++i) h.add(i * 1e-3);  // 1..100 ms
  EXPECT_EQ(h.count(), 100u);
  EXPECT_NEAR(*h.quantile_s(0.5), 0.050, 1.1e-4);
  EXPECT_NEAR(*h.quantile_s(0.99), 0.099, 1.1e-4);
  EXPECT_DOUBLE_EQ(*h.max_s(), 0.1);
  h.add(5.0);  // beyond the bins
  EXPECT_DOUBLE_EQ(*h.quantile_s(1.0), 5.0);
}

}  // namespace
}  // namespace ldrn::station
