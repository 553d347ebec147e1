#pragma once
// Streaming sample sources: the next block of complex I/Q samples and the sample index of its
// first sample. The receiver's time base is that index with the stream's sample rate
// (t = start + index / sample_rate_hz); nothing here reads a whole file.
//
// Samples come out as int16 I/Q (ci8 and ci16_le streams; ci8 is widened, values unchanged) or
// as float I/Q (any stream; integer values unchanged, not scaled).
// End of stream is a value (std::nullopt), not an error; a stream that ends inside a sample,
// a file whose size is not a whole number of samples, or a read failure are errors naming the
// file or stream.
#include <complex>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/gnss/result.hpp"
#include "common/sdr/io/byte_stream.hpp"
#include "common/sdr/io/sample_format.hpp"
#include "common/sdr/io/sigmf_meta.hpp"

namespace ldrn::sdr::io {

using SampleI16 = std::complex<std::int16_t>;
using SampleF32 = std::complex<float>;

struct BlockInfo {
  std::int64_t first_sample_index = 0;  // index of out[0] in the stream
  std::size_t samples = 0;              // > 0; fewer than asked only for the last block
};

class SampleSource {
 public:
  virtual ~SampleSource() = default;
  virtual const StreamFormat& format() const = 0;
  virtual const std::string& name() const = 0;
  virtual std::int64_t next_sample_index() const = 0;
  virtual std::optional<std::int64_t> total_samples() const = 0;  // known for files
  // Fills out with up to max_samples (> 0) samples; std::nullopt at end of stream.
  virtual gnss::Result<std::optional<BlockInfo>> next_block(std::size_t max_samples, std::vector<SampleI16>& out) = 0;
  virtual gnss::Result<std::optional<BlockInfo>> next_block(std::size_t max_samples, std::vector<SampleF32>& out) = 0;
  // Drops the next `samples` samples; returns how many were dropped (fewer only at end of stream).
  virtual gnss::Result<std::int64_t> skip(std::int64_t samples) = 0;
};

// A source over any byte stream.
std::unique_ptr<SampleSource> make_stream_source(std::unique_ptr<ByteStream> bytes, const StreamFormat& format);

// A SigMF recording: its metadata and a source over its data file.
struct SigmfRecording {
  SigmfMeta meta;
  std::unique_ptr<SampleSource> source;
};
gnss::Result<SigmfRecording> open_sigmf(const std::string& meta_path);

// A headerless file of interleaved I/Q (e.g. PocketSDR int8 .bin = ci8, gnss-sdr .dat = cf32_le).
gnss::Result<std::unique_ptr<SampleSource>> open_raw_file(const std::string& path, const StreamFormat& format);
// A pipe, stdin or socket already open (not closed by the source unless owns_fd).
std::unique_ptr<SampleSource> open_fd_source(int fd, bool owns_fd, const std::string& name, const StreamFormat& format);
// A TCP connection to a sample server sending raw I/Q.
gnss::Result<std::unique_ptr<SampleSource>> open_tcp_source(const std::string& host, std::uint16_t port,
                                                           const StreamFormat& format);

}  // namespace ldrn::sdr::io
