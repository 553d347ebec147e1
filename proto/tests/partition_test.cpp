// check_station_partition: a station sample's id against its writer's partitions (proto/dds.hpp).
#include <gtest/gtest.h>

#include "proto/dds.hpp"

namespace ldrn::proto {
namespace {

TEST(StationPartition, OwnPartitionOnly) {
  EXPECT_EQ(partitions::station("base1"), "station/base1");
  EXPECT_EQ(partitions::assist("base1"), "assist/base1");
  EXPECT_EQ(check_station_partition({"station/base1"}, "base1"), PartitionCheck::kOwn);
  EXPECT_EQ(check_station_partition({"station/base2"}, "base1"), PartitionCheck::kOther);
  EXPECT_EQ(check_station_partition({"station/base1", "station/base2"}, "base1"), PartitionCheck::kOther);
  EXPECT_EQ(check_station_partition({"station/*"}, "base1"), PartitionCheck::kOther);
  EXPECT_EQ(check_station_partition({"station/base"}, "base1"), PartitionCheck::kOther);   // prefix of the id
  EXPECT_EQ(check_station_partition({"station/base10"}, "base1"), PartitionCheck::kOther);
  EXPECT_EQ(check_station_partition({"base1"}, "base1"), PartitionCheck::kOther);
  EXPECT_EQ(check_station_partition({"", "station/base1"}, "base1"), PartitionCheck::kOther);
}

TEST(StationPartition, DefaultPartitionIsAnOlderStation) {
  EXPECT_EQ(check_station_partition({}, "base1"), PartitionCheck::kDefault);
  EXPECT_EQ(check_station_partition({""}, "base1"), PartitionCheck::kDefault);
}

}  // namespace
}  // namespace ldrn::proto
