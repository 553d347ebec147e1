#include "common/rinex/line_source.hpp"

#include <cstring>

#include "common/rinex/obs.hpp"

namespace ldrn::rinex::detail {
namespace {
constexpr std::size_t kChunkBytes = 256 * 1024;  // stream buffer; must exceed 2 * kMaxLineBytes
static_assert(kChunkBytes > 2 * kMaxLineBytes);
}  // namespace

LineSource::LineSource(std::string content) : buf_(std::move(content)), end_(buf_.size()), eof_(true) {}

LineSource::LineSource(std::unique_ptr<std::istream> in) : in_(std::move(in)) {
  buf_.resize(kChunkBytes);
  if (!in_) eof_ = true;
}

bool LineSource::fill() {
  if (eof_) return false;
  if (pos_ > 0) {  // compact the unread tail to the front
    std::memmove(buf_.data(), buf_.data() + pos_, end_ - pos_);
    end_ -= pos_;
    pos_ = 0;
  }
  const std::size_t room = buf_.size() - end_;
  in_->read(buf_.data() + end_, static_cast<std::streamsize>(room));
  const auto got = static_cast<std::size_t>(in_->gcount());
  end_ += got;
  if (in_->bad()) io_error_ = true;
  if (!*in_) eof_ = true;
  return got > 0;
}

std::optional<Line> LineSource::emit(std::size_t begin, std::size_t len, std::size_t consumed) {
  pos_ = begin + consumed;
  Line l;
  l.number = ++line_no_;
  if (len > kMaxLineBytes) {
    l.too_long = true;
  } else {
    std::string_view t(buf_.data() + begin, len);
    if (!t.empty() && t.back() == '\r') t.remove_suffix(1);
    l.text = t;
  }
  last_ = l;
  return l;
}

std::optional<Line> LineSource::next() {
  if (ungot_) {
    ungot_ = false;
    return last_;
  }
  bool discarding = false;  // inside an over-long line read from a stream
  std::size_t searched = 0;
  for (;;) {
    const char* b = buf_.data() + pos_;
    const std::size_t n = end_ - pos_;
    if (searched < n) {
      const void* nl = std::memchr(b + searched, '\n', n - searched);
      if (nl != nullptr) {
        const auto len = static_cast<std::size_t>(static_cast<const char*>(nl) - b);
        return emit(pos_, discarding ? kMaxLineBytes + 1 : len, len + 1);
      }
    }
    searched = n;
    if (eof_ || (in_ == nullptr)) {
      if (n == 0 && !discarding) return std::nullopt;
      return emit(pos_, discarding ? kMaxLineBytes + 1 : n, n);
    }
    if (n > kMaxLineBytes) {  // drop what we have of the long line, keep looking for its end
      discarding = true;
      pos_ = end_;
      searched = 0;
    }
    fill();  // compacts the unread tail to the front: `searched` stays relative to pos_
  }
}

}  // namespace ldrn::rinex::detail
