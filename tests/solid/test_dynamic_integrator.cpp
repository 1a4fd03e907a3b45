// solid::DynamicIntegrator, the one-step form of run_dynamic that the FSI coupling drives:
// stepping through it reproduces run_dynamic bitwise; trial steps from one start state with
// different loads leave no trace (the accepted step equals a direct one); the nodal force
// field loads the solid like the equivalent nodal forces.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "common/core/error.hpp"
#include "common/mesh/generators.hpp"
#include "solver/solid/solid_solver.hpp"

using namespace valvesim;
using namespace valvesim::solid;

namespace {

// A cantilever leaflet strip of solid-shell cells clamped at x = 0 (SVK, 1 MPa).
struct Strip {
  SolidModel model;
  std::vector<std::int32_t> tip;
  explicit Strip(double tip_force) {
    mesh::PlateSpec spec;
    spec.Lx = 0.02;
    spec.Ly = 0.005;
    spec.thickness = 5e-4;
    spec.nx = 8;
    spec.ny = 2;
    model.mesh = mesh::make_plate(spec);
    model.materials.push_back(make_svk({1e7, 0.3, 1100}));
    for (std::size_t e = 0; e < model.mesh.num_cells(); ++e) {
      ElementSetup s;
      s.material = model.materials.front().get();
      model.elements.push_back(s);
    }
    DisplacementConstraint clamp;
    clamp.name = "xmin";
    clamp.nodes = model.mesh.node_sets.at("xmin");
    clamp.fixed = {true, true, true};
    model.constraints.push_back(clamp);
    tip = model.mesh.node_sets.at("xmax");
    NodalForce f;
    f.name = "tip";
    f.nodes = tip;
    f.force = Eigen::Vector3d(0, 0, tip_force);
    f.amplitude = constant_amplitude();
    model.nodal_forces.push_back(f);
  }
};

DynamicSettings settings(DynamicScheme scheme) {
  DynamicSettings s;
  s.scheme = scheme;
  s.rho_inf = 0.6;
  s.dt = 2e-3;
  s.end_time = 5 * s.dt;
  return s;
}

}  // namespace

TEST(DynamicIntegrator, SteppingReproducesRunDynamicBitwise) {
  for (const DynamicScheme scheme : {DynamicScheme::kNewmark, DynamicScheme::kGeneralizedAlpha}) {
    Strip a(-2e-5), b(-2e-5);
    SolidSystem sa(a.model), sb(b.model);
    SolidState xa, xb;
    xa.resize(a.model);
    xb.resize(b.model);
    const DynamicSettings s = settings(scheme);
    ASSERT_TRUE(run_dynamic(sa, xa, s, {}, nullptr, nullptr));
    DynamicIntegrator in(sb, s, {});
    in.start(xb);
    for (int k = 0; k < 5; ++k) {
      SolidState next;
      StepInfo info;
      std::string reason;
      ASSERT_TRUE(in.advance(xb, s.dt, next, info, reason)) << reason;
      in.accept();
      xb = next;
    }
    std::printf("%s: tip w %.9e m after %g s\n",
                scheme == DynamicScheme::kNewmark ? "Newmark" : "generalised-alpha",
                xa.u[3 * a.tip.front() + 2], xa.time);
    EXPECT_NE(xa.u[3 * a.tip.front() + 2], 0.0);
    EXPECT_EQ(xa.time, xb.time);
    EXPECT_EQ((xa.u - xb.u).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ((xa.v - xb.v).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ((xa.a - xb.a).cwiseAbs().maxCoeff(), 0.0);
  }
}

TEST(DynamicIntegrator, TrialStepsWithOtherLoadsLeaveNoTrace) {
  // Subiterations of a coupled step: advance the same start state under three trial
  // loads (nodal force fields), accept the last; then one more step. A second strip that
  // took the last load directly must agree bitwise. Generalised-alpha: the start-of-step
  // forces enter every step, so a trial that leaked into them would show.
  const DynamicSettings s = settings(DynamicScheme::kGeneralizedAlpha);
  Strip a(0), b(0);
  SolidSystem sa(a.model), sb(b.model);
  SolidState xa, xb;
  xa.resize(a.model);
  xb.resize(b.model);
  DynamicIntegrator ia(sa, s, {}), ib(sb, s, {});
  ia.start(xa);
  ib.start(xb);
  auto field = [&](double w) {
    Eigen::VectorXd f = Eigen::VectorXd::Zero(a.model.num_dofs());
    for (auto n : a.tip) f[3 * n + 2] = w;
    return f;
  };
  SolidState next_a, next_b;
  StepInfo info;
  std::string reason;
  for (const double w : {-5e-5, 3e-5, -1e-5}) {
    a.model.nodal_force_field = field(w);
    ASSERT_TRUE(ia.advance(xa, s.dt, next_a, info, reason)) << reason;
  }
  ia.accept();
  b.model.nodal_force_field = field(-1e-5);
  ASSERT_TRUE(ib.advance(xb, s.dt, next_b, info, reason)) << reason;
  ib.accept();
  EXPECT_EQ((next_a.u - next_b.u).cwiseAbs().maxCoeff(), 0.0);
  // The next step starts from the accepted forces.
  SolidState after_a, after_b;
  ASSERT_TRUE(ia.advance(next_a, s.dt, after_a, info, reason)) << reason;
  ASSERT_TRUE(ib.advance(next_b, s.dt, after_b, info, reason)) << reason;
  EXPECT_EQ((after_a.u - after_b.u).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_NE(after_a.u.norm(), 0.0);
}

TEST(DynamicIntegrator, NodalForceFieldEqualsNodalForces) {
  const DynamicSettings s = settings(DynamicScheme::kNewmark);
  Strip a(-2e-5), b(0);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(b.model.num_dofs());
  for (auto n : b.tip) f[3 * n + 2] = -2e-5;
  b.model.nodal_force_field = f;
  SolidSystem sa(a.model), sb(b.model);
  SolidState xa, xb;
  xa.resize(a.model);
  xb.resize(b.model);
  ASSERT_TRUE(run_dynamic(sa, xa, s, {}, nullptr, nullptr));
  ASSERT_TRUE(run_dynamic(sb, xb, s, {}, nullptr, nullptr));
  EXPECT_LT((xa.u - xb.u).cwiseAbs().maxCoeff(), 1e-14 * xa.u.cwiseAbs().maxCoeff());
  b.model.nodal_force_field = Eigen::VectorXd::Zero(5);
  SolidState xc;
  xc.resize(b.model);
  EXPECT_THROW(run_dynamic(sb, xc, s, {}, nullptr, nullptr), Error);
}
