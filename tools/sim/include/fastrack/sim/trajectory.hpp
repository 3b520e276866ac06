// The whole session's motion: consecutive segments, each labelled with what the
// operator is doing (the truth.csv columns) and which sensor-level activity
// (rundown or free-run vibration) rides on it.
#pragma once

#include <fastrack/sim/motion_segment.hpp>

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace fastrack::sim {

/// The tool's motor, which shakes the sensors but not the truth pose.
enum class MotorActivity { Off, Rundown, FreeRun };

struct SegmentLabel {
  std::string state; ///< wire.md §4: holder, moving, stationary, fastening, freerun, shaking
  std::string bolt;  ///< bolt id in contact, or empty
  std::optional<int> attempt;
  std::optional<bool> expect_enable;
  MotorActivity motor = MotorActivity::Off;
};

struct TrajectoryPiece {
  double start = 0.0; ///< s from session start
  std::unique_ptr<MotionSegment> motion;
  SegmentLabel label;
  double end() const { return start + motion->duration(); }
};

class Trajectory {
public:
  /// Appends a segment starting where the previous one ended.
  void append(std::unique_ptr<MotionSegment> motion, SegmentLabel label);
  double duration() const { return pieces_.empty() ? 0.0 : pieces_.back().end(); }
  const std::vector<TrajectoryPiece>& pieces() const { return pieces_; }
  /// Index of the piece holding time t (the last one for t past the end).
  std::size_t find(double t) const;
  /// Last state (end of the last segment), identity at the origin when empty.
  ToolMotion last() const;

private:
  std::vector<TrajectoryPiece> pieces_;
};

/// Walks a trajectory forward in time without searching from the start.
class TrajectoryCursor {
public:
  explicit TrajectoryCursor(const Trajectory& trajectory)
      : trajectory_(&trajectory) {}
  /// The piece holding t; t must not decrease between calls.
  const TrajectoryPiece& seek(double t);
  ToolMotion at(double t);

private:
  const Trajectory* trajectory_;
  std::size_t index_ = 0;
};

} // namespace fastrack::sim
