#include "common/sdr/io/byte_stream.hpp"

#include <fcntl.h>
#include <netdb.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace ldrn::sdr::io {
namespace {

class FdByteStream final : public ByteStream {
 public:
  FdByteStream(int fd, bool owns_fd, std::string name, std::optional<std::uint64_t> size_bytes)
      : fd_(fd), owns_fd_(owns_fd), name_(std::move(name)), size_bytes_(size_bytes) {}
  ~FdByteStream() override {
    if (owns_fd_) ::close(fd_);
  }
  FdByteStream(const FdByteStream&) = delete;
  FdByteStream& operator=(const FdByteStream&) = delete;

  gnss::Result<ReadChunk> read_some(std::span<std::byte> dst) override {
    if (dst.empty()) return ReadChunk{};
    for (;;) {
      const ssize_t n = ::read(fd_, dst.data(), dst.size());
      if (n > 0) return ReadChunk{static_cast<std::size_t>(n), false};
      if (n == 0) return ReadChunk{0, true};
      if (errno != EINTR) return gnss::Error{name_, std::string("read failed: ") + std::strerror(errno)};
    }
  }
  const std::string& name() const override { return name_; }
  std::optional<std::uint64_t> size_bytes() const override { return size_bytes_; }

 private:
  int fd_;
  bool owns_fd_;
  std::string name_;
  std::optional<std::uint64_t> size_bytes_;
};

}  // namespace

gnss::Result<std::unique_ptr<ByteStream>> open_file_stream(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return gnss::Error{path, std::string("cannot open: ") + std::strerror(errno)};
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return gnss::Error{path, "not a regular file"};
  }
  return std::unique_ptr<ByteStream>(
      std::make_unique<FdByteStream>(fd, true, path, static_cast<std::uint64_t>(st.st_size)));
}

std::unique_ptr<ByteStream> fd_stream(int fd, bool owns_fd, const std::string& name) {
  return std::make_unique<FdByteStream>(fd, owns_fd, name, std::nullopt);
}

gnss::Result<std::unique_ptr<ByteStream>> connect_tcp_stream(const std::string& host, std::uint16_t port) {
  const std::string name = "tcp " + host + ":" + std::to_string(port);
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* res = nullptr;
  if (const int rc = ::getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &res); rc != 0)
    return gnss::Error{name, std::string("cannot resolve: ") + ::gai_strerror(rc)};
  std::string last_error = "no address";
  for (addrinfo* a = res; a != nullptr; a = a->ai_next) {
    const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol);
    if (fd < 0) continue;
    if (::connect(fd, a->ai_addr, a->ai_addrlen) == 0) {
      ::freeaddrinfo(res);
      return fd_stream(fd, true, name);
    }
    last_error = std::strerror(errno);
    ::close(fd);
  }
  ::freeaddrinfo(res);
  return gnss::Error{name, "cannot connect: " + last_error};
}

}  // namespace ldrn::sdr::io
