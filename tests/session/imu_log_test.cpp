// imu.log: writer/reader round trip and malformed lines named by file, line, column.
#include "temp_dir.hpp"

#include <fastrack/session/imu_log.hpp>
#include <fastrack/session/session_error.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

using fastrack::session::ImuLogChunk;
using fastrack::session::ImuLogReader;
using fastrack::session::ImuLogWriter;
using fastrack::session::SessionError;
using fastrack::test::TempDir;
using ::testing::HasSubstr;

namespace {

std::string read_all(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The what() of the error reading `text` as an imu.log, or "" if it reads.
std::string error_of(const TempDir& dir, const std::string& text) {
  const auto p = dir.write("imu.log", text);
  try {
    ImuLogReader r(p);
    ImuLogChunk c;
    while (r.next(c)) {
    }
  } catch (const SessionError& e) {
    return e.what();
  }
  return "";
}

} // namespace

TEST(ImuLog, WriterProducesTheWireMdFormat) {
  TempDir dir;
  const auto p = dir.path() / "imu.log";
  {
    ImuLogWriter w(p);
    const std::vector<std::uint8_t> rx = {0xCB, 0x3F, 0x9D, 0x0A};
    const std::vector<std::uint8_t> tx = {0xC4, 0xC1, 0x29, 0xCB};
    w.write(1'700'000'000'123'456'000LL, false, rx);
    w.write(1'700'000'000'200'000'999LL, true, tx);  // sub-µs part truncated
    w.write(1'700'000'000'300'000'000LL, false, {}); // nothing
    w.flush();
  }
  EXPECT_EQ(read_all(p), "(1700000000.123456) rx CB3F9D0A\n"
                         "(1700000000.200000) tx C4C129CB\n");
}

TEST(ImuLog, RoundTrip) {
  TempDir dir;
  const auto p = dir.path() / "imu.log";
  std::vector<std::vector<std::uint8_t>> chunks;
  {
    ImuLogWriter w(p);
    for (int i = 0; i < 100; ++i) {
      std::vector<std::uint8_t> c(static_cast<std::size_t>(1 + i % 50));
      for (std::size_t k = 0; k < c.size(); ++k) {
        c[k] = static_cast<std::uint8_t>(i * 31 + static_cast<int>(k) * 7);
      }
      w.write(1'700'000'000'000'000'000LL + i * 3'500'000LL, i % 10 == 3, c);
      chunks.push_back(c);
    }
  }
  ImuLogReader r(p);
  ImuLogChunk c;
  for (int i = 0; i < 100; ++i) {
    ASSERT_TRUE(r.next(c));
    EXPECT_EQ(c.t, 1'700'000'000'000'000'000LL + i * 3'500'000LL);
    EXPECT_EQ(c.tx, i % 10 == 3);
    EXPECT_EQ(c.bytes, chunks[static_cast<std::size_t>(i)]);
    EXPECT_EQ(r.line(), static_cast<std::size_t>(i + 1));
  }
  EXPECT_FALSE(r.next(c));
}

TEST(ImuLog, LowercaseHexAndEmptyLinesAreAccepted) {
  TempDir dir;
  ImuLogReader r(dir.write("imu.log", "(1.000001) rx cb0a\n\n(2.000000) rx FF\n"));
  ImuLogChunk c;
  ASSERT_TRUE(r.next(c));
  EXPECT_EQ(c.bytes, (std::vector<std::uint8_t>{0xCB, 0x0A}));
  EXPECT_EQ(c.t, 1'000'001'000);
  ASSERT_TRUE(r.next(c));
  EXPECT_EQ(r.line(), 3U);
}

TEST(ImuLog, MalformedLinesNameFileLineAndColumn) {
  TempDir dir;
  const std::string file = (dir.path() / "imu.log").string();
  const std::string good = "(1700000000.000933) rx CB00\n";
  // odd number of hex digits (a truncated byte)
  EXPECT_THAT(error_of(dir, good + "(1700000000.004433) rx CB0\n"),
              HasSubstr(file + ":2, column 26: odd number of hex digits"));
  // non-hex
  EXPECT_THAT(error_of(dir, good + good + "(1700000000.004433) rx CBZZ\n"),
              HasSubstr(file + ":3, column 26: expected a hex digit"));
  // bad timestamp: 5 decimals
  EXPECT_THAT(error_of(dir, "(1700000000.00443) rx CB\n"),
              HasSubstr(file + ":1, column 18: expected six digits of microseconds"));
  EXPECT_THAT(error_of(dir, "1700000000.004433 rx CB\n"), HasSubstr(file + ":1, column 1:"));
  // bad direction
  EXPECT_THAT(error_of(dir, "(1700000000.004433) RX CB\n"),
              HasSubstr(file + ":1, column 21: expected direction 'rx' or 'tx'"));
  // no bytes
  EXPECT_THAT(error_of(dir, "(1700000000.004433) rx\n"), HasSubstr(file + ":1, column 23:"));
  EXPECT_THAT(error_of(dir, "(1700000000.004433) rx \n"),
              HasSubstr(file + ":1, column 24: expected hex bytes"));
  // trailing space / CR are not hex
  EXPECT_THAT(error_of(dir, "(1700000000.004433) rx CB \n"), HasSubstr(file + ":1, column 26:"));
  EXPECT_EQ(error_of(dir, good), "");
}

TEST(ImuLog, MissingFileIsAnError) {
  TempDir dir;
  EXPECT_THROW(ImuLogReader(dir.path() / "nope.log"), SessionError);
  EXPECT_THROW(ImuLogWriter(dir.path() / "no-such-dir" / "imu.log"), SessionError);
}
