#pragma once
// NTRIP users file: who may read which mountpoint and upload to which, with salted password
// hashes (PBKDF2-HMAC-SHA256, OpenSSL PKCS5_PBKDF2_HMAC; RFC 8018 §5.2). One user a line:
//
//   # comment
//   name:pbkdf2-sha256:ITERATIONS:SALT_HEX:HASH_HEX:READ:UPLOAD
//
// READ and UPLOAD are "*" (every mountpoint), "" (none) or a comma list of mountpoint names
// (NEAR included by name). Salt 16 random bytes, hash 32 bytes, iterations >= 1000 (default
// 100000). A name is 1..64 characters without ':' or whitespace. v1 SOURCE uploads carry no user
// name: their password is checked against every user allowed to upload to that mountpoint.
// Parse errors name "file:line:field".
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/gnss/result.hpp"

namespace ldrn::server::ntrip {

inline constexpr int kDefaultPbkdf2Iterations = 100000;

struct MountSet {
  bool all = false;
  std::vector<std::string> names;
  bool contains(const std::string& mount) const;
};

struct User {
  std::string name;
  int iterations = kDefaultPbkdf2Iterations;
  std::vector<uint8_t> salt;
  std::vector<uint8_t> hash;
  MountSet read, upload;
};

class Users {
 public:
  static gnss::Result<Users> parse(const std::string& text, const std::string& name);
  static gnss::Result<Users> load(const std::string& path);
  // The user exists, the password matches and the user may read / upload to `mount`.
  bool may_read(const std::string& user, const std::string& password, const std::string& mount) const;
  bool may_upload(const std::string& user, const std::string& password, const std::string& mount) const;
  // v1 SOURCE: any user allowed to upload to `mount` with this password.
  bool may_upload_v1(const std::string& password, const std::string& mount) const;
  // Whether anyone is allowed to read `mount` with credentials (the sourcetable's 'B').
  const std::vector<User>& users() const { return users_; }

 private:
  const User* find(const std::string& user) const;
  std::vector<User> users_;
};

// PBKDF2-HMAC-SHA256 of password with salt, 32 bytes.
std::vector<uint8_t> pbkdf2_sha256(const std::string& password, const std::vector<uint8_t>& salt, int iterations);
// A users-file line for a new user (random salt from OpenSSL RAND_bytes). Error: bad name or
// mount list, no random bytes.
gnss::Result<std::string> make_user_line(const std::string& name, const std::string& password, const std::string& read,
                                         const std::string& upload, int iterations = kDefaultPbkdf2Iterations);
// Adds (or replaces) a user in a users file (created if absent), keeping the other lines.
gnss::Status add_user(const std::string& path, const std::string& name, const std::string& password,
                      const std::string& read, const std::string& upload, int iterations = kDefaultPbkdf2Iterations);

}  // namespace ldrn::server::ntrip
