// Element kernels: consistent tangents (finite differences of the condensed
// internal force with the EAS parameters in local equilibrium), rigid-body
// invariance and the constant-stress patch property of single elements.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "solver/solid/hex_element.hpp"
#include "solver/solid/non_physical_state.hpp"

namespace valvesim::solid {
namespace {

Matrix38 distorted_hex(double thickness) {
  Matrix38 x;
  x << 0.0, 1.1, 1.2, -0.1, 0.05, 1.05, 1.25, -0.05,  //
      0.0, 0.1, 0.9, 1.0, 0.02, 0.12, 0.95, 1.02,     //
      0.0, 0.05, -0.03, 0.02, thickness, thickness + 0.04, thickness - 0.02, thickness + 0.01;
  return x;
}

Matrix38 sample_displacement(double scale) {
  Matrix38 u;
  for (int a = 0; a < 8; ++a) {
    for (int d = 0; d < 3; ++d) u(d, a) = scale * std::sin(1.7 * a + 2.3 * d + 0.4);
  }
  return u;
}

// Iterates the EAS parameters to local equilibrium h(u, alpha) = 0.
EasVector equilibrate(const ElementSetup& s, const Matrix38& x, const Matrix38& u,
                      EasVector alpha) {
  ElementResult r;
  for (int it = 0; it < 30; ++it) {
    compute_element(s, x, u, alpha, false, r);
    alpha -= r.kaa_inv_h;
    if (r.kaa_inv_h.norm() < 1e-15 * (1 + alpha.norm())) break;
  }
  return alpha;
}

double condensed_tangent_error(ElementFormulation f, const Material& mat, double thickness) {
  ElementSetup s;
  s.formulation = f;
  s.kinematics = Kinematics::kNonlinear;
  s.material = &mat;
  const Matrix38 x = distorted_hex(thickness);
  const Matrix38 u = sample_displacement(0.04 * thickness);
  EasVector alpha = equilibrate(s, x, u, EasVector::Zero());
  ElementResult r0;
  compute_element(s, x, u, alpha, true, r0);
  Matrix24 fd;
  const double h = 1e-7 * thickness;
  for (int j = 0; j < 24; ++j) {
    Matrix38 up = u, um = u;
    up(j % 3, j / 3) += h;
    um(j % 3, j / 3) -= h;
    ElementResult rp, rm;
    compute_element(s, x, up, equilibrate(s, x, up, alpha), false, rp);
    compute_element(s, x, um, equilibrate(s, x, um, alpha), false, rm);
    fd.col(j) = (rp.internal_force - rm.internal_force) / (2 * h);
  }
  return (fd - r0.stiffness).cwiseAbs().maxCoeff() / r0.stiffness.cwiseAbs().maxCoeff();
}

TEST(Element, Hex8TangentIsConsistent) {
  const auto mat = make_neo_hooke({1.0e6, 0.3, 1000});
  EXPECT_LE(condensed_tangent_error(ElementFormulation::kHex8, *mat, 0.8), 1e-6);
}

TEST(Element, Hex8EasCondensedTangentIsConsistent) {
  const auto mat = make_neo_hooke({1.0e6, 0.3, 1000});
  EXPECT_LE(condensed_tangent_error(ElementFormulation::kHex8Eas, *mat, 0.8), 1e-6);
}

TEST(Element, SolidShellCondensedTangentIsConsistent) {
  const auto mat = make_svk({1.0e6, 0.3, 1000});
  EXPECT_LE(condensed_tangent_error(ElementFormulation::kSolidShell, *mat, 0.05), 1e-6);
}

TEST(Element, RigidRotationIsStressFree) {
  const auto mat = make_svk({1.0e6, 0.3, 1000});
  const Matrix38 x = distorted_hex(0.1);
  const Eigen::Matrix3d rot =
      Eigen::AngleAxisd(1.1, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  Matrix38 u;
  for (int a = 0; a < 8; ++a)
    u.col(a) = rot * x.col(a) + Eigen::Vector3d(0.3, 0.2, -0.1) - x.col(a);
  for (auto f :
       {ElementFormulation::kHex8, ElementFormulation::kHex8Eas, ElementFormulation::kSolidShell}) {
    ElementSetup s;
    s.formulation = f;
    s.material = mat.get();
    ElementResult r;
    compute_element(s, x, u, EasVector::Zero(), true, r);
    // Round-off bound: stresses of order 1e-15 E on faces of unit area.
    EXPECT_LE(r.internal_force.norm(), 1e-13 * 1.0e6) << static_cast<int>(f);
    EXPECT_LE(std::abs(r.energy), 1e-12) << static_cast<int>(f);
  }
}

// In-plane distorted element of constant thickness (top = bottom + t e_z): the
// geometry of the shell patch tests. ANS thickness/shear interpolation is exact
// for homogeneous strain on such elements (not on warped, tapered ones).
Matrix38 flat_distorted_hex(double thickness) {
  Matrix38 x = distorted_hex(thickness);
  for (int a = 0; a < 4; ++a) {
    x(2, a) = 0;
    x.col(a + 4) = x.col(a) + Eigen::Vector3d(0, 0, thickness);
  }
  return x;
}

TEST(Element, HomogeneousStrainIsReproducedExactlyOnDistortedElement) {
  // u = H X (linear field): every formulation must give E = sym(H) + H^T H / 2 at
  // all Gauss points with zero EAS parameters in equilibrium.
  const auto mat = make_svk({1.0e6, 0.25, 1000});
  Eigen::Matrix3d hgrad;
  hgrad << 0.02, 0.01, -0.005, 0.004, -0.01, 0.003, 0.002, -0.006, 0.015;
  const Eigen::Matrix3d f = Eigen::Matrix3d::Identity() + hgrad;
  const Eigen::Matrix3d e_exact = 0.5 * (f.transpose() * f - Eigen::Matrix3d::Identity());
  for (auto form :
       {ElementFormulation::kHex8, ElementFormulation::kHex8Eas, ElementFormulation::kSolidShell}) {
    const Matrix38 x =
        form == ElementFormulation::kSolidShell ? flat_distorted_hex(0.2) : distorted_hex(0.2);
    const Matrix38 u = hgrad * x;
    ElementSetup s;
    s.formulation = form;
    s.material = mat.get();
    const EasVector alpha = equilibrate(s, x, u, EasVector::Zero());
    EXPECT_LE(alpha.norm(), 1e-12);
    for (const auto& gp : element_stresses(s, x, u, alpha)) {
      EXPECT_LE((gp.strain - e_exact).norm(), 1e-13 * 1e3) << static_cast<int>(form);
    }
  }
}

TEST(Element, InvertedReferenceElementIsRejected) {
  const auto mat = make_svk({1.0e6, 0.3, 1000});
  Matrix38 x = distorted_hex(0.2);
  for (int a = 0; a < 4; ++a) std::swap(x(2, a), x(2, a + 4));  // top below bottom
  ElementSetup s;
  s.material = mat.get();
  ElementResult r;
  EXPECT_THROW(compute_element(s, x, Matrix38::Zero(), EasVector::Zero(), true, r),
               NonPhysicalState);
}

TEST(Element, MassMatrixIntegratesDensityTimesVolume) {
  const Matrix38 x = distorted_hex(0.3);
  const auto m = element_mass(x, 1200.0);
  EXPECT_NEAR(m.sum(), 1200.0 * element_volume(x), 1e-10);
}

}  // namespace
}  // namespace valvesim::solid
