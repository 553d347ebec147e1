#pragma once
// The one strict TOML reader of LDRN (toml++ underneath), shared by every config/ module: the
// station, server and rover-live configs (through TomlFields), the rover's [rtk] key table and
// the simulator's scenario loader. Nothing else reads TOML.
//
// A Table is a view of one TOML table of a parsed document. Every key a reader accepts is
// declared by reading it (get/sub/subs/node); finish() then reports every other key of the table
// as "unknown key". Errors never throw: the first one of the whole document is kept and returned
// by status(), as an Error whose `where` is "file:line:path.key" (the line of the offending node,
// or of the document when a required table is absent) and whose `what` says why:
// a parse error, a wrong type, a value outside its range, an unknown key.
//
// Absent keys leave the output unchanged (its default). Numbers: a double accepts an integer
// literal; an integer does not accept a float. Ranges are closed [lo, hi]; NaN is outside.
#include <toml++/toml.h>

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "common/gnss/result.hpp"

namespace ldrn::config {

class Table {
 public:
  static constexpr double kInf = std::numeric_limits<double>::infinity();

  // Parses a document (empty text = an empty document). A parse error is recorded: status() fails.
  static Table parse(const std::string& text, const std::string& name);
  // The whole file as text; an Error naming the file if it cannot be read.
  static gnss::Result<std::string> read_file(const std::string& path);

  bool present() const { return t_ != nullptr; }  // the table exists in the document
  bool has(const std::string& key) const { return t_ && t_->contains(key); }
  const std::string& path() const { return path_; }            // e.g. "city.district[1]"
  std::string key_path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  // "file:line:path.key" for a key of this table (the line of its node when it exists).
  std::string where(const std::string& key) const;

  void get(const std::string& key, double& out, double lo = -kInf, double hi = kInf);
  void get(const std::string& key, float& out, double lo = -kInf, double hi = kInf);
  void get(const std::string& key, int& out, int64_t lo = std::numeric_limits<int>::min(),
           int64_t hi = std::numeric_limits<int>::max());
  void get(const std::string& key, int64_t& out, int64_t lo = std::numeric_limits<int64_t>::min(),
           int64_t hi = std::numeric_limits<int64_t>::max());
  void get(const std::string& key, uint32_t& out, int64_t lo = 0, int64_t hi = std::numeric_limits<uint32_t>::max());
  void get(const std::string& key, bool& out);
  void get(const std::string& key, std::string& out);
  template <class T, class... Range>
  void get(const std::string& key, std::optional<T>& out, Range... range) {
    if (!has(key)) {
      mark(key);
      return;
    }
    T v{};
    get(key, v, range...);
    out = v;
  }
  // Arrays. n_required = 0: any length.
  void get(const std::string& key, std::vector<double>& out, std::size_t n_required = 0);
  void get(const std::string& key, std::vector<int>& out, std::size_t n_required = 0);
  void get(const std::string& key, std::vector<std::string>& out, std::size_t n_required = 0);
  void get(const std::string& key, std::array<double, 3>& out);

  // A sub-table (absent: a Table with present() false, whose reads leave defaults).
  Table sub(const std::string& key);
  // An array of tables ([[key]]); each element's path is "key[i]".
  std::vector<Table> subs(const std::string& key);
  // The raw node for shapes the getters do not cover (marks the key as read; nullptr if absent).
  const toml::node* node(const std::string& key);

  // Records an error at a key of this table / at this table (the first error of the document wins).
  void fail(const std::string& key, const std::string& what);
  void fail_table(const std::string& what);
  // Every key of this table that was not read is an error ("unknown key").
  void finish();
  // The first error of the document, if any.
  gnss::Status status() const;

 private:
  struct Doc {
    toml::table root;
    std::string name;
    std::optional<gnss::Error> err;
  };
  Table(std::shared_ptr<Doc> doc, const toml::table* t, std::string path)
      : doc_(std::move(doc)), t_(t), path_(std::move(path)), used_(std::make_shared<std::set<std::string>>()) {}
  const toml::node* find(const std::string& key);  // marks key as read
  void mark(const std::string& key) { used_->insert(key); }
  template <class T>
  void get_integer(const std::string& key, T& out, int64_t lo, int64_t hi);
  template <class T>
  void get_list(const std::string& key, std::vector<T>& out, std::size_t n_required, const char* expected);

  std::shared_ptr<Doc> doc_;
  const toml::table* t_ = nullptr;
  std::string path_;
  std::shared_ptr<std::set<std::string>> used_;  // shared by copies of this view
};

// Flat "[table] key" reader over Table for configs of one level of tables (station, server,
// rover live): get(table, key, …) reads table.key; finish() rejects unknown tables and keys,
// except the tables listed in ignore_tables (read by another module, e.g. "rtk").
class TomlFields {
 public:
  TomlFields(const std::string& text, std::string name, std::set<std::string> ignore_tables = {});
  static gnss::Result<std::string> read_file(const std::string& path) { return Table::read_file(path); }

  template <class T, class... Range>
  void get(const std::string& table, const std::string& key, T& out, Range... range) {
    section(table).get(key, out, static_cast<std::conditional_t<std::is_floating_point_v<T>, double, int64_t>>(range)...);
  }
  // Array of three numbers; `present` tells whether the key exists.
  void get3(const std::string& table, const std::string& key, std::array<double, 3>& out, bool& present);
  // Array of strings; `present` tells whether the key exists.
  void get_strings(const std::string& table, const std::string& key, std::vector<std::string>& out, bool& present);
  // A table of the document for a module that reads it itself (nullptr-like: present() false).
  Table table(const std::string& name) { return root_.sub(name); }
  // An array of tables of the document ([[name]]) for the caller to read (and finish()).
  std::vector<Table> tables(const std::string& name) { return root_.subs(name); }
  gnss::Status finish();

 private:
  Table& section(const std::string& table);
  Table root_;
  std::set<std::string> ignore_;
  std::vector<std::pair<std::string, Table>> sections_;
};

}  // namespace ldrn::config
