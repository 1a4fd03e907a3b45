#pragma once
// The coupled test case of tests/fsi: a flexible plate (one layer of 14 x 14 solid-shell
// cells, 1.4 x 1.4 x 0.02, SVK E = 1.6e5 Pa, nu = 0.3, rho = 50, clamped at its edges beyond
// the duct walls) across a square duct (x in [0, 2], y, z in [-0.5, 0.5], 2n x n x n cells,
// rho = 1, mu = 1) between fixed pressures 1 Pa (xmin) and 0 (xmax). Everything the coupled
// solver refers to lives in one object with stable addresses.
#include <cmath>
#include <memory>
#include <vector>

#include "common/mesh/generators.hpp"
#include "solver/fluid/fluid_solver.hpp"
#include "solver/fsi/coupled_solver.hpp"
#include "solver/ib/immersed_boundary.hpp"
#include "solver/solid/solid_solver.hpp"

namespace valvesim::test {

inline constexpr double kPlateX = 1.0 + 0.3 / 16;  // mid-surface, off the grid planes
inline constexpr double kHalfSpan = 0.7;           // plate [-0.7, 0.7]^2, duct [-0.5, 0.5]^2

// The plate: make_plate's (X, Y, Z) -> (kPlateX + Z, X, Y), a rotation, so its top face
// (zeta = +1) faces downstream (+x).
inline solid::SolidModel plate_model() {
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

inline bool inside_duct(const Eigen::Vector3d& x) {
  return std::abs(x[1]) < 0.5 && std::abs(x[2]) < 0.5;
}

// Mean x-displacement of the nodes on the plate's centre line through the thickness.
inline double centre_deflection(const solid::SolidModel& m, const Eigen::VectorXd& u) {
  double sum = 0;
  int count = 0;
  for (Eigen::Index j = 0; j < m.mesh.points.cols(); ++j)
    if (std::hypot(m.mesh.points(1, j), m.mesh.points(2, j)) < 1e-9) {
      sum += u[3 * j];
      ++count;
    }
  return sum / count;
}

inline fluid::FluidModel duct_model(int n, double poisson_rtol) {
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
  fm.settings.poisson.rtol = poisson_rtol;
  return fm;
}

struct PlateCase {
  fluid::FluidModel fm;
  fluid::FluidSolver fluid;
  solid::SolidModel sm;
  solid::SolidSystem system;
  solid::SolidState state;
  solid::DynamicIntegrator integrator;
  std::unique_ptr<ib::ImmersedBoundary> bodies;
  std::unique_ptr<fsi::CoupledSolver> coupled;

  PlateCase(int n, fluid::Communicator comm, const fsi::CouplingSettings& cs,
            double poisson_rtol = 1e-10)
      : fm(duct_model(n, poisson_rtol)),
        fluid(fm, comm),
        sm(plate_model()),
        system(sm),
        integrator(system, solid::DynamicSettings{}, {}) {  // trapezoidal Newmark
    state.resize(sm);
    integrator.start(state);
    std::vector<std::int32_t> cells(sm.mesh.num_cells());
    for (std::size_t k = 0; k < cells.size(); ++k) cells[k] = static_cast<std::int32_t>(k);
    fsi::Interface interface = fsi::Interface::shell_mid_surface(sm.mesh, cells);
    ib::Body leaflet;
    leaflet.name = "plate";
    leaflet.kind = ib::SurfaceKind::kThin;
    leaflet.surface = interface.surface();
    bodies = std::make_unique<ib::ImmersedBoundary>(fm.axes, fluid.layout(),
                                                    std::vector<ib::Body>{leaflet});
    fluid.set_immersed(bodies->constraints());
    fluid.initialize(0);
    coupled = std::make_unique<fsi::CoupledSolver>(
        fluid, *bodies, 0, fsi::SolidPart{&sm, &system, &integrator, &state}, std::move(interface),
        cs);
  }
  PlateCase(const PlateCase&) = delete;
  PlateCase& operator=(const PlateCase&) = delete;
};

}  // namespace valvesim::test
