#include <Eigen/Dense>
#include <cmath>

#include "solver/solid/material.hpp"
#include "solver/solid/non_physical_state.hpp"

namespace valvesim::solid {
namespace {

struct Kinematics {
  Eigen::Matrix3d c_inv;
  double jac = 1;
  double trace_c = 3;
};

Kinematics right_cauchy_green(const Vector6d& strain) {
  const Eigen::Matrix3d c = Eigen::Matrix3d::Identity() + 2.0 * strain_from_voigt(strain);
  const double det = c.determinant();
  if (!(det > 0)) throw NonPhysicalState("det C <= 0 (inverted material point)");
  Kinematics k;
  k.jac = std::sqrt(det);
  k.c_inv = c.inverse();
  k.trace_c = c.trace();
  return k;
}

class StVenantKirchhoff final : public Material {
 public:
  explicit StVenantKirchhoff(const SvkParameters& p)
      : lambda_(lame_lambda(p.youngs_modulus, p.poisson_ratio)),
        mu_(lame_mu(p.youngs_modulus, p.poisson_ratio)),
        density_(p.density) {
    c_.setZero();
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) c_(i, j) = lambda_;
      c_(i, i) += 2 * mu_;
      c_(i + 3, i + 3) = mu_;
    }
  }
  void evaluate(const Vector6d& e, MaterialResponse& out, bool with_tangent) const override {
    out.stress.noalias() = c_ * e;
    out.energy = 0.5 * e.dot(out.stress);
    if (with_tangent) out.tangent = c_;
  }
  double density() const override { return density_; }
  std::string name() const override { return "svk"; }

 private:
  double lambda_, mu_, density_;
  Matrix6d c_;
};

class NeoHooke final : public Material {
 public:
  explicit NeoHooke(const NeoHookeParameters& p)
      : lambda_(lame_lambda(p.youngs_modulus, p.poisson_ratio)),
        mu_(lame_mu(p.youngs_modulus, p.poisson_ratio)),
        density_(p.density) {}
  void evaluate(const Vector6d& e, MaterialResponse& out, bool with_tangent) const override {
    const Kinematics k = right_cauchy_green(e);
    const double log_j = std::log(k.jac);
    const Eigen::Matrix3d s =
        mu_ * (Eigen::Matrix3d::Identity() - k.c_inv) + lambda_ * log_j * k.c_inv;
    out.stress = stress_to_voigt(s);
    out.energy = 0.5 * mu_ * (k.trace_c - 3) - mu_ * log_j + 0.5 * lambda_ * log_j * log_j;
    if (with_tangent) {
      out.tangent =
          lambda_ * dyad(k.c_inv) + 2 * (mu_ - lambda_ * log_j) * symmetric_product(k.c_inv);
    }
  }
  double density() const override { return density_; }
  std::string name() const override { return "neo-hooke"; }

 private:
  double lambda_, mu_, density_;
};

class FungOrthotropic final : public Material {
 public:
  explicit FungOrthotropic(const FungParameters& p)
      : c_(p.c), kappa_(p.bulk_modulus), density_(p.density) {
    Vector6d d;
    d << 1, 1, 1, 0.5, 0.5, 0.5;
    a_hat_ = d.asDiagonal() * (0.5 * (p.a + p.a.transpose())) * d.asDiagonal();
  }
  void evaluate(const Vector6d& e, MaterialResponse& out, bool with_tangent) const override {
    const Vector6d ae = a_hat_ * e;
    const double q = e.dot(ae);
    // exp(Q) beyond ~e^200 means strains far outside any physiological range:
    // treat as a non-admissible trial state so the solver cuts back.
    if (!(q < 200.0))
      throw NonPhysicalState("Fung exponent Q = " + std::to_string(q) + " too large");
    const double eq = std::exp(q);
    out.stress = c_ * eq * ae;
    out.energy = 0.5 * c_ * (eq - 1);
    if (with_tangent) out.tangent = c_ * eq * (a_hat_ + 2.0 * ae * ae.transpose());
    if (kappa_ > 0) {
      const Kinematics k = right_cauchy_green(e);
      const double j2 = k.jac * k.jac;
      out.stress += 0.5 * kappa_ * (j2 - 1) * stress_to_voigt(k.c_inv);
      out.energy += 0.25 * kappa_ * (j2 - 1 - 2 * std::log(k.jac));
      if (with_tangent) {
        out.tangent += kappa_ * j2 * dyad(k.c_inv) - kappa_ * (j2 - 1) * symmetric_product(k.c_inv);
      }
    }
  }
  double density() const override { return density_; }
  bool anisotropic() const override { return true; }
  std::string name() const override { return "fung"; }

 private:
  double c_, kappa_, density_;
  Matrix6d a_hat_;
};

}  // namespace

std::unique_ptr<Material> make_svk(const SvkParameters& p) {
  return std::make_unique<StVenantKirchhoff>(p);
}
std::unique_ptr<Material> make_neo_hooke(const NeoHookeParameters& p) {
  return std::make_unique<NeoHooke>(p);
}
std::unique_ptr<Material> make_fung(const FungParameters& p) {
  return std::make_unique<FungOrthotropic>(p);
}

}  // namespace valvesim::solid
