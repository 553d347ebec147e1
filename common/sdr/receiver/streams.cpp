#include "common/sdr/receiver/streams.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>

#include "common/sdr/io/align.hpp"
#include "common/sdr/io/sigmf_meta.hpp"

namespace ldrn::sdr {

const char* to_string(StreamKind k) {
  switch (k) {
    case StreamKind::kSigmf: return "sigmf";
    case StreamKind::kRawFile: return "raw";
    case StreamKind::kPipe: return "pipe";
    case StreamKind::kTcp: return "tcp";
  }
  return "?";
}

namespace {

gnss::Result<ReceiverStream> open_one(const StreamSpec& sp) {
  ReceiverStream s;
  if (sp.kind == StreamKind::kSigmf) {
    auto rec = io::open_sigmf(sp.path);
    if (!rec) return rec.error();
    if (!rec->meta.center_frequency_hz)
      return gnss::Error{sp.path + ":captures[0].core:frequency", "absent (the receiver needs the band centre)"};
    s.band.sample_rate_hz = rec->meta.format.sample_rate_hz;
    s.band.center_frequency_hz = *rec->meta.center_frequency_hz;
    if (auto t = io::start_gpst_of(rec->meta)) s.band.start_time = *t;
    s.source = std::move(rec->source);
    return s;
  }
  const std::string name = sp.kind == StreamKind::kTcp ? sp.host + ":" + std::to_string(sp.port) : sp.path;
  if (!(sp.sample_rate_hz > 0)) return gnss::Error{name, "sample rate not given (> 0 Hz needed)"};
  if (!(sp.center_frequency_hz > 0)) return gnss::Error{name, "band centre frequency not given"};
  const io::StreamFormat fmt{sp.type, sp.sample_rate_hz};
  if (sp.kind == StreamKind::kRawFile) {
    auto src = io::open_raw_file(sp.path, fmt);
    if (!src) return src.error();
    s.source = std::move(*src);
  } else if (sp.kind == StreamKind::kPipe) {
    if (sp.path == "-") {
      s.source = io::open_fd_source(0, false, "stdin", fmt);
    } else {
      const int fd = ::open(sp.path.c_str(), O_RDONLY);
      if (fd < 0) return gnss::Error{sp.path, std::string("cannot open: ") + std::strerror(errno)};
      s.source = io::open_fd_source(fd, true, sp.path, fmt);
    }
  } else {
    auto src = io::open_tcp_source(sp.host, sp.port, fmt);
    if (!src) return src.error();
    s.source = std::move(*src);
  }
  s.band.sample_rate_hz = sp.sample_rate_hz;
  s.band.center_frequency_hz = sp.center_frequency_hz;
  s.band.start_time = sp.start_time;
  return s;
}

}  // namespace

gnss::Result<std::vector<ReceiverStream>> open_streams(const std::vector<StreamSpec>& specs,
                                                       const std::optional<StreamPacing>& pacing) {
  if (specs.empty()) return gnss::Error{"receiver input", "no sample stream"};
  std::vector<ReceiverStream> streams;
  for (const auto& sp : specs) {
    auto s = open_one(sp);
    if (!s) return s.error();
    streams.push_back(std::move(*s));
  }
  const bool timed = std::all_of(streams.begin(), streams.end(), [](const ReceiverStream& s) { return s.band.start_time.has_value(); });
  if (streams.size() > 1 && timed) {
    std::vector<io::StreamTiming> timings;
    for (const auto& s : streams)
      timings.push_back({s.source->name(), *s.band.start_time, s.band.sample_rate_hz, s.source->total_samples()});
    auto plan = io::plan_alignment(timings);
    if (!plan) return plan.error();
    std::vector<io::SampleSource*> ptrs;
    for (auto& s : streams) ptrs.push_back(s.source.get());
    if (auto st = io::apply_alignment(*plan, ptrs); !st.ok()) return st.error();
    for (auto& s : streams) s.band.start_time = plan->common_start_gpst;
  }
  if (pacing) {
    if (!(pacing->options.speed_factor > 0)) return gnss::Error{"receiver input: pacing.speed_factor", "must be > 0"};
    // One start for the streams of the front end: sample k of each is due at the same instant.
    const auto start = std::make_shared<io::PacingStart>();
    for (auto& s : streams) {
      auto p = std::make_unique<io::PacedSampleSource>(std::move(s.source), pacing->options, pacing->clock, start);
      s.paced = p.get();
      s.source = std::move(p);
    }
  }
  return streams;
}

// Samples into the correlator's range (|x| <= 2047): ci8 as read; ci16 and cf32 scaled once, from
// the first block's RMS, to an RMS of 256 (ci16 already within range is left as it is); samples
// beyond the range are clipped and counted.
gnss::Result<std::optional<io::BlockInfo>> read_block(ReceiverStream& s, size_t n, std::vector<std::complex<int16_t>>& out) {
  auto& src = *s.source;
  if (src.format().type != io::SampleType::kCf32Le) {
    auto r = src.next_block(n, out);
    if (!r || !r->has_value()) return r;
    if (s.scale == 0) {
      double ss = 0;
      int peak = 0;
      for (const auto& v : out) {
        ss += std::norm(std::complex<double>(v.real(), v.imag()));
        peak = std::max({peak, std::abs(static_cast<int>(v.real())), std::abs(static_cast<int>(v.imag()))});
      }
      const double rms = out.empty() ? 0.0 : std::sqrt(ss / (2.0 * static_cast<double>(out.size())));
      s.scale = peak <= 2047 || rms == 0 ? 1.0 : 256.0 / rms;
    }
    if (s.scale != 1.0) {
      // fixed point (Q16 scale, rounded) rather than lround per value: this loop was a third of
      // the receiver's CPU on ci16 input (perf)
      const auto m = static_cast<int32_t>(std::lround(s.scale * 65536.0));
      auto* p = reinterpret_cast<int16_t*>(out.data());
      int64_t clipped = 0;
      for (size_t i = 0; i < 2 * out.size(); ++i) {
        const auto y = static_cast<int32_t>((int64_t{p[i]} * m + 32768) >> 16);
        clipped += (y > 2047) | (y < -2047);
        p[i] = static_cast<int16_t>(std::clamp(y, -2047, 2047));
      }
      s.clipped += clipped;
    }
    return r;
  }
  auto r = src.next_block(n, s.float_buf);
  if (!r || !r->has_value()) return r;
  if (s.scale == 0) {
    double ss = 0;
    for (const auto& v : s.float_buf) ss += std::norm(v);
    const double rms = s.float_buf.empty() ? 0.0 : std::sqrt(ss / (2.0 * static_cast<double>(s.float_buf.size())));
    s.scale = rms == 0 ? 1.0 : 256.0 / rms;
  }
  out.resize(s.float_buf.size());
  const auto q = [&](float x) {
    const long y = std::lround(x * s.scale);
    if (std::abs(y) > 2047) ++s.clipped;
    return static_cast<int16_t>(std::clamp(y, -2047L, 2047L));
  };
  for (size_t i = 0; i < out.size(); ++i) out[i] = {q(s.float_buf[i].real()), q(s.float_buf[i].imag())};
  return r;
}

}  // namespace ldrn::sdr
