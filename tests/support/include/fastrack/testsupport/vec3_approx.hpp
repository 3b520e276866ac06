// Comparing seam vectors in tests of the layers that have no Eigen (drivers).
#pragma once

#include <fastrack/core/vec3.hpp>

#include <algorithm>

namespace fastrack::testsupport {

/// As Eigen's isApprox: ‖a − b‖ ≤ precision · min(‖a‖, ‖b‖).
inline bool is_approx(const Vec3& a, const Vec3& b, double precision = 1e-12) {
  return (a - b).norm() <= precision * std::min(a.norm(), b.norm());
}

} // namespace fastrack::testsupport
