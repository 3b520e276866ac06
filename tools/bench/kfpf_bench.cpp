// ns per IMU sample of the KF-PF (architecture.md, "Performance shape"):
// the shared-Riccati, structure-of-arrays tracker for N = 5 … 10000 particles,
// and the naive per-particle-covariance form. The input is a hand-like motion
// at 285.7 Hz (BROAD's rate) with a position every 10 ms; a position update is
// counted in the sample it precedes, as in a real run.
#include <fastrack/fusion/calibration/attitude_from_motion.hpp>
#include <fastrack/fusion/trackers/kfpf/kfpf_benchmark_reference.hpp>
#include <fastrack/fusion/trackers/kfpf/tracker_kfpf.hpp>

#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

namespace {

using namespace fastrack;
using namespace fastrack::fusion;

constexpr double kRate = 285.714;

struct Input {
  std::vector<ImuSample> imu;
  std::vector<PositionSample> positions;
};

const Input& input() {
  static const Input in = [] {
    Input out;
    const double g = 9.81;
    const int n = 20000;
    for (int k = 0; k < n; ++k) {
      const double t = k / kRate;
      ImuSample s;
      s.t = from_seconds(t);
      // A wobbling tool swinging on its balancer: enough to keep it off "stationary".
      s.gyro = {0.4 * std::sin(1.1 * t), 0.3 * std::cos(0.7 * t), 0.5 * std::sin(0.5 * t)};
      s.accel = {0.8 * std::sin(1.3 * t), 0.6 * std::cos(1.7 * t), g + 0.3 * std::sin(0.9 * t)};
      out.imu.push_back(s);
    }
    for (int k = 0; k * 0.01 < n / kRate; ++k) {
      PositionSample p;
      p.t = from_seconds(k * 0.01);
      p.p = {0.2 * std::sin(1.3 * k * 0.01), 0.15 * std::sin(1.7 * k * 0.01), 1.0};
      out.positions.push_back(p);
    }
    return out;
  }();
  return in;
}

/// Feeds the input round and round, one IMU sample per iteration.
template <class Filter>
void feed(benchmark::State& state, Filter& filter) {
  const Input& in = input();
  std::size_t i = 0;
  std::size_t j = 0;
  TimeNs offset = 0;
  const TimeNs span = in.imu.back().t + from_seconds(1.0 / kRate);
  for (auto _ : state) {
    if (i == in.imu.size()) {
      i = 0;
      j = 0;
      offset += span;
    }
    ImuSample s = in.imu[i++];
    s.t += offset;
    while (j < in.positions.size() && in.positions[j].t + offset <= s.t) {
      PositionSample p = in.positions[j++];
      p.t += offset;
      filter.update_position(p);
    }
    filter.update_imu(s);
  }
  // One iteration is one IMU sample: the time per iteration is the figure.
  state.SetItemsProcessed(state.iterations());
}

void BM_KfPf(benchmark::State& state) {
  StationModel station;
  station.gravity = 9.81;
  KfPf filter(station, kfpf_params_for(static_cast<int>(state.range(0))), 1);
  TrackerInit init;
  init.mode = InitMode::Known;
  filter.reset(init);
  feed(state, filter);
}
BENCHMARK(BM_KfPf)->Arg(5)->Arg(20)->Arg(80)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond);

void BM_KfPfBenchmarkReference(benchmark::State& state) {
  StationModel station;
  station.gravity = 9.81;
  KfPfParams params = kfpf_params_for(static_cast<int>(state.range(0)));
  KfPfBenchmarkReference filter(station, params, 1);
  filter.reset(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, 1), Eigen::Vector3d::Zero());
  feed(state, filter);
}
BENCHMARK(BM_KfPfBenchmarkReference)->Arg(20)->Arg(1000)->Unit(benchmark::kMicrosecond);

/// The one-off fit a restart in motion makes (attitude_from_motion.hpp) over its
/// 2 s of samples: the IMU loop's one long step at such a restart.
void BM_AttitudeFromMotionSolve(benchmark::State& state) {
  const Input& in = input();
  AttitudeFromMotionParams params;
  const AttitudeFromMotion estimator(params);
  AttitudeFromMotionState kept;
  estimator.reserve(kept, kRate);
  std::size_t j = 0;
  TimeNs previous = in.imu.front().t;
  for (const auto& s : in.imu) {
    while (j < in.positions.size() && in.positions[j].t <= s.t) {
      estimator.add_position(kept, to_eigen(in.positions[j].p), in.positions[j].t);
      ++j;
    }
    estimator.add_imu(kept, to_eigen(s.gyro), to_eigen(s.accel), s.t, seconds(s.t - previous));
    previous = s.t;
    if (estimator.ready(kept)) {
      break;
    }
  }
  for (auto _ : state) {
    benchmark::DoNotOptimize(estimator.solve(kept));
  }
}
BENCHMARK(BM_AttitudeFromMotionSolve)->Unit(benchmark::kMillisecond);

} // namespace

BENCHMARK_MAIN();
