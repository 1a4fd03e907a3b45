#pragma once
// Hyperelastic materials for the total-Lagrangian solid solver.
//
// A material maps the Green-Lagrange strain E (strain-like Voigt, in the element's
// material frame: fibre, cross-fibre, normal) to the second Piola-Kirchhoff stress
// S = dW/dE and the tangent C = d2W/dEdE, plus the stored energy W per unit
// reference volume. Laws:
//   St Venant-Kirchhoff   W = lambda/2 (tr E)^2 + mu E:E
//   neo-Hookean (compr.)  W = mu/2 (I1 - 3) - mu ln J + lambda/2 (ln J)^2
//   Fung orthotropic      W = c/2 (exp(Q) - 1) + kappa/4 (J^2 - 1 - 2 ln J)
//                         Q = sum over monomials a_{ij,kl} E_ij E_kl of the tensor
//                         components in the material frame (thesis eq. 24-26;
//                         Sun & Sacks 2005 planar form is the in-plane subset).
// The volumetric term of the Fung law penalises volume change with bulk modulus
// kappa so that near-incompressible tissue stays stable in compression and in
// the thickness direction; it vanishes for isochoric states.
#include <memory>
#include <string>

#include "solver/solid/voigt.hpp"

namespace valvesim::solid {

struct MaterialResponse {
  Vector6d stress;    ///< S, stress-like Voigt
  Matrix6d tangent;   ///< C = dS/dE (strain-like Voigt)
  double energy = 0;  ///< W per unit reference volume
};

class Material {
 public:
  virtual ~Material() = default;
  /// Evaluates S (and C when with_tangent) at Green-Lagrange strain E.
  virtual void evaluate(const Vector6d& strain, MaterialResponse& out, bool with_tangent) const = 0;
  /// Mass density in the reference configuration [kg/m^3].
  virtual double density() const = 0;
  /// True when the law depends on the material frame (fibre direction).
  virtual bool anisotropic() const { return false; }
  virtual std::string name() const = 0;
};

struct SvkParameters {
  double youngs_modulus = 0;
  double poisson_ratio = 0;
  double density = 0;
};

struct NeoHookeParameters {
  double youngs_modulus = 0;
  double poisson_ratio = 0;
  double density = 0;
};

/// Fung law: coefficients of Q as a symmetric matrix on the tensor components
/// (E11, E22, E33, E12, E13, E23): Q = e^T A e. A monomial coefficient q for
/// E_a E_b (a != b) in thesis eq. 26 enters as A_ab = A_ba = q/2.
struct FungParameters {
  double c = 0;                   ///< [Pa]
  Matrix6d a = Matrix6d::Zero();  ///< dimensionless
  double bulk_modulus = 0;        ///< kappa [Pa]
  double density = 0;
};

std::unique_ptr<Material> make_svk(const SvkParameters& p);
std::unique_ptr<Material> make_neo_hooke(const NeoHookeParameters& p);
std::unique_ptr<Material> make_fung(const FungParameters& p);

/// Lame parameters from E and nu.
inline double lame_lambda(double e, double nu) { return e * nu / ((1 + nu) * (1 - 2 * nu)); }
inline double lame_mu(double e, double nu) { return e / (2 * (1 + nu)); }

}  // namespace valvesim::solid
