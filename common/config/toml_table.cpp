#include "common/config/toml_table.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <sstream>

namespace ldrn::config {

Table Table::parse(const std::string& text, const std::string& name) {
  auto doc = std::make_shared<Doc>();
  doc->name = name;
  try {
    doc->root = toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    doc->err = gnss::Error{fmt::format("{}:{}", name, e.source().begin.line), std::string(e.description())};
  }
  const toml::table* root = &doc->root;
  return Table(std::move(doc), root, "");
}

gnss::Result<std::string> Table::read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return gnss::Error{path, "cannot open file"};
  std::stringstream ss;
  ss << f.rdbuf();
  if (f.bad()) return gnss::Error{path, "read error"};
  return ss.str();
}

std::string Table::where(const std::string& key) const {
  const toml::node* n = t_ ? t_->get(key) : nullptr;
  if (n && n->source().begin.line > 0) return fmt::format("{}:{}:{}", doc_->name, n->source().begin.line, key_path(key));
  return fmt::format("{}:{}", doc_->name, key_path(key));
}

const toml::node* Table::find(const std::string& key) {
  mark(key);
  return t_ ? t_->get(key) : nullptr;
}

void Table::fail(const std::string& key, const std::string& what) {
  if (!doc_->err) doc_->err = gnss::Error{where(key), what};
}

void Table::fail_table(const std::string& what) {
  if (doc_->err) return;
  const auto line = t_ ? t_->source().begin.line : 0;
  doc_->err = line > 0 ? gnss::Error{fmt::format("{}:{}:{}", doc_->name, line, path_), what}
                       : gnss::Error{fmt::format("{}:{}", doc_->name, path_), what};
}

void Table::get(const std::string& key, double& out, double lo, double hi) {
  const toml::node* n = find(key);
  if (!n) return;
  double v = 0;
  if (auto d = n->value_exact<double>()) v = *d;
  else if (auto i = n->value_exact<int64_t>()) v = static_cast<double>(*i);
  else return fail(key, "expected a number");
  if (!(v >= lo && v <= hi)) return fail(key, fmt::format("{} is outside [{}, {}]", v, lo, hi));
  out = v;
}

void Table::get(const std::string& key, float& out, double lo, double hi) {
  double v = out;
  get(key, v, lo, hi);
  out = static_cast<float>(v);
}

template <class T>
void Table::get_integer(const std::string& key, T& out, int64_t lo, int64_t hi) {
  const toml::node* n = find(key);
  if (!n) return;
  const auto i = n->value_exact<int64_t>();
  if (!i) return fail(key, "expected an integer");
  if (*i < lo || *i > hi) return fail(key, fmt::format("{} is outside [{}, {}]", *i, lo, hi));
  out = static_cast<T>(*i);
}

void Table::get(const std::string& key, int& out, int64_t lo, int64_t hi) { get_integer(key, out, lo, hi); }
void Table::get(const std::string& key, int64_t& out, int64_t lo, int64_t hi) { get_integer(key, out, lo, hi); }
void Table::get(const std::string& key, uint32_t& out, int64_t lo, int64_t hi) {
  get_integer(key, out, std::max<int64_t>(lo, 0), std::min<int64_t>(hi, std::numeric_limits<uint32_t>::max()));
}

void Table::get(const std::string& key, bool& out) {
  const toml::node* n = find(key);
  if (!n) return;
  if (auto b = n->value_exact<bool>()) out = *b;
  else fail(key, "expected true or false");
}

void Table::get(const std::string& key, std::string& out) {
  const toml::node* n = find(key);
  if (!n) return;
  if (auto s = n->value_exact<std::string>()) out = *s;
  else fail(key, "expected a string");
}

template <class T>
void Table::get_list(const std::string& key, std::vector<T>& out, std::size_t n_required, const char* expected) {
  const toml::node* n = find(key);
  if (!n) return;
  const toml::array* a = n->as_array();
  const std::string what = n_required ? fmt::format("expected an array of {} {}", n_required, expected)
                                      : fmt::format("expected an array of {}", expected);
  if (!a) return fail(key, what);
  std::vector<T> v;
  for (const auto& e : *a) {
    if constexpr (std::is_same_v<T, double>) {
      if (auto d = e.value_exact<double>()) v.push_back(*d);
      else if (auto i = e.value_exact<int64_t>()) v.push_back(static_cast<double>(*i));
      else return fail(key, what);
    } else if constexpr (std::is_same_v<T, int>) {
      const auto i = e.value_exact<int64_t>();
      if (!i || *i < std::numeric_limits<int>::min() || *i > std::numeric_limits<int>::max()) return fail(key, what);
      v.push_back(static_cast<int>(*i));
    } else {
      if (auto s = e.value_exact<std::string>()) v.push_back(*s);
      else return fail(key, what);
    }
  }
  if (n_required && v.size() != n_required) return fail(key, what);
  out = std::move(v);
}

void Table::get(const std::string& key, std::vector<double>& out, std::size_t n) { get_list(key, out, n, "numbers"); }
void Table::get(const std::string& key, std::vector<int>& out, std::size_t n) { get_list(key, out, n, "integers"); }
void Table::get(const std::string& key, std::vector<std::string>& out, std::size_t n) {
  get_list(key, out, n, "strings");
}
void Table::get(const std::string& key, std::array<double, 3>& out) {
  std::vector<double> v;
  get(key, v, 3);
  if (v.size() == 3) out = {v[0], v[1], v[2]};
}

Table Table::sub(const std::string& key) {
  const toml::node* n = find(key);
  if (n && !n->is_table()) {
    fail(key, "expected a table");
    n = nullptr;
  }
  return Table(doc_, n ? n->as_table() : nullptr, key_path(key));
}

std::vector<Table> Table::subs(const std::string& key) {
  std::vector<Table> out;
  const toml::node* n = find(key);
  if (!n) return out;
  const toml::array* a = n->as_array();
  if (!a) {
    fail(key, "expected an array of tables ([[" + key_path(key) + "]])");
    return out;
  }
  for (std::size_t i = 0; i < a->size(); ++i) {
    const std::string p = fmt::format("{}[{}]", key_path(key), i);
    if (!(*a)[i].is_table()) {
      fail(key, fmt::format("{}: expected a table", p));
      return {};
    }
    out.push_back(Table(doc_, (*a)[i].as_table(), p));
  }
  return out;
}

const toml::node* Table::node(const std::string& key) { return find(key); }

void Table::finish() {
  if (!t_) return;
  for (const auto& [k, v] : *t_) {
    const std::string ks(k.str());
    if (!used_->count(ks)) return fail(ks, "unknown key");
  }
}

gnss::Status Table::status() const {
  if (doc_->err) return *doc_->err;
  return {};
}

TomlFields::TomlFields(const std::string& text, std::string name, std::set<std::string> ignore_tables)
    : root_(Table::parse(text, name)), ignore_(std::move(ignore_tables)) {}

Table& TomlFields::section(const std::string& table) {
  for (auto& [n, t] : sections_)
    if (n == table) return t;
  sections_.emplace_back(table, root_.sub(table));
  return sections_.back().second;
}

void TomlFields::get3(const std::string& table, const std::string& key, std::array<double, 3>& out, bool& present) {
  Table& t = section(table);
  present = t.has(key);
  t.get(key, out);
}

void TomlFields::get_strings(const std::string& table, const std::string& key, std::vector<std::string>& out,
                             bool& present) {
  Table& t = section(table);
  present = t.has(key);
  t.get(key, out);
}

gnss::Status TomlFields::finish() {
  for (auto& [n, t] : sections_) t.finish();
  for (const auto& n : ignore_) (void)root_.node(n);
  root_.finish();
  return root_.status();
}

}  // namespace ldrn::config
