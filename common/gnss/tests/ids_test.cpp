#include "common/gnss/ids.hpp"

#include <gtest/gtest.h>

using namespace ldrn::gnss;

TEST(SatId, ParsesAndPrintsRinexNames) {
  auto g = SatId::parse("G05");
  ASSERT_TRUE(g);
  EXPECT_EQ(g->sys, System::Gps);
  EXPECT_EQ(g->prn, 5);
  EXPECT_EQ(g->to_string(), "G05");
  auto s = SatId::parse("S23");
  ASSERT_TRUE(s);
  EXPECT_EQ(s->prn, 123);
  EXPECT_EQ(s->to_string(), "S23");
  EXPECT_EQ(SatId::parse("G 7")->prn, 7);
  EXPECT_FALSE(SatId::parse("X01"));
  EXPECT_FALSE(SatId::parse("G"));
  EXPECT_FALSE(SatId::parse("G0"));
  EXPECT_FALSE(SatId::parse("Gab"));
}

TEST(Signal, WavelengthsMatchIcdFrequencies) {
  EXPECT_NEAR(signals::kGpsL1CA.wavelength_m(), 0.190293672798, 1e-11);
  EXPECT_NEAR(signals::kGpsL2CL.wavelength_m(), 0.244210213425, 1e-11);
  EXPECT_EQ(signals::kGalE1BC.carrier_hz(), 1575.42e6);
  EXPECT_EQ(signals::kGpsL2CM.to_string(), "G2S");
}
