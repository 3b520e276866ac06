// A per-test temporary directory, removed at the end of the test even on failure.
#pragma once

#include <fastrack/testsupport/temp_dir.hpp>

#include <filesystem>
#include <fstream>
#include <string>

namespace fastrack::test {

/// The shared per-test folder (tests/support) with a one-call file writer.
class TempDir : public testsupport::TempDir {
public:
  TempDir()
      : testsupport::TempDir("fastrack-session") {}
  std::filesystem::path write(const std::string& name, const std::string& text) const {
    const std::filesystem::path p = path() / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
};

} // namespace fastrack::test
