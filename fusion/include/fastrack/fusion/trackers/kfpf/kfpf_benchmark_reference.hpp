// The KF-PF written the straightforward way, for the benchmark only: each
// particle is an object with its own 9-state position KF (6-6) and its own 9×9
// covariance, propagated and updated with full matrices. It computes what
// KfPf computes (same likelihood, same resampling) and shows what the shared
// Riccati recursion and the structure-of-arrays layout save.
#pragma once

#include <fastrack/fusion/station_model.hpp>
#include <fastrack/fusion/trackers/kfpf/kfpf_params.hpp>
#include <fastrack/fusion/trackers/kfpf/kfpf_random.hpp>
#include <fastrack/fusion/types.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <vector>

namespace fastrack::fusion {

class KfPfBenchmarkReference {
public:
  KfPfBenchmarkReference(const StationModel& station, const KfPfParams& params,
                         std::uint64_t seed = 1);

  /// Starts every particle at `orientation` (tight Gaussian) and `position`, gyro bias `bias`.
  void reset(const Eigen::Quaterniond& orientation, const Eigen::Vector3d& position,
             const Eigen::Vector3d& bias);
  void update_imu(const ImuSample& sample);
  void update_position(const PositionSample& sample);
  Eigen::Quaterniond orientation() const;

private:
  using Vec9 = Eigen::Matrix<double, 9, 1>;
  using Mat9 = Eigen::Matrix<double, 9, 9>;
  struct Particle {
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
    Vec9 x = Vec9::Zero(); ///< [Px Vx Ax Py Vy Ay Pz Vz Az]
    Mat9 cov = Mat9::Identity();
    double innovation = 0.0;
  };
  void predict(Particle& p, double dt) const;
  void resample();

  StationModel station_;
  KfPfParams params_;
  ParticleRandom random_;
  std::vector<Particle> particles_;
  std::vector<Particle> scratch_;
  std::vector<double> weights_;
  Eigen::Vector3d bias_{0, 0, 0};
  TimeNs t_imu_ = 0;
  TimeNs t_kf_ = 0;
  bool started_ = false;
  double window_elapsed_s_ = 0.0;
  double noise_elapsed_s_ = 0.0;
  std::size_t best_ = 0;
};

} // namespace fastrack::fusion
