#include "common/sdr/io/sample_source.hpp"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <thread>

#include "common/sdr/io/tests/io_test_util.hpp"

namespace ldrn::sdr::io {
namespace {
using testutil::expected_i;
using testutil::expected_q;

constexpr SampleType kAllTypes[] = {SampleType::kCi8, SampleType::kCi16Le, SampleType::kCf32Le};

// Reads the whole source in blocks of block_samples (float view) and checks every sample
// against the pattern, the block indices and the end of stream; returns the sample count.
std::int64_t read_and_check(SampleSource& src, std::size_t block_samples) {
  std::vector<SampleF32> buf;
  std::int64_t n = 0;
  for (;;) {
    auto b = src.next_block(block_samples, buf);
    EXPECT_TRUE(b.ok()) << b.error().message();
    if (!b.ok() || !b->has_value()) break;
    EXPECT_EQ((*b)->first_sample_index, n);
    EXPECT_EQ((*b)->samples, buf.size());
    for (std::size_t k = 0; k < buf.size(); ++k) {
      EXPECT_EQ(buf[k].real(), expected_i(src.format().type, n + static_cast<std::int64_t>(k)));
      EXPECT_EQ(buf[k].imag(), expected_q(src.format().type, n + static_cast<std::int64_t>(k)));
    }
    n += static_cast<std::int64_t>(buf.size());
  }
  auto again = src.next_block(block_samples, buf);  // stays at end of stream
  EXPECT_TRUE(again.ok() && !again->has_value());
  return n;
}

TEST(SampleSource, SigmfFileRoundTripEachDatatype) {
  const auto dir = testutil::scratch_dir();
  for (auto t : kAllTypes) {
    const auto meta = testutil::write_sigmf(dir / to_string(t), testutil::meta_json(t, 2e6), 1000);
    auto rec = open_sigmf(meta);
    ASSERT_TRUE(rec.ok()) << rec.error().message();
    EXPECT_EQ(rec->source->total_samples(), 1000);
    EXPECT_EQ(read_and_check(*rec->source, 77), 1000) << to_string(t);  // 12 full blocks + 76
  }
}

TEST(SampleSource, IntegerTypesReadAsInt16Unchanged) {
  const auto dir = testutil::scratch_dir();
  for (auto t : {SampleType::kCi8, SampleType::kCi16Le}) {
    auto rec = open_sigmf(testutil::write_sigmf(dir / to_string(t), testutil::meta_json(t, 1e6), 300));
    ASSERT_TRUE(rec.ok());
    std::vector<SampleI16> buf;
    auto b = rec->source->next_block(256, buf);
    ASSERT_TRUE(b.ok() && b->has_value());
    ASSERT_EQ(buf.size(), 256u);
    for (std::size_t k = 0; k < buf.size(); ++k) {
      ASSERT_EQ(buf[k].real(), expected_i(t, static_cast<std::int64_t>(k)));
      ASSERT_EQ(buf[k].imag(), expected_q(t, static_cast<std::int64_t>(k)));
    }
    auto tail = rec->source->next_block(256, buf);
    ASSERT_TRUE(tail.ok() && tail->has_value());
    EXPECT_EQ((*tail)->first_sample_index, 256);
    EXPECT_EQ((*tail)->samples, 44u);
  }
}

TEST(SampleSource, Cf32AsInt16IsAnError) {
  const auto dir = testutil::scratch_dir();
  auto rec = open_sigmf(testutil::write_sigmf(dir / "f", testutil::meta_json(SampleType::kCf32Le, 1e6), 10));
  ASSERT_TRUE(rec.ok());
  std::vector<SampleI16> buf;
  auto b = rec->source->next_block(4, buf);
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.error().message().find("f.sigmf-data"), std::string::npos) << b.error().message();
}

TEST(SampleSource, TruncatedFileIsAnErrorAtOpenNamingTheFile) {
  const auto dir = testutil::scratch_dir();
  for (auto t : {SampleType::kCi16Le, SampleType::kCf32Le}) {
    const auto base = dir / ("trunc_" + to_string(t));
    const auto meta = testutil::write_sigmf(base, testutil::meta_json(t, 1e6), 10);
    auto bytes = testutil::pattern_bytes(t, 10);
    bytes.pop_back();
    testutil::write_file(base.string() + ".sigmf-data", bytes);
    auto rec = open_sigmf(meta);
    ASSERT_FALSE(rec.ok()) << to_string(t);
    EXPECT_NE(rec.error().message().find(base.string() + ".sigmf-data"), std::string::npos) << rec.error().message();
    EXPECT_NE(rec.error().message().find("truncated"), std::string::npos) << rec.error().message();
  }
}

TEST(SampleSource, SkipDropsSamplesAndKeepsTheIndex) {
  const auto dir = testutil::scratch_dir();
  auto rec = open_sigmf(testutil::write_sigmf(dir / "s", testutil::meta_json(SampleType::kCi8, 1e6), 200'000));
  ASSERT_TRUE(rec.ok());
  auto dropped = rec->source->skip(150'001);
  ASSERT_TRUE(dropped.ok());
  EXPECT_EQ(*dropped, 150'001);
  std::vector<SampleF32> buf;
  auto b = rec->source->next_block(10, buf);
  ASSERT_TRUE(b.ok() && b->has_value());
  EXPECT_EQ((*b)->first_sample_index, 150'001);
  EXPECT_EQ(buf[0].real(), expected_i(SampleType::kCi8, 150'001));
  EXPECT_EQ(*rec->source->skip(1'000'000), 200'000 - 150'011);  // short at end of stream
}

// Writes `bytes` to fd in uneven chunks (so reads see partial samples), then closes it.
std::thread write_in_chunks(int fd, std::vector<char> bytes) {
  return std::thread([fd, bytes = std::move(bytes)] {
    std::size_t off = 0, chunk = 1;
    while (off < bytes.size()) {
      const std::size_t n = std::min(chunk, bytes.size() - off);
      const ssize_t w = ::write(fd, bytes.data() + off, n);
      if (w <= 0) break;
      off += static_cast<std::size_t>(w);
      chunk = chunk * 3 + 1;
    }
    ::close(fd);
  });
}

TEST(SampleSource, PipeRoundTripEachDatatype) {
  for (auto t : kAllTypes) {
    int fds[2];
    ASSERT_EQ(::pipe(fds), 0);
    auto writer = write_in_chunks(fds[1], testutil::pattern_bytes(t, 5000));
    auto src = open_fd_source(fds[0], true, "pipe", {t, 4e6});
    EXPECT_FALSE(src->total_samples().has_value());
    EXPECT_EQ(read_and_check(*src, 1024), 5000) << to_string(t);
    writer.join();
  }
}

TEST(SampleSource, SocketpairStreamEndingInsideASampleIsAnError) {
  int fds[2];
  ASSERT_EQ(::socketpair(AF_UNIX, SOCK_STREAM, 0, fds), 0);
  auto bytes = testutil::pattern_bytes(SampleType::kCi16Le, 100);
  bytes.resize(bytes.size() - 3);
  auto writer = write_in_chunks(fds[1], bytes);
  auto src = open_fd_source(fds[0], true, "socketpair", {SampleType::kCi16Le, 1e6});
  std::vector<SampleI16> buf;
  auto first = src->next_block(64, buf);
  ASSERT_TRUE(first.ok() && first->has_value());
  auto second = src->next_block(64, buf);
  ASSERT_FALSE(second.ok());
  EXPECT_NE(second.error().message().find("socketpair"), std::string::npos) << second.error().message();
  EXPECT_NE(second.error().message().find("inside a sample"), std::string::npos);
  writer.join();
}

TEST(SampleSource, TcpLoopbackRoundTrip) {
  const int listener = ::socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(listener, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;  // ephemeral
  ASSERT_EQ(::bind(listener, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  ASSERT_EQ(::listen(listener, 1), 0);
  socklen_t len = sizeof addr;
  ASSERT_EQ(::getsockname(listener, reinterpret_cast<sockaddr*>(&addr), &len), 0);
  const auto port = ntohs(addr.sin_port);
  std::thread server([listener] {
    const int conn = ::accept(listener, nullptr, nullptr);
    if (conn >= 0) write_in_chunks(conn, testutil::pattern_bytes(SampleType::kCi8, 40'000)).join();
  });
  auto src = open_tcp_source("127.0.0.1", port, {SampleType::kCi8, 4e6});
  ASSERT_TRUE(src.ok()) << src.error().message();
  EXPECT_EQ((*src)->name(), "tcp 127.0.0.1:" + std::to_string(port));
  EXPECT_EQ(read_and_check(**src, 4000), 40'000);
  server.join();
  ::close(listener);
}

TEST(SampleSource, TcpRefusedNamesTheAddress) {
  // Bind then close a socket to get a port that nothing listens on.
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(s, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  socklen_t len = sizeof addr;
  ::getsockname(s, reinterpret_cast<sockaddr*>(&addr), &len);
  ::close(s);
  auto src = open_tcp_source("127.0.0.1", ntohs(addr.sin_port), {SampleType::kCi8, 4e6});
  ASSERT_FALSE(src.ok());
  EXPECT_NE(src.error().message().find("tcp 127.0.0.1:"), std::string::npos) << src.error().message();
}

std::string shared_data(const std::string& rel) {
  const char* d = std::getenv("LDRN_SHARED_DATA");
  return std::string(d ? d : "../shared/data") + "/" + rel;
}

// PocketSDR's MAX2771 front end writes 2-bit I/Q as int8 levels -3, -1, +1, +3 (MANIFEST.txt):
// read as ci8 every value is one of them; read with any other datatype they are not.
TEST(SampleSource, PocketSdrRawInt8FirstBlockHasTwoBitLevels) {
  const auto path = shared_data("if_pocketsdr_samples/L1_20211202_084700_4MHz_IQ.bin");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " absent (shared data not available)";
  auto src = open_raw_file(path, {SampleType::kCi8, 4e6});
  ASSERT_TRUE(src.ok()) << src.error().message();
  EXPECT_EQ((*src)->total_samples(), 2'000'000);
  std::vector<SampleI16> buf;
  auto b = (*src)->next_block(65536, buf);
  ASSERT_TRUE(b.ok() && b->has_value());
  ASSERT_EQ(buf.size(), 65536u);
  double sum_i = 0, sum_q = 0, pow_i = 0, pow_q = 0;
  int outer = 0;
  for (auto s : buf) {
    for (int v : {static_cast<int>(s.real()), static_cast<int>(s.imag())}) {
      ASSERT_TRUE(v == -3 || v == -1 || v == 1 || v == 3) << v;
      outer += std::abs(v) == 3;
    }
    sum_i += s.real();
    sum_q += s.imag();
    pow_i += s.real() * s.real();
    pow_q += s.imag() * s.imag();
  }
  const double n = static_cast<double>(buf.size());
  EXPECT_LT(std::abs(sum_i / n), 0.1);
  EXPECT_LT(std::abs(sum_q / n), 0.1);
  EXPECT_NEAR(pow_i / pow_q, 1.0, 0.2);  // I and Q balanced
  EXPECT_GT(outer, static_cast<int>(0.1 * 2 * n));  // the outer levels are used
}

// gnss-sdr's CTTC USRP capture: complex float32 carrying integer ADC values, zero mean.
TEST(SampleSource, GnssSdrRawCf32FirstBlockIsZeroMeanIntegers) {
  const auto path = shared_data("if_gnss-sdr_signal_samples/GSoC_CTTC_capture_2012_07_26_4Msps_4ms.dat");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " absent (shared data not available)";
  auto src = open_raw_file(path, {SampleType::kCf32Le, 4e6});
  ASSERT_TRUE(src.ok()) << src.error().message();
  EXPECT_EQ((*src)->total_samples(), 16'000);
  std::vector<SampleF32> buf;
  auto b = (*src)->next_block(8000, buf);
  ASSERT_TRUE(b.ok() && b->has_value());
  double sum = 0, pow = 0;
  for (auto s : buf)
    for (float v : {s.real(), s.imag()}) {
      ASSERT_TRUE(std::isfinite(v));
      ASSERT_EQ(v, std::round(v));
      ASSERT_LT(std::abs(v), 32768.f);
      sum += v;
      pow += static_cast<double>(v) * v;
    }
  const double rms = std::sqrt(pow / (2.0 * static_cast<double>(buf.size())));
  EXPECT_GT(rms, 10.0);
  EXPECT_LT(std::abs(sum / (2.0 * static_cast<double>(buf.size()))), 0.1 * rms);
}

}  // namespace
}  // namespace ldrn::sdr::io

namespace ldrn::sdr::io {
namespace {

// A stream of `total` zero bytes that records the largest read it was asked for.
class CountingStream final : public ByteStream {
 public:
  explicit CountingStream(std::uint64_t total) : left_(total) {}
  gnss::Result<ReadChunk> read_some(std::span<std::byte> dst) override {
    largest_request = std::max(largest_request, dst.size());
    if (left_ == 0) return ReadChunk{0, true};
    const auto n = static_cast<std::size_t>(std::min<std::uint64_t>(left_, dst.size()));
    std::fill_n(dst.begin(), n, std::byte{0});
    left_ -= n;
    return ReadChunk{n, false};
  }
  const std::string& name() const override { return name_; }
  std::optional<std::uint64_t> size_bytes() const override { return std::nullopt; }
  std::size_t largest_request = 0;

 private:
  std::uint64_t left_;
  std::string name_ = "counting";
};

// 64 MB of ci16 read in 1000-sample blocks: no read asks for more than one block.
TEST(SampleSource, ReadsInBlocksNeverTheWholeStream) {
  auto owned = std::make_unique<CountingStream>(64ull << 20);
  auto* stream = owned.get();
  auto src = make_stream_source(std::move(owned), {SampleType::kCi16Le, 4e6});
  std::vector<SampleI16> buf;
  std::int64_t n = 0;
  for (;;) {
    auto b = src->next_block(1000, buf);
    ASSERT_TRUE(b.ok());
    if (!b->has_value()) break;
    n += static_cast<std::int64_t>((*b)->samples);
  }
  EXPECT_EQ(n, (64ll << 20) / 4);
  EXPECT_EQ(stream->largest_request, 4000u);
}

}  // namespace
}  // namespace ldrn::sdr::io
