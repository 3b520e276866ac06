// A 3-vector and a unit quaternion as they cross the seams between layers.
// Hand-written on purpose: the estimation does its algebra in Eigen (fusion/types.hpp
// converts), while drivers, the interlock and the parsers need only a few
// operations and should not compile Eigen's headers to get them. The accessors
// read as Eigen's do (x(), [i], dot(), norm()), so code on either side of a seam looks alike.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>

namespace fastrack {

struct Vec3 {
  std::array<double, 3> v{0.0, 0.0, 0.0};

  constexpr Vec3() = default;
  constexpr Vec3(double x, double y, double z)
      : v{x, y, z} {}
  /// From any fixed-size 3×1 column that reads as x(), y(), z() (Eigen's vectors and
  /// their expressions), so that the estimation can hand its results over as they are
  /// without this header knowing Eigen.
  template <typename Column>
  requires(Column::RowsAtCompileTime == 3 && Column::ColsAtCompileTime == 1) constexpr Vec3(
      const Column& c) // NOLINT(google-explicit-constructor): a seam conversion
      : v{c.x(), c.y(), c.z()} {}

  constexpr double x() const { return v[0]; }
  constexpr double y() const { return v[1]; }
  constexpr double z() const { return v[2]; }
  constexpr double operator[](std::size_t i) const { return v[i]; }
  constexpr double& operator[](std::size_t i) { return v[i]; }

  constexpr Vec3& operator+=(const Vec3& b) {
    v = {x() + b.x(), y() + b.y(), z() + b.z()};
    return *this;
  }
  constexpr Vec3& operator-=(const Vec3& b) {
    v = {x() - b.x(), y() - b.y(), z() - b.z()};
    return *this;
  }
  constexpr double dot(const Vec3& b) const { return x() * b.x() + y() * b.y() + z() * b.z(); }
  double norm() const { return std::sqrt(dot(*this)); }

  friend constexpr bool operator==(const Vec3&, const Vec3&) = default;
};

constexpr Vec3 operator+(const Vec3& a, const Vec3& b) {
  return {a.x() + b.x(), a.y() + b.y(), a.z() + b.z()};
}
constexpr Vec3 operator-(const Vec3& a, const Vec3& b) {
  return {a.x() - b.x(), a.y() - b.y(), a.z() - b.z()};
}
constexpr Vec3 operator*(double s, const Vec3& a) {
  return {s * a.x(), s * a.y(), s * a.z()};
}

/// Hamilton quaternion w + xi + yj + zk; as an orientation, tool -> fixed.
struct Quat {
  std::array<double, 4> wxyz{1.0, 0.0, 0.0, 0.0};

  constexpr Quat() = default;
  constexpr Quat(double w, double x, double y, double z)
      : wxyz{w, x, y, z} {}

  constexpr double w() const { return wxyz[0]; }
  constexpr double x() const { return wxyz[1]; }
  constexpr double y() const { return wxyz[2]; }
  constexpr double z() const { return wxyz[3]; }

  friend constexpr bool operator==(const Quat&, const Quat&) = default;
};

} // namespace fastrack
