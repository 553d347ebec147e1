#include "common/sdr/io/sigmf_meta.hpp"

#include <gtest/gtest.h>

#include "common/sdr/io/tests/io_test_util.hpp"

namespace ldrn::sdr::io {
namespace {
using nlohmann::json;
using testutil::meta_json;

gnss::Result<SigmfMeta> parse(const json& j) { return parse_sigmf_meta(j.dump(), "/d/rec.sigmf-meta"); }

// The error's text names the meta file and the field.
void expect_error_names(const gnss::Result<SigmfMeta>& r, const std::string& field) {
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("/d/rec.sigmf-meta"), std::string::npos) << r.error().message();
  EXPECT_NE(r.error().message().find(field), std::string::npos) << r.error().message();
}

TEST(SigmfMeta, ReadsCoreAndProjectFields) {
  auto j = meta_json(SampleType::kCi16Le, 5e6);
  j["global"]["ldrn:start_gpst_week"] = 2269;
  j["global"]["ldrn:start_gpst_tow_s"] = 3600.5;
  j["captures"][0]["core:datetime"] = "2023-07-08T00:59:42.500Z";
  auto m = parse(j);
  ASSERT_TRUE(m.ok()) << m.error().message();
  EXPECT_EQ(m->format.type, SampleType::kCi16Le);
  EXPECT_EQ(m->format.sample_rate_hz, 5e6);
  EXPECT_EQ(m->center_frequency_hz, 1575.42e6);
  EXPECT_EQ(m->datetime_utc, "2023-07-08T00:59:42.500Z");
  ASSERT_TRUE(m->start_gpst.has_value());
  EXPECT_EQ(*m->start_gpst, gnss::GpsTime::from_week_tow(2269, 3600.5));
  EXPECT_EQ(m->data_path, "/d/rec.sigmf-data");
}

TEST(SigmfMeta, EachSupportedDatatype) {
  for (auto t : {SampleType::kCi8, SampleType::kCi16Le, SampleType::kCf32Le}) {
    auto m = parse(meta_json(t, 4e6));
    ASSERT_TRUE(m.ok()) << to_string(t) << ": " << m.error().message();
    EXPECT_EQ(m->format.type, t);
  }
  EXPECT_EQ(bytes_per_sample(SampleType::kCi8), 2u);
  EXPECT_EQ(bytes_per_sample(SampleType::kCi16Le), 4u);
  EXPECT_EQ(bytes_per_sample(SampleType::kCf32Le), 8u);
}

TEST(SigmfMeta, UnsupportedDatatypeNamesFileAndField) {
  for (const char* dt : {"cu8", "ri16_le", "ci16_be", "cf64_le", ""}) {
    auto j = meta_json(SampleType::kCi8, 4e6);
    j["global"]["core:datatype"] = dt;
    expect_error_names(parse(j), "global.core:datatype");
  }
}

TEST(SigmfMeta, MalformedFieldsNameTheField) {
  auto no_rate = meta_json(SampleType::kCi8, 4e6);
  no_rate["global"].erase("core:sample_rate");
  expect_error_names(parse(no_rate), "global.core:sample_rate");
  auto neg_rate = meta_json(SampleType::kCi8, -1.0);
  expect_error_names(parse(neg_rate), "global.core:sample_rate");
  auto text_freq = meta_json(SampleType::kCi8, 4e6);
  text_freq["captures"][0]["core:frequency"] = "L1";
  expect_error_names(parse(text_freq), "captures[0].core:frequency");
  auto bad_dt = meta_json(SampleType::kCi8, 4e6);
  bad_dt["captures"][0]["core:datetime"] = "yesterday";
  expect_error_names(parse(bad_dt), "captures[0].core:datetime");
  auto half_start = meta_json(SampleType::kCi8, 4e6);
  half_start["global"]["ldrn:start_gpst_week"] = 2269;
  expect_error_names(parse(half_start), "ldrn:start_gpst_tow_s");
  auto no_global = json::object({{"captures", json::array()}});
  expect_error_names(parse(no_global), "global");
  auto no_type = meta_json(SampleType::kCi8, 4e6);
  no_type["global"].erase("core:datatype");
  expect_error_names(parse(no_type), "global.core:datatype");
}

TEST(SigmfMeta, NotJsonNamesFile) {
  auto r = parse_sigmf_meta("{\"global\": ", "/d/rec.sigmf-meta");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("/d/rec.sigmf-meta"), std::string::npos);
}

TEST(SigmfMeta, MissingDataFileNamesIt) {
  const auto dir = testutil::scratch_dir();
  const auto meta = (dir / "lonely.sigmf-meta").string();
  std::ofstream(meta) << meta_json(SampleType::kCi8, 4e6).dump();
  auto r = read_sigmf_meta(meta);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("lonely.sigmf-data"), std::string::npos) << r.error().message();
  auto gone = read_sigmf_meta((dir / "absent.sigmf-meta").string());
  ASSERT_FALSE(gone.ok());
  EXPECT_NE(gone.error().message().find("absent.sigmf-meta"), std::string::npos);
}

TEST(SigmfMeta, DatasetFieldLocatesDataBesideMeta) {
  auto j = meta_json(SampleType::kCi8, 4e6);
  j["global"]["core:dataset"] = "samples.bin";
  auto m = parse(j);
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->data_path, "/d/samples.bin");
}

TEST(SigmfMeta, StartTimePrefersProjectKeysThenDatetime) {
  auto j = meta_json(SampleType::kCi8, 4e6);
  j["captures"][0]["core:datetime"] = "2021-12-02T08:47:00Z";
  auto from_dt = parse(j);
  ASSERT_TRUE(from_dt.ok());
  auto t = start_gpst_of(*from_dt);
  ASSERT_TRUE(t.ok());
  // GPST = UTC + 18 s since 2017.
  EXPECT_EQ(*t, gnss::GpsTime::from_calendar({2021, 12, 2, 8, 47, 18.0}));
  j["global"]["ldrn:start_gpst_week"] = 2000;
  j["global"]["ldrn:start_gpst_tow_s"] = 10.0;
  EXPECT_EQ(*start_gpst_of(*parse(j)), gnss::GpsTime::from_week_tow(2000, 10.0));
  auto none = parse(meta_json(SampleType::kCi8, 4e6));
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(start_gpst_of(*none).ok());
}

}  // namespace
}  // namespace ldrn::sdr::io
