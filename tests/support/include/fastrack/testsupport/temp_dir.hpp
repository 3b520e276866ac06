// A fresh folder per test under the system temp dir, removed with everything in it.
#pragma once

#include <filesystem>
#include <string>

namespace fastrack::testsupport {

class TempDir {
public:
  /// mkdtemp of "<tmp>/<prefix>-XXXXXX"; throws std::runtime_error.
  explicit TempDir(const std::string& prefix = "fastrack-test");
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

private:
  std::filesystem::path path_;
};

} // namespace fastrack::testsupport
