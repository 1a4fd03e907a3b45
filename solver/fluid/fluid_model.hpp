#pragma once
// valvesim::fluid::FluidModel — everything the incompressible flow solver needs, as plain
// data: the grid axes, the fluid, the boundary conditions on the six box faces, body force,
// initial state and linear-solver settings. Built by the case layer (fluid_case.cpp) or by
// the coupling; no PETSc, no I/O.
#include <Eigen/Core>
#include <array>
#include <functional>
#include <string>

#include "solver/grid/axis.hpp"

namespace valvesim::fluid {

/// The six faces of the box, in the order xmin, xmax, ymin, ymax, zmin, zmax.
enum class Side { kXmin = 0, kXmax, kYmin, kYmax, kZmin, kZmax };
inline int direction(Side s) { return static_cast<int>(s) / 2; }
inline bool is_high(Side s) { return static_cast<int>(s) % 2 == 1; }
const char* side_name(Side s);

enum class BoundaryKind {
  kVelocity,    ///< Dirichlet velocity: walls (zero), moving walls, inlets
  kSlip,        ///< zero normal velocity, zero tangential stress
  kPeriodic,    ///< both faces of the direction must say so
  kPressure,    ///< fixed (or Windkessel-driven) pressure, zero normal velocity gradient
  kConvective,  ///< convective outflow du/dt + U du/dn = 0
};

using VectorField = std::function<Eigen::Vector3d(const Eigen::Vector3d& x, double t)>;
using ScalarField = std::function<double(const Eigen::Vector3d& x, double t)>;

struct BoundaryCondition {
  BoundaryKind kind = BoundaryKind::kVelocity;
  /// kVelocity: the velocity on the face [m/s]; empty = a wall at rest.
  VectorField velocity;
  /// kVelocity inlets given by a flow rate: the normal velocity into the domain is
  /// shape(x) * flow_rate(t) / integral(shape dA); `velocity` is then ignored.
  std::function<double(const Eigen::Vector3d& x)> inlet_shape;
  std::function<double(double t)> inlet_flow_rate;  ///< [m^3/s]
  /// kPressure: the pressure on the face [Pa] (may be updated between steps).
  double pressure = 0;
  /// kConvective: the convection speed [m/s]; <= 0 uses the mean outflow velocity.
  double convective_velocity = 0;
};

enum class PoissonPreconditioner { kPfmg, kSmg, kBoomerAmg, kGamg };

struct LinearSolverSettings {
  double rtol = 1e-10;
  double atol = 1e-14;
  int max_iterations = 500;
};

struct FluidSettings {
  PoissonPreconditioner poisson_pc = PoissonPreconditioner::kPfmg;
  LinearSolverSettings poisson{1e-10, 0, 500};
  LinearSolverSettings helmholtz{1e-12, 0, 500};
  /// Extra PETSc options ("-poisson_ksp_monitor ..."), applied before the solvers are set up.
  std::string petsc_options;
  /// Ghost layers of the velocity fields. Immersed bodies need 3: the image points of
  /// their ghost reconstruction reach up to 3 points from an owned point.
  int ghost_width = 1;
};

struct FluidModel {
  std::array<grid::Axis, 3> axes;
  double density = 1000;      ///< [kg/m^3]
  double viscosity = 3.5e-3;  ///< dynamic viscosity [Pa s]
  std::array<BoundaryCondition, 6> boundaries;
  VectorField body_force;        ///< acceleration [m/s^2]; empty = none
  VectorField initial_velocity;  ///< empty = at rest
  ScalarField initial_pressure;  ///< empty = zero
  FluidSettings settings;

  const BoundaryCondition& boundary(Side s) const { return boundaries[static_cast<int>(s)]; }
  BoundaryCondition& boundary(Side s) { return boundaries[static_cast<int>(s)]; }
};

}  // namespace valvesim::fluid
