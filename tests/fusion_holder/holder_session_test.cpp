// The tool in its holder on a simulated two-cycle session (fastrack simulate
// --cycles 2 on the thesis testbed): each tracker reports in_holder while the
// tool rests in the holder (truth.csv's state "holder"), not during the cycles,
// seated within its stationary time plus the debounce and taken out promptly,
// and the seat re-anchors the orientation.
#include <fastrack/config/station.hpp>
#include <fastrack/config/station_model.hpp>
#include <fastrack/fusion/tracker.hpp>
#include <fastrack/protocol/gx2.hpp>
#include <fastrack/session/session_reader.hpp>
#include <fastrack/session/station_geometry.hpp>
#include <fastrack/session/truth_csv.hpp>
#include <fastrack/testsupport/child_process.hpp>
#include <fastrack/testsupport/temp_dir.hpp>

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

namespace fastrack {
namespace {

namespace fs = std::filesystem;

/// [begin, end) in s on the session clock, from the first row to the first row after.
struct Interval {
  double begin = 0.0;
  double end = 0.0;
};

struct Timeline {
  std::vector<Interval> truth;  ///< rows whose truth state is "holder"
  std::vector<Interval> seated; ///< samples the tracker reported in_holder
  /// Orientation error (deg) at the last seated sample of each seated interval.
  std::vector<double> error_at_leave_deg;
  double t_begin = 0.0; ///< the first IMU sample, s
  double t_end = 0.0;
};

void extend(std::vector<Interval>& list, bool on, bool& was_on, double t) {
  if (on && !was_on) {
    list.push_back({t, t});
  }
  if (!on && was_on) {
    list.back().end = t;
  }
  was_on = on;
}

double angle_deg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  const double w = std::abs((a * b.conjugate()).normalized().w());
  return 2.0 * std::acos(std::min(1.0, w)) * 180.0 / std::numbers::pi;
}

Timeline run_tracker(const fs::path& dir, const std::string& name,
                     fusion::InitMode mode = fusion::InitMode::Holder) {
  const session::SessionFiles files = session::locate(dir);
  const config::Station station = config::load_station(files.station);
  const fusion::StationModel model = config::to_station_model(station);
  auto tracker = fusion::make_tracker(name, model, fusion::TrackerOptions{});
  fusion::TrackerInit init;
  init.mode = mode; // Holder: the station's default where it has one
  tracker->reset(init);

  session::SessionImuOptions imu_options;
  imu_options.wire_time = gx2::wire_time_ns(station.imu.packet == "C2" ? 31 : 43, station.imu.baud);
  session::SessionImuStream imu(files.imu_log, imu_options);
  session::SessionPositionStream balancer(files.can_log, session::balancer_geometry(station));
  session::TruthReader truth(*files.truth_csv);

  Timeline out;
  bool truth_on = false;
  bool seated_on = false;
  Eigen::Quaterniond last_q = Eigen::Quaterniond::Identity();
  Eigen::Quaterniond last_truth = Eigen::Quaterniond::Identity();
  ImuSample sample;
  PositionSample position;
  session::TruthRow row;
  std::vector<fusion::BoltEvent> events;
  bool have_position = balancer.next(position);
  while (imu.next(sample) && truth.next(row)) {
    while (have_position && position.t <= sample.t) {
      if (position.valid) {
        tracker->update_position(position);
      }
      have_position = balancer.next(position);
    }
    tracker->update_imu(sample);
    tracker->take_events(events);
    const TrackState& s = tracker->state();
    const double t = seconds(sample.t);
    extend(out.truth, row.state == "holder", truth_on, t);
    if (seated_on && !s.in_holder) {
      out.error_at_leave_deg.push_back(angle_deg(last_q, last_truth));
    }
    extend(out.seated, s.in_holder, seated_on, t);
    last_q = to_eigen(s.orientation);
    if (row.orientation) {
      last_truth = to_eigen(*row.orientation);
    }
    if (out.t_end == 0.0) {
      out.t_begin = t;
    }
    out.t_end = t;
  }
  if (truth_on) {
    out.truth.back().end = out.t_end;
  }
  if (seated_on) {
    out.seated.back().end = out.t_end;
    out.error_at_leave_deg.push_back(angle_deg(last_q, last_truth));
  }
  return out;
}

std::string describe(const std::vector<Interval>& list, double t0) {
  std::ostringstream s;
  for (const auto& i : list) {
    s << " [" << i.begin - t0 << ", " << i.end - t0 << ")";
  }
  return s.str();
}

class HolderSession : public ::testing::Test {
protected:
  static void SetUpTestSuite() {
    dir_ = new testsupport::TempDir("fastrack-holder");
    const fs::path scenario = fs::path(FASTRACK_SOURCE_DIR) / "tools/scenarios/thesis_testbed.toml";
    testsupport::ChildStdio stdio;
    stdio.stdout_file = *dir_ / "simulate.out";
    stdio.stderr_file = *dir_ / "simulate.err";
    testsupport::ChildProcess sim({testsupport::fastrack_binary().string(), "simulate",
                                   "--scenario", scenario.string(), "--cycles", "2", "--seed", "3",
                                   "--out", (*dir_ / "session").string()},
                                  stdio);
    const auto status = sim.wait(std::chrono::minutes(2));
    ASSERT_TRUE(status.has_value()) << "fastrack simulate did not finish";
    ASSERT_EQ(sim.exit_code(), 0) << sim.stderr_text();
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static fs::path session() { return dir_->path() / "session"; }

  /// Seated within the tracker's still time + the debounce of the tool coming to rest
  /// in the holder; out within a few samples of the lift; never otherwise.
  static void check(const std::string& tracker, double max_seat_delay_s) {
    const Timeline tl = run_tracker(session(), tracker);
    const double t0 = tl.truth.empty() ? 0.0 : tl.truth.front().begin;
    const std::string both =
        "truth:" + describe(tl.truth, t0) + "\n" + tracker + ":" + describe(tl.seated, t0);
    // Two cycles: in the holder at the start, between the cycles and at the end.
    ASSERT_EQ(tl.truth.size(), 3U) << both;
    ASSERT_EQ(tl.seated.size(), tl.truth.size()) << both;
    for (std::size_t i = 0; i < tl.truth.size(); ++i) {
      const Interval& want = tl.truth[i];
      const Interval& got = tl.seated[i];
      EXPECT_GE(got.begin, want.begin) << "interval " << i << "\n" << both;
      EXPECT_LE(got.begin, want.begin + max_seat_delay_s) << "interval " << i << "\n" << both;
      if (i + 1 < tl.truth.size()) {
        // Taken out: the cycle starts at once (a few 10 ms samples of lift).
        EXPECT_GE(got.end, want.end - 0.02) << "interval " << i << "\n" << both;
        EXPECT_LE(got.end, want.end + 0.25) << "interval " << i << "\n" << both;
      } else {
        EXPECT_DOUBLE_EQ(got.end, tl.t_end) << both;
      }
    }
    // Re-anchored: when the tool leaves the holder (and at the end) the orientation is
    // the seat's, whatever the cycle left (Rule 4-3, (4-30)).
    ASSERT_EQ(tl.error_at_leave_deg.size(), tl.seated.size());
    for (std::size_t i = 1; i < tl.error_at_leave_deg.size(); ++i) {
      EXPECT_LT(tl.error_at_leave_deg[i], 1.0) << tracker << " leaving seat " << i;
    }
  }

  static testsupport::TempDir* dir_;
};

testsupport::TempDir* HolderSession::dir_ = nullptr;

// kfpf: Rule 6-4 still time 1 s, then 0.3 s of debounce.
TEST_F(HolderSession, KfPfReportsTheHolderBetweenAndAroundTheCycles) {
  check("kfpf", 1.8);
}

TEST_F(HolderSession, KfFuzzyReportsTheHolderBetweenAndAroundTheCycles) {
  check("kf-fuzzy", 1.8);
}

// ekf: the watch's own Rule 4-1 detector (a 1 s window), not fed during the EKF's rest second.
TEST_F(HolderSession, EkfReportsTheHolderBetweenAndAroundTheCycles) {
  check("ekf", 2.5);
}

// BROAD's stations have no holder: in_holder stays false all through a real session.
TEST(HolderBroad, AStationWithoutAHolderNeverReportsIt) {
  const fs::path dir =
      fs::path(FASTRACK_SHARED_DIR) / "data" / "broad" / "15_undisturbed_fast_translation_A";
  ASSERT_FALSE(config::to_station_model(config::load_station(dir / "station.toml")).holder);
  const Timeline tl = run_tracker(dir, "kfpf", fusion::InitMode::Unknown);
  EXPECT_TRUE(tl.truth.empty());
  EXPECT_TRUE(tl.seated.empty()) << describe(tl.seated, 0.0);
  EXPECT_GT(tl.t_end - tl.t_begin, 100.0); // the whole session was fed
}

} // namespace
} // namespace fastrack
