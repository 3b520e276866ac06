// truth.csv (wire.md §4): reference data, one row per IMU sample. Header row exactly
//   t,px,py,pz,qw,qx,qy,qz,tipx,tipy,tipz,state,bolt,attempt,expect_enable
// Empty fields mean "not known"; p, q and tip are each all present or all empty.
#pragma once

#include <fastrack/core/time.hpp>
#include <fastrack/core/vec3.hpp>

#include <cstddef>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <string_view>

namespace fastrack::session {

inline constexpr std::string_view kTruthHeader =
    "t,px,py,pz,qw,qx,qy,qz,tipx,tipy,tipz,state,bolt,attempt,expect_enable";

struct TruthRow {
  TimeNs t = 0;                    ///< when the sample was taken, logs' clock
  std::optional<Vec3> position;    ///< tracked point, fixed frame, m
  std::optional<Quat> orientation; ///< tool -> fixed
  std::optional<Vec3> tip;         ///< m
  std::string state; ///< holder, moving, stationary, fastening, freerun, shaking, or empty
  std::string bolt;  ///< bolt id in contact, or empty
  std::optional<int> attempt;
  std::optional<bool> expect_enable;
};

/// True for the state names wire.md §4 allows (and the empty string).
bool is_truth_state(std::string_view state);

class TruthReader {
public:
  /// Opens the file and checks the header row; throws SessionError.
  explicit TruthReader(const std::filesystem::path& path);
  /// Next row; false at the end. A malformed row throws SessionError naming the line,
  /// the column (byte offset) and the field.
  bool next(TruthRow& row);
  std::size_t line() const { return line_; }
  const std::filesystem::path& path() const { return path_; }

private:
  std::filesystem::path path_;
  std::ifstream in_;
  std::string text_;
  std::size_t line_ = 0;
};

class TruthWriter {
public:
  /// Creates the file and writes the header row.
  explicit TruthWriter(const std::filesystem::path& path);
  /// p and tip with 6 decimals (1 µm), q with 9; throws SessionError on a state name
  /// wire.md does not allow or a field containing ',' or a newline.
  void write(const TruthRow& row);
  void flush();

private:
  std::filesystem::path path_;
  std::ofstream out_;
  std::string line_;
};

} // namespace fastrack::session
