// NavBitWipeoffSource (assist/wipeoff_symbols.hpp) on NavBitStore data: each symbol by transmit
// time with the mode of its stream's kind, none outside the held symbols and validity windows.
#include "rover/assist/wipeoff_symbols.hpp"

#include <gtest/gtest.h>

namespace ldrn::rover {
namespace {

const gnss::GpsTime kT0 = gnss::GpsTime::from_week_tow(2269, 534600);

nav::SymbolStream stream(const char* sat, gnss::Signal sig, nav::SymbolKind kind, double t_off, int64_t period_ns,
                         size_t n, std::optional<nav::GpsInterval> validity = std::nullopt) {
  nav::SymbolStreamFields f;
  f.sat = *gnss::SatId::parse(sat);
  f.sig = sig;
  f.t_first = kT0 + t_off;
  f.symbol_period_ns = period_ns;
  f.kind = kind;
  f.validity = validity;
  for (size_t i = 0; i < n; ++i) f.symbols.push_back(static_cast<uint8_t>((i * 7 + 3) % 5 < 2));
  return *nav::SymbolStream::make(std::move(f));
}

TEST(NavBitWipeoffSource, EverySymbolByTransmitTimeWithTheModeOfItsStream) {
  NavBitStore store;
  const auto lnav = stream("G05", gnss::signals::kGpsL1CA, nav::SymbolKind::kFused, 0, 20'000'000, 300);
  const auto sbas = stream("S23", gnss::signals::kSbasL1, nav::SymbolKind::kFused, 0, 2'000'000, 500);
  const auto pred = stream("G07", gnss::signals::kGpsL1CA, nav::SymbolKind::kPredicted, 0, 20'000'000, 300);
  const auto obs = stream("G09", gnss::signals::kGpsL1CA, nav::SymbolKind::kObserved, 0, 20'000'000, 300);
  for (const auto* s : {&lnav, &sbas, &pred, &obs}) store.add(*s);
  const NavBitWipeoffSource w(store);
  struct Case {
    const nav::SymbolStream* s;
    sdr::WipeoffMode mode;
  };
  for (const Case& c : {Case{&lnav, sdr::WipeoffMode::kPredicted}, Case{&sbas, sdr::WipeoffMode::kObserved},
                        Case{&pred, sdr::WipeoffMode::kPredicted}, Case{&obs, sdr::WipeoffMode::kObserved}}) {
    for (size_t k = 0; k < c.s->size(); ++k) {
      // The leading edge of symbol k, as a channel asks for it.
      const gnss::GpsTime t = c.s->t_first() + static_cast<double>(k) * c.s->symbol_period_s();
      const auto got = w.symbol_at(c.s->sat(), c.s->sig(), t);
      ASSERT_TRUE(got) << c.s->sat().to_string() << " symbol " << k;
      EXPECT_EQ(got->bit, c.s->symbols()[k]) << c.s->sat().to_string() << " symbol " << k;
      EXPECT_EQ(got->mode, c.mode) << c.s->sat().to_string();
    }
    const gnss::GpsTime end = c.s->t_first() + static_cast<double>(c.s->size()) * c.s->symbol_period_s();
    EXPECT_FALSE(w.symbol_at(c.s->sat(), c.s->sig(), end));                 // after the last symbol
    EXPECT_FALSE(w.symbol_at(c.s->sat(), c.s->sig(), c.s->t_first() - 1e-3));  // before the first
  }
  // Another signal of a satellite held, and a satellite not held: nothing.
  EXPECT_FALSE(w.symbol_at(lnav.sat(), gnss::Signal{gnss::System::Gps, '2', 'S'}, kT0 + 1.0));
  EXPECT_FALSE(w.symbol_at(*gnss::SatId::parse("G30"), gnss::signals::kGpsL1CA, kT0 + 1.0));
}

TEST(NavBitWipeoffSource, AStreamIsUsedOnlyInItsValidityWindowAndALaterOneTakesOver) {
  NavBitStore store;
  // A prediction of one 6 s subframe inside a longer span of symbols, then the next subframe.
  const auto a = stream("G05", gnss::signals::kGpsL1CA, nav::SymbolKind::kFused, 0, 20'000'000, 600,
                        nav::GpsInterval{kT0 + 0.0, kT0 + 6.0});
  const auto b = stream("G05", gnss::signals::kGpsL1CA, nav::SymbolKind::kFused, 6.0, 20'000'000, 300);
  store.add(a);
  const NavBitWipeoffSource w(store);
  EXPECT_TRUE(w.symbol_at(a.sat(), a.sig(), kT0 + 5.98));
  EXPECT_FALSE(w.symbol_at(a.sat(), a.sig(), kT0 + 6.0));  // within a's symbols, outside its window
  store.add(b);
  const auto got = w.symbol_at(a.sat(), a.sig(), kT0 + 6.0);
  ASSERT_TRUE(got);
  EXPECT_EQ(got->bit, b.symbols()[0]);
}

TEST(NavBitWipeoffSource, TheFusedModesAreOptions) {
  NavBitStore store;
  const auto sbas = stream("S23", gnss::signals::kSbasL1, nav::SymbolKind::kFused, 0, 2'000'000, 10);
  const auto lnav = stream("G05", gnss::signals::kGpsL1CA, nav::SymbolKind::kFused, 0, 20'000'000, 10);
  store.add(sbas);
  store.add(lnav);
  const NavBitWipeoffSource w(store, {sdr::WipeoffMode::kPredicted, sdr::WipeoffMode::kObserved});
  EXPECT_EQ(w.symbol_at(sbas.sat(), sbas.sig(), kT0)->mode, sdr::WipeoffMode::kPredicted);
  EXPECT_EQ(w.symbol_at(lnav.sat(), lnav.sig(), kT0)->mode, sdr::WipeoffMode::kObserved);
}

}  // namespace
}  // namespace ldrn::rover
