#include "ldrn_server/ntrip/users.hpp"

#include <fmt/format.h>
#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <openssl/rand.h>

#include <charconv>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace ldrn::server::ntrip {

namespace {

std::string hex(const std::vector<uint8_t>& b) {
  std::string s;
  for (uint8_t x : b) s += fmt::format("{:02x}", x);
  return s;
}

bool unhex(std::string_view s, std::vector<uint8_t>& out) {
  if (s.size() % 2) return false;
  out.clear();
  for (std::size_t i = 0; i < s.size(); i += 2) {
    unsigned v = 0;
    auto r = std::from_chars(s.data() + i, s.data() + i + 2, v, 16);
    if (r.ec != std::errc{} || r.ptr != s.data() + i + 2) return false;
    out.push_back(static_cast<uint8_t>(v));
  }
  return true;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

gnss::Status check_name(const std::string& n, const std::string& where) {
  if (n.empty() || n.size() > 64) return gnss::Error{where, "user name must have 1..64 characters"};
  for (char c : n)
    if (c == ':' || static_cast<unsigned char>(c) <= 0x20 || c == 0x7f) return gnss::Error{where, "user name has ':', a space or a control character"};
  return {};
}

gnss::Result<MountSet> parse_mounts(const std::string& s, const std::string& where) {
  MountSet m;
  if (s == "*") {
    m.all = true;
    return m;
  }
  if (s.empty()) return m;
  for (const auto& n : split(s, ',')) {
    if (n.empty()) return gnss::Error{where, "empty mountpoint name in the list"};
    for (char c : n)
      if (static_cast<unsigned char>(c) <= 0x20 || c == '/' || c == ';' || c == ':' || c == '*')
        return gnss::Error{where, fmt::format("mountpoint '{}' has a character not allowed", n)};
    m.names.push_back(n);
  }
  return m;
}

bool password_ok(const User& u, const std::string& password) {
  const auto h = pbkdf2_sha256(password, u.salt, u.iterations);
  return h.size() == u.hash.size() && CRYPTO_memcmp(h.data(), u.hash.data(), h.size()) == 0;
}

}  // namespace

bool MountSet::contains(const std::string& mount) const {
  if (all) return true;
  for (const auto& n : names)
    if (n == mount) return true;
  return false;
}

std::vector<uint8_t> pbkdf2_sha256(const std::string& password, const std::vector<uint8_t>& salt, int iterations) {
  std::vector<uint8_t> out(32);
  if (PKCS5_PBKDF2_HMAC(password.data(), static_cast<int>(password.size()), salt.data(), static_cast<int>(salt.size()),
                        iterations, EVP_sha256(), static_cast<int>(out.size()), out.data()) != 1)
    out.clear();
  return out;
}

gnss::Result<Users> Users::parse(const std::string& text, const std::string& name) {
  Users u;
  std::istringstream in(text);
  std::string line;
  int ln = 0;
  while (std::getline(in, line)) {
    ++ln;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    const auto f = split(line, ':');
    const std::string where = fmt::format("{}:{}", name, ln);
    if (f.size() != 7) return gnss::Error{where, fmt::format("{} fields, 7 expected (name:pbkdf2-sha256:iterations:salt:hash:read:upload)", f.size())};
    User us;
    us.name = f[0];
    if (auto s = check_name(us.name, where + ":name"); !s) return s.error();
    if (f[1] != "pbkdf2-sha256") return gnss::Error{where + ":scheme", fmt::format("'{}' unknown (pbkdf2-sha256)", f[1])};
    auto r = std::from_chars(f[2].data(), f[2].data() + f[2].size(), us.iterations);
    if (r.ec != std::errc{} || r.ptr != f[2].data() + f[2].size() || us.iterations < 1000 || us.iterations > 10'000'000)
      return gnss::Error{where + ":iterations", "not an integer in 1000..10000000"};
    if (!unhex(f[3], us.salt) || us.salt.size() < 8) return gnss::Error{where + ":salt", "not hexadecimal of at least 8 bytes"};
    if (!unhex(f[4], us.hash) || us.hash.size() != 32) return gnss::Error{where + ":hash", "not 32 bytes of hexadecimal"};
    auto rd = parse_mounts(f[5], where + ":read");
    if (!rd) return rd.error();
    auto up = parse_mounts(f[6], where + ":upload");
    if (!up) return up.error();
    us.read = *rd;
    us.upload = *up;
    if (u.find(us.name)) return gnss::Error{where + ":name", fmt::format("user '{}' listed twice", us.name)};
    u.users_.push_back(std::move(us));
  }
  return u;
}

gnss::Result<Users> Users::load(const std::string& path) {
  std::ifstream in(path);
  if (!in) return gnss::Error{path, "cannot open the users file"};
  std::stringstream ss;
  ss << in.rdbuf();
  return parse(ss.str(), path);
}

const User* Users::find(const std::string& user) const {
  for (const auto& u : users_)
    if (u.name == user) return &u;
  return nullptr;
}

bool Users::may_read(const std::string& user, const std::string& password, const std::string& mount) const {
  const User* u = find(user);
  return u && u->read.contains(mount) && password_ok(*u, password);
}

bool Users::may_upload(const std::string& user, const std::string& password, const std::string& mount) const {
  const User* u = find(user);
  return u && u->upload.contains(mount) && password_ok(*u, password);
}

bool Users::may_upload_v1(const std::string& password, const std::string& mount) const {
  for (const auto& u : users_)
    if (u.upload.contains(mount) && password_ok(u, password)) return true;
  return false;
}

gnss::Result<std::string> make_user_line(const std::string& name, const std::string& password, const std::string& read,
                                         const std::string& upload, int iterations) {
  if (auto s = check_name(name, "user"); !s) return s.error();
  if (auto m = parse_mounts(read, "read"); !m) return m.error();
  if (auto m = parse_mounts(upload, "upload"); !m) return m.error();
  if (iterations < 1000) return gnss::Error{"iterations", "at least 1000"};
  std::vector<uint8_t> salt(16);
  if (RAND_bytes(salt.data(), static_cast<int>(salt.size())) != 1) return gnss::Error{"RAND_bytes", "no random bytes"};
  const auto h = pbkdf2_sha256(password, salt, iterations);
  if (h.empty()) return gnss::Error{"PKCS5_PBKDF2_HMAC", "failed"};
  return fmt::format("{}:pbkdf2-sha256:{}:{}:{}:{}:{}", name, iterations, hex(salt), hex(h), read, upload);
}

gnss::Status add_user(const std::string& path, const std::string& name, const std::string& password,
                      const std::string& read, const std::string& upload, int iterations) {
  auto line = make_user_line(name, password, read, upload, iterations);
  if (!line) return line.error();
  std::string kept;
  if (std::filesystem::exists(path)) {
    std::ifstream in(path);
    std::string l;
    while (std::getline(in, l))
      if (l.rfind(name + ":", 0) != 0) kept += l + "\n";
  } else {
    kept = "# LDRN NTRIP users: name:pbkdf2-sha256:iterations:salt:hash:read:upload\n";
  }
  kept += *line + "\n";
  // Check the result parses before replacing the file.
  if (auto u = Users::parse(kept, path); !u) return u.error();
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    if (!out) return gnss::Error{tmp, "cannot write"};
    out << kept;
    if (!out) return gnss::Error{tmp, "write failed"};
  }
  std::filesystem::permissions(tmp, std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) return gnss::Error{path, ec.message()};
  return {};
}

}  // namespace ldrn::server::ntrip
