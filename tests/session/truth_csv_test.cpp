// truth.csv: header check, round trip, empty fields, malformed rows named precisely.
#include "temp_dir.hpp"

#include <fastrack/session/session_error.hpp>
#include <fastrack/session/truth_csv.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

using fastrack::Quat;
using fastrack::Vec3;
using fastrack::session::SessionError;
using fastrack::session::TruthReader;
using fastrack::session::TruthRow;
using fastrack::session::TruthWriter;
using fastrack::test::TempDir;
using ::testing::HasSubstr;

namespace {

const std::string kHeader = std::string(fastrack::session::kTruthHeader) + "\n";

std::string error_of(const TempDir& dir, const std::string& text) {
  const auto p = dir.write("truth.csv", text);
  try {
    TruthReader r(p);
    TruthRow row;
    while (r.next(row)) {
    }
  } catch (const SessionError& e) {
    return e.what();
  }
  return "";
}

} // namespace

TEST(TruthCsv, ReadsTheBroadLayout) {
  TempDir dir;
  const auto p = dir.write(
      "truth.csv", kHeader + "1700000000.000000,,,,,,,,,,,stationary,,,\n"
                             "1700000000.007000,-0.277363,-0.435579,1.223147,0.999734,-0.019520,"
                             "0.012227,-0.001416,-0.128633,-0.438025,1.169542,stationary,,,\n"
                             "1700000001.5,0,0,0,1,0,0,0,0,0,0,fastening,B4,3,1\n");
  TruthReader r(p);
  TruthRow row;
  ASSERT_TRUE(r.next(row));
  EXPECT_EQ(row.t, 1'700'000'000'000'000'000LL);
  EXPECT_FALSE(row.position);
  EXPECT_FALSE(row.orientation);
  EXPECT_FALSE(row.tip);
  EXPECT_EQ(row.state, "stationary");
  EXPECT_FALSE(row.attempt);
  ASSERT_TRUE(r.next(row));
  EXPECT_EQ(row.t, 1'700'000'000'007'000'000LL);
  ASSERT_TRUE(row.position);
  EXPECT_DOUBLE_EQ(row.position->z(), 1.223147);
  ASSERT_TRUE(row.orientation);
  EXPECT_DOUBLE_EQ(row.orientation->w(), 0.999734);
  EXPECT_DOUBLE_EQ(row.orientation->z(), -0.001416);
  EXPECT_DOUBLE_EQ(row.tip->x(), -0.128633);
  ASSERT_TRUE(r.next(row));
  EXPECT_EQ(row.t, 1'700'000'001'500'000'000LL);
  EXPECT_EQ(row.bolt, "B4");
  EXPECT_EQ(row.attempt, 3);
  EXPECT_EQ(row.expect_enable, true);
  EXPECT_FALSE(r.next(row));
}

TEST(TruthCsv, WriterRoundTrips) {
  TempDir dir;
  const auto p = dir.path() / "truth.csv";
  TruthRow a;
  a.t = 1'700'000'000'003'500'000LL;
  a.position = Vec3(0.1234567, -2.0, 3.5);
  a.orientation = Quat(0.5, -0.5, 0.5, -0.5);
  a.tip = Vec3(1, 2, 3);
  a.state = "moving";
  TruthRow b;
  b.t = 1'700'000'000'003'500'001LL; // not a whole µs: written with 9 decimals
  b.bolt = "B1";
  b.attempt = 2;
  b.expect_enable = false;
  {
    TruthWriter w(p);
    w.write(a);
    w.write(b);
    TruthRow bad;
    bad.state = "dancing";
    EXPECT_THROW(w.write(bad), SessionError);
    bad.state = "";
    bad.bolt = "B1,B2";
    EXPECT_THROW(w.write(bad), SessionError);
  }
  TruthReader r(p);
  TruthRow row;
  ASSERT_TRUE(r.next(row));
  EXPECT_EQ(row.t, a.t);
  EXPECT_NEAR(row.position->x(), 0.123457, 1e-12);
  EXPECT_DOUBLE_EQ(row.orientation->x(), -0.5);
  EXPECT_DOUBLE_EQ(row.tip->z(), 3.0);
  EXPECT_EQ(row.state, "moving");
  EXPECT_FALSE(row.attempt);
  EXPECT_FALSE(row.expect_enable);
  ASSERT_TRUE(r.next(row));
  EXPECT_EQ(row.t, b.t);
  EXPECT_FALSE(row.position);
  EXPECT_EQ(row.bolt, "B1");
  EXPECT_EQ(row.attempt, 2);
  EXPECT_EQ(row.expect_enable, false);
  EXPECT_FALSE(r.next(row));
}

TEST(TruthCsv, HeaderMustBeExact) {
  TempDir dir;
  const std::string file = (dir.path() / "truth.csv").string();
  EXPECT_THAT(error_of(dir, "t,px,py,pz,qw,qx,qy,qz,tipx,tipy,tipz,state,bolt,attempt\n"),
              HasSubstr(file + ":1, column 57: expected the header row t,px,"));
  EXPECT_THAT(error_of(dir, "t,x,py\n"), HasSubstr(file + ":1, column 3:"));
  EXPECT_THAT(error_of(dir, ""), HasSubstr(file + ":1: empty file"));
  EXPECT_EQ(error_of(dir, kHeader), "");
}

TEST(TruthCsv, MalformedRowsNameLineColumnAndField) {
  TempDir dir;
  const std::string file = (dir.path() / "truth.csv").string();
  EXPECT_THAT(error_of(dir, kHeader + "1700000000.000000,1,2,,,,,,,,,,,,\n"),
              HasSubstr(file + ":2, column 23: field 'pz': empty while the rest"));
  EXPECT_THAT(error_of(dir, kHeader + "1700000000.000000,1,2,x,,,,,,,,,,,\n"),
              HasSubstr(file + ":2, column 23: field 'pz': expected a number, got 'x'"));
  EXPECT_THAT(error_of(dir, kHeader + "1700000000,,,,,,,,,,,,,,\n"),
              HasSubstr(file + ":2, column 1: field 't'"));
  EXPECT_THAT(error_of(dir, kHeader + "1.0,,,,,,,,,,,idle,,,\n"),
              HasSubstr(file + ":2, column 15: field 'state'"));
  EXPECT_THAT(error_of(dir, kHeader + "1.0,,,,,,,,,,,,,x,\n"),
              HasSubstr(file + ":2, column 17: field 'attempt'"));
  EXPECT_THAT(error_of(dir, kHeader + "1.0,,,,,,,,,,,,,,yes\n"),
              HasSubstr(file + ":2, column 18: field 'expect_enable'"));
  EXPECT_THAT(error_of(dir, kHeader + "1.0,,,,,,,,,,,,,\n"),
              HasSubstr(file + ":2, column 17: expected 15 fields, found 14"));
  EXPECT_THAT(error_of(dir, kHeader + "1.0,,,,,,,,,,,,,,,\n"),
              HasSubstr(file + ":2, column 19: more than 15 fields"));
}
