// Physics of --ideal sessions: the IMU signals are the derivatives of the truth.
// Gyro = body rate of the truth orientation; accelerometer = specific force of the
// truth trajectory at the IMU's lever arm; strapdown integration of the IMU from
// the true state reproduces the true pose. The station has a lever arm and a
// non-identity mounting so both enter every check.
#include "sim_test_support.hpp"

#include <fastrack/config/station.hpp>
#include <fastrack/fusion/types.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <numbers>

namespace fastrack::sim::test {
namespace {

constexpr double kH = 0.01; // 100 Hz

Eigen::Vector3d rotation_vector(const Eigen::Quaterniond& d0) {
  Eigen::Quaterniond d = d0;
  if (d.w() < 0) {
    d.coeffs() = -d.coeffs();
  }
  const Eigen::AngleAxisd aa(d);
  return aa.angle() * aa.axis();
}

bool motor_row(const session::TruthRow& r) {
  return r.state == "fastening" || r.state == "freerun";
}

class IdealSession : public ::testing::Test {
protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    config::Station station =
        config::load_station(source_dir() / "config/stations/thesis_testbed.toml");
    const Eigen::Quaterniond m(Eigen::AngleAxisd(2.1, Eigen::Vector3d(1, -2, 0.5).normalized()));
    station.imu.mounting = {m.w(), m.x(), m.y(), m.z()};
    station.imu.lever_arm = {0.05, -0.03, 0.09};
    std::ofstream(dir_->path() / "station.toml") << config::format_station(station);
    std::ofstream(dir_->path() / "scenario.toml") << R"(
[[step]]
action = "fasten"
bolt = "B1"
[[step]]
action = "shake"
duration = 3.0
[[step]]
action = "spin"
turns = 1.0
[[step]]
action = "freerun"
bolt = "B2"
duration = 1.0
[[step]]
action = "fasten"
bolt = "B4"
[[step]]
action = "idle"
duration = 1.0
)";
    ASSERT_TRUE(simulate(dir_->path() / "scenario.toml", dir_->path() / "session", 9, true,
                         dir_->path() / "station.toml"));
    session_ = new LoadedSession(load_session(dir_->path() / "session"));
    // Read the mounting back from the session's own station file.
    const config::Station written = config::load_station(dir_->path() / "session/station.toml");
    const auto& q = written.imu.mounting;
    mounting_ = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized();
    lever_ = {written.imu.lever_arm[0], written.imu.lever_arm[1], written.imu.lever_arm[2]};
    gravity_ = written.gravity;
  }
  static void TearDownTestSuite() {
    delete session_;
    delete dir_;
  }

  static Eigen::Vector3d imu_point(std::size_t k) {
    const auto& r = session_->truth[k];
    return to_eigen(*r.position) + to_eigen(*r.orientation) * lever_;
  }

  static TempDir* dir_;
  static LoadedSession* session_;
  static Eigen::Quaterniond mounting_;
  static Eigen::Vector3d lever_;
  static double gravity_;
};

TempDir* IdealSession::dir_ = nullptr;
LoadedSession* IdealSession::session_ = nullptr;
Eigen::Quaterniond IdealSession::mounting_;
Eigen::Vector3d IdealSession::lever_;
double IdealSession::gravity_ = 9.8036;

TEST_F(IdealSession, GyroIsTheBodyRateOfTheTruthOrientation) {
  const auto& t = session_->truth;
  const auto& imu = session_->imu;
  ASSERT_EQ(t.size(), imu.size());
  double residual = 0;
  double signal = 0;
  double peak = 0;
  std::size_t n = 0;
  for (std::size_t k = 0; k + 1 < t.size(); ++k) {
    if (motor_row(t[k]) || motor_row(t[k + 1])) {
      continue;
    }
    // Finite difference of consecutive truth quaternions: the rate at the midpoint.
    const Eigen::Vector3d w_truth =
        rotation_vector(to_eigen(*t[k].orientation).conjugate() * to_eigen(*t[k + 1].orientation)) /
        kH;
    const Eigen::Vector3d w_imu = mounting_ * (0.5 * (imu[k].gyro + imu[k + 1].gyro));
    residual += (w_truth - w_imu).squaredNorm();
    signal += w_imu.squaredNorm();
    peak = std::max(peak, w_imu.norm());
    ++n;
  }
  const double ratio = std::sqrt(residual / signal);
  std::cout << "gyro: RMS residual " << std::sqrt(residual / static_cast<double>(n))
            << " rad/s, signal RMS " << std::sqrt(signal / static_cast<double>(n))
            << " rad/s (peak " << peak << "), ratio " << ratio * 100 << " %\n";
  EXPECT_LT(ratio, 0.01);
  EXPECT_GT(peak, 2.0); // the session turns the tool briskly
}

TEST_F(IdealSession, AccelerometerIsTheSpecificForceAtTheLeverArm) {
  const auto& t = session_->truth;
  const auto& imu = session_->imu;
  double residual = 0;
  double signal = 0;
  double dynamic = 0;
  std::size_t n = 0;
  const Eigen::Vector3d up(0, 0, gravity_);
  for (std::size_t k = 1; k + 1 < t.size(); ++k) {
    if (motor_row(t[k - 1]) || motor_row(t[k]) || motor_row(t[k + 1])) {
      continue;
    }
    const Eigen::Vector3d a =
        (imu_point(k + 1) - 2.0 * imu_point(k) + imu_point(k - 1)) / (kH * kH);
    const Eigen::Quaterniond q_imu = to_eigen(*t[k].orientation) * mounting_;
    const Eigen::Vector3d f_truth = q_imu.conjugate() * (a + up);
    residual += (f_truth - imu[k].accel).squaredNorm();
    signal += imu[k].accel.squaredNorm();
    dynamic = std::max(dynamic, a.norm());
    ++n;
  }
  const double ratio = std::sqrt(residual / signal);
  std::cout << "accel: RMS residual " << std::sqrt(residual / static_cast<double>(n))
            << " m/s², signal RMS " << std::sqrt(signal / static_cast<double>(n))
            << " m/s² (peak motion " << dynamic << " m/s²), ratio " << ratio * 100 << " %\n";
  EXPECT_LT(ratio, 0.01);
  EXPECT_GT(dynamic, 10.0); // the shake is in the window
}

/// Strapdown state of the IMU point.
struct Nav {
  Eigen::Quaterniond q; ///< IMU -> fixed
  Eigen::Vector3d v;
  Eigen::Vector3d p;
};

struct NavRate {
  Eigen::Vector4d dq;
  Eigen::Vector3d dv;
  Eigen::Vector3d dp;
};

NavRate rate_of(const Nav& s, const Eigen::Vector3d& w, const Eigen::Vector3d& f, double g) {
  const Eigen::Quaterniond dq = s.q * Eigen::Quaterniond(0, w.x(), w.y(), w.z());
  return {0.5 * dq.coeffs(), s.q * f - Eigen::Vector3d(0, 0, g), s.v};
}

Nav advance(const Nav& s, const NavRate& r, double h) {
  Nav out;
  out.q.coeffs() = s.q.coeffs() + h * r.dq;
  out.v = s.v + h * r.dv;
  out.p = s.p + h * r.dp;
  return out;
}

/// One RK4 step over [t_k, t_k+1]; the signals at the half step come from the cubic
/// through samples k-1..k+2.
Nav rk4(const Nav& s, const std::vector<SessionSample>& imu, std::size_t k, double g) {
  const auto mid = [&](Eigen::Vector3d SessionSample::*field) -> Eigen::Vector3d {
    return (-(imu[k - 1].*field) + 9.0 * (imu[k].*field) + 9.0 * (imu[k + 1].*field) -
            (imu[k + 2].*field)) /
           16.0;
  };
  const Eigen::Vector3d w_mid = mid(&SessionSample::gyro);
  const Eigen::Vector3d f_mid = mid(&SessionSample::accel);
  const NavRate k1 = rate_of(s, imu[k].gyro, imu[k].accel, g);
  const NavRate k2 = rate_of(advance(s, k1, kH / 2), w_mid, f_mid, g);
  const NavRate k3 = rate_of(advance(s, k2, kH / 2), w_mid, f_mid, g);
  const NavRate k4 = rate_of(advance(s, k3, kH), imu[k + 1].gyro, imu[k + 1].accel, g);
  NavRate sum;
  sum.dq = (k1.dq + 2 * k2.dq + 2 * k3.dq + k4.dq) / 6.0;
  sum.dv = (k1.dv + 2 * k2.dv + 2 * k3.dv + k4.dv) / 6.0;
  sum.dp = (k1.dp + 2 * k2.dp + 2 * k3.dp + k4.dp) / 6.0;
  Nav out = advance(s, sum, kH);
  out.q.normalize();
  return out;
}

TEST_F(IdealSession, StrapdownFromTheTrueStateReproducesTheTruePose) {
  const auto& t = session_->truth;
  const auto& imu = session_->imu;
  const std::size_t window = 200; // 2 s
  // Window starts every 0.25 s wherever the motor is off for the whole window: still
  // (moves inside the window), the last still sample before a move, and moving or
  // shaking samples (moving at the start).
  std::vector<std::size_t> starts;
  for (std::size_t k = 3; k + window + 3 < t.size(); ++k) {
    bool clean = true;
    for (std::size_t j = k - 3; j <= k + window + 3 && clean; ++j) {
      clean = !motor_row(t[j]);
    }
    if (!clean) {
      continue;
    }
    const bool still = t[k].state == "stationary" || t[k].state == "holder";
    const bool before_move =
        (t[k].state == "stationary" || t[k].state == "holder") && t[k + 1].state == "moving";
    const bool mid_motion = (t[k].state == "moving" || t[k].state == "shaking") &&
                            t[k - 3].state == t[k].state && t[k + 3].state == t[k].state &&
                            (imu_point(k + 1) - imu_point(k - 1)).norm() > 0.004;
    if ((still || before_move || mid_motion) && (starts.empty() || k > starts.back() + 25)) {
      starts.push_back(k);
    }
  }
  ASSERT_GE(starts.size(), 30U);
  double worst_p = 0;
  double worst_deg = 0;
  int moving_starts = 0;
  for (const std::size_t k0 : starts) {
    Nav s;
    s.q = to_eigen(*t[k0].orientation) * mounting_;
    s.p = imu_point(k0);
    // A still tool has no velocity; elsewhere a fourth-order central difference of
    // the truth gives it.
    const bool still = t[k0].state == "stationary" || t[k0].state == "holder";
    s.v.setZero();
    if (!still) {
      s.v = (-imu_point(k0 + 2) + 8.0 * imu_point(k0 + 1) - 8.0 * imu_point(k0 - 1) +
             imu_point(k0 - 2)) /
            (12.0 * kH);
    }
    const double v0 = s.v.norm();
    moving_starts += v0 > 0.05 ? 1 : 0;
    double max_p = 0;
    double max_deg = 0;
    for (std::size_t k = k0; k < k0 + window; ++k) {
      s = rk4(s, imu, k, gravity_);
      const Eigen::Quaterniond q_tool = s.q * mounting_.conjugate();
      const Eigen::Vector3d p_tool = s.p - q_tool * lever_;
      max_p = std::max(max_p, (p_tool - to_eigen(*t[k + 1].position)).norm());
      max_deg = std::max(max_deg, q_tool.angularDistance(to_eigen(*t[k + 1].orientation)) * 180.0 /
                                      std::numbers::pi);
    }
    if (max_p > 0.15e-3 || v0 > 0.5) {
      std::cout << "strapdown from t=" << (static_cast<double>(k0) * kH) << " s (" << t[k0].state
                << ", |v0| " << v0 << "): max position error " << max_p * 1e3 << " mm, orientation "
                << max_deg << "°\n";
    }
    worst_p = std::max(worst_p, max_p);
    worst_deg = std::max(worst_deg, max_deg);
  }
  std::cout << "strapdown over " << starts.size() << " windows of 2 s (" << moving_starts
            << " starting in motion): worst position error " << worst_p * 1e3
            << " mm, worst orientation error " << worst_deg << "°\n";
  EXPECT_LT(worst_p, 0.001);
  EXPECT_LT(worst_deg, 0.05);
  EXPECT_GE(moving_starts, 5);
}

} // namespace
} // namespace fastrack::sim::test
