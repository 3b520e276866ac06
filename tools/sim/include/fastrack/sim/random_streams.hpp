// One seeded generator per purpose (planning, IMU, balancer, host timing), so the
// streams do not depend on each other's consumption. Determinism: the same seed
// gives byte-identical sessions with the same standard library; the std
// distributions (normal, uniform) are not specified bit-for-bit by the standard,
// so another libstdc++/libc++ may give different (equally valid) sessions.
#pragma once

#include <cstdint>
#include <random>

namespace fastrack::sim {

enum class RandomStream : std::uint32_t {
  Plan = 1,
  Imu = 2,
  Balancer = 3,
  HostTiming = 4,
  OperatorErrors = 5, ///< the steps [operator_errors] draws, cycle by cycle
};

inline std::mt19937_64 make_rng(std::uint64_t seed, RandomStream stream) {
  std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                    static_cast<std::uint32_t>(stream)};
  return std::mt19937_64(seq);
}

} // namespace fastrack::sim
