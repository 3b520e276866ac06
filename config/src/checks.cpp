// Value checks shared by the section readers.
#include "sections.hpp"

#include <cmath>

namespace fastrack::config::detail {

void require_positive(const SectionReader& section, std::string_view key, double value,
                      std::string_view unit) {
  if (!(value > 0.0)) {
    section.fail(key, "expected a value > 0 " + std::string(unit) + ", found " + show(value));
  }
}

void require_range(const SectionReader& section, std::string_view key, int value, int low,
                   int high) {
  if (value < low || value > high) {
    section.fail(key, "expected an integer in " + std::to_string(low) + ".." +
                          std::to_string(high) + ", found " + std::to_string(value));
  }
}

void require_unit_vector(const SectionReader& section, std::string_view key, const Vec3& v) {
  const double norm = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  if (!(std::abs(norm - 1.0) <= kUnitTolerance)) {
    section.fail(key, "expected a unit vector (norm 1 within 1e-6), found norm " + show(norm));
  }
}

void require_unit_quaternion(const SectionReader& section, std::string_view key, const Quat& q) {
  const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (!(std::abs(norm - 1.0) <= kUnitTolerance)) {
    section.fail(key, "expected a unit quaternion [w, x, y, z] (norm 1 within 1e-6), found norm " +
                          show(norm));
  }
}

void require_below_pivot(const SectionReader& section, std::string_view key, const Vec3& point,
                         const PivotPlace& pivot, const std::string& what) {
  // The tool hangs on the balancer wire, which leaves the pivot downwards
  // (wire.md §2: d has −cos α cos β in z); nothing at or above the pivot's
  // height can be reached with the tool hanging on it.
  if (!(point[2] < pivot.pivot[2])) {
    section.fail(key, what + " at z = " + show(point[2]) +
                          " m is not below the balancer pivot (balancer.pivot z = " +
                          show(pivot.pivot[2]) + " m, line " + std::to_string(pivot.line) + ")");
  }
}

} // namespace fastrack::config::detail
