// tools/calibrate: the guided state machine on recorded samples, and the session
// calibration behind `fastrack calibrate --session DIR --write` on a session written here.
#include <fastrack/calibrate/calibration_guide.hpp>
#include <fastrack/calibrate/session_calibration.hpp>
#include <fastrack/config/station.hpp>
#include <fastrack/protocol/gx2.hpp>
#include <fastrack/session/imu_log.hpp>

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace fastrack::calibrate {
namespace {

constexpr double kG = 9.8036;
constexpr double kRate = 100.0;

// A person turning a sensor with gain, bias and a little misalignment onto faces.
struct Sensor {
  Eigen::Vector3d gain{1.02, 0.985, 1.01};
  Eigen::Vector3d bias{0.12, -0.2, 0.08};
  Eigen::Matrix3d t;
  Eigen::Vector3d gyro_bias{0.003, -0.002, 0.004};
  std::mt19937_64 rng{9};
  std::normal_distribution<double> noise{0.0, 0.004};
  std::vector<ImuSample> samples;
  TimeNs now = 0;
  Sensor() { t << 1, 0.01, -0.006, -0.008, 1, 0.012, 0.005, -0.01, 1; }

  void emit(const Eigen::Vector3d& f, const Eigen::Vector3d& w) {
    ImuSample s;
    s.t = now;
    s.accel = gain.cwiseProduct(t * f) + bias + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    s.gyro = w + gyro_bias + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)) * 0.1;
    s.seq = samples.size();
    samples.push_back(s);
    now += from_seconds(1.0 / kRate);
  }
  void hold(const Eigen::Vector3d& down, double secs) {
    for (int i = 0; i < static_cast<int>(secs * kRate); ++i) {
      emit(kG * down.normalized(), Eigen::Vector3d::Zero());
    }
  }
  void turn(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double secs) {
    const int n = static_cast<int>(secs * kRate);
    for (int i = 0; i < n; ++i) {
      const double s = static_cast<double>(i) / n;
      const Eigen::Vector3d d = (from.normalized() * (1 - s) + to.normalized() * s).normalized();
      emit(kG * d + Eigen::Vector3d(0.6 * std::sin(9 * s), 0.4, 0), Eigen::Vector3d(1.2, 0.3, 0));
    }
  }
};

const std::vector<Eigen::Vector3d> kFaces{
    {0, 0, 1},  {0, 0, -1},  {1, 0, 0},       {-1, 0, 0},     {0, 1, 0},
    {0, -1, 0}, {1, 1, 0.5}, {-1, 0.6, -0.4}, {0.4, -1, 0.8}, {-0.5, -0.5, 1}};

Sensor recording(bool repeat_a_face) {
  Sensor s;
  Eigen::Vector3d prev = kFaces.front();
  for (std::size_t j = 0; j < kFaces.size(); ++j) {
    s.turn(prev, kFaces[j], 1.2);
    s.hold(kFaces[j], 2.6);
    prev = kFaces[j];
    if (repeat_a_face && j == 2) { // the person puts it back on face 1 by mistake
      s.turn(prev, kFaces[0], 1.2);
      s.hold(kFaces[0], 2.6);
      prev = kFaces[0];
    }
  }
  s.turn(prev, kFaces[0], 1.0);
  return s;
}

TEST(CalibrationGuide, PromptsFaceByFaceRefusesARepeatAndFinishes) {
  const Sensor s = recording(true);
  CalibrationGuideParams p;
  p.finder.rate_hz = kRate;
  p.finder.accel_noise = 0.03;
  p.faces = 9;
  CalibrationGuide guide(p);
  EXPECT_EQ(guide.start().text, "face 1 of 9: put the sensor on a new face");
  std::vector<GuideMessage> said;
  for (const auto& sample : s.samples) {
    if (auto m = guide.update(sample)) {
      said.push_back(*m);
    }
  }
  ASSERT_TRUE(guide.done());
  EXPECT_EQ(guide.captured().size(), 9u);
  int captured = 0;
  int same = 0;
  int hold = 0;
  for (const auto& m : said) {
    captured += m.prompt == GuidePrompt::Captured ? 1 : 0;
    same += m.prompt == GuidePrompt::SameFace ? 1 : 0;
    hold += m.prompt == GuidePrompt::HoldStill ? 1 : 0;
  }
  EXPECT_EQ(captured, 9);
  EXPECT_EQ(same, 1);
  EXPECT_GE(hold, 9);
  // "face 3 of 9: hold still" comes before "face 3 of 9: captured".
  bool hold3 = false;
  bool order_ok = false;
  for (const auto& m : said) {
    hold3 = hold3 || m.text == "face 3 of 9: hold still";
    if (m.text == "face 3 of 9: captured") {
      order_ok = hold3;
    }
  }
  EXPECT_TRUE(order_ok);
  EXPECT_NE(said.back().text.find("all 9 faces captured"), std::string::npos);

  // The captured faces calibrate the sensor; the nine-parameter model leaves less.
  const CalibrationReport r = calibrate_poses(guide.captured(), kG);
  ASSERT_TRUE(r.six_result.solved);
  ASSERT_TRUE(r.nine_result.solved);
  EXPECT_LT(r.nine_result.residuals.rms, r.six_result.residuals.rms);
  EXPECT_LT((r.gyro_bias - s.gyro_bias).norm(), 1e-3);
}

std::filesystem::path temp_dir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() /
             ("fastrack-calibrate-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

struct TempDir {
  std::filesystem::path path;
  explicit TempDir(const std::string& name)
      : path(temp_dir(name)) {}
  ~TempDir() { std::filesystem::remove_all(path); }
};

// Writes a session folder: station.toml, imu.log (0xCB packets as received), empty can.log.
void write_session(const std::filesystem::path& dir, const Sensor& s) {
  config::Station st;
  st.name = "calibration-bench";
  st.gravity = kG;
  {
    std::ofstream f(dir / "station.toml");
    f << config::format_station(st);
  }
  { std::ofstream can(dir / "can.log"); }
  session::ImuLogWriter log(dir / "imu.log");
  const TimeNs t0 = from_seconds(1700000000.0);
  for (const auto& sample : s.samples) {
    gx2::Gx2Sample g;
    for (std::size_t a = 0; a < 3; ++a) {
      g.accel_g[a] = static_cast<float>(sample.accel[a] / gx2::kMetresPerSecond2PerG);
      g.rate_rads[a] = static_cast<float>(sample.gyro[a]);
      g.mag_gauss[a] = 0.3F;
    }
    g.timer = static_cast<std::uint32_t>(static_cast<double>(sample.t) * 19660800.0 / 1e9);
    const auto packet = gx2::encode_cb(g);
    log.write(t0 + sample.t + 4'000'000, false, packet);
  }
  log.flush();
}

TEST(SessionCalibration, ReadsTheSessionAndUpdatesTheStationFile) {
  TempDir dir("library");
  const Sensor s = recording(false);
  write_session(dir.path, s);
  SessionCalibrationOptions options;
  options.gravity = kG;
  options.finder.rate_hz = kRate;
  options.finder.accel_noise = 0.05;
  options.wire_time_ns = gx2::wire_time_ns(43, 115200);
  const CalibrationReport r = calibrate_session(dir.path, options);
  EXPECT_EQ(r.samples, s.samples.size());
  ASSERT_EQ(r.poses.size(), kFaces.size());
  ASSERT_TRUE(r.six_result.solved);
  ASSERT_TRUE(r.nine_result.solved);
  EXPECT_LT(r.nine_result.residuals.rms, 0.5 * r.six_result.residuals.rms);
  std::ostringstream text;
  write_report(r, text);
  EXPECT_NE(text.str().find("nine-parameter residual"), std::string::npos);

  const auto file = dir.path / "station.toml";
  config::update_calibration_section(file, to_config(r, config::CalibrationConfig{}));
  const config::Station st = config::load_station(file);
  for (int a = 0; a < 3; ++a) {
    const auto i = static_cast<std::size_t>(a);
    EXPECT_NEAR(st.calibration.accel_bias[i], s.bias(a), 0.01) << a;
    EXPECT_NEAR(st.calibration.gyro_bias[i], s.gyro_bias(a), 1e-3) << a;
  }
}

TEST(SessionCalibration, TooFewPosesIsAClearErrorAndNoModel) {
  TempDir dir("few");
  Sensor s;
  s.hold(kFaces[0], 3.0);
  s.turn(kFaces[0], kFaces[1], 1.0);
  s.hold(kFaces[1], 3.0);
  write_session(dir.path, s);
  SessionCalibrationOptions options;
  options.gravity = kG;
  options.finder.rate_hz = kRate;
  const CalibrationReport r = calibrate_session(dir.path, options);
  EXPECT_FALSE(r.six_result.solved);
  ASSERT_TRUE(r.problem.has_value());
  EXPECT_NE(r.problem->find("found 2 stationary poses"), std::string::npos) << *r.problem;
}

} // namespace
} // namespace fastrack::calibrate
