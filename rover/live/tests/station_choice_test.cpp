#include "rover/live/station_choice.hpp"

#include <gtest/gtest.h>

#include <map>

namespace ldrn::rover {
namespace {

std::vector<proto::StationCandidateMsg> list(std::initializer_list<std::pair<const char*, double>> l) {
  std::vector<proto::StationCandidateMsg> v;
  for (const auto& [id, d] : l) v.push_back({id, d, {0, 0, 0}});
  return v;
}

StationDistances table(std::initializer_list<std::pair<const char*, double>> l) {
  StationDistances d;
  d.update(list(l));
  return d;
}

const gnss::GpsTime kT0 = gnss::GpsTime::from_week_tow(2300, 345600.0);

// Feeds: live stations with their newest epoch (s after kT0); stations not named are silent
// with their newest epoch at `silent_newest_s` (nullopt: never heard).
auto feeds(std::map<std::string, double> live, std::optional<double> silent_newest_s = 0.0) {
  return [live = std::move(live), silent_newest_s](const std::string& id) {
    StationFeedState f;
    if (auto it = live.find(id); it != live.end()) {
      f.live = true;
      f.newest_epoch = kT0 + it->second;
    } else if (silent_newest_s) {
      f.newest_epoch = kT0 + *silent_newest_s;
    }
    return f;
  };
}

std::optional<std::string> target(const std::optional<StationSwitch>& s) {
  return s ? std::optional<std::string>(s->station) : std::nullopt;
}

// The receiver-station demo: the rover took NW04 (21.9 km), the first station on line; MAST
// (1.8 km) appeared in the next assignment.
TEST(StationChoice, MovesToAMarkedlyNearerLiveStation) {
  const auto d = table({{"MAST", 1803.0}, {"NW04", 21944.1}});
  const auto s = choose_station("NW04", d, feeds({{"MAST", 1}, {"NW04", 1}}), 0.5);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->station, "MAST");
  EXPECT_EQ(s->reason, SwitchReason::kNearer);
}

TEST(StationChoice, StaysWhenTheNearestIsNotNearerByTheRatio) {
  EXPECT_EQ(target(choose_station("MAST", table({{"NW01", 1700.0}, {"MAST", 1803.0}}),
                                  feeds({{"MAST", 1}, {"NW01", 1}}), 0.5)),
            std::nullopt);
  // Just inside and just outside the ratio.
  EXPECT_EQ(target(choose_station("MAST", table({{"NW01", 899.0}, {"MAST", 1800.0}}),
                                  feeds({{"MAST", 1}, {"NW01", 1}}), 0.5)),
            "NW01");
  EXPECT_EQ(target(choose_station("MAST", table({{"NW01", 901.0}, {"MAST", 1800.0}}),
                                  feeds({{"MAST", 1}, {"NW01", 1}}), 0.5)),
            std::nullopt);
}

TEST(StationChoice, NeverToAStationWhoseObservationsDoNotArrive) {
  const auto d = table({{"MAST", 1803.0}, {"NW04", 21944.1}});
  EXPECT_EQ(target(choose_station("NW04", d, feeds({{"NW04", 1}}), 0.5)), std::nullopt);
}

TEST(StationChoice, RatioZeroDisablesTheDistanceRuleNotTheSilenceOne) {
  const auto d = table({{"MAST", 1803.0}, {"NW04", 21944.1}});
  EXPECT_EQ(target(choose_station("NW04", d, feeds({{"MAST", 1}, {"NW04", 1}}), 0.0)), std::nullopt);
  EXPECT_EQ(target(choose_station("NW04", d, feeds({{"MAST", 1}}), 0.0)), "MAST");
  EXPECT_EQ(target(choose_station("MAST", d, feeds({{"MAST", 1}, {"NW04", 1}}), 0.5)), std::nullopt);
  EXPECT_EQ(target(choose_station("", d, feeds({{"MAST", 1}}), 0.5)), std::nullopt);
  EXPECT_EQ(target(choose_station("MAST", StationDistances{}, feeds({{"MAST", 1}}), 0.5)), std::nullopt);
}

// The load run of docs/binaries/network.md: MAST silent, the server's latest list held only the
// stations that had published within its silence window (NW06, 11.9 km). The rover's table still
// knows the nearer ones: it goes to the nearest live one.
TEST(StationChoice, ASilentStationGivesWayToTheNearestLiveOneWhateverTheLastListHeld) {
  StationDistances d;
  d.update(list({{"MAST", 2500.0}, {"NW01", 4100.0}, {"NW06", 11900.0}}));
  d.update(list({{"NW06", 11900.0}}));  // a later list: only NW06 was live at the server
  EXPECT_EQ(d.distance_m("MAST"), 2500.0);
  const auto s = choose_station("MAST", d, feeds({{"NW01", 2}, {"NW06", 2}}, 1.0), 0.5);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->station, "NW01");
  EXPECT_EQ(s->reason, SwitchReason::kSilent);
  // Only the far one live: it is the nearest live one.
  EXPECT_EQ(target(choose_station("MAST", d, feeds({{"NW06", 2}}, 1.0), 0.5)), "NW06");
  // Nobody live: stay.
  EXPECT_EQ(target(choose_station("MAST", d, feeds({}, 1.0), 0.5)), std::nullopt);
}

// Under load every station lags alike: a live station with no newer data than the silent current
// one gains nothing (a switch costs an ambiguity reset).
TEST(StationChoice, NoSilenceSwitchToAStationThatIsNotAhead) {
  const auto d = table({{"MAST", 2500.0}, {"NW01", 4100.0}});
  EXPECT_EQ(target(choose_station("MAST", d, feeds({{"NW01", 1.0}}, 1.0), 0.5)), std::nullopt);
  EXPECT_EQ(target(choose_station("MAST", d, feeds({{"NW01", 0.8}}, 1.0), 0.5)), std::nullopt);
  EXPECT_EQ(target(choose_station("MAST", d, feeds({{"NW01", 1.2}}, 1.0), 0.5)), "NW01");
  // The current one never heard from: any live one is ahead of it.
  EXPECT_EQ(target(choose_station("MAST", d, feeds({{"NW01", 0.0}}, std::nullopt), 0.5)), "NW01");
}

// Back from silence: the near station live again is taken back once markedly nearer.
TEST(StationChoice, BackToTheNearStationWhenItIsLiveAgain) {
  const auto d = table({{"MAST", 1800.0}, {"NW06", 11900.0}});
  EXPECT_EQ(target(choose_station("NW06", d, feeds({{"MAST", 5}, {"NW06", 5}}), 0.5)), "MAST");
}

}  // namespace
}  // namespace ldrn::rover
