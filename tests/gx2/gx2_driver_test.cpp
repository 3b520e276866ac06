// The 3DM-GX2 driver over a real pseudo-terminal against a small in-test device.
#include "devices_testkit.hpp"
#include "fake_gx2.hpp"

#include <fastrack/gx2/gx2_driver.hpp>

#include <gtest/gtest.h>

#include <random>

namespace fastrack {
namespace {

using testkit::FakeGx2;
using testkit::run_until;

struct Harness {
  testkit::TempDir dir;
  boost::asio::io_context io;
  std::filesystem::path link = dir / "imu";
  std::unique_ptr<FakeGx2> device = std::make_unique<FakeGx2>(io, link);
  std::vector<ImuSample> samples;
  std::vector<gx2::Gx2Event> events;
  std::unique_ptr<gx2::Gx2Driver> driver;

  explicit Harness(gx2::Gx2DriverParams params = {}) {
    params.port = link.string();
    params.baud = 460800;
    params.reply_timeout = std::chrono::milliseconds(2000); // a loaded machine is slow
    params.silence_timeout = std::chrono::milliseconds(20000);
    driver = std::make_unique<gx2::Gx2Driver>(
        io, params,
        gx2::Gx2Handlers{[this](const ImuSample& s) { samples.push_back(s); },
                         [this](const gx2::Gx2Event& e) { events.push_back(e); }, nullptr,
                         nullptr});
  }
  int count(gx2::Gx2EventKind kind) const {
    return static_cast<int>(std::count_if(events.begin(), events.end(),
                                          [kind](const auto& e) { return e.kind == kind; }));
  }
  bool start_streaming(int streams = 1) {
    driver->start();
    return run_until(io, [&] { return count(gx2::Gx2EventKind::Streaming) >= streams; });
  }
  bool receive(std::size_t n) {
    return run_until(io, [&] { return samples.size() >= n; });
  }
};

TEST(Gx2Driver, StartUpIdentifiesThenStreamsDecodedSamples) {
  Harness h;
  ASSERT_TRUE(h.start_streaming());
  // wire.md §1 start-up, in order: FA, E9, EA 02, C4 C1 29 CB.
  ASSERT_GE(h.device->requests.size(), 4U);
  EXPECT_EQ(h.device->requests[0], (std::vector<std::uint8_t>{0xFA}));
  EXPECT_EQ(h.device->requests[1], (std::vector<std::uint8_t>{0xE9}));
  EXPECT_EQ(h.device->requests[2], (std::vector<std::uint8_t>{0xEA, 0x02}));
  EXPECT_EQ(h.device->requests[3], (std::vector<std::uint8_t>{0xC4, 0xC1, 0x29, 0xCB}));
  ASSERT_EQ(h.count(gx2::Gx2EventKind::Identified), 1);
  const auto identified = std::find_if(h.events.begin(), h.events.end(), [](const auto& e) {
    return e.kind == gx2::Gx2EventKind::Identified;
  });
  EXPECT_NE(identified->detail.find("firmware 4242"), std::string::npos) << identified->detail;
  EXPECT_NE(identified->detail.find("3DM-GX2 TEST"), std::string::npos) << identified->detail;

  h.device->stream(0, 50);
  ASSERT_TRUE(h.receive(50));
  for (std::size_t i = 0; i < h.samples.size(); ++i) {
    const ImuSample& s = h.samples[i];
    EXPECT_EQ(s.seq, i);
    EXPECT_NEAR(s.accel.x(), static_cast<double>(i) * gx2::kMetresPerSecond2PerG, 1e-3);
    EXPECT_NEAR(s.gyro.z(), 0.03, 1e-6);
    EXPECT_TRUE(s.has_mag);
    EXPECT_LE(s.t, s.arrival); // device time never after the bytes arrived
    if (i > 0) {
      EXPECT_EQ(s.device_ticks - h.samples[i - 1].device_ticks, h.device->step);
      EXPECT_GE(s.t, h.samples[i - 1].t); // host-clock sample time never steps back
    }
  }
  EXPECT_EQ(h.driver->counters().parser.checksum_errors, 0U);
}

TEST(Gx2Driver, GarbageAndCorruptPacketsAreSkippedAndGoodPacketsAfterThemDecoded) {
  Harness h;
  ASSERT_TRUE(h.start_streaming());
  h.device->stream(0, 10);
  ASSERT_TRUE(h.receive(10));
  // Garbage, then packet 10 with a wrong checksum, then a packet cut short, then good ones.
  std::vector<std::uint8_t> bad{0x00, 0x13, 0x37, 0x75, 0xB4, 0xFF};
  auto corrupt = h.device->packet(10);
  corrupt[42] ^= 0x5A;
  bad.insert(bad.end(), corrupt.begin(), corrupt.end());
  const auto cut = h.device->packet(11);
  bad.insert(bad.end(), cut.begin(), cut.begin() + 20);
  h.device->write_raw(bad);
  h.device->stream(12, 20);
  ASSERT_TRUE(h.receive(30));
  const auto& c = h.driver->counters().parser;
  EXPECT_GE(c.checksum_errors, 1U);
  EXPECT_GE(c.resyncs, 1U);
  EXPECT_GE(c.bytes_skipped, bad.size());
  ASSERT_EQ(h.samples.size(), 30U);
  // Exactly packets 0..9 and 12..31, in order: nothing invented from the garbage.
  for (std::size_t i = 0; i < 30; ++i) {
    const double expected = static_cast<double>(i < 10 ? i : i + 2);
    EXPECT_NEAR(h.samples[i].accel.x() / gx2::kMetresPerSecond2PerG, expected, 1e-4) << i;
  }
  EXPECT_EQ(h.samples[10].device_ticks - h.samples[9].device_ticks, 3ULL * h.device->step);
}

TEST(Gx2Driver, ReconnectsAfterUnplugAndSamplesResume) {
  gx2::Gx2DriverParams params;
  params.backoff_initial = std::chrono::milliseconds(20);
  Harness h(params);
  ASSERT_TRUE(h.start_streaming());
  h.device->stream(0, 5);
  ASSERT_TRUE(h.receive(5));

  h.device->unplug(); // the master closes: the driver's reads fail (EIO)
  ASSERT_TRUE(run_until(h.io, [&] { return h.count(gx2::Gx2EventKind::Lost) >= 1; }));
  h.device.reset();
  // Re-plug: a new pty behind the same path; the start-up runs again on it.
  h.device = std::make_unique<FakeGx2>(h.io, h.link);
  h.device->first_timer = 5'000'000;
  ASSERT_TRUE(run_until(h.io, [&] { return h.count(gx2::Gx2EventKind::Streaming) >= 2; }));
  EXPECT_EQ(h.device->requests.front(), (std::vector<std::uint8_t>{0xFA}));
  h.device->stream(0, 5);
  ASSERT_TRUE(h.receive(10));
  EXPECT_EQ(h.driver->counters().connects, 2U);
  EXPECT_GE(h.driver->counters().losses, 1U);
  EXPECT_EQ(h.samples[9].seq, 9U);
  EXPECT_GT(h.samples[5].arrival, h.samples[4].arrival);
}

TEST(Gx2Driver, TimerWrapKeepsUnwrappedTicksAndTimeMonotonic) {
  Harness h;
  ASSERT_TRUE(h.start_streaming());
  // 2^32 ticks = 218.45 s: start 10 packets before the wrap.
  h.device->first_timer = static_cast<std::uint32_t>(0x1'0000'0000ULL - 10ULL * h.device->step);
  h.device->stream(0, 30);
  ASSERT_TRUE(h.receive(30));
  for (std::size_t i = 1; i < h.samples.size(); ++i) {
    EXPECT_EQ(h.samples[i].device_ticks - h.samples[i - 1].device_ticks, h.device->step) << i;
    EXPECT_GE(h.samples[i].t, h.samples[i - 1].t) << i;
  }
  EXPECT_GT(h.samples.back().device_ticks, 0xFFFF'FFFFULL);
}

TEST(Gx2Driver, RandomBytesSoakDoesNotBreakTheStream) {
  Harness h;
  ASSERT_TRUE(h.start_streaming());
  std::mt19937 rng(20261213);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uint64_t next_packet = 0;
  std::size_t random_bytes = 0;
  for (int round = 0; round < 100; ++round) {
    std::vector<std::uint8_t> noise(static_cast<std::size_t>(200 + round * 10));
    for (auto& b : noise) {
      b = static_cast<std::uint8_t>(byte(rng));
    }
    random_bytes += noise.size();
    h.device->write_raw(noise);
    h.device->stream(next_packet, 3);
    next_packet += 3;
    h.io.poll();
  }
  // The good packets after each burst are found again (a burst may swallow the packet
  // right after it when a random header byte claims its bytes, so not all of them).
  ASSERT_TRUE(h.receive(200));
  h.io.restart();
  h.io.run_for(std::chrono::milliseconds(100));
  const auto& c = h.driver->counters().parser;
  EXPECT_GE(c.resyncs, 100U);
  EXPECT_GE(c.bytes_skipped, random_bytes / 2);
  EXPECT_GE(h.samples.size(), 200U);
  EXPECT_LE(h.samples.size(), 300U + 5U); // an accidental valid packet is rare, not impossible
  EXPECT_TRUE(h.driver->streaming());
  std::cout << "soak: " << random_bytes << " random bytes, " << h.samples.size() << " of "
            << next_packet << " packets decoded, " << c.checksum_errors << " checksum errors, "
            << c.resyncs << " resyncs, " << c.bytes_skipped << " bytes skipped\n";
}

} // namespace
} // namespace fastrack
