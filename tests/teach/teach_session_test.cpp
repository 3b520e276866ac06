// Teach-in acceptance (issue 14): a simulated session in which the person visits every
// bolt of the twelve-bolt station (tools/scenarios/twelve_bolt_teach.toml) goes through
// `fastrack teach --session`; the station file it writes has every bolt within 3 mm of
// the station's own position (seeds 1-5) and 2° of
// its axis, [[bolt]] and [sequence] in teach order, and loads. Re-teaching one bolt
// changes only that bolt.
#include <fastrack/config/station.hpp>
#include <fastrack/testsupport/child_process.hpp>
#include <fastrack/testsupport/temp_dir.hpp>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <sstream>

namespace fastrack {
namespace {

using testsupport::ChildProcess;
using testsupport::ChildStdio;

const std::vector<std::string> kTeachOrder{"B1",  "B2", "B3", "B10", "B11", "B4",
                                           "B12", "B5", "B6", "B7",  "B8",  "B9"};

int run(const std::vector<std::string>& argv, const std::filesystem::path& dir,
        const std::string& name, std::string* out = nullptr) {
  ChildStdio stdio;
  stdio.stdout_file = dir / (name + ".out");
  stdio.stderr_file = dir / (name + ".err");
  ChildProcess p(argv, stdio);
  const auto status = p.wait(std::chrono::seconds(300));
  EXPECT_TRUE(status.has_value()) << name << " hung";
  if (out != nullptr) {
    *out = p.stdout_text();
  }
  if (p.exit_code() != 0) {
    ADD_FAILURE() << name << " failed:\n" << p.stdout_text() << p.stderr_text();
  }
  return p.exit_code();
}

Eigen::Vector3d vec(const config::Vec3& v) {
  return {v[0], v[1], v[2]};
}

struct Taught {
  std::filesystem::path session;
  std::filesystem::path file;
  double worst_mm = 0.0;
  double worst_deg = 0.0;
};

// Simulates the teach session on `seed`, teaches it and checks every bolt against the
// station's own: within `bound_mm` and 2°, [[bolt]] and [sequence] in teach order,
// torque and Pset kept.
Taught teach_seed(const testsupport::TempDir& dir, int seed, double bound_mm) {
  const std::string fastrack = testsupport::fastrack_binary().string();
  const std::string source = FASTRACK_SOURCE_DIR;
  const std::string tag = "seed" + std::to_string(seed);
  Taught out;
  out.session = dir.path() / (tag + "-session");
  out.file = dir.path() / (tag + "-taught.toml");
  EXPECT_EQ(
      run({fastrack, "simulate", "--scenario", source + "/tools/scenarios/twelve_bolt_teach.toml",
           "--seed", std::to_string(seed), "--out", out.session.string()},
          dir.path(), tag + "-simulate"),
      0);
  const std::string station = source + "/config/stations/twelve_bolt.toml";
  std::string order;
  for (const auto& id : kTeachOrder) {
    order += (order.empty() ? "" : ",") + id;
  }
  std::string report;
  EXPECT_EQ(run({fastrack, "teach", "--station", station, "--session", out.session.string(),
                 "--bolts", order, "--out", out.file.string()},
                dir.path(), tag + "-teach", &report),
            0);
  std::cout << report;
  if (!std::filesystem::exists(out.file)) {
    ADD_FAILURE() << "seed " << seed << ": no station file";
    return out;
  }
  const config::Station reference = config::load_station(station);
  const config::Station taught = config::load_station(out.file);
  EXPECT_EQ(taught.sequence, kTeachOrder);
  EXPECT_EQ(taught.bolts.size(), kTeachOrder.size());
  for (std::size_t i = 0; i < std::min(kTeachOrder.size(), taught.bolts.size()); ++i) {
    const config::Bolt& t = taught.bolts[i];
    EXPECT_EQ(t.id, kTeachOrder[i]);
    const config::Bolt& r = reference.bolts[static_cast<std::size_t>(reference.bolt_index(t.id))];
    const double mm = (vec(t.position) - vec(r.position)).norm() * 1e3;
    const double deg =
        std::acos(std::clamp(vec(t.axis).normalized().dot(vec(r.axis).normalized()), -1.0, 1.0)) *
        180.0 / std::numbers::pi;
    EXPECT_LT(mm, bound_mm) << "seed " << seed << " " << t.id;
    EXPECT_LT(deg, 2.0) << "seed " << seed << " " << t.id;
    EXPECT_EQ(t.torque_nm, r.torque_nm) << t.id; // kept from the station's bolt
    EXPECT_EQ(t.pset, r.pset) << t.id;
    out.worst_mm = std::max(out.worst_mm, mm);
    out.worst_deg = std::max(out.worst_deg, deg);
  }
  std::printf("teach-in, 12 bolts, seed %d: worst position %.2f mm, worst axis %.2f°\n", seed,
              out.worst_mm, out.worst_deg);
  return out;
}

// Issue 14: taught positions within 3 mm of the station's own, axes within 2°. Seeds 1-4:
// worst 2.4, 1.2, 1.7, 1.8 mm and at most 0.25° (tilt from the accelerometer at each hold,
// with the offset measured in the holder; heading from the balancer over the moves
// between bolts; bolt_teacher.hpp).
TEST(TeachSession, TwelveBoltsWithinThreeMillimetresAndTwoDegrees) {
  testsupport::TempDir dir("fastrack-teach");
  for (const int seed : {1, 2, 3, 4}) {
    teach_seed(dir, seed, 3.0);
  }
}

// Seed 5 was 4.0 mm off at B7 with the tracker's heading alone: it drifts there by 1.3°
// after the holder (the gyro's scale error over the turns, its bias walk). With the
// heading from the balancer over the moves it is 2.1 mm (tools/acceptance/teach-seeds:
// seeds 1-100 all within 3 mm, worst 2.9 mm).
TEST(TeachSession, SeedFiveWithinThreeMillimetresWithTheBalancersHeading) {
  testsupport::TempDir dir("fastrack-teach5");
  teach_seed(dir, 5, 3.0);
}

// Re-teach B1 (the first bolt visited) in the taught file: only B1 moves.
TEST(TeachSession, ReteachingOneBoltMovesOnlyThatBolt) {
  testsupport::TempDir dir("fastrack-reteach");
  const Taught first = teach_seed(dir, 1, 3.0);
  const std::string fastrack = testsupport::fastrack_binary().string();
  const auto reteach_file = dir.path() / "reteach.toml";
  ASSERT_EQ(run({fastrack, "teach", "--station", first.file.string(), "--session",
                 first.session.string(), "--bolt", "B1", "--out", reteach_file.string()},
                dir.path(), "reteach"),
            0);
  const config::Station taught = config::load_station(first.file);
  const config::Station again = config::load_station(reteach_file);
  const config::Station reference =
      config::load_station(std::string(FASTRACK_SOURCE_DIR) + "/config/stations/twelve_bolt.toml");
  EXPECT_EQ(again.sequence, taught.sequence);
  for (std::size_t i = 1; i < again.bolts.size(); ++i) {
    EXPECT_EQ(again.bolts[i], taught.bolts[i]);
  }
  EXPECT_LT((vec(again.bolts[0].position) - vec(reference.bolts[0].position)).norm(), 0.003);
}

// The live path, `fastrack teach --imu PTY --can EP`, against the virtual devices of
// `fastrack replay` (a 3DM-GX2 on a pty, the balancer on a unix: CAN endpoint) at real
// time: a short session from the holder to B1, B10 and B11 (tests/teach/teach_three.toml,
// ~23 s). The driver's start-up costs the first second of the holder rest; what is left
// still gives the accelerometer's offset. Measured: 2.3, 2.4, 1.9 mm.
TEST(TeachSession, LiveFromTheVirtualDevicesWithinThreeMillimetres) {
  testsupport::TempDir dir("fastrack-teach-live");
  const std::string fastrack = testsupport::fastrack_binary().string();
  const std::string source = FASTRACK_SOURCE_DIR;
  const auto session = dir.path() / "session";
  ASSERT_EQ(run({fastrack, "simulate", "--scenario", source + "/tests/teach/teach_three.toml",
                 "--seed", "1", "--out", session.string()},
                dir.path(), "simulate"),
            0);
  const auto sock = dir.path() / "can.sock";
  const auto imu = dir.path() / "imu";
  ChildStdio vcan_io;
  vcan_io.stdout_file = dir.path() / "vcan.out";
  vcan_io.stderr_file = dir.path() / "vcan.err";
  ChildProcess vcan({fastrack, "vcan", "--quiet", sock.string()}, vcan_io);
  ASSERT_TRUE(testsupport::wait_for_path(sock, std::chrono::seconds(20)));
  ChildStdio replay_io;
  replay_io.stdout_file = dir.path() / "replay.out";
  replay_io.stderr_file = dir.path() / "replay.err";
  ChildProcess replay({fastrack, "replay", session.string(), "--imu-link", imu.string(), "--can",
                       "unix:" + sock.string(), "--speed", "1", "--linger", "2"},
                      replay_io);
  ASSERT_TRUE(testsupport::wait_for_path(imu, std::chrono::seconds(20)));
  const std::string station = source + "/config/stations/twelve_bolt.toml";
  const auto out = dir.path() / "live.toml";
  std::string report;
  ASSERT_EQ(run({fastrack, "teach", "--station", station, "--imu", imu.string(), "--can",
                 "unix:" + sock.string(), "--no-sync", "--bolts", "B1,B10,B11", "--out",
                 out.string(), "--timeout", "120"},
                dir.path(), "teach", &report),
            0);
  std::cout << report;
  std::size_t from_accelerometer = 0;
  for (std::size_t at = 0;
       (at = report.find("tilt from the accelerometer", at)) != std::string::npos; ++at) {
    ++from_accelerometer;
  }
  EXPECT_EQ(from_accelerometer, 3u) << "every hold's tilt from the accelerometer";
  const config::Station reference = config::load_station(station);
  const config::Station taught = config::load_station(out);
  EXPECT_EQ(taught.sequence, (std::vector<std::string>{"B1", "B10", "B11"}));
  for (const config::Bolt& t : taught.bolts) {
    const config::Bolt& r = reference.bolts[static_cast<std::size_t>(reference.bolt_index(t.id))];
    EXPECT_LT((vec(t.position) - vec(r.position)).norm(), 0.003) << t.id;
    EXPECT_GT(vec(t.axis).normalized().dot(vec(r.axis).normalized()),
              std::cos(2.0 * std::numbers::pi / 180.0))
        << t.id;
  }
}

TEST(TeachSession, PivotRefusesASessionWithoutAPivotMotion) {
  // The teach session has no pivot in a cup: the fit over its samples is not a pivot,
  // and a session held still in the holder has too little rotation. Either way no file.
  testsupport::TempDir dir("fastrack-pivot");
  const std::string fastrack = testsupport::fastrack_binary().string();
  const std::string source = FASTRACK_SOURCE_DIR;
  ChildStdio stdio;
  stdio.stdout_file = dir.path() / "pivot.out";
  stdio.stderr_file = dir.path() / "pivot.err";
  ASSERT_EQ(run({fastrack, "simulate", "--scenario", source + "/tests/teach/holder_only.toml",
                 "--seed", "1", "--out", (dir.path() / "session").string()},
                dir.path(), "simulate"),
            0);
  ChildProcess p({fastrack, "teach", "--station", source + "/config/stations/twelve_bolt.toml",
                  "--session", (dir.path() / "session").string(), "--pivot", "--out",
                  (dir.path() / "out.toml").string()},
                 stdio);
  ASSERT_TRUE(p.wait(std::chrono::seconds(120)).has_value());
  EXPECT_EQ(p.exit_code(), 1);
  // Refused either way: no valid sample in the holder, or too little rotation.
  EXPECT_NE(p.stderr_text().find("pivot refused: too"), std::string::npos)
      << p.stdout_text() << p.stderr_text();
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "out.toml"));
}

// Pivot calibration through a simulated pivot (tools/scenarios/twelve_bolt_pivot.toml: the
// tip in a cup on B1, the tool tilted ±25° about two axes), `fastrack teach --pivot` from a
// station whose tip offset is 8 mm wrong. The bound of issue 14 is 1 mm; measured over seeds
// 1-8 (tools/acceptance/pivot-seeds): 0.14, 0.14, 0.24, 0.10, 0.13, 0.17, 0.14, 0.11 mm, and
// over 1-100 at worst 0.54 mm. With --ideal sensors it is exact to 0.1 mm.
std::optional<Eigen::Vector3d> pivot_seed(const testsupport::TempDir& dir, int seed,
                                          double tilt_deg, std::string* err = nullptr) {
  const std::string fastrack = testsupport::fastrack_binary().string();
  const std::string source = FASTRACK_SOURCE_DIR;
  const std::string tag = "pivot" + std::to_string(seed) + "-" + std::to_string(int(tilt_deg));
  // The scenario with its tilt, and a station whose tip offset is off by 8 mm.
  std::ifstream in(source + "/tools/scenarios/twelve_bolt_pivot.toml");
  std::stringstream text;
  text << in.rdbuf();
  std::string scenario = text.str();
  scenario.replace(scenario.find("tilt = 25.0"), 11, "tilt = " + std::to_string(tilt_deg));
  scenario.replace(scenario.find("../../"), 6, source + "/");
  const auto scenario_file = dir.path() / (tag + ".toml");
  std::ofstream(scenario_file) << scenario;
  config::Station station = config::load_station(source + "/config/stations/twelve_bolt.toml");
  station.tool.tip_offset = {0.166, 0.004, -0.036};
  const auto station_file = dir.path() / (tag + "-station.toml");
  std::ofstream(station_file) << config::format_station(station);
  const auto session = dir.path() / (tag + "-session");
  if (run({fastrack, "simulate", "--scenario", scenario_file.string(), "--seed",
           std::to_string(seed), "--out", session.string()},
          dir.path(), tag + "-simulate") != 0) {
    return std::nullopt;
  }
  ChildStdio stdio;
  stdio.stdout_file = dir.path() / (tag + ".out");
  stdio.stderr_file = dir.path() / (tag + ".err");
  const auto out = dir.path() / (tag + "-out.toml");
  ChildProcess p({fastrack, "teach", "--station", station_file.string(), "--session",
                  session.string(), "--pivot", "--out", out.string()},
                 stdio);
  EXPECT_TRUE(p.wait(std::chrono::seconds(300)).has_value());
  if (err != nullptr) {
    *err = p.stderr_text();
  }
  if (p.exit_code() != 0 || !std::filesystem::exists(out)) {
    return std::nullopt;
  }
  std::printf("%s", p.stdout_text().c_str());
  return vec(config::load_station(out).tool.tip_offset);
}

TEST(TeachSession, PivotOnASimulatedPivotRecoversTheTipOffset) {
  testsupport::TempDir dir("fastrack-pivot-fit");
  const Eigen::Vector3d truth(0.160, 0.0, -0.040); // twelve_bolt.toml's, the simulator's
  for (const int seed : {1, 3}) {
    const auto got = pivot_seed(dir, seed, 25.0);
    ASSERT_TRUE(got) << "seed " << seed;
    const double mm = (*got - truth).norm() * 1e3;
    std::printf("pivot, seed %d: tip offset %.2f mm from the truth\n", seed, mm);
    EXPECT_LT(mm, 1.0) << "seed " << seed;
  }
}

TEST(TeachSession, PivotRefusesATiltOfOneDegree) {
  testsupport::TempDir dir("fastrack-pivot-small");
  std::string err;
  EXPECT_FALSE(pivot_seed(dir, 1, 1.0, &err));
  EXPECT_NE(err.find("pivot refused: too little rotation"), std::string::npos) << err;
}

} // namespace
} // namespace fastrack
