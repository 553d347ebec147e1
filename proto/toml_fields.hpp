#pragma once
// Strict TOML field reader shared by the config/ modules of ldrn_station, ldrn_server and the
// rover's live mode (header-only; nothing else reads TOML). Every key read is declared with
// get(); finish() reports the first error: a parse error, a wrong type, a value outside its
// range, or an unknown table/key ("file:line:table.key").
#include <toml++/toml.h>

#include <array>
#include <fmt/format.h>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "common/gnss/result.hpp"

namespace ldrn::proto {

class TomlFields {
 public:
  // Parses text (empty text = all defaults). ignore_tables are skipped by finish() (e.g. "rtk").
  TomlFields(const std::string& text, std::string name, std::set<std::string> ignore_tables = {})
      : name_(std::move(name)), ignore_(std::move(ignore_tables)) {
    try {
      tbl_ = toml::parse(text, name_);
    } catch (const toml::parse_error& e) {
      fail(name_ + ":" + std::to_string(e.source().begin.line), std::string(e.description()));
    }
  }
  static gnss::Result<std::string> read_file(const std::string& path) {
    std::ifstream f(path);
    if (!f) return gnss::Error{path, "cannot open config file"};
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
  }
  const toml::table& table() const { return tbl_; }

  template <class T>
  void get(const std::string& table, const std::string& key, T& out, std::optional<double> lo = std::nullopt,
           std::optional<double> hi = std::nullopt) {
    known_.insert(table + "." + key);
    const toml::node* n = find(table, key);
    if (!n) return;
    const std::string where = loc(*n, table, key);
    if constexpr (std::is_same_v<T, std::string>) {
      if (auto v = n->value<std::string>()) out = *v;
      else fail(where, "expected a string");
    } else if constexpr (std::is_same_v<T, bool>) {
      if (auto v = n->value<bool>()) out = *v;
      else fail(where, "expected true or false");
    } else if constexpr (std::is_integral_v<T>) {
      auto v = n->value<int64_t>();
      if (!v || !n->is_integer()) return fail(where, "expected an integer");
      if ((lo && static_cast<double>(*v) < *lo) || (hi && static_cast<double>(*v) > *hi))
        return fail(where, fmt::format("{} outside [{}, {}]", *v, lo.value_or(-1e300), hi.value_or(1e300)));
      out = static_cast<T>(*v);
    } else {
      auto v = n->value<double>();
      if (!v) return fail(where, "expected a number");
      if ((lo && *v < *lo) || (hi && *v > *hi))
        return fail(where, fmt::format("{} outside [{}, {}]", *v, lo.value_or(-1e300), hi.value_or(1e300)));
      out = static_cast<T>(*v);
    }
  }
  // Array of three numbers; sets `present` when the key exists.
  void get3(const std::string& table, const std::string& key, std::array<double, 3>& out, bool& present) {
    known_.insert(table + "." + key);
    const toml::node* n = find(table, key);
    present = false;
    if (!n) return;
    const auto* a = n->as_array();
    if (!a || a->size() != 3) return fail(loc(*n, table, key), "expected an array of 3 numbers");
    for (size_t i = 0; i < 3; ++i) {
      auto v = a->get(i)->value<double>();
      if (!v) return fail(loc(*n, table, key), "expected an array of 3 numbers");
      out[i] = *v;
    }
    present = true;
  }
  // Array of strings; sets `present` when the key exists.
  void get_strings(const std::string& table, const std::string& key, std::vector<std::string>& out, bool& present) {
    known_.insert(table + "." + key);
    const toml::node* n = find(table, key);
    present = false;
    if (!n) return;
    const auto* a = n->as_array();
    if (!a) return fail(loc(*n, table, key), "expected an array of strings");
    std::vector<std::string> v;
    for (size_t i = 0; i < a->size(); ++i) {
      auto x = a->get(i)->value<std::string>();
      if (!x) return fail(loc(*n, table, key), "expected an array of strings");
      v.push_back(*x);
    }
    out = std::move(v);
    present = true;
  }
  void fail(const std::string& where, const std::string& what) {
    if (!err_) err_ = gnss::Error{where, what};
  }
  // Unknown tables or keys are errors.
  gnss::Status finish() {
    if (err_) return *err_;
    for (const auto& [tk, tv] : tbl_) {
      const std::string t(tk.str());
      if (ignore_.count(t)) continue;
      const auto* sub = tv.as_table();
      if (!sub) return gnss::Error{name_ + ":" + std::to_string(tk.source().begin.line) + ":" + t, "expected a table"};
      for (const auto& [k, v] : *sub) {
        const std::string full = t + "." + std::string(k.str());
        if (!known_.count(full)) return gnss::Error{name_ + ":" + std::to_string(k.source().begin.line) + ":" + full, "unknown key"};
      }
    }
    return {};
  }

 private:
  const toml::node* find(const std::string& table, const std::string& key) const {
    const auto* t = tbl_.get(table);
    if (!t || !t->as_table()) return nullptr;
    return t->as_table()->get(key);
  }
  std::string loc(const toml::node& n, const std::string& table, const std::string& key) const {
    return fmt::format("{}:{}:{}.{}", name_, n.source().begin.line, table, key);
  }
  toml::table tbl_;
  std::string name_;
  std::set<std::string> ignore_;
  std::set<std::string> known_;
  std::optional<gnss::Error> err_;
};

}  // namespace ldrn::proto
