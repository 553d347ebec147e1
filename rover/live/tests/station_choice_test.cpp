#include "rover/live/station_choice.hpp"

#include <gtest/gtest.h>

#include <set>

namespace ldrn::rover {
namespace {

std::vector<proto::StationCandidateMsg> list(std::initializer_list<std::pair<const char*, double>> l) {
  std::vector<proto::StationCandidateMsg> v;
  for (const auto& [id, d] : l) v.push_back({id, d, {0, 0, 0}});
  return v;
}

auto alive_set(std::set<std::string> s) {
  return [s = std::move(s)](const std::string& id) { return s.count(id) > 0; };
}

// The receiver-station demo: the rover took NW04 (21.9 km), the first station on line; MAST
// (1.8 km) appeared in the next assignment.
TEST(NearerStation, MovesToAMarkedlyNearerLiveStation) {
  const auto c = list({{"MAST", 1803.0}, {"NW04", 21944.1}});
  EXPECT_EQ(nearer_station("NW04", c, alive_set({"MAST", "NW04"}), 0.5), "MAST");
}

TEST(NearerStation, StaysWhenTheFrontIsNotNearerByTheRatio) {
  const auto c = list({{"NW01", 1700.0}, {"MAST", 1803.0}});
  EXPECT_EQ(nearer_station("MAST", c, alive_set({"MAST", "NW01"}), 0.5), std::nullopt);
  // Just inside and just outside the ratio.
  const auto c2 = list({{"NW01", 899.0}, {"MAST", 1800.0}});
  EXPECT_EQ(nearer_station("MAST", c2, alive_set({"MAST", "NW01"}), 0.5), "NW01");
  const auto c3 = list({{"NW01", 901.0}, {"MAST", 1800.0}});
  EXPECT_EQ(nearer_station("MAST", c3, alive_set({"MAST", "NW01"}), 0.5), std::nullopt);
}

TEST(NearerStation, NeverToAStationWhoseObservationsDoNotArrive) {
  const auto c = list({{"MAST", 1803.0}, {"NW04", 21944.1}});
  EXPECT_EQ(nearer_station("NW04", c, alive_set({"NW04"}), 0.5), std::nullopt);
}

TEST(NearerStation, RatioZeroDisablesAndTheCurrentFrontOrMissingStays) {
  const auto c = list({{"MAST", 1803.0}, {"NW04", 21944.1}});
  EXPECT_EQ(nearer_station("NW04", c, alive_set({"MAST", "NW04"}), 0.0), std::nullopt);
  EXPECT_EQ(nearer_station("MAST", c, alive_set({"MAST", "NW04"}), 0.5), std::nullopt);
  // The current station silent at the server (not listed): the silence path decides.
  EXPECT_EQ(nearer_station("NW06", c, alive_set({"MAST", "NW04", "NW06"}), 0.5), std::nullopt);
  EXPECT_EQ(nearer_station("", c, alive_set({"MAST"}), 0.5), std::nullopt);
  EXPECT_EQ(nearer_station("MAST", {}, alive_set({"MAST"}), 0.5), std::nullopt);
}

}  // namespace
}  // namespace ldrn::rover
