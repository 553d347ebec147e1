#pragma once
// Error values for boundaries (parsers, configs, network messages).
// An Error names where (file:line:field or topic/field) and why.
#include <string>
#include <utility>
#include <variant>

namespace ldrn::gnss {

struct Error {
  std::string where;  // e.g. "rover.obs:123:C1C" or "config.toml:rtk.cn0_min_dbhz"
  std::string what;   // human-readable reason
  std::string message() const { return where.empty() ? what : where + ": " + what; }
};

// Result<T>: a value or an Error (std::expected is C++23; this is the subset we use).
template <class T>
class Result {
 public:
  Result(T v) : v_(std::move(v)) {}                 // NOLINT(implicit)
  Result(Error e) : v_(std::move(e)) {}             // NOLINT(implicit)
  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }
  T& value() & { return std::get<0>(v_); }
  const T& value() const& { return std::get<0>(v_); }
  T&& value() && { return std::get<0>(std::move(v_)); }
  T* operator->() { return &std::get<0>(v_); }
  const T* operator->() const { return &std::get<0>(v_); }
  T& operator*() & { return std::get<0>(v_); }
  const T& operator*() const& { return std::get<0>(v_); }
  const Error& error() const { return std::get<1>(v_); }

 private:
  std::variant<T, Error> v_;
};

// Status: success or an Error.
class Status {
 public:
  Status() = default;
  Status(Error e) : err_(std::move(e)), ok_(false) {}  // NOLINT(implicit)
  static Status success() { return {}; }
  bool ok() const { return ok_; }
  explicit operator bool() const { return ok_; }
  const Error& error() const { return err_; }

 private:
  Error err_;
  bool ok_ = true;
};

}  // namespace ldrn::gnss
