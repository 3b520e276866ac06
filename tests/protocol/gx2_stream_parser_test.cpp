// Gx2StreamParser: any chunking, garbage, checksum failures, one-byte slides, counters.
#include <fastrack/protocol/gx2.hpp>

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace gx2 = fastrack::gx2;

namespace {

std::vector<std::uint8_t> cb(std::uint32_t timer) {
  gx2::Gx2Sample s;
  s.accel_g = {0.0F, 0.0F, 1.0F};
  s.rate_rads = {0.1F * static_cast<float>(timer % 7), 0.0F, 0.0F};
  s.mag_gauss = {0.3F, 0.0F, 0.4F};
  s.timer = timer;
  const auto p = gx2::encode_cb(s);
  return {p.begin(), p.end()};
}

void append(std::vector<std::uint8_t>& out, const auto& bytes) {
  out.insert(out.end(), bytes.begin(), bytes.end());
}

struct Collected {
  std::vector<std::uint8_t> commands;
  std::vector<std::uint32_t> timers;
};

Collected feed_in_chunks(gx2::Gx2StreamParser& parser, const std::vector<std::uint8_t>& stream,
                         std::mt19937& rng, std::size_t max_chunk) {
  Collected c;
  std::uniform_int_distribution<std::size_t> len(1, max_chunk);
  std::size_t pos = 0;
  while (pos < stream.size()) {
    const std::size_t n = std::min(len(rng), stream.size() - pos);
    parser.feed(std::span<const std::uint8_t>(stream.data() + pos, n), [&](const gx2::Gx2Reply& r) {
      c.commands.push_back(r.command);
      EXPECT_EQ(r.bytes.size(), gx2::reply_length(r.command));
      if (const auto s = gx2::decode_sample(r.bytes)) {
        c.timers.push_back(s->timer);
      }
    });
    pos += n;
  }
  return c;
}

} // namespace

TEST(Gx2StreamParser, AnyChunkingYieldsEveryPacketInOrder) {
  std::vector<std::uint8_t> stream;
  append(stream, gx2::encode_continuous_echo(0xCB, 5));
  for (std::uint32_t i = 0; i < 200; ++i) {
    append(stream, cb(1000 + i));
  }
  for (const std::size_t max_chunk : {1UL, 2UL, 7UL, 43UL, 100UL, 5000UL}) {
    gx2::Gx2StreamParser parser;
    std::mt19937 rng(static_cast<unsigned>(max_chunk));
    const Collected c = feed_in_chunks(parser, stream, rng, max_chunk);
    ASSERT_EQ(c.commands.size(), 201U) << max_chunk;
    EXPECT_EQ(c.commands[0], 0xC4);
    for (std::uint32_t i = 0; i < 200; ++i) {
      ASSERT_EQ(c.timers[i], 1000 + i);
    }
    EXPECT_EQ(parser.counters().packets, 201U);
    EXPECT_EQ(parser.counters().checksum_errors, 0U);
    EXPECT_EQ(parser.counters().resyncs, 0U);
    EXPECT_EQ(parser.counters().bytes_skipped, 0U);
    EXPECT_EQ(parser.pending(), 0U);
  }
}

TEST(Gx2StreamParser, LeadingGarbageIsSkippedAndCountedOnce) {
  std::vector<std::uint8_t> stream = {0x00, 0x75, 0xB4, 0x11, 0xFA}; // no known header byte
  append(stream, cb(1));
  append(stream, cb(2));
  gx2::Gx2StreamParser parser;
  std::vector<std::uint32_t> timers;
  parser.feed(stream, [&](const gx2::Gx2Reply& r) {
    timers.push_back(gx2::decode_sample(r.bytes)->timer);
  });
  EXPECT_EQ(timers, (std::vector<std::uint32_t>{1, 2}));
  EXPECT_EQ(parser.counters().bytes_skipped, 5U);
  EXPECT_EQ(parser.counters().resyncs, 1U);
  EXPECT_EQ(parser.counters().checksum_errors, 0U);
}

TEST(Gx2StreamParser, FalseHeaderByteSlidesOneByte) {
  // A stray 0xCB right before a packet: 43 bytes from it fail the checksum, one byte is
  // dropped, and the real packet that starts at the next byte is found.
  std::vector<std::uint8_t> stream = {0xCB};
  append(stream, cb(42));
  gx2::Gx2StreamParser parser;
  std::vector<std::uint32_t> timers;
  parser.feed(stream, [&](const gx2::Gx2Reply& r) {
    timers.push_back(gx2::decode_sample(r.bytes)->timer);
  });
  EXPECT_EQ(timers, (std::vector<std::uint32_t>{42}));
  EXPECT_EQ(parser.counters().checksum_errors, 1U);
  EXPECT_EQ(parser.counters().bytes_skipped, 1U);
  EXPECT_EQ(parser.counters().resyncs, 1U);
}

TEST(Gx2StreamParser, CorruptedPacketIsDroppedAndTheNextOneRecovered) {
  std::vector<std::uint8_t> stream;
  append(stream, cb(1));
  std::vector<std::uint8_t> bad = cb(2);
  bad[20] ^= 0x40;
  append(stream, bad);
  append(stream, cb(3));
  append(stream, cb(4));
  gx2::Gx2StreamParser parser;
  std::mt19937 rng(7);
  const Collected c = feed_in_chunks(parser, stream, rng, 9);
  EXPECT_EQ(c.timers, (std::vector<std::uint32_t>{1, 3, 4}));
  EXPECT_GE(parser.counters().checksum_errors, 1U);
  EXPECT_EQ(parser.counters().resyncs, 1U);
  // Every byte of the bad packet is dropped (a slide never skips into a good packet).
  EXPECT_EQ(parser.counters().bytes_skipped, 43U);
  EXPECT_EQ(parser.counters().packets, 3U);
}

TEST(Gx2StreamParser, TruncatedPacketStaysPendingUntilCompleted) {
  const std::vector<std::uint8_t> p = cb(9);
  gx2::Gx2StreamParser parser;
  int n = 0;
  parser.feed(std::span<const std::uint8_t>(p.data(), 30), [&](const gx2::Gx2Reply&) { ++n; });
  EXPECT_EQ(n, 0);
  EXPECT_EQ(parser.pending(), 30U);
  parser.feed(std::span<const std::uint8_t>(p.data() + 30, 13), [&](const gx2::Gx2Reply&) { ++n; });
  EXPECT_EQ(n, 1);
  EXPECT_EQ(parser.pending(), 0U);
}

TEST(Gx2StreamParser, RandomGarbageBetweenPacketsLosesNoGoodPacketThatFollowsCleanBytes) {
  std::mt19937 rng(1234);
  std::uniform_int_distribution<int> byte(0, 255);
  std::vector<std::uint8_t> stream;
  std::vector<std::uint32_t> expected;
  for (std::uint32_t i = 0; i < 300; ++i) {
    if (i % 10 == 5) {
      for (int k = 0; k < 17; ++k) {
        stream.push_back(static_cast<std::uint8_t>(byte(rng)));
      }
    }
    append(stream, cb(i));
    expected.push_back(i);
  }
  gx2::Gx2StreamParser parser;
  const Collected c = feed_in_chunks(parser, stream, rng, 64);
  // Garbage can at most hide a packet whose start it overlaps; with 17 random bytes a
  // false sync that swallows a real packet needs a checksum collision (1 in 65536).
  EXPECT_EQ(c.timers, expected);
  EXPECT_EQ(parser.counters().packets, 300U);
  EXPECT_EQ(parser.counters().bytes_skipped, 30U * 17U);
  EXPECT_EQ(parser.counters().resyncs, 30U);
}
