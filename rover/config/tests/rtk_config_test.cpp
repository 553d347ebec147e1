#include "rover/config/rtk_config.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include "rover/config/rtk_profiles.hpp"

namespace ldrn::rover {
namespace {

// The values the paper states (Baseline System Performance - Configuration) are our defaults too.
TEST(RtkConfig, DefaultsTakeThePapersStatedValues) {
  auto o = parse_rtk_options("", "x", {});
  ASSERT_TRUE(o) << o.error().message();
  EXPECT_DOUBLE_EQ(o->cn0_min_dbhz, 37.5);
  EXPECT_DOUBLE_EQ(o->lock_stat_min, 0.5);
  EXPECT_DOUBLE_EQ(o->elevation_min_deg, 15.0);
  EXPECT_DOUBLE_EQ(o->sigma_code_m, 0.9);
  EXPECT_DOUBLE_EQ(o->sigma_phase_m, 0.004);
  EXPECT_DOUBLE_EQ(o->vel_noise_h_mps, 0.4);
  EXPECT_DOUBLE_EQ(o->vel_noise_v_mps, 0.06);
  EXPECT_DOUBLE_EQ(o->nis_threshold, 2.0);
  EXPECT_EQ(o->exclusion_depth, 8);
  EXPECT_DOUBLE_EQ(o->pf_bar, 0.001);
}

TEST(RtkConfig, ReadsTomlAndOverrides) {
  auto o = parse_rtk_options("[rtk]\nuse_sbas_l1 = false\nexclusion_depth = 0\nweighting = \"rtklib\"\n", "c.toml",
                             {"rtk.cn0_min_dbhz=40", "elevation_min_deg=10.5", "antex_file=/x/y.atx"});
  ASSERT_TRUE(o) << o.error().message();
  EXPECT_FALSE(o->use_sbas_l1);
  EXPECT_EQ(o->exclusion_depth, 0);
  EXPECT_EQ(o->weighting, rtk::ElevationWeighting::kRtklib);
  EXPECT_DOUBLE_EQ(o->cn0_min_dbhz, 40.0);
  EXPECT_DOUBLE_EQ(o->elevation_min_deg, 10.5);
  EXPECT_EQ(o->antex_file, "/x/y.atx");
}

TEST(RtkConfig, Cn0MaskModeIsAKeyWithTwoValues) {
  auto a = parse_rtk_options("[rtk]\ncn0_mask = \"absolute\"\n", "c.toml", {});
  ASSERT_TRUE(a) << a.error().message();
  EXPECT_EQ(a->cn0_mask, rtk::Cn0Mask::kAbsolute);
  auto r = parse_rtk_options("", "c.toml", {"cn0_mask=relative", "cn0_rel_margin_db=6"});
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_EQ(r->cn0_mask, rtk::Cn0Mask::kRelative);
  EXPECT_DOUBLE_EQ(r->cn0_rel_margin_db, 6.0);
  auto bad = parse_rtk_options("[rtk]\ncn0_mask = \"learnt\"\n", "c.toml", {});
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message().find("cn0_mask"), std::string::npos) << bad.error().message();
  EXPECT_FALSE(parse_rtk_options("", "c", {"cn0_rel_quantile=1.5"}));
  EXPECT_FALSE(parse_rtk_options("", "c", {"fix_dynamics_alpha=0.9"}));
}

TEST(RtkConfig, UnknownKeyNamesFileLineAndKey) {
  auto o = parse_rtk_options("[rtk]\ncn0_min_dbhz = 30\ncn0_mni = 3\n", "c.toml", {});
  ASSERT_FALSE(o);
  EXPECT_NE(o.error().message().find("c.toml:3"), std::string::npos) << o.error().message();
  EXPECT_NE(o.error().message().find("cn0_mni"), std::string::npos);
  EXPECT_FALSE(parse_rtk_options("[rkt]\n", "c.toml", {}));
  EXPECT_FALSE(parse_rtk_options("", "c.toml", {"nope=1"}));
}

TEST(RtkConfig, WrongTypeAndRangeAreErrorsNotClamped) {
  auto t = parse_rtk_options("[rtk]\nexclusion_depth = \"eight\"\n", "c.toml", {});
  ASSERT_FALSE(t);
  EXPECT_NE(t.error().message().find("exclusion_depth"), std::string::npos);
  auto r = parse_rtk_options("[rtk]\nelevation_min_deg = 95\n", "c.toml", {});
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message().find("elevation_min_deg"), std::string::npos);
  EXPECT_FALSE(parse_rtk_options("", "c", {"pf_bar=0"}));
  EXPECT_FALSE(parse_rtk_options("", "c", {"vel_noise_v_mps=0"}));  // the time update needs Q > 0
  EXPECT_FALSE(parse_rtk_options("[rtk]\ncn0_min_dbhz = \n", "c.toml", {}));  // TOML syntax error
}

TEST(RtkConfig, DumpRoundTrips) {
  rtk::RtkOptions o;
  o.exclusion_depth = 3;
  o.use_galileo_e1 = false;
  o.weighting = rtk::ElevationWeighting::kNone;
  auto back = parse_rtk_options(dump_toml(o), "dump", {});
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_EQ(back->exclusion_depth, 3);
  EXPECT_FALSE(back->use_galileo_e1);
  EXPECT_EQ(back->weighting, rtk::ElevationWeighting::kNone);
}

// Beyond the paper: the float-level code w-test is off by default (the paper's engine) and
// set like every other key; negative thresholds are errors.
TEST(RtkConfig, FloatWTestDefaultAndConfigurable) {
  auto d = parse_rtk_options("", "x", {});
  ASSERT_TRUE(d) << d.error().message();
  EXPECT_DOUBLE_EQ(d->float_wtest_max, 4.0);
  EXPECT_EQ(d->float_wtest_exclusion_max, 3);
  auto t = parse_rtk_options("[rtk]\nfloat_wtest_max = 0\n", "c.toml", {});  // the paper's engine
  ASSERT_TRUE(t) << t.error().message();
  EXPECT_DOUBLE_EQ(t->float_wtest_max, 0.0);
  auto o = parse_rtk_options("", "x", {"float_wtest_max=3.5"});
  ASSERT_TRUE(o) << o.error().message();
  EXPECT_DOUBLE_EQ(o->float_wtest_max, 3.5);
  auto bad = parse_rtk_options("[rtk]\nfloat_wtest_max = -1.0\n", "c.toml", {});
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message().find("float_wtest_max"), std::string::npos) << bad.error().message();
  rtk::RtkOptions r;
  r.float_wtest_max = 4.5;
  auto back = parse_rtk_options(dump_toml(r), "dump", {});
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_DOUBLE_EQ(back->float_wtest_max, 4.5);
  EXPECT_NE(dump_toml(rtk::RtkOptions{}).find("float_wtest_max = 4"), std::string::npos);
}

// --- profiles ---

// key -> value line of dump_toml (comments dropped).
std::map<std::string, std::string> dumped(const rtk::RtkOptions& o) {
  std::map<std::string, std::string> m;
  std::istringstream is(dump_toml(o));
  for (std::string line; std::getline(is, line);) {
    const auto eq = line.find(" = ");
    if (line.empty() || line[0] == '#' || line[0] == '[' || eq == std::string::npos) continue;
    m[line.substr(0, eq)] = line.substr(eq + 3);
  }
  return m;
}
std::set<std::string> differing_keys(const rtk::RtkOptions& a, const rtk::RtkOptions& b) {
  const auto da = dumped(a), db = dumped(b);
  std::set<std::string> d;
  for (const auto& [k, v] : da)
    if (db.at(k) != v) d.insert(k);
  return d;
}

// The paper's engine differs from ours in exactly the additions of ours (and the signals and C/N0
// mask of the paper's receiver), each set to the paper's value.
TEST(RtkProfiles, PaperDiffersFromTheDefaultsInOurAdditionsOnly) {
  const auto p = find_rtk_profile("paper");
  ASSERT_TRUE(p) << p.error().message();
  EXPECT_EQ(differing_keys(p->options, rtk::RtkOptions{}),
            (std::set<std::string>{"float_exclusion_max_m", "float_wtest_max", "fix_q1_per_dim_max", "fix_phase_geometry_min",
                                   "fix_radius_m", "min_ambiguities_to_fix", "use_gps_l2w", "use_galileo_e5b", "cn0_mask",
                                   "fix_dynamics_alpha", "aperture_fit_guided", "fix_probation_epochs",
                                   "code_without_phase"}));
  // The paper's receiver: no L2 P(Y), no E5b, the absolute 37.5 dB-Hz mask; no dynamics check.
  EXPECT_FALSE(p->options.use_gps_l2w);
  EXPECT_FALSE(p->options.use_galileo_e5b);
  EXPECT_EQ(p->options.cn0_mask, rtk::Cn0Mask::kAbsolute);
  EXPECT_DOUBLE_EQ(p->options.cn0_min_dbhz, 37.5);
  EXPECT_DOUBLE_EQ(p->options.fix_dynamics_alpha, 0.0);
  EXPECT_EQ(p->options.float_exclusion_max_m, 1);   // N-choose-1 only
  EXPECT_DOUBLE_EQ(p->options.float_wtest_max, 0);  // no w-test
  EXPECT_DOUBLE_EQ(p->options.fix_q1_per_dim_max, 0);  // no integer-fit test
  EXPECT_EQ(p->options.min_ambiguities_to_fix, 1);  // no minimum beyond the aperture test
  const auto d = find_rtk_profile("default");
  ASSERT_TRUE(d);
  EXPECT_TRUE(differing_keys(d->options, rtk::RtkOptions{}).empty());
  EXPECT_TRUE(validate(p->options));
}

// docs/binaries/ldrn_rover.md documents every option, line by line, as "paper" or "ours"; the
// keys marked as differing in the paper profile are exactly those that do.
TEST(RtkProfiles, EveryDefaultIsDocumentedAsPaperOrOurs) {
  std::ifstream f("docs/binaries/ldrn_rover.md");
  ASSERT_TRUE(f) << "run from the source tree";
  // Table rows: | `key` | default | paper profile | source | why |
  const std::regex row(R"(^\| `([a-z0-9_]+)` \| ([^|]*)\| ([^|]*)\| (paper|ours)\b.*)");
  std::map<std::string, std::string> source;
  std::set<std::string> documented_different;
  for (std::string line; std::getline(f, line);) {
    std::smatch m;
    if (!std::regex_match(line, m, row)) continue;
    source[m[1]] = m[4];
    if (m[3].str().find("same") == std::string::npos) documented_different.insert(m[1]);
  }
  const auto keys = dumped(rtk::RtkOptions{});
  for (const auto& [k, v] : keys) EXPECT_TRUE(source.count(k)) << k << " is not documented";
  for (const auto& [k, v] : source) EXPECT_TRUE(keys.count(k)) << k << " is documented but not an option";
  EXPECT_EQ(documented_different, differing_keys(paper_rtk_options(), rtk::RtkOptions{}));
  for (const auto& k : documented_different) EXPECT_EQ(source[k], "ours") << k;
}

// `ldrn_rover config --profile paper` output (dump_toml of it) loads back to the same options,
// with no profile named.
TEST(RtkProfiles, PaperDumpLoadsBackToThePaperOptions) {
  auto p = parse_rtk_options("", "x", {"profile=paper"});
  ASSERT_TRUE(p) << p.error().message();
  const std::string text = dump_toml(*p);
  auto back = parse_rtk_options(text, "dump", {});
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_TRUE(differing_keys(*back, *p).empty());
  EXPECT_TRUE(differing_keys(*back, paper_rtk_options()).empty());
  EXPECT_EQ(dump_toml(*back), text);
}

// A file and --set apply on top of the profile, whatever the order; an override's profile wins
// over the file's; the file may name one itself.
TEST(RtkProfiles, ConfigAndOverridesApplyOnTopOfTheProfile) {
  auto o = parse_rtk_options("[rtk]\nfix_q1_per_dim_max = 3.0\ncn0_min_dbhz = 35\n", "c.toml",
                             {"min_ambiguities_to_fix=5", "profile=paper"});
  ASSERT_TRUE(o) << o.error().message();
  EXPECT_DOUBLE_EQ(o->fix_q1_per_dim_max, 3.0);       // file over profile
  EXPECT_EQ(o->min_ambiguities_to_fix, 5);            // --set over profile
  EXPECT_DOUBLE_EQ(o->cn0_min_dbhz, 35.0);
  EXPECT_DOUBLE_EQ(o->float_wtest_max, 0.0);          // the profile's
  EXPECT_EQ(o->float_exclusion_max_m, 1);
  auto f = parse_rtk_options("[rtk]\ncn0_min_dbhz = 35\nprofile = \"paper\"\n", "c.toml", {});
  ASSERT_TRUE(f) << f.error().message();
  EXPECT_DOUBLE_EQ(f->float_wtest_max, 0.0);
  EXPECT_DOUBLE_EQ(f->cn0_min_dbhz, 35.0);
  auto w = parse_rtk_options("[rtk]\nprofile = \"paper\"\n", "c.toml", {"rtk.profile=\"default\""});
  ASSERT_TRUE(w) << w.error().message();
  EXPECT_DOUBLE_EQ(w->float_wtest_max, rtk::RtkOptions{}.float_wtest_max);
}

TEST(RtkProfiles, UnknownProfileFailsNamingTheKnownOnes) {
  const auto p = find_rtk_profile("papr");
  ASSERT_FALSE(p);
  EXPECT_NE(p.error().message().find("papr"), std::string::npos);
  EXPECT_NE(p.error().message().find("default, paper"), std::string::npos) << p.error().message();
  auto o = parse_rtk_options("", "x", {"profile=papr"});
  ASSERT_FALSE(o);
  EXPECT_NE(o.error().message().find("known: default, paper"), std::string::npos) << o.error().message();
  auto t = parse_rtk_options("[rtk]\nprofile = \"fast\"\n", "c.toml", {});
  ASSERT_FALSE(t);
  EXPECT_NE(t.error().message().find("c.toml:2:rtk.profile"), std::string::npos) << t.error().message();
  EXPECT_FALSE(parse_rtk_options("[rtk]\nprofile = 3\n", "c.toml", {}));
}

}  // namespace
}  // namespace ldrn::rover
