#include "common/config/toml_table.hpp"

#include <gtest/gtest.h>

namespace ldrn::config {
namespace {

TEST(TomlTable, ReadsTypedValuesAndLeavesAbsentKeysAtTheirDefaults) {
  auto root = Table::parse("[a]\nx = 2\ny = 1.5\nn = 7\nb = true\ns = \"hi\"\nv = [1, 2.5, 3]\nl = [\"p\", \"q\"]\n", "t.toml");
  auto a = root.sub("a");
  double x = 0, absent = 9;
  int n = 0;
  bool b = false;
  std::string s;
  std::array<double, 3> v{};
  std::vector<std::string> l;
  std::optional<double> opt, opt_absent;
  a.get("x", x);  // an integer literal is a number
  a.get("y", opt);
  a.get("n", n, 0, 10);
  a.get("b", b);
  a.get("s", s);
  a.get("v", v);
  a.get("l", l);
  a.get("absent", absent);
  a.get("absent2", opt_absent);
  a.finish();
  root.finish();
  ASSERT_TRUE(root.status()) << root.status().error().message();
  EXPECT_EQ(x, 2.0);
  EXPECT_EQ(opt, 1.5);
  EXPECT_FALSE(opt_absent);
  EXPECT_EQ(n, 7);
  EXPECT_TRUE(b);
  EXPECT_EQ(s, "hi");
  EXPECT_EQ(v[1], 2.5);
  EXPECT_EQ(l, (std::vector<std::string>{"p", "q"}));
  EXPECT_EQ(absent, 9.0);
}

gnss::Error first_error(const std::string& text, void (*read)(Table&)) {
  auto root = Table::parse(text, "t.toml");
  read(root);
  const auto st = root.status();
  EXPECT_FALSE(st) << text;
  return st ? gnss::Error{"", ""} : st.error();
}

TEST(TomlTable, ErrorsNameFileLineKeyAndReason) {
  auto e = first_error("[a]\n\nn = 1.5\n", [](Table& r) {
    int n = 0;
    r.sub("a").get("n", n);
  });
  EXPECT_EQ(e.where, "t.toml:3:a.n");
  EXPECT_NE(e.what.find("integer"), std::string::npos);
  e = first_error("[a]\nx = 11\n", [](Table& r) {
    double x = 0;
    r.sub("a").get("x", x, 0.0, 10.0);
  });
  EXPECT_EQ(e.where, "t.toml:2:a.x");
  EXPECT_NE(e.what.find("outside [0, 10]"), std::string::npos);
  e = first_error("[a]\nx = nan\n", [](Table& r) {
    double x = 0;
    r.sub("a").get("x", x, 0.0, 10.0);  // NaN is outside every range
  });
  EXPECT_EQ(e.where, "t.toml:2:a.x");
  e = first_error("[a]\nx = 1\ncolour = 2\n", [](Table& r) {
    double x = 0;
    auto a = r.sub("a");
    a.get("x", x);
    a.finish();
  });
  EXPECT_EQ(e.where, "t.toml:3:a.colour");
  EXPECT_EQ(e.what, "unknown key");
  e = first_error("[[d]]\nr = 1\n[[d]]\nr = \"x\"\n", [](Table& r) {
    for (auto& d : r.subs("d")) {
      double x = 0;
      d.get("r", x);
    }
  });
  EXPECT_EQ(e.where, "t.toml:4:d[1].r");
  e = first_error("[a]\nv = [1, 2]\n", [](Table& r) {
    std::array<double, 3> v{};
    r.sub("a").get("v", v);
  });
  EXPECT_NE(e.what.find("3 numbers"), std::string::npos);
  e = first_error("a = 3\n", [](Table& r) { (void)r.sub("a"); });
  EXPECT_EQ(e.what, "expected a table");
  e = first_error("[a\n", [](Table&) {});
  EXPECT_EQ(e.where.rfind("t.toml:1", 0), 0u);
}

TEST(TomlTable, FirstErrorOfTheDocumentWins) {
  auto root = Table::parse("[a]\nx = \"no\"\ny = \"no\"\n", "t.toml");
  auto a = root.sub("a");
  double x = 0, y = 0;
  a.get("x", x);
  a.get("y", y);
  ASSERT_FALSE(root.status());
  EXPECT_EQ(root.status().error().where, "t.toml:2:a.x");
}

TEST(TomlFields, UnknownTablesAndKeysAreErrorsExceptIgnoredTables) {
  TomlFields ok("[s]\nid = \"A\"\n[rtk]\nanything = 1\n", "c.toml", {"rtk"});
  std::string id;
  ok.get("s", "id", id);
  EXPECT_TRUE(ok.finish());
  EXPECT_EQ(id, "A");

  TomlFields bad_table("[s]\nid = \"A\"\n[other]\nx = 1\n", "c.toml");
  bad_table.get("s", "id", id);
  const auto st = bad_table.finish();
  ASSERT_FALSE(st);
  EXPECT_EQ(st.error().where, "c.toml:3:other");

  TomlFields bad_key("[s]\nid = \"A\"\nport = 5\n", "c.toml");
  bad_key.get("s", "id", id);
  ASSERT_FALSE(bad_key.finish());
  EXPECT_EQ(bad_key.finish().error().where, "c.toml:3:s.port");

  TomlFields range("[s]\nport = 70000\n", "c.toml");
  uint32_t port = 1;
  range.get("s", "port", port, 1, 65535);
  ASSERT_FALSE(range.finish());
  EXPECT_EQ(port, 1u);
}

}  // namespace
}  // namespace ldrn::config
