#include "common/rtcm/frame.hpp"

#include <gtest/gtest.h>

#include <iostream>
#include <random>

namespace ldrn::rtcm {
namespace {

std::vector<uint8_t> random_payload(std::mt19937_64& rng, std::size_t n) {
  std::vector<uint8_t> p(n);
  for (auto& b : p) b = static_cast<uint8_t>(rng());
  return p;
}

std::vector<std::vector<uint8_t>> drain(Deframer& d) {
  std::vector<std::vector<uint8_t>> out;
  while (auto f = d.next()) out.push_back(std::move(*f));
  return out;
}

TEST(RtcmFrame, EncodesHeaderAndDeframes) {
  const std::vector<uint8_t> payload{0x3E, 0xD0, 0x01, 0x02};
  const auto f = encode_frame(payload);
  ASSERT_TRUE(f.ok());
  ASSERT_EQ(f->size(), 10u);
  EXPECT_EQ((*f)[0], 0xD3);
  EXPECT_EQ((*f)[1], 0x00);
  EXPECT_EQ((*f)[2], 0x04);
  Deframer d;
  d.push(*f);
  const auto frames = drain(d);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0], payload);
  EXPECT_EQ(*message_number(frames[0]), 1005);
}

TEST(RtcmFrame, MaximumLengthAcceptedLongerRefused) {
  EXPECT_TRUE(encode_frame(std::vector<uint8_t>(1023, 0xAA)).ok());
  const auto f = encode_frame(std::vector<uint8_t>(1024, 0xAA));
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.error().where, "rtcm frame:length");
}

TEST(RtcmFrame, EmptyPayloadFrames) {
  Deframer d;
  d.push(*encode_frame({}));
  const auto frames = drain(d);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_TRUE(frames[0].empty());
}

// A flipped frame, then 1100 zero bytes (enough for any corrupted length), then a good frame:
// the deframer must yield the good frame only and account for the corrupted one.
TEST(RtcmFrame, EverySingleBitFlipIsRejectedAndCounted) {
  std::mt19937_64 rng(7);
  const auto frame = *encode_frame(random_payload(rng, 40));
  const std::vector<uint8_t> tail_payload{0x41, 0x10, 0x20};
  const auto tail = *encode_frame(tail_payload);
  for (std::size_t bit = 0; bit < frame.size() * 8; ++bit) {
    auto bad = frame;
    bad[bit / 8] ^= static_cast<uint8_t>(0x80u >> (bit % 8));
    Deframer d;
    d.push(bad);
    d.push(std::vector<uint8_t>(1100, 0x00));
    d.push(tail);
    const auto frames = drain(d);
    ASSERT_EQ(frames.size(), 1u) << "bit " << bit;
    EXPECT_EQ(frames[0], tail_payload) << "bit " << bit;
    const auto& g = d.diagnostics();
    EXPECT_GE(g.bytes_discarded, 1100u + 1u) << "bit " << bit;
    if (bit >= 8) {  // the preamble survived: the header or CRC check must have fired
      EXPECT_GE(g.crc_failures + g.reserved_bits_nonzero, 1u) << "bit " << bit;
    }
  }
}

TEST(RtcmFrame, ResynchronisesAfterRandomGarbage) {
  const unsigned seed = std::random_device{}();
  std::cout << "seed " << seed << "\n";
  std::mt19937_64 rng(seed);
  std::vector<std::vector<uint8_t>> sent;
  std::vector<uint8_t> stream;
  for (int i = 0; i < 200; ++i) {
    const auto garbage = random_payload(rng, rng() % 300);
    stream.insert(stream.end(), garbage.begin(), garbage.end());
    sent.push_back(random_payload(rng, rng() % 1024));
    const auto f = *encode_frame(sent.back());
    stream.insert(stream.end(), f.begin(), f.end());
  }
  // The stream goes on: a false preamble in the last garbage may announce a length reaching
  // past the last frame, and the deframer rightly waits for those bytes before skipping it.
  stream.insert(stream.end(), 1100, 0x00);
  Deframer d;
  d.push(stream);
  const auto frames = drain(d);
  // Garbage can by chance form a valid frame only with probability ~2^-24 per candidate.
  ASSERT_EQ(frames.size(), sent.size()) << "seed " << seed;
  for (std::size_t i = 0; i < sent.size(); ++i) EXPECT_EQ(frames[i], sent[i]) << "seed " << seed;
  EXPECT_EQ(d.diagnostics().frames_ok, sent.size());
  EXPECT_GT(d.diagnostics().bytes_discarded, 0u);
}

TEST(RtcmFrame, GarbageBetweenFramesCounted) {
  const std::vector<uint8_t> garbage{0x01, 0x02, 0xD3, 0xFF, 0x05};  // 0xD3 then bad reserved bits
  Deframer d;
  d.push(garbage);
  d.push(*encode_frame(std::vector<uint8_t>{0x10, 0x20}));
  const auto frames = drain(d);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(d.diagnostics().bytes_discarded, garbage.size());
  EXPECT_EQ(d.diagnostics().reserved_bits_nonzero, 1u);
}

TEST(RtcmFrame, ChunkedAtEveryByteBoundary) {
  std::mt19937_64 rng(11);
  const auto a = random_payload(rng, 25);
  const auto b = random_payload(rng, 60);
  std::vector<uint8_t> stream = *encode_frame(a);
  const auto fb = *encode_frame(b);
  stream.insert(stream.end(), fb.begin(), fb.end());
  for (std::size_t cut = 0; cut <= stream.size(); ++cut) {
    Deframer d;
    std::vector<std::vector<uint8_t>> frames;
    d.push({stream.data(), cut});
    for (auto& f : drain(d)) frames.push_back(f);
    d.push({stream.data() + cut, stream.size() - cut});
    for (auto& f : drain(d)) frames.push_back(f);
    ASSERT_EQ(frames.size(), 2u) << "cut " << cut;
    EXPECT_EQ(frames[0], a);
    EXPECT_EQ(frames[1], b);
    EXPECT_EQ(d.diagnostics().bytes_discarded, 0u);
  }
}

TEST(RtcmFrame, OneByteChunks) {
  std::mt19937_64 rng(13);
  std::vector<std::vector<uint8_t>> sent;
  std::vector<uint8_t> stream;
  for (int i = 0; i < 20; ++i) {
    sent.push_back(random_payload(rng, rng() % 200));
    const auto f = *encode_frame(sent.back());
    stream.insert(stream.end(), f.begin(), f.end());
  }
  Deframer d;
  std::vector<std::vector<uint8_t>> frames;
  for (uint8_t byte : stream) {
    d.push({&byte, 1});
    for (auto& f : drain(d)) frames.push_back(f);
  }
  EXPECT_EQ(frames, sent);
  EXPECT_EQ(d.buffered_bytes(), 0u);
}

TEST(RtcmFrame, MessageNumberOfShortPayloadIsAnError) {
  const auto m = message_number(std::vector<uint8_t>{0x3E});
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.error().where, "rtcm:DF002 message_number");
}

}  // namespace
}  // namespace ldrn::rtcm
