// candump -l lines: parse, format, round trips, errors with their column.
#include <fastrack/protocol/candump.hpp>

#include <gtest/gtest.h>

#include <string>

using fastrack::protocol::CandumpParseError;
using fastrack::protocol::CanFrame;
using fastrack::protocol::format_candump_line;
using fastrack::protocol::parse_candump_line;

namespace {

std::size_t error_column(const std::string& line) {
  try {
    parse_candump_line(line);
  } catch (const CandumpParseError& e) {
    return e.column();
  }
  ADD_FAILURE() << "no error for: " << line;
  return 0;
}

} // namespace

TEST(Candump, ParsesTheWireMdExampleExactly) {
  const auto r = parse_candump_line("(1700000000.123456) can0 291#40E20100");
  EXPECT_EQ(r.t, 1'700'000'000'123'456'000LL);
  EXPECT_EQ(r.iface, "can0");
  EXPECT_EQ(r.frame.id, 0x291U);
  EXPECT_FALSE(r.frame.extended);
  EXPECT_EQ(r.frame.dlc, 4);
  EXPECT_EQ(r.frame.data[0], 0x40);
  EXPECT_EQ(r.frame.data[3], 0x00);
}

TEST(Candump, EveryKindOfFrameRoundTrips) {
  for (const std::string line : {
           "(1700000000.123456) can0 291#40E20100",
           "(1700000000.000001) can0 080#",
           "(1700000000.999999) can0 12345678#DEADBEEF",
           "(1700000000.500000) can0 00000012#01",
           "(1700000000.500000) can0 1FFFFFFF#0102030405060708",
           "(1700000000.500000) can0 123#R",
           "(1700000000.500000) can0 123#R5",
           "(1700000000.500000) vcan0 20000080#0000000000000000",
           "(0000000005.000000) can1 7FF#FF",
       }) {
    const auto r = parse_candump_line(line);
    EXPECT_EQ(format_candump_line(r.t, r.iface, r.frame), line);
  }
}

TEST(Candump, FlagsAndLengthsOfSpecialFrames) {
  const auto ext = parse_candump_line("(1.000000) can0 00000012#01").frame;
  EXPECT_TRUE(ext.extended);
  EXPECT_EQ(ext.id, 0x12U);
  const auto rtr = parse_candump_line("(1.000000) can0 123#R").frame;
  EXPECT_TRUE(rtr.rtr);
  EXPECT_EQ(rtr.dlc, 0);
  EXPECT_EQ(parse_candump_line("(1.000000) can0 123#R5").frame.dlc, 5);
  const auto err = parse_candump_line("(1.000000) can0 20000080#0000000000000000").frame;
  EXPECT_TRUE(err.error);
  EXPECT_FALSE(err.extended);
  EXPECT_EQ(err.id, 0x80U);
  EXPECT_EQ(err.dlc, 8);
  const auto sync = parse_candump_line("(1.000000) can0 080#").frame;
  EXPECT_EQ(sync.dlc, 0);
  // can-utils' input conveniences: lowercase hex, '.' between bytes, padded names.
  const auto dots = parse_candump_line("(1.000000)  can0 1ab#de.ad.be.ef").frame;
  EXPECT_EQ(dots.id, 0x1ABU);
  EXPECT_EQ(dots.dlc, 4);
  EXPECT_EQ(dots.data[3], 0xEF);
}

TEST(Candump, TimestampIsExactIntegerNanoseconds) {
  // 0.1 + 0.2 style rounding cannot happen: the fraction is parsed as an integer.
  EXPECT_EQ(parse_candump_line("(1699999999.999999) c 080#").t, 1'699'999'999'999'999'000LL);
  EXPECT_EQ(parse_candump_line("(0.000000) c 080#").t, 0);
  std::string out;
  fastrack::protocol::append_log_timestamp(out, 1'700'000'000'123'456'789LL);
  EXPECT_EQ(out, "(1700000000.123456)"); // truncated to µs
  EXPECT_THROW(fastrack::protocol::append_log_timestamp(out, -1), std::invalid_argument);
}

TEST(Candump, ErrorsNameTheColumnAndWhatWasExpected) {
  // column is 1-based: the first byte of the line is column 1.
  EXPECT_EQ(error_column("1700000000.123456) can0 080#"), 1U);
  EXPECT_EQ(error_column("(1700000000.12345) can0 080#"), 18U);  // ')' where a 6th digit goes
  EXPECT_EQ(error_column("(1700000000,123456) can0 080#"), 12U); // ',' for '.'
  EXPECT_EQ(error_column("(1700000000.123456)can0 080#"), 20U);
  EXPECT_EQ(error_column("(1700000000.123456) can0"), 25U);
  EXPECT_EQ(error_column("(1700000000.123456) can0 12#"), 28U);         // 2-digit id
  EXPECT_EQ(error_column("(1700000000.123456) can0 291#40E2010"), 37U); // odd digits
  EXPECT_EQ(error_column("(1700000000.123456) can0 291#40G2"), 32U);
  EXPECT_EQ(error_column("(1700000000.123456) can0 800#"), 26U); // above 7FF
  EXPECT_EQ(error_column("(1700000000.123456) can0 123##0"), 30U);
  EXPECT_EQ(error_column("(1700000000.123456) can0 123#R9"), 31U);
  EXPECT_EQ(error_column("(1700000000.123456) can0 123#000102030405060708"), 46U);
  EXPECT_EQ(error_column("(1700000000.123456) can0 291#40E20100\r"), 38U);
  try {
    parse_candump_line("(1700000000.123456) can0 291#4");
    FAIL() << "no error";
  } catch (const CandumpParseError& e) {
    EXPECT_EQ(e.column(), 31U);
    EXPECT_NE(e.expected().find("second hex digit"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("column 31"), std::string::npos) << e.what();
  }
}
