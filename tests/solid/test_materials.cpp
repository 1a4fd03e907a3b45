// Material tangents against central finite differences of the stress
// (issue 2 acceptance: relative error <= 1e-6), and stress against energy.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "solver/solid/material.hpp"

namespace valvesim::solid {
namespace {

Vector6d sample_strain() {
  Vector6d e;
  e << 0.08, -0.03, 0.05, 0.04, -0.02, 0.03;
  return e;
}

// Central difference of the material response along each strain component:
// column b of the result is (pick(E + h e_b) - pick(E - h e_b)) / 2h.
template <class Pick>
Eigen::MatrixXd central_difference(const Material& m, const Vector6d& e, Pick pick) {
  const double h = 1e-6;
  Eigen::MatrixXd fd;
  for (int b = 0; b < 6; ++b) {
    MaterialResponse rp, rm;
    Vector6d ep = e, em = e;
    ep(b) += h;
    em(b) -= h;
    m.evaluate(ep, rp, false);
    m.evaluate(em, rm, false);
    const Eigen::VectorXd d = (pick(rp) - pick(rm)) / (2 * h);
    if (b == 0) fd.resize(d.size(), 6);
    fd.col(b) = d;
  }
  return fd;
}

// Max relative error of C against FD of S, normalised by max |C|.
double tangent_error(const Material& m, const Vector6d& e) {
  MaterialResponse r0;
  m.evaluate(e, r0, true);
  const Eigen::MatrixXd fd =
      central_difference(m, e, [](const MaterialResponse& r) { return Eigen::VectorXd(r.stress); });
  return (fd - r0.tangent).cwiseAbs().maxCoeff() / r0.tangent.cwiseAbs().maxCoeff();
}

// Max relative error of S against FD of W, normalised by max |S|.
double stress_error(const Material& m, const Vector6d& e) {
  MaterialResponse r0;
  m.evaluate(e, r0, false);
  const Eigen::MatrixXd fd = central_difference(
      m, e, [](const MaterialResponse& r) { return Eigen::VectorXd::Constant(1, r.energy); });
  return (fd.row(0).transpose() - r0.stress).cwiseAbs().maxCoeff() /
         r0.stress.cwiseAbs().maxCoeff();
}

FungParameters fung_parameters() {
  // Sun & Sacks (2005) planar form with the thesis eq. 26 thickness terms added;
  // values chosen of the order of bovine pericardium fits (c ~ kPa, A ~ 10-100).
  FungParameters p;
  p.c = 5.0e3;
  p.a.setZero();
  p.a(0, 0) = 60;             // A1 E11^2
  p.a(1, 1) = 25;             // A2 E22^2
  p.a(0, 1) = p.a(1, 0) = 6;  // 2 A3 E11 E22
  p.a(3, 3) = 12;             // A4 E12^2
  p.a(0, 3) = p.a(3, 0) = 1.5;
  p.a(1, 3) = p.a(3, 1) = -1.0;
  p.a(4, 4) = 8;  // transverse shear
  p.a(5, 5) = 8;
  p.a(2, 2) = 10;  // E33^2
  p.a(2, 4) = p.a(4, 2) = 0.5;
  p.bulk_modulus = 2.0e5;
  p.density = 1000;
  return p;
}

TEST(Materials, SvkTangentMatchesFiniteDifferences) {
  const auto m = make_svk({1.0e6, 0.3, 1000});
  EXPECT_LE(tangent_error(*m, sample_strain()), 1e-6);
  EXPECT_LE(stress_error(*m, sample_strain()), 1e-6);
}

TEST(Materials, NeoHookeTangentMatchesFiniteDifferences) {
  const auto m = make_neo_hooke({1.0e6, 0.45, 1000});
  EXPECT_LE(tangent_error(*m, sample_strain()), 1e-6);
  EXPECT_LE(stress_error(*m, sample_strain()), 1e-6);
}

TEST(Materials, FungTangentMatchesFiniteDifferences) {
  const auto m = make_fung(fung_parameters());
  EXPECT_LE(tangent_error(*m, sample_strain()), 1e-6);
  EXPECT_LE(stress_error(*m, sample_strain()), 1e-6);
}

TEST(Materials, NeoHookeReducesToLinearElasticityAtSmallStrain) {
  const double e = 2.0e5, nu = 0.3;
  const auto nh = make_neo_hooke({e, nu, 1000});
  const auto svk = make_svk({e, nu, 1000});
  MaterialResponse a, b;
  nh->evaluate(Vector6d::Zero(), a, true);
  svk->evaluate(Vector6d::Zero(), b, true);
  EXPECT_LE((a.tangent - b.tangent).norm() / b.tangent.norm(), 1e-12);
  EXPECT_LE(a.stress.norm(), 1e-9);
}

TEST(Materials, FungStressFreeInReferenceState) {
  const auto m = make_fung(fung_parameters());
  MaterialResponse r;
  m->evaluate(Vector6d::Zero(), r, true);
  EXPECT_LE(r.stress.norm(), 1e-9);
  EXPECT_DOUBLE_EQ(r.energy, 0.0);
  // Initial tangent: c * A_hat plus the bulk term kappa (1 x 1) on the normal block.
  EXPECT_NEAR(r.tangent(0, 0), 5.0e3 * 60 + 2.0e5, 1e-6);
}

}  // namespace
}  // namespace valvesim::solid
