#pragma once
// Internal: line-at-a-time access to a file, stream or in-memory text with bounded memory.
// Lines are returned as views valid until the next call to next(); '\n' and a trailing '\r'
// are stripped. A line longer than kMaxLineBytes comes back with too_long set and empty
// text (its bytes are discarded), so hostile input cannot grow memory without bound.
#include <cstddef>
#include <istream>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

namespace ldrn::rinex::detail {

struct Line {
  std::string_view text;
  std::size_t number = 0;  // 1-based line number
  bool too_long = false;
};

class LineSource {
 public:
  explicit LineSource(std::string content);            // whole text in memory
  explicit LineSource(std::unique_ptr<std::istream> in);  // streamed in chunks
  std::optional<Line> next();
  // The following next() returns the last line again (one line of look-ahead).
  void unget() { ungot_ = true; }
  bool io_error() const { return io_error_; }
  std::size_t line_number() const { return line_no_; }

 private:
  bool fill();  // append more stream bytes into the buffer; false when none came
  std::optional<Line> emit(std::size_t begin, std::size_t len, std::size_t consumed);

  std::unique_ptr<std::istream> in_;
  std::string buf_;
  std::size_t pos_ = 0, end_ = 0;
  bool eof_ = false;
  bool io_error_ = false;
  bool ungot_ = false;
  std::size_t line_no_ = 0;
  Line last_;
};

}  // namespace ldrn::rinex::detail
