#include <fastrack/fusion/calibration/imu_correction.hpp>
#include <fastrack/fusion/types.hpp>

#include <cmath>

namespace fastrack::fusion {

bool ImuCorrection::is_identity() const {
  return accel_gain == Eigen::Vector3d::Ones() && accel_bias.isZero(0.0) &&
         accel_misalignment == Eigen::Matrix3d::Identity() &&
         gyro_gain == Eigen::Vector3d::Ones() && gyro_bias.isZero(0.0);
}

Eigen::Vector3d ImuCorrection::accel(const Eigen::Vector3d& raw) const {
  return accel_misalignment * (raw - accel_bias).cwiseQuotient(accel_gain);
}

Eigen::Vector3d ImuCorrection::gyro(const Eigen::Vector3d& raw) const {
  Eigen::Vector3d out = (raw - gyro_bias).cwiseQuotient(gyro_gain);
  for (Eigen::Index a = 0; a < 3; ++a) {
    if (gyro_range > 0.0 && std::abs(raw[a]) >= gyro_range) {
      out[a] = raw[a];
    }
  }
  return out;
}

ImuSample ImuCorrection::apply(const ImuSample& raw) const {
  ImuSample out = raw;
  out.accel = to_vec3(accel(to_eigen(raw.accel)));
  out.gyro = to_vec3(gyro(to_eigen(raw.gyro)));
  return out;
}

} // namespace fastrack::fusion
