#pragma once
// The receiver's sample streams (one per band): opened from SigMF recordings, headerless files,
// pipes or TCP sockets (common/sdr/io), aligned by sample time when their start times are known,
// optionally paced at their sample rate (--realtime), and read in blocks already in the
// correlator's int16 range. Shared by ldrn_receiver and ldrn_station.
#include <complex>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/gnss/result.hpp"
#include "common/sdr/io/pacing.hpp"
#include "common/sdr/io/sample_source.hpp"
#include "common/sdr/receiver/receiver.hpp"

namespace ldrn::sdr {

enum class StreamKind { kSigmf, kRawFile, kPipe, kTcp };
const char* to_string(StreamKind k);

struct StreamSpec {
  StreamKind kind = StreamKind::kSigmf;
  std::string path;  // .sigmf-meta (kSigmf), the file (kRawFile), a FIFO or "-" for stdin (kPipe)
  std::string host;  // kTcp
  uint16_t port = 0;
  // Headerless streams (kRawFile, kPipe, kTcp): format, band centre and optional start time.
  io::SampleType type = io::SampleType::kCi8;
  double sample_rate_hz = 0;
  double center_frequency_hz = 0;
  std::optional<gnss::GpsTime> start_time;
};

// A SigMF recording (everything else from its metadata).
inline StreamSpec sigmf_stream(std::string meta_path) {
  StreamSpec s;
  s.kind = StreamKind::kSigmf;
  s.path = std::move(meta_path);
  return s;
}

struct ReceiverStream {
  std::unique_ptr<io::SampleSource> source;
  io::PacedSampleSource* paced = nullptr;  // when paced (owned by source)
  BandConfig band;
  double scale = 0;  // input units -> kernel units; 0 until the first block
  int64_t clipped = 0;
  std::vector<std::complex<float>> float_buf;
};

// Pacing of every stream (--realtime): one clock for all, so their due times compare.
struct StreamPacing {
  io::PacingOptions options;
  std::shared_ptr<io::PacingClock> clock = io::steady_pacing_clock();
};

// Opens every stream; aligns them by start time when all have one (io/align.hpp); wraps them in
// a pacer when pacing is given. Errors name the stream and the field.
gnss::Result<std::vector<ReceiverStream>> open_streams(const std::vector<StreamSpec>& specs,
                                                       const std::optional<StreamPacing>& pacing);
// The same, paced at the sample rate on the steady clock when realtime.
inline gnss::Result<std::vector<ReceiverStream>> open_streams(const std::vector<StreamSpec>& specs, bool realtime) {
  return open_streams(specs, realtime ? std::optional<StreamPacing>(StreamPacing{}) : std::nullopt);
}

// The next block of up to n samples in kernel units (|x| <= 2047): ci8 as read; ci16 and cf32
// scaled once, from the first block's RMS, to an RMS of 256 (ci16 already in range unchanged);
// samples beyond the range are clipped and counted. std::nullopt at the end of the stream.
gnss::Result<std::optional<io::BlockInfo>> read_block(ReceiverStream& s, size_t n, std::vector<std::complex<int16_t>>& out);

}  // namespace ldrn::sdr
