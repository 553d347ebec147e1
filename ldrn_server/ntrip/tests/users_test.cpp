#include "ldrn_server/ntrip/users.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace ldrn::server::ntrip {
namespace {

TEST(NtripUsers, Pbkdf2KnownVector) {
  // RFC 7914 §11 PBKDF2-HMAC-SHA256 test vector: P="passwd", S="salt", c=1, dkLen=64 (first 32 bytes).
  const std::vector<uint8_t> salt{'s', 'a', 'l', 't'};
  const auto h = pbkdf2_sha256("passwd", salt, 1);
  const std::vector<uint8_t> want{0x55, 0xac, 0x04, 0x6e, 0x56, 0xe3, 0x08, 0x9f, 0xec, 0x16, 0x91, 0xc2, 0x25, 0x44, 0xb6, 0x05,
                                  0xf9, 0x41, 0x85, 0x21, 0x6d, 0xde, 0x04, 0x65, 0xe6, 0x8b, 0x9d, 0x57, 0xc2, 0x0d, 0xac, 0xbc};
  EXPECT_EQ(h, want);
}

TEST(NtripUsers, LinesRoundTripAndRights) {
  auto a = make_user_line("alice", "pw1", "*", "", 1000);
  auto b = make_user_line("station", "up", "BASE1", "NEW,OTHER", 1000);
  ASSERT_TRUE(a.ok() && b.ok());
  auto u = Users::parse("# comment\n" + *a + "\n\n" + *b + "\n", "users");
  ASSERT_TRUE(u.ok()) << u.error().message();
  EXPECT_TRUE(u->may_read("alice", "pw1", "BASE1"));
  EXPECT_TRUE(u->may_read("alice", "pw1", "NEAR"));
  EXPECT_FALSE(u->may_read("alice", "pw2", "BASE1"));
  EXPECT_FALSE(u->may_read("bob", "pw1", "BASE1"));
  EXPECT_FALSE(u->may_upload("alice", "pw1", "NEW"));
  EXPECT_TRUE(u->may_read("station", "up", "BASE1"));
  EXPECT_FALSE(u->may_read("station", "up", "BASE2"));
  EXPECT_TRUE(u->may_upload("station", "up", "NEW"));
  EXPECT_TRUE(u->may_upload_v1("up", "OTHER"));
  EXPECT_FALSE(u->may_upload_v1("pw1", "NEW"));
  // Two users with the same password hash differently (salted).
  auto c = make_user_line("carol", "pw1", "*", "", 1000);
  EXPECT_NE(a->substr(a->find(':', 25)), c->substr(c->find(':', 25)));
}

TEST(NtripUsers, ParseErrorsNameLineAndField) {
  auto a = make_user_line("alice", "pw", "*", "", 1000);
  ASSERT_TRUE(a.ok());
  struct Case {
    std::string text, where;
  };
  const std::vector<Case> cases = {
      {"alice:pbkdf2-sha256:1000:00\n", "users:1"},
      {"\nalice:md5:1000:0011223344556677:" + std::string(64, '0') + ":*:\n", "users:2:scheme"},
      {"alice:pbkdf2-sha256:10:0011223344556677:" + std::string(64, '0') + ":*:\n", "users:1:iterations"},
      {"alice:pbkdf2-sha256:1000:zz11223344556677:" + std::string(64, '0') + ":*:\n", "users:1:salt"},
      {"alice:pbkdf2-sha256:1000:0011223344556677:" + std::string(62, '0') + ":*:\n", "users:1:hash"},
      {"alice:pbkdf2-sha256:1000:0011223344556677:" + std::string(64, '0') + ":A,,B:\n", "users:1:read"},
      {*a + "\n" + *a + "\n", "users:2:name"},
  };
  for (const auto& c : cases) {
    auto u = Users::parse(c.text, "users");
    ASSERT_FALSE(u.ok()) << c.text;
    EXPECT_EQ(u.error().where, c.where) << u.error().message();
  }
}

TEST(NtripUsers, AddUserReplacesAndKeepsOthers) {
  const auto path = std::filesystem::temp_directory_path() / ("ldrn_users_test_" + std::to_string(::getpid()));
  std::filesystem::remove(path);
  ASSERT_TRUE(add_user(path, "alice", "one", "*", "", 1000).ok());
  ASSERT_TRUE(add_user(path, "bob", "two", "BASE1", "", 1000).ok());
  ASSERT_TRUE(add_user(path, "alice", "three", "*", "NEW", 1000).ok());
  auto u = Users::load(path);
  ASSERT_TRUE(u.ok()) << u.error().message();
  EXPECT_EQ(u->users().size(), 2u);
  EXPECT_FALSE(u->may_read("alice", "one", "X"));
  EXPECT_TRUE(u->may_read("alice", "three", "X"));
  EXPECT_TRUE(u->may_upload("alice", "three", "NEW"));
  EXPECT_TRUE(u->may_read("bob", "two", "BASE1"));
  EXPECT_FALSE(add_user(path, "bad name", "x", "*", "", 1000).ok());
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace ldrn::server::ntrip
