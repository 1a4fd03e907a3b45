#pragma once
// Voigt notation used throughout solver/solid.
//
// Strain-like vectors hold (E11, E22, E33, 2E12, 2E13, 2E23) — engineering shear —
// and stress-like vectors (S11, S22, S33, S12, S13, S23), so that S . E is the
// work density and the tangent C = dS/dE is a symmetric 6x6 matrix.
#include <Eigen/Core>
#include <array>

namespace valvesim::solid {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

/// Tensor index pairs of each Voigt slot.
inline constexpr std::array<std::array<int, 2>, 6> kVoigtPairs = {
    {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}}};

/// Symmetric tensor -> stress-like Voigt vector (no factor 2 on shear).
inline Vector6d stress_to_voigt(const Eigen::Matrix3d& t) {
  Vector6d v;
  for (int a = 0; a < 6; ++a) v(a) = t(kVoigtPairs[a][0], kVoigtPairs[a][1]);
  return v;
}

/// Strain-like Voigt vector (engineering shear) -> symmetric tensor.
inline Eigen::Matrix3d strain_from_voigt(const Vector6d& v) {
  Eigen::Matrix3d t;
  t << v(0), 0.5 * v(3), 0.5 * v(4), 0.5 * v(3), v(1), 0.5 * v(5), 0.5 * v(4), 0.5 * v(5), v(2);
  return t;
}

/// Stress-like Voigt vector -> symmetric tensor.
inline Eigen::Matrix3d stress_from_voigt(const Vector6d& v) {
  Eigen::Matrix3d t;
  t << v(0), v(3), v(4), v(3), v(1), v(5), v(4), v(5), v(2);
  return t;
}

/// Voigt matrix of the fourth-order tensor A_ijkl = 1/2 (B_ik B_jl + B_il B_jk)
/// for a symmetric B, so that (A : E) in stress-like Voigt = M * (E in strain-like Voigt).
inline Matrix6d symmetric_product(const Eigen::Matrix3d& b) {
  Matrix6d m;
  for (int a = 0; a < 6; ++a) {
    const int i = kVoigtPairs[a][0], j = kVoigtPairs[a][1];
    for (int c = 0; c < 6; ++c) {
      const int k = kVoigtPairs[c][0], l = kVoigtPairs[c][1];
      m(a, c) = 0.5 * (b(i, k) * b(j, l) + b(i, l) * b(j, k));
    }
  }
  return m;
}

/// Voigt matrix of the dyad B (x) B for a symmetric B.
inline Matrix6d dyad(const Eigen::Matrix3d& b) {
  const Vector6d v = stress_to_voigt(b);
  return v * v.transpose();
}

}  // namespace valvesim::solid
