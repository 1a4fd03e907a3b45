// fsi::CoupledSolver on a case with a known end state: a flexible plate (one layer of
// solid-shell cells, clamped at its edges beyond the duct walls) spans a square duct between
// fixed pressures 1 Pa and 0. The fluid comes to rest, where it loads the plate with exactly
// the pressure difference on the part inside the duct: the coupled end state must be the
// solid's static solution under that pressure (a follower load on the upstream face), to the
// accuracy of the traction jump across a thin body (closed-leaflet-leak: -0.8 % at this
// resolution).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "common/mesh/generators.hpp"
#include "solver/fluid/fluid_solver.hpp"
#include "solver/fsi/coupled_solver.hpp"
#include "solver/ib/immersed_boundary.hpp"
#include "solver/solid/solid_solver.hpp"

using namespace valvesim;

namespace {

constexpr double kPlateX = 1.0 + 0.3 / 16;  // mid-surface, off the grid planes
constexpr double kHalfSpan = 0.7;           // plate [-0.7, 0.7]^2, duct [-0.5, 0.5]^2

// The plate: make_plate's (X, Y, Z) -> (kPlateX + Z, X, Y), a rotation, so its top face
// (zeta = +1) faces downstream (+x).
solid::SolidModel plate_model() {
  mesh::PlateSpec spec;
  spec.Lx = spec.Ly = 2 * kHalfSpan;
  spec.thickness = 0.02;
  spec.nx = spec.ny = 14;  // element edges on the duct walls (+-0.5)
  spec.origin = Eigen::Vector3d(-kHalfSpan, -kHalfSpan, 0);
  solid::SolidModel m;
  m.mesh = mesh::make_plate(spec);
  for (Eigen::Index j = 0; j < m.mesh.points.cols(); ++j) {
    const Eigen::Vector3d p = m.mesh.points.col(j);
    m.mesh.points.col(j) = Eigen::Vector3d(kPlateX + p[2], p[0], p[1]);
  }
  m.materials.push_back(solid::make_svk({1.6e5, 0.3, 50.0}));
  for (std::size_t e = 0; e < m.mesh.num_cells(); ++e) {
    solid::ElementSetup s;
    s.material = m.materials.front().get();
    m.elements.push_back(s);
  }
  for (const char* edge : {"xmin", "xmax", "ymin", "ymax"}) {
    solid::DisplacementConstraint c;
    c.name = edge;
    c.nodes = m.mesh.node_sets.at(edge);
    c.fixed = {true, true, true};
    m.constraints.push_back(c);
  }
  return m;
}

bool inside_duct(const Eigen::Vector3d& x) { return std::abs(x[1]) < 0.5 && std::abs(x[2]) < 0.5; }

// Mean x-displacement of the nodes on the plate's centre line through the thickness.
double centre_deflection(const solid::SolidModel& m, const Eigen::VectorXd& u) {
  double sum = 0;
  int count = 0;
  for (Eigen::Index j = 0; j < m.mesh.points.cols(); ++j)
    if (std::hypot(m.mesh.points(1, j), m.mesh.points(2, j)) < 1e-9) {
      sum += u[3 * j];
      ++count;
    }
  return sum / count;
}

}  // namespace

TEST(CoupledSolver, PlateAcrossADuctSettlesToTheStaticSolution) {
  // Reference: the static plate under 1 Pa on its upstream face inside the duct.
  double w_static = 0;
  {
    solid::SolidModel m = plate_model();
    solid::PressureLoad p;
    p.name = "delta-p";
    p.faces = m.mesh.face_sets.at("bottom");
    p.value = 1.0;
    p.distribution = [](const Eigen::Vector3d& x) { return inside_duct(x) ? 1.0 : 0.0; };
    m.pressures.push_back(p);
    solid::SolidSystem system(m);
    solid::SolidState state;
    state.resize(m);
    solid::StaticSettings s;
    s.increments = 2;
    ASSERT_TRUE(solid::run_static(system, state, s, {}, nullptr, nullptr));
    w_static = centre_deflection(m, state.u);
    std::printf("static centre deflection %.6e m\n", w_static);
  }

  // The coupled case.
  const int n = 16;
  fluid::FluidModel fm;
  fm.axes = {grid::uniform_axis(0, 2, 2 * n, false), grid::uniform_axis(-0.5, 0.5, n, false),
             grid::uniform_axis(-0.5, 0.5, n, false)};
  fm.density = 1;
  fm.viscosity = 1;
  fm.boundaries[0].kind = fm.boundaries[1].kind = fluid::BoundaryKind::kPressure;
  fm.boundaries[0].pressure = 1.0;
  fm.boundaries[1].pressure = 0.0;
  fm.settings.ghost_width = 3;
  fm.settings.poisson_pc = fluid::PoissonPreconditioner::kBoomerAmg;
  fluid::FluidSolver fluid(fm, fluid::Communicator::kSelf);

  solid::SolidModel sm = plate_model();
  solid::SolidSystem system(sm);
  solid::SolidState state;
  state.resize(sm);
  solid::DynamicSettings ds;  // trapezoidal Newmark
  solid::DynamicIntegrator integrator(system, ds, {});
  integrator.start(state);
  fsi::Interface interface = fsi::Interface::shell_mid_surface(sm.mesh, [&] {
    std::vector<std::int32_t> cells(sm.mesh.num_cells());
    for (std::size_t k = 0; k < cells.size(); ++k) cells[k] = static_cast<std::int32_t>(k);
    return cells;
  }());
  ib::Body leaflet;
  leaflet.name = "plate";
  leaflet.kind = ib::SurfaceKind::kThin;
  leaflet.surface = interface.surface();
  ib::ImmersedBoundary bodies(fm.axes, fluid.layout(), {leaflet});
  fluid.set_immersed(bodies.constraints());
  fluid.initialize(0);

  fsi::CouplingSettings cs;
  cs.accelerator.kind = fsi::AcceleratorSettings::Kind::kIqnIls;
  cs.accelerator.reuse = 4;
  cs.tolerance = 1e-4;
  fsi::CoupledSolver coupled(fluid, bodies, 0, {&sm, &system, &integrator, &state},
                             std::move(interface), cs);
  const double dt = 0.05;
  double w = 0, w_previous = 0, force = 0;
  int total = 0, max_sub = 0, steps = 0;
  for (int step = 1; step <= 100; ++step) {
    const fsi::CouplingStepStats st = coupled.step(dt);
    ASSERT_TRUE(st.converged);
    ASSERT_EQ(st.residuals.size(), static_cast<std::size_t>(st.subiterations));
    total += st.subiterations;
    max_sub = std::max(max_sub, st.subiterations);
    steps = step;
    w_previous = w;
    w = centre_deflection(sm, state.u);
    force = st.force[0];
    if (step % 10 == 0)
      std::printf("t %.2f  centre deflection %.6e m  subiterations %d  force x %.5f N\n", st.time,
                  w, st.subiterations, force);
    if (step > 20 && std::abs(w - w_previous) < 2e-5 * std::abs(w)) break;
  }
  std::printf(
      "after %d steps: static %.6e m, coupled %.6e m (%+.3f %%); force on the plate "
      "%.5f N against dp A = 1 N; subiterations %.2f per step, max %d\n",
      steps, w_static, w, 100 * (w / w_static - 1), force, double(total) / steps, max_sub);
  EXPECT_GT(w_static, 0.0);
  // Both within the traction jump's accuracy across a thin body (closed-leaflet-leak:
  // 0.9924 Pa for 1 Pa on this grid).
  EXPECT_NEAR(w / w_static, 1.0, 0.02);
  EXPECT_NEAR(force, 1.0, 0.02);
  EXPECT_LT(double(total) / steps, 6.0);  // IQN-ILS with reuse: a few solves per step
}
