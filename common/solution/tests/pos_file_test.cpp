#include "common/solution/pos_file.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "common/gnss/constants.hpp"

namespace ldrn::solution {
namespace {

namespace fs = std::filesystem;
using gnss::GpsTime;
using gnss::Vec3;

// Rows and column lines written by rnx2rtkp 2.4.3 b34 on matrtklib_static (first epoch).
const std::string kRtkXyzHms =
    "2024/06/24 08:20:00.000  -3817681.3767   3562839.9765   3650158.3762   1  15   0.0056   "
    "0.0060   0.0046  -0.0047   0.0037  -0.0037   0.00   34.0";
const std::string kRtkLlhHms =
    "2024/06/24 08:20:00.000   35.134699034  136.977575476   104.8593   1  15   0.0038   0.0034 "
    "  0.0079   0.0012  -0.0019  -0.0031   0.00   34.0";
const std::string kRtkLlhTow =
    "2320 116400.000   35.134699034  136.977575476   104.8593   1  15   0.0038   0.0034   0.0079 "
    "  0.0012  -0.0019  -0.0031   0.00   34.0";
const std::string kColXyzHms =
    "%  GPST                      x-ecef(m)      y-ecef(m)      z-ecef(m)   Q  ns   sdx(m)   "
    "sdy(m)   sdz(m)  sdxy(m)  sdyz(m)  sdzx(m) age(s)  ratio";
const std::string kColLlhHms =
    "%  GPST                  latitude(deg) longitude(deg)  height(m)   Q  ns   sdn(m)   sde(m)  "
    " sdu(m)  sdne(m)  sdeu(m)  sdun(m) age(s)  ratio";
const std::string kColXyzTow =
    "%  GPST              x-ecef(m)      y-ecef(m)      z-ecef(m)   Q  ns   sdx(m)   sdy(m)   "
    "sdz(m)  sdxy(m)  sdyz(m)  sdzx(m) age(s)  ratio";
const std::string kColLlhTow =
    "%  GPST          latitude(deg) longitude(deg)  height(m)   Q  ns   sdn(m)   sde(m)   sdu(m)  "
    "sdne(m)  sdeu(m)  sdun(m) age(s)  ratio";

std::string last_line(const std::string& s) {
  std::string t = s;
  if (!t.empty() && t.back() == '\n') t.pop_back();
  return t.substr(t.rfind('\n') + 1);
}

TEST(PosFile, ColumnLinesMatchRtklib) {
  EXPECT_EQ(last_line(format_pos_header({}, {PosFormat::kXyz, TimeForm::kCalendar})), kColXyzHms);
  EXPECT_EQ(last_line(format_pos_header({}, {PosFormat::kLlh, TimeForm::kCalendar})), kColLlhHms);
  EXPECT_EQ(last_line(format_pos_header({}, {PosFormat::kXyz, TimeForm::kWeekTow})), kColXyzTow);
  EXPECT_EQ(last_line(format_pos_header({}, {PosFormat::kLlh, TimeForm::kWeekTow})), kColLlhTow);
}

TEST(PosFile, HeaderLinesMatchRtklibLayout) {
  PosHeaderInfo h;
  h.program = "RTKLIB ver.2.4.3";
  h.input_files = {"rover.obs", "base.obs"};
  h.obs_start = GpsTime::from_week_tow(2320, 116400.0);
  h.options = {{"pos mode", "Kinematic"}};
  h.ref_pos_ecef_m = gnss::ecef_from_geodetic(
      {35.134707705 * gnss::kDegToRad, 136.977577939 * gnss::kDegToRad, 104.8530});
  const std::string s = format_pos_header(h, {PosFormat::kLlh, TimeForm::kWeekTow});
  EXPECT_NE(s.find("% program   : RTKLIB ver.2.4.3\n% inp file  : rover.obs\n% inp file  : base.obs\n"),
            std::string::npos);
  EXPECT_NE(s.find("% obs start : 2024/06/24 08:20:00.0 GPST (week2320 116400.0s)\n"),
            std::string::npos);
  EXPECT_NE(s.find("% pos mode  : Kinematic\n"), std::string::npos);
  EXPECT_NE(s.find("% ref pos   : 35.134707705  136.977577939   104.8530\n%\n% (lat/lon/height"),
            std::string::npos);
}

TEST(PosFile, RtklibRowsReformatIdentically) {
  struct Case {
    std::string col, row;
    PosWriteOptions opt;
  };
  for (const auto& c : {Case{kColXyzHms, kRtkXyzHms, {PosFormat::kXyz, TimeForm::kCalendar}},
                        Case{kColLlhHms, kRtkLlhHms, {PosFormat::kLlh, TimeForm::kCalendar}},
                        Case{kColLlhTow, kRtkLlhTow, {PosFormat::kLlh, TimeForm::kWeekTow}}}) {
    const PosFile f = parse_pos(c.col + "\n" + c.row + "\r\n", "mem.pos");
    ASSERT_EQ(f.records.size(), 1u) << (f.errors.empty() ? "" : f.errors[0].message());
    EXPECT_TRUE(f.has_column_line);
    EXPECT_EQ(f.format, c.opt.format);
    EXPECT_EQ(f.records[0].t, GpsTime::from_week_tow(2320, 116400.0));
    EXPECT_EQ(f.records[0].q, Quality::kFix);
    EXPECT_EQ(f.records[0].ns, 15);
    EXPECT_DOUBLE_EQ(f.records[0].ratio, 34.0);
    EXPECT_EQ(format_pos_row(f.records[0], c.opt), c.row);
  }
}

TEST(PosFile, LlhAndXyzRowsAgreeOnPosition) {
  const PosFile a = parse_pos(kColXyzHms + "\n" + kRtkXyzHms + "\n");
  const PosFile b = parse_pos(kColLlhHms + "\n" + kRtkLlhHms + "\n");
  ASSERT_EQ(a.records.size(), 1u);
  ASSERT_EQ(b.records.size(), 1u);
  EXPECT_LT((a.records[0].r_ecef_m - b.records[0].r_ecef_m).norm(), 2e-4);
  // Covariances: same solution in two frames, 4-decimal rounding of sd (~1e-4 m).
  const Vec3 da = a.records[0].cov_ecef_m2->diagonal().cwiseSqrt();
  const Vec3 db = b.records[0].cov_ecef_m2->diagonal().cwiseSqrt();
  EXPECT_LT((da - db).norm(), 3e-4);
}

TEST(PosFile, FormatGuessedWithoutColumnLine) {
  const PosFile a = parse_pos(kRtkXyzHms + "\n");
  const PosFile b = parse_pos(kRtkLlhTow + "\n");
  ASSERT_EQ(a.records.size(), 1u);
  ASSERT_EQ(b.records.size(), 1u);
  EXPECT_EQ(a.format, PosFormat::kXyz);
  EXPECT_EQ(b.format, PosFormat::kLlh);
  EXPECT_FALSE(a.has_column_line);
}

TEST(PosFile, UtcTimeSystemConvertedToGpst) {
  std::string col = kColLlhHms;
  col.replace(col.find("GPST"), 4, "UTC ");
  const PosFile f = parse_pos(col + "\n" + kRtkLlhHms + "\n");
  ASSERT_EQ(f.records.size(), 1u);
  EXPECT_EQ(f.time_system, TimeSystem::kUtc);
  EXPECT_EQ(f.records[0].t, GpsTime::from_week_tow(2320, 116418.0));  // + 18 s leap
}

TEST(PosFile, BadRowsSkippedWithLocation) {
  std::string bad_q = kRtkLlhHms;
  bad_q.replace(bad_q.find("   1  15"), 8, "   9  15");
  std::string bad_lat = kRtkLlhHms;
  bad_lat.replace(bad_lat.find("35.134699034"), 12, "35.13x699034");
  const std::string content = kColLlhHms + "\n" + kRtkLlhHms + "\n" + bad_q + "\n" + bad_lat +
                              "\n2024/06/24 08:20:0x.000 1 2 3\n" +
                              "2024/13/24 08:20:00.000" + kRtkLlhHms.substr(23) + "\n";
  const PosFile f = parse_pos(content, "x.pos");
  EXPECT_EQ(f.records.size(), 1u);
  EXPECT_EQ(f.bad_rows, 4u);
  ASSERT_EQ(f.errors.size(), 4u);
  EXPECT_EQ(f.errors[0].where, "x.pos:3:Q");
  EXPECT_EQ(f.errors[1].where, "x.pos:4:latitude");
  EXPECT_EQ(f.errors[2].where, "x.pos:5:columns");
  EXPECT_EQ(f.errors[3].where, "x.pos:6:time");
}

TEST(PosFile, DmsFilesAreRejectedRowByRow) {
  const std::string content =
      "%  GPST          latitude(d'\")  longitude(d'\") height(m)   Q  ns   sdn(m)   sde(m)   sdu(m)"
      "  sdne(m)  sdeu(m)  sdun(m) age(s)  ratio\n"
      "2320 116400.000  35 08 04.91652 136 58 39.27171   104.8593   1  15   0.0038   0.0034   0.0079"
      "   0.0012  -0.0019  -0.0031   0.00   34.0\n";
  const PosFile f = parse_pos(content, "d.pos");
  EXPECT_TRUE(f.records.empty());
  ASSERT_EQ(f.bad_rows, 1u);
  EXPECT_EQ(f.errors[0].where, "d.pos:2:header");
}

TEST(PosFile, ReadMissingFileIsError) {
  const auto r = read_pos("/nonexistent/dir/x.pos");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().where, "/nonexistent/dir/x.pos");
}

std::vector<PosRecord> random_records(uint32_t seed, int n) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> lat(-89.0, 89.0), lon(-180.0, 180.0), h(-100.0, 3000.0),
      u(-1.0, 1.0);
  std::vector<PosRecord> out;
  GpsTime t = GpsTime::from_week_tow(2320, 116400.0);
  for (int i = 0; i < n; ++i) {
    PosRecord r;
    r.t = t + 0.2 * i;
    r.r_ecef_m = gnss::ecef_from_geodetic({lat(rng) * gnss::kDegToRad, lon(rng) * gnss::kDegToRad, h(rng)});
    r.q = *quality_from_int(1 + i % 6);
    r.ns = i % 40;
    gnss::Mat3 A;
    for (int k = 0; k < 9; ++k) A(k / 3, k % 3) = 0.05 * u(rng);
    r.cov_ecef_m2 = A * A.transpose() + 1e-4 * gnss::Mat3::Identity();
    r.age_s = 0.5 * (i % 3);
    r.ratio = 10.0 * (u(rng) + 1.0);
    out.push_back(r);
  }
  return out;
}

TEST(PosFile, WriteReadRoundTripBothFormats) {
  const uint32_t seed = 20240624;
  std::printf("seed %u\n", seed);
  const auto recs = random_records(seed, 200);
  const fs::path dir = fs::temp_directory_path() / ("ldrn_pos_rt_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  for (const auto fmt : {PosFormat::kLlh, PosFormat::kXyz}) {
    for (const auto tf : {TimeForm::kCalendar, TimeForm::kWeekTow}) {
      const std::string path = (dir / ("rt_" + to_string(fmt) + to_string(tf) + ".pos")).string();
      PosHeaderInfo h;
      h.obs_start = recs.front().t;
      h.obs_end = recs.back().t;
      ASSERT_TRUE(write_pos(path, h, recs, {fmt, tf}).ok());
      const auto f = read_pos(path);
      ASSERT_TRUE(f.ok()) << f.error().message();
      EXPECT_EQ(f->format, fmt);
      EXPECT_EQ(f->bad_rows, 0u);
      ASSERT_EQ(f->records.size(), recs.size());
      for (std::size_t i = 0; i < recs.size(); ++i) {
        const auto& a = recs[i];
        const auto& b = f->records[i];
        EXPECT_LT(std::abs(b.t - a.t.rounded(1e-3)), 1e-9) << i;
        EXPECT_LT((b.r_ecef_m - a.r_ecef_m).norm(), 2e-4) << i;
        EXPECT_EQ(b.q, a.q);
        EXPECT_EQ(b.ns, a.ns);
        EXPECT_NEAR(b.age_s, a.age_s, 0.005);
        EXPECT_NEAR(b.ratio, a.ratio, 0.05);
        const auto sa = sd_columns(a, fmt), sb = sd_columns(b, fmt);
        for (int k = 0; k < 6; ++k) EXPECT_NEAR(sa[k], sb[k], 6e-5) << i << " " << k;
      }
    }
  }
  fs::remove_all(dir);
}

TEST(PosFile, StreamingWriterMatchesWholeFileWriter) {
  const auto recs = random_records(7, 5);
  const fs::path dir = fs::temp_directory_path() / ("ldrn_pos_sw_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string a = (dir / "a.pos").string(), b = (dir / "b.pos").string();
  ASSERT_TRUE(write_pos(a, {}, recs).ok());
  auto w = PosWriter::open(b);
  ASSERT_TRUE(w.ok());
  ASSERT_TRUE(w->write_header({}).ok());
  for (const auto& r : recs) ASSERT_TRUE(w->write(r).ok());
  ASSERT_TRUE(w->flush().ok());
  auto slurp = [](const std::string& p) {
    std::ifstream in(p);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  EXPECT_EQ(slurp(a), slurp(b));
  EXPECT_FALSE(PosWriter::open((dir / "no" / "such" / "x.pos").string()).ok());
  fs::remove_all(dir);
}

// Real RTKLIB outputs: epoch and fix counts against the recorded results.jsonl.
TEST(PosFile, ReadsRealRtklibOutputs) {
  const char* env = std::getenv("LDRN_SHARED_DATA");
  const fs::path root = env ? env : "../shared/data";
  if (!fs::exists(root)) GTEST_SKIP() << "shared data directory absent: " << root;
  int files = 0;
  for (const auto& ds : fs::directory_iterator(root)) {
    const fs::path results = ds.path() / "rtklib" / "results.jsonl";
    if (!fs::exists(results)) continue;
    std::ifstream in(results);
    std::string line;
    while (std::getline(in, line)) {
      if (line.empty()) continue;
      const auto j = nlohmann::json::parse(line);
      const fs::path pos = ds.path() / j.at("file").get<std::string>();
      if (!fs::exists(pos)) continue;
      const auto f = read_pos(pos.string());
      ASSERT_TRUE(f.ok()) << f.error().message();
      SCOPED_TRACE(pos.string());
      EXPECT_TRUE(f->has_column_line);
      EXPECT_EQ(f->format, PosFormat::kLlh);
      EXPECT_EQ(f->bad_rows, 0u);
      EXPECT_EQ(static_cast<int>(f->records.size()), j.at("epochs").get<int>());
      int fix = 0, flt = 0;
      for (const auto& r : f->records) {
        fix += r.q == Quality::kFix;
        flt += r.q == Quality::kFloat;
      }
      EXPECT_EQ(fix, j.at("fix").get<int>());
      EXPECT_EQ(flt, j.at("float").get<int>());
      ++files;
    }
  }
  EXPECT_GE(files, 1);
  // rtkpost output with calendar time and velocity columns.
  const fs::path rtk = root / "matrtklib_static" / "rover_rtk.pos";
  if (fs::exists(rtk)) {
    const auto f = read_pos(rtk.string());
    ASSERT_TRUE(f.ok());
    EXPECT_EQ(f->bad_rows, 0u);
    ASSERT_EQ(f->records.size(), 301u);
    EXPECT_EQ(f->records.front().t, GpsTime::from_week_tow(2320, 116400.0));
    EXPECT_EQ(f->records.back().t, GpsTime::from_week_tow(2320, 116700.0));
    EXPECT_EQ(f->records.front().ns, 42);
  }
}

}  // namespace
}  // namespace ldrn::solution
