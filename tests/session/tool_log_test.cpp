// tool.log (wire.md §4): what the writer writes the reader reads back, byte for byte
// where the spec fixes it; bad lines name the file, the line, the field (and the byte
// for JSON syntax).
#include "temp_dir.hpp"

#include <fastrack/session/session_error.hpp>
#include <fastrack/session/tool_log.hpp>

#include <gtest/gtest.h>

#include <fstream>
#include <string>

namespace fastrack::session {
namespace {

std::filesystem::path write_lines(const std::filesystem::path& dir, const std::string& text) {
  const auto file = dir / "tool.log";
  std::ofstream(file) << text;
  return file;
}

SessionError tool_log_error(const std::string& text) {
  test::TempDir dir;
  ToolLogReader reader(write_lines(dir.path(), text));
  try {
    ToolLogRecord r;
    while (reader.next(r)) {
    }
  } catch (const SessionError& e) {
    return e;
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return SessionError("", 0, "");
}

TEST(ToolLog, TheSpecsExampleLineReads) {
  test::TempDir dir;
  ToolLogReader reader(write_lines(
      dir.path(), "{\"t\":1700000012.345678,\"event\":\"result\",\"ok\":true,\"torque_nm\":25.01,"
                  "\"angle_deg\":44.8,\"pset\":1}\n\n{\"t\":1700000012.5,\"event\":\"link\","
                  "\"up\":false,\"extra\":[1,2]}\n"));
  ToolLogRecord r;
  ASSERT_TRUE(reader.next(r));
  EXPECT_EQ(r.t, 1700000012345678000);
  EXPECT_EQ(r.event, ToolLogEvent::Result);
  EXPECT_TRUE(r.ok);
  EXPECT_DOUBLE_EQ(r.torque_nm, 25.01);
  EXPECT_DOUBLE_EQ(r.angle_deg, 44.8);
  EXPECT_EQ(r.pset, 1);
  EXPECT_FALSE(r.tightening_id);
  ASSERT_TRUE(reader.next(r)); // the blank line is skipped; extra keys are ignored
  EXPECT_EQ(reader.line(), 3U);
  EXPECT_EQ(r.event, ToolLogEvent::Link);
  EXPECT_FALSE(r.up);
  EXPECT_FALSE(reader.next(r));
}

TEST(ToolLog, WhatTheWriterWritesReadsBack) {
  test::TempDir dir;
  const auto file = dir.path() / "tool.log";
  {
    ToolLogWriter w(file);
    ToolLogRecord r;
    r.t = 1700000001'000001'000;
    r.event = ToolLogEvent::Enabled;
    r.bolt = "B4";
    w.write(r);
    r.event = ToolLogEvent::Running;
    r.t += 250'000'000;
    w.write(r);
    r.event = ToolLogEvent::Result;
    r.t += 1'500'000'000;
    r.ok = false;
    r.torque_nm = 19.5;
    r.angle_deg = 12.3;
    r.pset = 3;
    r.tightening_id = "17";
    w.write(r);
  }
  std::ifstream in(file);
  std::string first;
  std::getline(in, first);
  EXPECT_EQ(first, "{\"t\":1700000001.000001,\"bolt\":\"B4\",\"event\":\"enabled\"}");
  ToolLogReader reader(file);
  ToolLogRecord r;
  ASSERT_TRUE(reader.next(r));
  EXPECT_EQ(r.event, ToolLogEvent::Enabled);
  EXPECT_EQ(r.bolt, "B4");
  ASSERT_TRUE(reader.next(r));
  EXPECT_EQ(r.event, ToolLogEvent::Running);
  EXPECT_EQ(r.t, 1700000001'250001'000);
  ASSERT_TRUE(reader.next(r));
  EXPECT_EQ(r.event, ToolLogEvent::Result);
  EXPECT_FALSE(r.ok);
  EXPECT_DOUBLE_EQ(r.torque_nm, 19.5);
  EXPECT_EQ(r.tightening_id, "17");
  const auto e = to_run_event(r, [](const std::string& id) { return id == "B4" ? 3 : -1; });
  ASSERT_TRUE(e);
  EXPECT_EQ(e->kind, ToolRunKind::Result);
  EXPECT_EQ(e->bolt, 3);
}

TEST(ToolLog, BadLinesNameLineAndField) {
  struct Bad {
    const char* text;
    std::size_t line;
    const char* says;
  };
  for (const Bad& b : {
           Bad{"{\"t\":1.0,\"event\":\"running\"}\n{\"t\":1.0,\"event\":}\n", 2, "not JSON"},
           Bad{"[1,2]\n", 1, "one JSON object"},
           Bad{"{\"event\":\"running\"}\n", 1, "field 't': missing"},
           Bad{"{\"t\":\"soon\",\"event\":\"running\"}\n", 1, "field 't': expected a number"},
           Bad{"{\"t\":2.0,\"event\":\"running\"}\n{\"t\":1.0,\"event\":\"running\"}\n", 2,
               "field 't': goes back in time"},
           Bad{"{\"t\":1.0,\"event\":\"start\"}\n", 1, "field 'event': unknown event \"start\""},
           Bad{"{\"t\":1.0,\"event\":\"result\",\"ok\":1,\"torque_nm\":2,\"angle_deg\":3,"
               "\"pset\":1}\n",
               1, "field 'ok': expected true or false"},
           Bad{"{\"t\":1.0,\"event\":\"result\",\"ok\":true,\"angle_deg\":3,\"pset\":1}\n", 1,
               "field 'torque_nm': missing"},
           Bad{"{\"t\":1.0,\"event\":\"pset\",\"pset\":1.5}\n", 1,
               "field 'pset': expected an integer"},
           Bad{"{\"t\":1.0,\"event\":\"link\"}\n", 1, "field 'up': missing"},
       }) {
    const SessionError e = tool_log_error(b.text);
    EXPECT_EQ(e.line(), b.line) << b.text;
    EXPECT_NE(std::string(e.what()).find(b.says), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("tool.log:" + std::to_string(b.line)), std::string::npos)
        << e.what();
  }
  // JSON syntax: the byte is named too.
  EXPECT_GT(tool_log_error("{\"t\":1.0,\"event\":}\n").column(), 0U);
}

} // namespace
} // namespace fastrack::session
