#include "common/sdr/io/sample_source.hpp"

#include <algorithm>
#include <cstring>

namespace ldrn::sdr::io {
namespace {

std::int16_t le_i16(const std::byte* p) {
  return static_cast<std::int16_t>(static_cast<std::uint16_t>(p[0]) | (static_cast<std::uint16_t>(p[1]) << 8));
}

float le_f32(const std::byte* p) {
  const std::uint32_t u = static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
                          (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
  float f;
  std::memcpy(&f, &u, sizeof f);
  return f;
}

// One loop per datatype (the type switch outside it, so the compiler vectorises the widening).
template <class T, SampleType kType>
void decode_as(const std::byte* src, std::size_t samples, std::complex<T>* out) {
  constexpr std::size_t half = kType == SampleType::kCi8 ? 1 : kType == SampleType::kCi16Le ? 2 : 4;
  for (std::size_t k = 0; k < samples; ++k) {
    const std::byte* p = src + k * 2 * half;
    if constexpr (kType == SampleType::kCi8)
      out[k] = {static_cast<T>(static_cast<std::int8_t>(p[0])), static_cast<T>(static_cast<std::int8_t>(p[1]))};
    else if constexpr (kType == SampleType::kCi16Le)
      out[k] = {static_cast<T>(le_i16(p)), static_cast<T>(le_i16(p + 2))};
    else
      out[k] = {static_cast<T>(le_f32(p)), static_cast<T>(le_f32(p + 4))};
  }
}

template <class T>
void decode(SampleType type, const std::byte* src, std::size_t samples, std::vector<std::complex<T>>& out) {
  out.resize(samples);
  switch (type) {
    case SampleType::kCi8: return decode_as<T, SampleType::kCi8>(src, samples, out.data());
    case SampleType::kCi16Le: return decode_as<T, SampleType::kCi16Le>(src, samples, out.data());
    case SampleType::kCf32Le: return decode_as<T, SampleType::kCf32Le>(src, samples, out.data());
  }
}

class StreamSampleSource final : public SampleSource {
 public:
  StreamSampleSource(std::unique_ptr<ByteStream> bytes, const StreamFormat& format)
      : bytes_(std::move(bytes)), format_(format), sample_bytes_(bytes_per_sample(format.type)) {
    if (auto size = bytes_->size_bytes()) total_ = static_cast<std::int64_t>(*size / sample_bytes_);
  }
  const StreamFormat& format() const override { return format_; }
  const std::string& name() const override { return bytes_->name(); }
  std::int64_t next_sample_index() const override { return next_index_; }
  std::optional<std::int64_t> total_samples() const override { return total_; }

  gnss::Result<std::optional<BlockInfo>> next_block(std::size_t max_samples, std::vector<SampleI16>& out) override {
    if (format_.type == SampleType::kCf32Le)
      return gnss::Error{name(), "cf32_le samples cannot be read as int16; read them as float"};
    return read_block(max_samples, out);
  }
  gnss::Result<std::optional<BlockInfo>> next_block(std::size_t max_samples, std::vector<SampleF32>& out) override {
    return read_block(max_samples, out);
  }

  gnss::Result<std::int64_t> skip(std::int64_t samples) override {
    constexpr std::int64_t kChunkSamples = 65536;
    std::int64_t dropped = 0;
    while (dropped < samples) {
      auto got = fill(static_cast<std::size_t>(std::min(kChunkSamples, samples - dropped)));
      if (!got) return got.error();
      if (*got == 0) break;
      dropped += static_cast<std::int64_t>(*got);
      next_index_ += static_cast<std::int64_t>(*got);
    }
    return dropped;
  }

 private:
  // Reads up to `samples` whole samples into buf_; fewer only at end of stream.
  gnss::Result<std::size_t> fill(std::size_t samples) {
    buf_.resize(samples * sample_bytes_);
    std::size_t have = 0;
    while (have < buf_.size()) {
      auto chunk = bytes_->read_some(std::span<std::byte>(buf_).subspan(have));
      if (!chunk) return chunk.error();
      if (chunk->end_of_stream) break;
      have += chunk->bytes;
    }
    if (have % sample_bytes_ != 0)
      return gnss::Error{name(), "stream ends inside a sample (" + std::to_string(have % sample_bytes_) +
                                     " trailing bytes of a " + std::to_string(sample_bytes_) + "-byte " +
                                     to_string(format_.type) + " sample) after sample " +
                                     std::to_string(next_index_ + static_cast<std::int64_t>(have / sample_bytes_))};
    return have / sample_bytes_;
  }

  template <class T>
  gnss::Result<std::optional<BlockInfo>> read_block(std::size_t max_samples, std::vector<std::complex<T>>& out) {
    if (max_samples == 0) return gnss::Error{name(), "next_block: max_samples must be positive"};
    auto got = fill(max_samples);
    if (!got) return got.error();
    if (*got == 0) {
      out.clear();
      return std::optional<BlockInfo>{};
    }
    decode(format_.type, buf_.data(), *got, out);
    const BlockInfo info{next_index_, *got};
    next_index_ += static_cast<std::int64_t>(*got);
    return std::optional<BlockInfo>{info};
  }

  std::unique_ptr<ByteStream> bytes_;
  StreamFormat format_;
  std::size_t sample_bytes_;
  std::optional<std::int64_t> total_;
  std::int64_t next_index_ = 0;
  std::vector<std::byte> buf_;
};

gnss::Status check_whole_samples(const ByteStream& bytes, SampleType type) {
  const auto size = bytes.size_bytes();
  const std::size_t sb = bytes_per_sample(type);
  if (size && *size % sb != 0)
    return gnss::Error{bytes.name(), "truncated: " + std::to_string(*size) + " bytes is not a whole number of " +
                                         std::to_string(sb) + "-byte " + to_string(type) + " samples"};
  return {};
}

}  // namespace

std::unique_ptr<SampleSource> make_stream_source(std::unique_ptr<ByteStream> bytes, const StreamFormat& format) {
  return std::make_unique<StreamSampleSource>(std::move(bytes), format);
}

gnss::Result<std::unique_ptr<SampleSource>> open_raw_file(const std::string& path, const StreamFormat& format) {
  if (!(format.sample_rate_hz > 0)) return gnss::Error{path, "sample_rate_hz must be positive"};
  auto bytes = open_file_stream(path);
  if (!bytes) return bytes.error();
  if (auto st = check_whole_samples(**bytes, format.type); !st) return st.error();
  return make_stream_source(std::move(*bytes), format);
}

gnss::Result<SigmfRecording> open_sigmf(const std::string& meta_path) {
  auto meta = read_sigmf_meta(meta_path);
  if (!meta) return meta.error();
  auto src = open_raw_file(meta->data_path, meta->format);
  if (!src) return src.error();
  return SigmfRecording{std::move(*meta), std::move(*src)};
}

std::unique_ptr<SampleSource> open_fd_source(int fd, bool owns_fd, const std::string& name,
                                             const StreamFormat& format) {
  return make_stream_source(fd_stream(fd, owns_fd, name), format);
}

gnss::Result<std::unique_ptr<SampleSource>> open_tcp_source(const std::string& host, std::uint16_t port,
                                                           const StreamFormat& format) {
  auto bytes = connect_tcp_stream(host, port);
  if (!bytes) return bytes.error();
  return make_stream_source(std::move(*bytes), format);
}

}  // namespace ldrn::sdr::io
