#include <gtest/gtest.h>

#include "common/nav/codecs/lnav.hpp"
#include "common/nav/rinex_nav.hpp"
#include "ldrn_station/pipeline/lnav_prediction.hpp"

namespace ldrn::station {
namespace {

TEST(LnavPrediction, DecodesBackToTheEphemeris) {
  auto nf = nav::read_nav("tests/data/matrtklib_static/base.nav");
  ASSERT_TRUE(nf.ok());
  nav::NavStore store;
  nav::load_into(store, *nf);
  const gnss::GpsTime t0 = gnss::GpsTime::from_week_tow(2320, 116400.5);
  const gnss::GpsTime edge = next_subframe_edge(t0);
  EXPECT_DOUBLE_EQ(edge.tow_s(), 116406.0);
  int predicted = 0;
  for (const auto& sat : store.satellites()) {
    if (sat.sys != gnss::System::Gps) continue;
    auto p = predict_lnav_subframe(store, sat, edge, "base1");
    if (!p) continue;
    ++predicted;
    ASSERT_EQ(p->symbols.size(), 300u);
    auto sf = nav::codecs::decode_lnav_subframe(p->symbols);
    ASSERT_TRUE(sf.ok()) << sf.error().message();
    EXPECT_EQ(sf->subframe_id, static_cast<int>(116406 / 6) % 5 + 1);
    EXPECT_EQ(sf->tow_next_s, 116412);
    EXPECT_EQ(p->kind, proto::BitKind::kPredicted);
    EXPECT_DOUBLE_EQ(p->valid_to - p->valid_from, 6.0);
  }
  EXPECT_GT(predicted, 4);
  EXPECT_FALSE(predict_lnav_subframe(store, store.satellites().front(), t0, "base1").ok());  // not an edge
}

}  // namespace
}  // namespace ldrn::station
