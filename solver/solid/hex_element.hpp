#pragma once
// Eight-node hexahedral elements, total Lagrangian (thesis sec. 2.3-2.4).
//
// Weak form (reference configuration B0, Green-Lagrange strain E, second
// Piola-Kirchhoff stress S = dW/dE):
//   int_B0 S : dE dV + int_B0 rho0 a . du dV = int_B0 rho0 b . du dV + int_dB0 t . du dA.
// Strains are formed from the covariant components E_ij = (g_i.g_j - G_i.G_j)/2
// of the natural basis (thesis eq. 17-18), transformed to the element's
// material frame (fibre, cross-fibre, normal) where the material is evaluated.
//
// Formulations:
//  * kHex8       — standard trilinear hex, 2x2x2 Gauss (locks in bending).
//  * kHex8Eas    — hex with 9 enhanced assumed strain modes (Simo & Rifai 1990;
//                  Andelfinger & Ramm 1993): E11~xi, E22~eta, E33~zeta,
//                  2E12~xi,eta, 2E13~xi,zeta, 2E23~eta,zeta.
//  * kSolidShell — solid-shell for thin structures, zeta = thickness direction
//                  (Vu-Quoc & Tan 2003; Klinkel, Gruttmann & Wagner 1999):
//      ANS transverse shear (Dvorkin-Bathe; thesis eq. 19-21): 2E13 sampled at
//        (0, -1), (0, +1), 2E23 at (-1, 0), (+1, 0) on the Gauss point's zeta level;
//      ANS thickness strain (Betsch & Stein 1995): E33 sampled at the four
//        corners (+-1, +-1, 0) and interpolated bilinearly (curvature locking);
//      EAS (thesis eq. 22-23), 7 modes: membrane E11~xi, E22~eta, 2E12~xi,eta
//        and thickness E33~zeta, xi zeta, eta zeta (Poisson thickness locking).
// Enhanced strains E_enh = det J0 / det J T0 M(xi) alpha use the Jacobian at the
// element centre, which makes the modes orthogonal to constant stress and lets
// the element pass the patch test. The alpha are condensed at element level and
// updated after each global solve (thesis sec. 2.4 algorithm):
//   alpha += -K_aa^-1 (h + K_au du).
// Geometrically linear kinematics (small strain) use the same machinery with the
// current basis g_i replaced by G_i and no geometric stiffness.
#include <Eigen/Core>

#include "solver/solid/material.hpp"

namespace valvesim::solid {

enum class ElementFormulation { kHex8, kHex8Eas, kSolidShell };
enum class Kinematics { kLinear, kNonlinear };

inline constexpr int kMaxEasModes = 9;
int eas_mode_count(ElementFormulation f);

using Matrix38 = Eigen::Matrix<double, 3, 8>;
using Vector24 = Eigen::Matrix<double, 24, 1>;
using Matrix24 = Eigen::Matrix<double, 24, 24>;
using EasVector = Eigen::Matrix<double, kMaxEasModes, 1>;

struct ElementSetup {
  ElementFormulation formulation = ElementFormulation::kSolidShell;
  Kinematics kinematics = Kinematics::kNonlinear;
  /// Material frame: columns are the fibre, cross-fibre and normal directions
  /// (orthonormal, global coordinates). Identity for isotropic materials.
  Eigen::Matrix3d frame = Eigen::Matrix3d::Identity();
  const Material* material = nullptr;
};

/// Condensed element contributions and what the EAS update needs afterwards.
struct ElementResult {
  Vector24 internal_force;                              ///< f* = f_u - K_ua K_aa^-1 h
  Matrix24 stiffness;                                   ///< K* = K_uu - K_ua K_aa^-1 K_au
  double energy = 0;                                    ///< stored energy int W dV
  EasVector kaa_inv_h;                                  ///< K_aa^-1 h
  Eigen::Matrix<double, kMaxEasModes, 24> kaa_inv_kau;  ///< K_aa^-1 K_au
};

/// Evaluates one element. X: reference nodal coordinates (columns), u: nodal
/// displacements, alpha: current EAS parameters (ignored for kHex8).
/// Throws NonPhysicalState for inadmissible states.
void compute_element(const ElementSetup& setup, const Matrix38& X, const Matrix38& u,
                     const EasVector& alpha, bool with_tangent, ElementResult& out);

/// Consistent mass matrix (scalar 8x8 block; the 24x24 matrix is M (x) I3).
Eigen::Matrix<double, 8, 8> element_mass(const Matrix38& X, double density);

/// Stress state at one Gauss point, in global coordinates.
struct GaussPointStress {
  Eigen::Vector3d position;  ///< reference position
  Eigen::Vector3d natural;   ///< (xi, eta, zeta)
  Eigen::Matrix3d pk2;       ///< second Piola-Kirchhoff stress (global basis)
  Eigen::Matrix3d cauchy;    ///< sigma = F S F^T / J
  Eigen::Matrix3d strain;    ///< Green-Lagrange strain used by the material (global basis)
  double weight = 0;         ///< quadrature weight times det J (reference volume)
};

/// Stresses at the 8 Gauss points (same strain fields as compute_element).
std::array<GaussPointStress, 8> element_stresses(const ElementSetup& setup, const Matrix38& X,
                                                 const Matrix38& u, const EasVector& alpha);

/// Reference volume of a hex.
double element_volume(const Matrix38& X);

}  // namespace valvesim::solid
