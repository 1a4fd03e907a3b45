// Immersed bodies on 2 MPI ranks against 1 (STYLE.md 8): the same immersed-boundary flow is
// run once on both ranks (Communicator::kWorld) and once on each rank alone
// (Communicator::kSelf), and the velocity and pressure sampled at every cell centre must
// agree, and so must the surface tractions of every triangle side. Three flows: the
// circular Couette flow of immersed_flow_test.cpp (static bodies, a rotating-wall velocity
// field), a closed box stirred by a moving lid around a sphere that oscillates along x (the
// level sets are regenerated every step), and a thin plate deforming across a duct on the
// partition plane (vertex velocities; its two faces on different ranks), also with a trial
// step and FluidSolver::restore() before every step, as the coupled subiterations do. Three more
// cases compare the constraints themselves (point states, reconstruction stencils and values) of
// each rank's part of the grid with the serial ones, which locates a disagreement when the
// flows differ. Run under `mpiexec -np 2` (CTest test ib.mpi-ranks); on one rank the cases fail.
//
// Tolerance of the flows: 1e-8 of the velocity scale (and of the pressure scale rho U^2).
// Both runs solve the same discrete equations; they differ in the partition only: in the
// order of the floating-point sums of the Krylov reductions and in the coarse grids of
// BoomerAMG's parallel coarsening (the Poisson preconditioner of flows with bodies), so each
// step's linear solves (Poisson rtol 1e-10, Helmholtz 1e-12) stop at iterates that agree to
// about their tolerance, and a few dozen steps accumulate at most ~1e-9 (measured: 6e-13 in
// the velocity, 2e-11 in the pressure). A wrong state or stencil at a rank boundary changes
// the solution by O(h) there (1e-3 .. 1e-1 of U at these grids).
#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "common/mesh/surface_mesh.hpp"
#include "solver/fluid/flow_view.hpp"
#include "solver/fluid/fluid_solver.hpp"
#include "solver/ib/immersed_boundary.hpp"
#include "solver/ib/traction.hpp"
#include "tests/common/mpi_test_main.hpp"

using namespace valvesim;

namespace {

constexpr double kFlowTolerance = 1e-8;  // of the velocity (pressure) scale, see the top

int world_rank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

int world_size() {
  int s = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &s);
  return s;
}

double max_over_world(double v) {
  double out = 0;
  MPI_Allreduce(&v, &out, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  return out;
}

grid::Axis uniform(double lo, double hi, int n, bool periodic) {
  grid::AxisSpec s;
  s.lo = lo;
  s.hi = hi;
  s.cells = n;
  s.periodic = periodic;
  return grid::make_axis(s, {});
}

/// A flow with immersed bodies: the model, its bodies at t = 0, and how they move.
struct ImmersedCase {
  std::string name;
  fluid::FluidModel model;
  std::vector<ib::Body> bodies;
  double dt = 0;
  int steps = 0;
  double velocity_scale = 0;  // U [m/s]; the pressure scale is rho U^2
  /// Moves the bodies to time t (nullptr: static bodies).
  std::function<void(ib::ImmersedBoundary&, double t)> move;
  /// Before every step, a trial step to another position from the saved state, then the
  /// state restored (FluidSolver::state / restore, as the coupled subiterations do).
  bool trial_steps = false;
  /// ib::ImmersedOptions::close_gaps_cells of the bodies.
  int close_gaps = 0;
};

// Circular Couette flow between an inner cylinder rotating at omega 1 (a closed body with a
// rigid-rotation velocity field) and an outer cylinder at rest (a lumen), a slab periodic in
// z, n^2 x 4 cells, started from rest: the transient of immersed_flow_test.cpp.
ImmersedCase couette(int n, int steps) {
  const double r1 = 0.5, r2 = 1.0, omega = 1.0, half = 1.15, h = 2 * half / n;
  ImmersedCase c;
  c.name = "Couette";
  fluid::FluidModel& m = c.model;
  m.axes = {uniform(-half, half, n, false), uniform(-half, half, n, false),
            uniform(0, 4 * h, 4, true)};
  m.density = 1;
  m.viscosity = 1;
  m.boundaries[4].kind = m.boundaries[5].kind = fluid::BoundaryKind::kPeriodic;
  m.settings.ghost_width = 3;
  m.settings.poisson_pc = fluid::PoissonPreconditioner::kBoomerAmg;  // as with bodies in cases
  const Eigen::Vector3d base(0, 0, -1), axis(0, 0, 1);
  ib::Body inner;
  inner.name = "inner";
  inner.kind = ib::SurfaceKind::kSolid;
  inner.surface = mesh::make_cylinder_surface(base, axis, r1, 2 + 4 * h, 256, 2, true);
  inner.velocity_field = [omega](const Eigen::Vector3d& x) {
    return Eigen::Vector3d(-omega * x[1], omega * x[0], 0);
  };
  ib::Body outer;
  outer.name = "outer";
  outer.kind = ib::SurfaceKind::kLumen;
  outer.surface = mesh::make_cylinder_surface(base, axis, r2, 2 + 4 * h, 256, 2, false);
  c.bodies = {inner, outer};
  c.dt = 0.5 * h;
  c.steps = steps;
  c.velocity_scale = omega * r1;
  return c;
}

// A closed unit box (n^3 cells, walls at rest, the lid y = 1 moving at U = 1 along x,
// Re = 100) around a sphere of radius 0.2 whose centre oscillates along x:
// x_c(t) = 0.5 + A sin(w t), moving as a rigid body with that velocity.
ImmersedCase lid_driven_sphere(int n, int steps) {
  const double h = 1.0 / n, amplitude = 0.1, w = 4.0;
  const Eigen::Vector3d c0(0.5, 0.45, 0.5);
  ImmersedCase c;
  c.name = "lid-driven box with a moving sphere";
  fluid::FluidModel& m = c.model;
  m.axes = {uniform(0, 1, n, false), uniform(0, 1, n, false), uniform(0, 1, n, false)};
  m.density = 1;
  m.viscosity = 0.01;
  m.boundary(fluid::Side::kYmax).velocity = [](const Eigen::Vector3d&, double) {
    return Eigen::Vector3d(1, 0, 0);
  };
  m.settings.ghost_width = 3;
  m.settings.poisson_pc = fluid::PoissonPreconditioner::kBoomerAmg;
  ib::Body sphere;
  sphere.name = "sphere";
  sphere.kind = ib::SurfaceKind::kSolid;
  sphere.surface = mesh::make_sphere_surface(c0, 0.2, 3);
  sphere.velocity_field = [](const Eigen::Vector3d&) { return Eigen::Vector3d::Zero(); };
  const Eigen::Matrix3Xd rest = sphere.surface.points;
  c.bodies = {sphere};
  c.dt = 0.4 * h;
  c.steps = steps;
  c.velocity_scale = 1;
  c.move = [rest, amplitude, w](ib::ImmersedBoundary& bodies, double t) {
    Eigen::Matrix3Xd points = rest;
    points.row(0).array() += amplitude * std::sin(w * t);
    bodies.move_body(0, points);
    const double u = amplitude * w * std::cos(w * t);
    bodies.set_velocity_field(0, [u](const Eigen::Vector3d&) { return Eigen::Vector3d(u, 0, 0); });
  };
  return c;
}

// Moves body 0 from its vertices `rest` along x by A sin(w t) max(0, 1 - (y^2 + z^2) /
// 0.5), A = 0.02, w = 6, with the matching vertex velocities (as the coupling moves a
// leaflet).
std::function<void(ib::ImmersedBoundary&, double)> bulging(const Eigen::Matrix3Xd& rest) {
  return [rest](ib::ImmersedBoundary& bodies, double t) {
    const double amplitude = 0.02, w = 6.0;
    Eigen::Matrix3Xd points = rest;
    Eigen::Matrix3Xd velocity = Eigen::Matrix3Xd::Zero(3, rest.cols());
    for (Eigen::Index j = 0; j < rest.cols(); ++j) {
      const double shape =
          std::max(0.0, 1 - (rest(1, j) * rest(1, j) + rest(2, j) * rest(2, j)) / 0.5);
      points(0, j) += amplitude * std::sin(w * t) * shape;
      velocity(0, j) = amplitude * w * std::cos(w * t) * shape;
    }
    bodies.move_body(0, points, velocity);
  };
}

// A thin curved plate (a leaflet, kThin) across a square duct between pressures 1 Pa and 0
// (2n x n x n cells), its mid-surface x = 1 + 0.3 h + b (1 - (y^2 + z^2) / 0.98) over
// [-0.7, 0.7]^2 (reaching beyond the walls), deforming along x by A sin(w t) max(0, 1 -
// (y^2 + z^2) / 0.5) with the matching vertex velocities (as the coupling moves a leaflet),
// in the middle of the duct, where the 2-rank partition splits it: the two faces of the
// numerical thickness lie on different ranks.
ImmersedCase thin_plate_in_duct(int n, int steps) {
  const double h = 1.0 / n, bulge = 0.01;  // moved by bulging()
  ImmersedCase c;
  c.name = "thin plate moving across a duct";
  fluid::FluidModel& m = c.model;
  m.axes = {uniform(0, 2, 2 * n, false), uniform(-0.5, 0.5, n, false),
            uniform(-0.5, 0.5, n, false)};
  m.density = 1;
  m.viscosity = 0.05;
  m.boundaries[0].kind = m.boundaries[1].kind = fluid::BoundaryKind::kPressure;
  m.boundaries[0].pressure = 1.0;
  m.settings.ghost_width = 3;
  m.settings.poisson_pc = fluid::PoissonPreconditioner::kBoomerAmg;
  ib::Body plate;
  plate.name = "plate";
  plate.kind = ib::SurfaceKind::kThin;
  const int k = 20;
  plate.surface.points.resize(3, (k + 1) * (k + 1));
  for (int j = 0; j <= k; ++j)
    for (int i = 0; i <= k; ++i) {
      const double y = -0.7 + 1.4 * i / k, z = -0.7 + 1.4 * j / k;
      plate.surface.points.col(j * (k + 1) + i) =
          Eigen::Vector3d(1.0 + 0.3 * h + bulge * (1 - (y * y + z * z) / 0.98), y, z);
    }
  for (int j = 0; j < k; ++j)
    for (int i = 0; i < k; ++i) {
      const int a = j * (k + 1) + i, b = a + 1, cc = a + k + 2, d = a + k + 1;
      plate.surface.triangles.push_back({a, b, cc});
      plate.surface.triangles.push_back({a, cc, d});
    }
  const Eigen::Matrix3Xd rest = plate.surface.points;
  c.bodies = {plate};
  c.dt = 0.02;
  c.steps = steps;
  c.velocity_scale = 0.5;
  c.move = bulging(rest);
  return c;
}

// Two thin plates across the same duct (default numerical thickness: 2 h each), a flat one
// at x = 1 - 0.5 h - s / 2 and the curved, moving one of thin_plate_in_duct at
// x = 1 - 0.5 h + s / 2 + b (1 - (y^2 + z^2) / 0.98), s = 2.6 h: between their numerical
// thicknesses a gap of 0.6 h around the cell centres x = 1 - 0.5 h at the duct's walls,
// 0.76 h at its centre, moving by up to 0.32 h as the curved plate moves (coapting
// leaflets), with close_gaps = 1: the closed cells lie beside the 2-rank partition's split
// at x = 1.
// `shift` moves both plates by that many cells along x: 3 puts the closed cells at the
// edge of the other rank's readable box (ghost width 3), where that rank decides them from
// the cells of its enlarged evaluation box alone.
ImmersedCase coapting_plates_in_duct(int n, int steps, int shift = 0) {
  ImmersedCase c = thin_plate_in_duct(n, steps);
  c.name = "coapting plates in a duct (gaps of one cell closed), shifted by " +
           std::to_string(shift) + " cells";
  c.close_gaps = 1;
  const double h = 1.0 / n, s = 2.6 * h, x0 = 1 - 0.5 * h + shift * h;
  ib::Body& moving = c.bodies[0];
  // thin_plate_in_duct's plate lies at x = 1 + 0.3 h + bulge(y, z).
  moving.surface.points.row(0).array() += x0 - 1 + 0.5 * s - 0.3 * h;
  ib::Body flat = moving;
  flat.name = "flat plate";
  flat.surface.points.row(0).setConstant(x0 - 0.5 * s);
  const Eigen::Matrix3Xd rest = moving.surface.points;
  c.bodies.push_back(flat);  // (moving is not valid after this)
  c.move = bulging(rest);
  return c;
}

std::vector<Eigen::Vector3d> cell_centres(const std::array<grid::Axis, 3>& axes) {
  std::vector<Eigen::Vector3d> pts;
  for (int k = 0; k < axes[2].cells(); ++k)
    for (int j = 0; j < axes[1].cells(); ++j)
      for (int i = 0; i < axes[0].cells(); ++i)
        pts.emplace_back(axes[0].center(i), axes[1].center(j), axes[2].center(k));
  return pts;
}

struct FlowResult {
  std::vector<Eigen::Vector4d> samples;  // u, v, w, p at the cell centres
  int ranks = 0;
  // Surface tractions of every body, per triangle and side (3 components and the valid
  // flag), merged over the ranks: each side is evaluated by one rank.
  std::vector<std::vector<double>> tractions;
};

FlowResult run_flow(const ImmersedCase& c, fluid::Communicator comm) {
  fluid::FluidSolver solver(c.model, comm);
  ib::ImmersedOptions options;
  options.close_gaps_cells = c.close_gaps;
  ib::ImmersedBoundary bodies(c.model.axes, solver.layout(), c.bodies, options);
  if (c.move) c.move(bodies, 0);
  solver.set_immersed(bodies.constraints());
  solver.initialize(0);
  for (int k = 0; k < c.steps; ++k) {
    if (c.trial_steps) {
      const fluid::FluidSolver::State start = solver.state();
      c.move(bodies, (k + 1.5) * c.dt);
      solver.set_immersed(bodies.constraints());
      solver.step(c.dt);
      solver.restore(start);
    }
    if (c.move) {  // the constraints of the step's end time
      c.move(bodies, (k + 1) * c.dt);
      solver.set_immersed(bodies.constraints());
    }
    solver.step(c.dt);
  }
  FlowResult out{solver.sample(cell_centres(c.model.axes)), solver.ranks(), {}};
  const auto fields = solver.local_fields();
  const auto layout = solver.layout();
  const ib::FlowView view = fluid::flow_view(solver, fields, layout);
  for (std::size_t b = 0; b < bodies.bodies().size(); ++b) {
    const ib::SurfaceTractions tr =
        ib::compute_tractions(view, bodies.bodies()[b], bodies.half_thickness(b));
    const std::size_t nt = bodies.bodies()[b].surface.num_triangles();
    std::vector<double> merged(8 * nt, 0.0);
    for (std::size_t t = 0; t < nt; ++t)
      for (int side = 0; side < 2; ++side) {
        if (!tr.valid[side][t]) continue;
        for (int d = 0; d < 3; ++d)
          merged[8 * t + 4 * side + d] = tr.traction[side](d, static_cast<Eigen::Index>(t));
        merged[8 * t + 4 * side + 3] = 1;
      }
    solver.sum_over_ranks(merged.data(), static_cast<int>(merged.size()));
    out.tractions.push_back(std::move(merged));
  }
  return out;
}

struct Agreement {
  double velocity = 0;        // max |u(2 ranks) - u(1 rank)| / U, max over ranks
  double pressure = 0;        // max |p - p_mean| difference / (rho U^2), max over ranks
  double velocity_range = 0;  // max |u| / U (the flow is not trivial)
};

Agreement compare(const ImmersedCase& c, const FlowResult& world, const FlowResult& self) {
  const double u = c.velocity_scale, p = c.model.density * u * u;
  double mean_world = 0, mean_self = 0;
  for (std::size_t q = 0; q < world.samples.size(); ++q) {
    mean_world += world.samples[q][3] / static_cast<double>(world.samples.size());
    mean_self += self.samples[q][3] / static_cast<double>(self.samples.size());
  }
  Agreement a;
  for (std::size_t q = 0; q < world.samples.size(); ++q) {
    const Eigen::Vector4d& x = world.samples[q];
    const Eigen::Vector4d& y = self.samples[q];
    a.velocity = std::max(a.velocity, (x.head<3>() - y.head<3>()).cwiseAbs().maxCoeff() / u);
    a.pressure = std::max(a.pressure, std::abs((x[3] - mean_world) - (y[3] - mean_self)) / p);
    a.velocity_range = std::max(a.velocity_range, x.head<3>().cwiseAbs().maxCoeff() / u);
  }
  a.velocity = max_over_world(a.velocity);
  a.pressure = max_over_world(a.pressure);
  a.velocity_range = max_over_world(a.velocity_range);
  return a;
}

void expect_same_flow(const ImmersedCase& c) {
  ASSERT_GE(world_size(), 2) << "this test compares 2 ranks with 1: run it under mpiexec -np 2";
  const FlowResult world = run_flow(c, fluid::Communicator::kWorld);
  const FlowResult self = run_flow(c, fluid::Communicator::kSelf);
  ASSERT_EQ(world.ranks, world_size());
  ASSERT_EQ(self.ranks, 1);
  const Agreement a = compare(c, world, self);
  if (world_rank() == 0) {
    std::printf(
        "%s, %d steps, %zu cell centres: max |u(%d ranks) - u(1 rank)| / U = %.3e, "
        "max |dp| / (rho U^2) = %.3e (tolerance %.0e); max |u| / U = %.3f\n",
        c.name.c_str(), c.steps, world.samples.size(), world.ranks, a.velocity, a.pressure,
        kFlowTolerance, a.velocity_range);
  }
  EXPECT_GT(a.velocity_range, 0.05) << "the flow should not be at rest";
  EXPECT_LE(a.velocity, kFlowTolerance);
  EXPECT_LE(a.pressure, kFlowTolerance);
  // Tractions: every side evaluated exactly once over the ranks, where the serial run
  // evaluates it, with the same value (scale rho U^2, as the pressure). (The Couette slab's
  // triangles have their centroids outside the slab: none is evaluated there.)
  ASSERT_EQ(world.tractions.size(), self.tractions.size());
  double traction = 0;
  long sides = 0, mismatched = 0;
  for (std::size_t b = 0; b < world.tractions.size(); ++b)
    for (std::size_t k = 0; k < world.tractions[b].size(); k += 4) {
      const double vw = world.tractions[b][k + 3], vs = self.tractions[b][k + 3];
      if (vs != 0) ++sides;
      if (vw != vs) ++mismatched;
      for (int d = 0; d < 3; ++d)
        traction =
            std::max(traction, std::abs(world.tractions[b][k + d] - self.tractions[b][k + d]));
    }
  traction /= c.model.density * c.velocity_scale * c.velocity_scale;
  if (world_rank() == 0)
    std::printf(
        "  tractions: %ld sides evaluated, %ld evaluated on another count of ranks, "
        "max |t(2 ranks) - t(1 rank)| / (rho U^2) = %.3e\n",
        sides, mismatched, traction);
  EXPECT_EQ(mismatched, 0);
  EXPECT_LE(traction, kFlowTolerance);
}

// --- the constraints of each rank's part of the grid against the serial ones ---------------

// Point states must agree on every point the rank reads, with one exception: a non-fluid
// point on the outermost layer of the rank's readable box whose only fluid neighbours lie
// outside the box is marked solid there, where the serial run (which sees the neighbour)
// marks it ghost. Both are non-fluid, which is all the flow solver distinguishes; the
// reconstruction stencils, which skip solid points, are compared in full below.
struct ConstraintMismatch {
  long states = 0;       // readable points whose state differs (outer-layer ghost/solid aside)
  long outer_layer = 0;  // outer-layer points that are ghost in serial and solid here
  long rows = 0;         // owned constrained points whose row differs (or is missing)
  double weight = 0;     // max |weight difference| over rows with the same stencil points
  double value = 0;      // max |value difference| [m/s]
  double cut = 0;        // max |difference| of the apertures and flux weights (relative to
                         // max(1, |weight|); inner points)
  double flux = 0;       // max |boundary flux difference| of the inner cells [m^3/s]
  std::string first;     // where the first mismatch is
  long compared_states = 0, compared_rows = 0;
};

std::string where(int c, const grid::GridIndex& i, const grid::StaggeredLayout& l) {
  return "set " + std::to_string(c) + " point (" + std::to_string(i[0]) + ", " +
         std::to_string(i[1]) + ", " + std::to_string(i[2]) + "), owned box [" +
         std::to_string(l.owned[c].lo[0]) + ".." + std::to_string(l.owned[c].hi[0]) + ") x [" +
         std::to_string(l.owned[c].lo[1]) + ".." + std::to_string(l.owned[c].hi[1]) + ") x [" +
         std::to_string(l.owned[c].lo[2]) + ".." + std::to_string(l.owned[c].hi[2]) + ")";
}

ConstraintMismatch compare_constraints(const grid::ImmersedConstraints& part,
                                       const grid::StaggeredLayout& pl,
                                       const grid::ImmersedConstraints& whole,
                                       const grid::StaggeredLayout& wl) {
  ConstraintMismatch m;
  auto note = [&](const std::string& s) {
    if (m.first.empty()) m.first = s;
  };
  for (int c = 0; c < 4; ++c) {
    const grid::IndexBox& r = pl.readable[c];
    grid::GridIndex i;
    for (i[2] = r.lo[2]; i[2] < r.hi[2]; ++i[2])
      for (i[1] = r.lo[1]; i[1] < r.hi[1]; ++i[1])
        for (i[0] = r.lo[0]; i[0] < r.hi[0]; ++i[0]) {
          if (!wl.readable[c].contains(i)) continue;
          ++m.compared_states;
          const auto a = part.state[c][static_cast<std::size_t>(r.linear(i))];
          const auto b = whole.state[c][static_cast<std::size_t>(wl.readable[c].linear(i))];
          bool outer = false;
          for (int d = 0; d < 3; ++d) outer = outer || i[d] == r.lo[d] || i[d] == r.hi[d] - 1;
          const auto pk = static_cast<std::size_t>(r.linear(i));
          const auto wk = static_cast<std::size_t>(wl.readable[c].linear(i));
          if (!outer && part.cut_cell() && whole.cut_cell()) {
            if (c < 3) {
              m.cut = std::max(m.cut, std::abs(part.aperture[c][pk] - whole.aperture[c][wk]));
              const double fa = part.flux_weight[c][pk], fb = whole.flux_weight[c][wk];
              m.cut = std::max(m.cut, std::abs(fa - fb) / std::max(1.0, std::abs(fb)));
            } else {
              m.flux = std::max(m.flux, std::abs(part.boundary_flux[pk] - whole.boundary_flux[wk]));
            }
          }
          if (outer && a == grid::PointState::kSolid && b == grid::PointState::kGhost) {
            ++m.outer_layer;
          } else if (a != b) {
            ++m.states;
            note("state of " + where(c, i, pl) + ": " + std::to_string(static_cast<int>(a)) +
                 " on this rank, " + std::to_string(static_cast<int>(b)) + " serial");
          }
        }
  }
  for (int c = 0; c < 3; ++c) {
    const grid::IndexBox& wr = wl.readable[c];
    std::vector<long> row_of(static_cast<std::size_t>(wr.size()), -1);
    for (std::size_t k = 0; k < whole.rows[c].size(); ++k)
      row_of[static_cast<std::size_t>(wr.linear(whole.rows[c][k].index))] = static_cast<long>(k);
    for (const grid::ConstrainedPoint& a : part.rows[c]) {
      ++m.compared_rows;
      const long k = row_of[static_cast<std::size_t>(wr.linear(a.index))];
      if (k < 0) {
        ++m.rows;
        note("row of " + where(c, a.index, pl) + ": constrained on this rank only");
        continue;
      }
      const grid::ConstrainedPoint& b = whole.rows[c][static_cast<std::size_t>(k)];
      bool same = a.terms == b.terms;
      const grid::StencilTerm* sa = part.stencil(c, a);
      const grid::StencilTerm* sb = whole.stencil(c, b);
      for (int t = 0; same && t < a.terms; ++t) same = sa[t].index == sb[t].index;
      if (!same) {
        ++m.rows;
        note("stencil of " + where(c, a.index, pl) + ": " + std::to_string(a.terms) +
             " terms on this rank, " + std::to_string(b.terms) + " serial");
        continue;
      }
      for (int t = 0; t < a.terms; ++t)
        m.weight = std::max(m.weight, std::abs(sa[t].weight - sb[t].weight));
      m.value = std::max(m.value, std::abs(a.value - b.value));
    }
  }
  return m;
}

void expect_same_constraints(const ImmersedCase& c, double t) {
  ASSERT_GE(world_size(), 2) << "this test compares 2 ranks with 1: run it under mpiexec -np 2";
  const fluid::FluidSolver world(c.model, fluid::Communicator::kWorld);
  const fluid::FluidSolver self(c.model, fluid::Communicator::kSelf);
  // With the cut-cell balance, so that its apertures and fluxes are compared too.
  ib::ImmersedOptions options;
  options.cut_cell = true;
  options.close_gaps_cells = c.close_gaps;
  ib::ImmersedBoundary part(c.model.axes, world.layout(), c.bodies, options);
  ib::ImmersedBoundary whole(c.model.axes, self.layout(), c.bodies, options);
  if (c.move) {
    c.move(part, t);
    c.move(whole, t);
  }
  const ConstraintMismatch m =
      compare_constraints(part.constraints(), world.layout(), whole.constraints(), self.layout());
  if (c.close_gaps > 0) {
    EXPECT_GT(whole.closed_cells(), 0) << "the case should close gaps";
  }
  const std::string at = c.move ? " at t = " + std::to_string(t) : "";
  const double states = max_over_world(static_cast<double>(m.states));
  const double rows = max_over_world(static_cast<double>(m.rows));
  const double weight = max_over_world(m.weight);
  const double value = max_over_world(m.value);
  const double cut = max_over_world(m.cut);
  const double flux = max_over_world(m.flux);
  for (int r = 0; r < world_size(); ++r) {
    MPI_Barrier(MPI_COMM_WORLD);
    if (r != world_rank()) continue;
    std::printf(
        "%s%s, rank %d: %ld of %ld states (and %ld outer-layer ghost/solid) and %ld of %ld "
        "rows differ from the serial ones; max |weight difference| %.2e, max |value "
        "difference| %.2e m/s; cut cells: max |aperture, flux weight difference| %.2e, max "
        "|boundary flux difference| %.2e m^3/s%s%s\n",
        c.name.c_str(), at.c_str(), r, m.states, m.compared_states, m.outer_layer, m.rows,
        m.compared_rows, m.weight, m.value, m.cut, m.flux,
        m.first.empty() ? "" : "; first: ", m.first.c_str());
    std::fflush(stdout);
  }
  // The level sets are evaluated at the same coordinates on every partition; only the
  // CGAL search path (its hints) depends on the block, so phi, the normals and the weights
  // agree to round-off.
  EXPECT_EQ(states, 0);
  EXPECT_EQ(rows, 0);
  EXPECT_LE(weight, 1e-12);
  EXPECT_LE(value, 1e-12 * c.velocity_scale);
  EXPECT_LE(cut, 1e-9);
  double h = 1;
  for (const auto& a : c.model.axes) h = std::min(h, a.min_width());
  EXPECT_LE(flux, 1e-12 * c.velocity_scale * h * h);
}

}  // namespace

TEST(ImmersedMpi, CouetteConstraintsOfEachRankMatchTheSerialOnes) {
  expect_same_constraints(couette(24, 0), 0);
}

TEST(ImmersedMpi, MovingSphereConstraintsOfEachRankMatchTheSerialOnes) {
  const ImmersedCase c = lid_driven_sphere(24, 0);
  for (double t : {0.0, 0.1, 0.25, 0.4}) expect_same_constraints(c, t);
}

TEST(ImmersedMpi, MovingThinPlateConstraintsOfEachRankMatchTheSerialOnes) {
  const ImmersedCase c = thin_plate_in_duct(16, 0);
  for (double t : {0.0, 0.1, 0.25, 0.4}) expect_same_constraints(c, t);
}

TEST(ImmersedMpi, CoaptingPlatesWithClosedGapsMatchTheSerialConstraints) {
  for (int shift : {0, -3, 3}) {
    const ImmersedCase c = coapting_plates_in_duct(16, 0, shift);
    for (double t : {0.0, 0.1, 0.25, 0.4}) expect_same_constraints(c, t);
  }
}

TEST(ImmersedMpi, CoaptingPlatesWithClosedGapsFlowTheSameOnTwoRanksAndOne) {
  expect_same_flow(coapting_plates_in_duct(16, 20));
}

TEST(ImmersedMpi, ThinPlateMovingAcrossADuctIsTheSameOnTwoRanksAndOne) {
  expect_same_flow(thin_plate_in_duct(16, 20));
}

TEST(ImmersedMpi, ThinPlateWithTrialStepsAndRestoresIsTheSameOnTwoRanksAndOne) {
  ImmersedCase c = thin_plate_in_duct(16, 10);
  c.name += " (a trial step and a restore before each step)";
  c.trial_steps = true;
  expect_same_flow(c);
}

TEST(ImmersedMpi, CouetteFlowIsTheSameOnTwoRanksAndOne) { expect_same_flow(couette(24, 40)); }

TEST(ImmersedMpi, LidDrivenBoxWithAMovingSphereIsTheSameOnTwoRanksAndOne) {
  expect_same_flow(lid_driven_sphere(24, 30));
}

int main(int argc, char** argv) { return test::run_all_tests_on_every_rank(argc, argv); }
