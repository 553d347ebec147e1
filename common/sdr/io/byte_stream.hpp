#pragma once
// Byte streams under the sample sources: a regular file, an inherited file descriptor (a pipe,
// stdin, one end of a socketpair) or a TCP connection. All are POSIX file descriptors read
// with read(2) in caller-sized chunks: nothing is read ahead or held in memory.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include "common/gnss/result.hpp"

namespace ldrn::sdr::io {

struct ReadChunk {
  std::size_t bytes = 0;
  bool end_of_stream = false;  // true: the writer closed; no bytes follow (bytes is then 0)
};

class ByteStream {
 public:
  virtual ~ByteStream() = default;
  // Reads at least one byte into dst unless the stream has ended (blocks until then).
  virtual gnss::Result<ReadChunk> read_some(std::span<std::byte> dst) = 0;
  virtual const std::string& name() const = 0;            // for errors: a path, "fd 0", "tcp 127.0.0.1:1234"
  virtual std::optional<std::uint64_t> size_bytes() const = 0;  // known for regular files only
};

// Opens a regular file for reading; the size is taken at open.
gnss::Result<std::unique_ptr<ByteStream>> open_file_stream(const std::string& path);
// Wraps an open descriptor. owns_fd: close it when the stream is destroyed.
std::unique_ptr<ByteStream> fd_stream(int fd, bool owns_fd, const std::string& name);
// Connects to host:port (numeric IPv4 or a name getaddrinfo resolves).
gnss::Result<std::unique_ptr<ByteStream>> connect_tcp_stream(const std::string& host, std::uint16_t port);

}  // namespace ldrn::sdr::io
