// can.log: writer/reader round trip, errors with file/line/column, and can-utils'
// own log2long reading what the writer produced.
#include "temp_dir.hpp"

#include <fastrack/protocol/balancer.hpp>
#include <fastrack/session/can_log.hpp>
#include <fastrack/session/session_error.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fcntl.h>
#include <fstream>
#include <spawn.h>
#include <sys/wait.h>
#include <vector>

using fastrack::protocol::CanFrame;
using fastrack::session::CanLogReader;
using fastrack::session::CanLogRecord;
using fastrack::session::CanLogWriter;
using fastrack::session::SessionError;
using fastrack::test::TempDir;
using ::testing::HasSubstr;

extern char** environ;

namespace {

std::vector<CanLogRecord> sample_records() {
  namespace fp = fastrack::protocol;
  std::vector<CanLogRecord> r;
  const fastrack::TimeNs t0 = 1'700'000'000'000'000'000LL;
  r.push_back({t0, "can0", fp::make_heartbeat(0x11, fp::NmtState::BootUp)});
  r.push_back({t0 + 10'000'000, "can0", fp::make_nmt_start()});
  r.push_back({t0 + 20'000'000, "can0", fp::make_sync()});
  r.push_back({t0 + 20'200'000, "can0", fp::make_tpdo2(0x11, 0x0016D9C0)});
  CanFrame ext;
  ext.id = 0x18FEF100;
  ext.extended = true;
  ext.dlc = 8;
  ext.data = {1, 2, 3, 4, 5, 6, 7, 8};
  r.push_back({t0 + 20'300'000, "can0", ext});
  CanFrame rtr;
  rtr.id = 0x711;
  rtr.rtr = true;
  r.push_back({t0 + 20'400'000, "can0", rtr});
  rtr.dlc = 1;
  r.push_back({t0 + 20'500'000, "can0", rtr});
  CanFrame err;
  err.error = true;
  err.id = 0x80;
  err.dlc = 8;
  r.push_back({t0 + 20'600'000, "vcan1", err});
  CanFrame small_ext;
  small_ext.id = 0x7;
  small_ext.extended = true;
  r.push_back({t0 + 20'700'000, "can0", small_ext});
  return r;
}

/// Runs `program` with stdin from `in` and stdout to `out`; returns its exit status.
int run(const char* program, const std::filesystem::path& in, const std::filesystem::path& out) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, in.c_str(), O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  char* argv[] = {const_cast<char*>(program), nullptr};
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, program, &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    return -1;
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::vector<std::string> lines_of(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::vector<std::string> v;
  for (std::string s; std::getline(in, s);) {
    v.push_back(s);
  }
  return v;
}

} // namespace

TEST(CanLog, RoundTrip) {
  TempDir dir;
  const auto p = dir.path() / "can.log";
  const auto records = sample_records();
  {
    CanLogWriter w(p);
    for (const auto& r : records) {
      w.write(r);
    }
    w.flush();
  }
  const auto text = lines_of(p);
  ASSERT_EQ(text.size(), records.size());
  EXPECT_EQ(text[0], "(1700000000.000000) can0 711#00");
  EXPECT_EQ(text[1], "(1700000000.010000) can0 000#0100");
  EXPECT_EQ(text[2], "(1700000000.020000) can0 080#");
  EXPECT_EQ(text[3], "(1700000000.020200) can0 291#C0D91600");
  EXPECT_EQ(text[4], "(1700000000.020300) can0 18FEF100#0102030405060708");
  EXPECT_EQ(text[5], "(1700000000.020400) can0 711#R");
  EXPECT_EQ(text[6], "(1700000000.020500) can0 711#R1");
  EXPECT_EQ(text[7], "(1700000000.020600) vcan1 20000080#0000000000000000");
  EXPECT_EQ(text[8], "(1700000000.020700) can0 00000007#");
  CanLogReader reader(p);
  CanLogRecord r;
  for (const auto& want : records) {
    ASSERT_TRUE(reader.next(r));
    EXPECT_EQ(r.t, want.t);
    EXPECT_EQ(r.iface, want.iface);
    EXPECT_EQ(r.frame, want.frame);
  }
  EXPECT_FALSE(reader.next(r));
}

TEST(CanLog, CanUtilsLog2longAcceptsEveryLineTheWriterProduced) {
  TempDir dir;
  const auto p = dir.path() / "can.log";
  const auto records = sample_records();
  {
    CanLogWriter w(p);
    for (const auto& r : records) {
      w.write(r);
    }
  }
  const auto out = dir.path() / "long.txt";
  ASSERT_EQ(run("/usr/bin/log2long", p, out), 0);
  const auto text = lines_of(out);
  ASSERT_EQ(text.size(), records.size());
  // log2long re-prints each frame in candump's long form: "(time)  iface  ID   [len]  data".
  EXPECT_THAT(text[0], HasSubstr("(1700000000.000000)"));
  EXPECT_THAT(text[0], HasSubstr("711   [1]  00"));
  EXPECT_THAT(text[2], HasSubstr("080   [0]"));
  EXPECT_THAT(text[3], HasSubstr("291   [4]  C0 D9 16 00"));
  EXPECT_THAT(text[4], HasSubstr("18FEF100   [8]  01 02 03 04 05 06 07 08"));
  EXPECT_THAT(text[5], HasSubstr("711   [0]  remote request"));
  EXPECT_THAT(text[6], HasSubstr("711   [1]  remote request"));
  EXPECT_THAT(text[7], HasSubstr("vcan1"));
  EXPECT_THAT(text[7], HasSubstr("ERRORFRAME"));
  EXPECT_THAT(text[8], HasSubstr("00000007   [0]"));
}

TEST(CanLog, Log2longRejectsWhatOurReaderRejects) {
  // The check above is meaningful only if log2long fails on a bad line.
  TempDir dir;
  const auto bad = dir.write("bad.log", "(1700000000.000000) can0 12#\n");
  EXPECT_NE(run("/usr/bin/log2long", bad, dir.path() / "out.txt"), 0);
  CanLogReader reader(bad);
  CanLogRecord r;
  EXPECT_THROW(reader.next(r), SessionError);
}

TEST(CanLog, WriterRefusesWhatWouldNotReadBack) {
  TempDir dir;
  CanLogWriter w(dir.path() / "can.log");
  EXPECT_THROW(w.write(0, "can 0", fastrack::protocol::make_sync()), SessionError);
  EXPECT_THROW(w.write(0, "", fastrack::protocol::make_sync()), SessionError);
  EXPECT_THROW(w.write(-1, "can0", fastrack::protocol::make_sync()), SessionError);
}

TEST(CanLog, MalformedLineNamesFileLineAndColumn) {
  TempDir dir;
  const auto p = dir.write("can.log", "(1700000000.000000) can0 080#\n"
                                      "(1700000000.010000) can0 291#C0D9160\n");
  CanLogReader reader(p);
  CanLogRecord r;
  ASSERT_TRUE(reader.next(r));
  try {
    reader.next(r);
    FAIL() << "no error";
  } catch (const SessionError& e) {
    EXPECT_EQ(e.line(), 2U);
    EXPECT_EQ(e.column(), 37U);
    EXPECT_THAT(e.what(), HasSubstr(p.string() + ":2, column 37: expected second hex digit"));
  }
}
