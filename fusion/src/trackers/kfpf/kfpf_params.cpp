// Per-N defaults of the KF-PF (kfpf_params.hpp).
#include <fastrack/fusion/trackers/kfpf/kfpf_params.hpp>

#include <algorithm>
#include <array>
#include <cmath>

namespace fastrack::fusion {

KfPfParams kfpf_params_for(int particles) {
  KfPfParams p;
  p.particles = particles;
  // Unknown initial orientation: (N, gain, settle time s). The thesis (§6.4.1) used
  // ×40/390 s, ×16/150 s, ×4/30 s on its 480 s trial; on BROAD trial 15 (N = 20)
  // ×16/150 s leaves 3.8° RMSE after the first 10 s of motion, ×4/20 s 1.1°
  // (6 seeds), so the schedule is the thesis' divided by 4 in gain and ~7.5 in time.
  constexpr std::array<std::array<double, 3>, 3> table{{{5, 10, 52}, {20, 4, 20}, {80, 1.5, 6}}};
  const double n = std::clamp(static_cast<double>(std::max(particles, 1)), 5.0, 80.0);
  std::size_t i = n <= 20.0 ? 0 : 1;
  const double f = std::log(n / table[i][0]) / std::log(table[i + 1][0] / table[i][0]);
  auto lerp_log = [&](std::size_t c) {
    return std::exp(std::log(table[i][c]) +
                    f * (std::log(table[i + 1][c]) - std::log(table[i][c])));
  };
  p.unknown_noise_gain = lerp_log(1);
  p.unknown_noise_settle_s = lerp_log(2);
  return p;
}

} // namespace fastrack::fusion
