// A small 3DM-GX2 on a pseudo-terminal for the driver tests: answers FA, E9, EA, C4,
// streams 0xCB packets with a known pattern on demand, and lets a test write any
// bytes (garbage, corrupted packets) or "unplug" it by closing the master.
#pragma once

#include <fastrack/protocol/gx2.hpp>

#include <boost/asio/io_context.hpp>
#include <boost/asio/posix/stream_descriptor.hpp>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace fastrack::testkit {

class FakeGx2 {
public:
  FakeGx2(boost::asio::io_context& io, std::filesystem::path link);
  ~FakeGx2();

  /// Packet number `n` of the pattern: accel x = n, timer = first_timer + n × step.
  gx2::CbPacket packet(std::uint64_t n) const;
  /// Writes packets [from, from + count) of the pattern.
  void stream(std::uint64_t from, std::uint64_t count);
  void write_raw(std::span<const std::uint8_t> bytes);
  /// Closes the master and the slave it holds: the host sees EIO, as on an unplug.
  void unplug();

  std::uint32_t first_timer = 1000;
  std::uint32_t step = 68'811;                     ///< 3.5 ms at 19,660,800 ticks/s
  std::uint8_t streaming = 0;                      ///< cc of the last C4
  std::vector<std::vector<std::uint8_t>> requests; ///< whole requests, in order

private:
  void read_more();
  void parse();

  std::filesystem::path link_;
  boost::asio::io_context& io_;
  int slave_ = -1;
  boost::asio::posix::stream_descriptor master_;
  std::vector<std::uint8_t> pending_;
  std::uint8_t rx_[256]{};
  std::shared_ptr<int> life_ = std::make_shared<int>(0);
};

} // namespace fastrack::testkit
