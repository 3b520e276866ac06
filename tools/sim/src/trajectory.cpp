#include <fastrack/sim/trajectory.hpp>

#include <algorithm>
#include <stdexcept>

namespace fastrack::sim {

void Trajectory::append(std::unique_ptr<MotionSegment> motion, SegmentLabel label) {
  const double start = duration();
  pieces_.push_back(TrajectoryPiece{start, std::move(motion), std::move(label)});
}

std::size_t Trajectory::find(double t) const {
  if (pieces_.empty()) {
    throw std::logic_error("empty trajectory");
  }
  const auto it = std::upper_bound(pieces_.begin(), pieces_.end(), t,
                                   [](double v, const TrajectoryPiece& p) { return v < p.start; });
  if (it == pieces_.begin()) {
    return 0;
  }
  return static_cast<std::size_t>(it - pieces_.begin()) - 1;
}

ToolMotion Trajectory::last() const {
  if (pieces_.empty()) {
    return ToolMotion{};
  }
  return pieces_.back().motion->end();
}

const TrajectoryPiece& TrajectoryCursor::seek(double t) {
  const auto& pieces = trajectory_->pieces();
  if (pieces.empty()) {
    throw std::logic_error("empty trajectory");
  }
  while (index_ + 1 < pieces.size() && t >= pieces[index_ + 1].start) {
    ++index_;
  }
  return pieces[index_];
}

ToolMotion TrajectoryCursor::at(double t) {
  const TrajectoryPiece& piece = seek(t);
  return piece.motion->at(t - piece.start);
}

} // namespace fastrack::sim
