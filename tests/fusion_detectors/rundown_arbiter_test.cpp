// Which rundowns identify a bolt (fusion/rundown_arbiter.hpp): the controller's
// RUNNING where it reports it, else the IMU, and never two for one rundown.
#include <fastrack/fusion/detectors/rundown_arbiter.hpp>

#include <gtest/gtest.h>

#include <random>

namespace fastrack::fusion {
namespace {

/// The tool held still on a bolt; vibration (white, 5 m/s² RMS) when the motor runs.
class Station {
public:
  /// Runs `seconds` of samples at 100 Hz; returns the onsets seen.
  int run(double seconds_, bool vibrating) {
    int onsets = 0;
    const int n = static_cast<int>(seconds_ * 100.0 + 0.5);
    for (int k = 0; k < n; ++k) {
      t += 10'000'000;
      arbiter.update_position(t, Eigen::Vector3d(0.1, -0.3, 0.2));
      Eigen::Vector3d f(0.0, 0.0, 9.81);
      if (vibrating) {
        f += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
      }
      arbiter.update_imu(t, f, Eigen::Vector3d::Zero());
      onsets += arbiter.onset() ? 1 : 0;
    }
    return onsets;
  }
  void tool(ToolRunKind kind, BoltIndex bolt = kNoBolt) {
    ToolRunEvent e;
    e.t = t;
    e.kind = kind;
    e.bolt = bolt;
    arbiter.update_tool(e);
  }
  RundownArbiter arbiter;
  TimeNs t = 0;
  std::mt19937_64 rng{5};
  std::normal_distribution<double> noise{0.0, 5.0 / 1.732};
};

TEST(RundownArbiter, TheControllersRunningDefinesTheRundown) {
  Station s;
  s.tool(ToolRunKind::LinkUp);
  s.run(1.0, false);
  s.tool(ToolRunKind::Enabled, 4);
  s.tool(ToolRunKind::Running, 4);
  EXPECT_EQ(s.run(2.0, true), 1);
  EXPECT_EQ(s.arbiter.onset_source(), RundownSource::Tool);
  EXPECT_EQ(s.arbiter.enabled_bolt(), 4);
  EXPECT_TRUE(s.arbiter.active());
  s.tool(ToolRunKind::Result, 4);
  EXPECT_EQ(s.run(1.0, false), 0);
  EXPECT_TRUE(s.arbiter.controller_decides());
  // From now on the IMU's signature alone starts nothing.
  EXPECT_EQ(s.run(2.0, true), 0);
}

TEST(RundownArbiter, RunningDuringTheImusRundownIsTheSameRundown) {
  Station s;
  s.tool(ToolRunKind::LinkUp);
  s.run(1.0, false);
  EXPECT_EQ(s.run(0.5, true), 1); // the IMU first (RUNNING is polled)
  s.tool(ToolRunKind::Running);
  EXPECT_EQ(s.run(1.0, true), 0);
  s.tool(ToolRunKind::Result);
  EXPECT_EQ(s.run(1.0, false), 0);
}

TEST(RundownArbiter, AControllerWithoutRunningLeavesItToTheImuAndItsResultClosesIt) {
  Station s;
  s.tool(ToolRunKind::LinkUp);
  s.run(1.0, false);
  // A rundown with a pause longer than the IMU bridges: still one, its result closes it.
  EXPECT_EQ(s.run(1.0, true), 1);
  s.run(0.6, false);
  EXPECT_EQ(s.run(1.0, true), 0);
  s.run(0.2, false);
  s.tool(ToolRunKind::Result);
  EXPECT_EQ(s.run(1.0, false), 0);
  // The next rundown is a new one.
  EXPECT_EQ(s.run(1.0, true), 1);
  s.tool(ToolRunKind::Result);
  // A result with no rundown seen: the IMU missed it; identified at the result.
  s.run(3.0, false);
  s.tool(ToolRunKind::Result);
  EXPECT_EQ(s.run(0.1, false), 1);
  EXPECT_EQ(s.arbiter.onset_source(), RundownSource::Tool);
}

TEST(RundownArbiter, WithoutAControllerTheImuDecides) {
  Station s;
  s.run(1.0, false);
  EXPECT_EQ(s.run(1.0, true), 1);
  EXPECT_EQ(s.arbiter.onset_source(), RundownSource::Imu);
  s.run(1.0, false);
  EXPECT_EQ(s.run(1.0, true), 1);
}

} // namespace
} // namespace fastrack::fusion
