// A fresh directory per test for journal files, removed afterwards.
#pragma once

#include <fastrack/journal/journal.hpp>

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace fastrack::journal::testing {

class JournalTest : public ::testing::Test {
protected:
  std::filesystem::path dir;

  void SetUp() override {
    std::string pattern = (std::filesystem::temp_directory_path() / "journal-XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir = pattern;
  }
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
};

/// A result row with every field set from (cycle, index, ok, attempt).
inline FasteningRecord make_fastening(std::int64_t cycle, int index, bool ok, int attempt = 1) {
  FasteningRecord f;
  f.cycle = cycle;
  f.bolt = "B" + std::to_string(index + 1);
  f.sequence_index = index;
  f.attempt = attempt;
  f.pset = 10 + index;
  f.torque_target_cnm = 2500 + index;
  f.ok = ok;
  f.final_torque_cnm = ok ? 2503 + index : 1210;
  f.final_angle_ddeg = 1234 + index;
  f.tip = {0.1 * index, -0.25, 0.0125};
  f.identified_by = "kfpf";
  f.confidence = 0.875;
  f.time = 1'700'000'000'000'000'000 + index * 1'000'000'000LL;
  return f;
}

} // namespace fastrack::journal::testing
