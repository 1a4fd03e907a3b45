#pragma once
// The ib::FlowView of a flow solver's current fields: what ib::compute_tractions and
// ib::control_volume_force read (the grid, the layout, the immersed constraints in effect,
// velocity and pressure on the rank's readable boxes, the fluid's properties and its body
// force at the solver's time). Header-only; solver/ib itself does not depend on the solver.
#include "solver/fluid/fluid_solver.hpp"
#include "solver/ib/traction.hpp"

namespace valvesim::fluid {

/// `fields` (solver.local_fields()) and `layout` (solver.layout()) must outlive the view, and
/// so must the solver (its model and constraints are referenced).
inline ib::FlowView flow_view(const FluidSolver& solver, const FluidSolver::LocalFields& fields,
                              const grid::StaggeredLayout& layout) {
  ib::FlowView view;
  view.axes = &solver.model().axes;
  view.layout = &layout;
  view.constraints = &solver.immersed();
  view.values = &fields.values;
  view.viscosity = solver.model().viscosity;
  view.density = solver.model().density;
  if (const auto& f = solver.model().body_force) {
    const double time = solver.time();
    view.body_force = [&f, time](const Eigen::Vector3d& x) { return f(x, time); };
  }
  return view;
}

}  // namespace valvesim::fluid
