// The `fluid:` section of a case file: every key declared once with its default, range,
// unit and help (printed by `valvesim case --print-defaults`). Format and examples:
// docs/fluid-case-format.md.
#include "solver/fluid/case/fluid_case.hpp"
#include "solver/fluid/case/immersed_bodies.hpp"

namespace valvesim::fluid {
namespace {

using config::Range;
using config::Schema;

Schema axis_schema(const char* name) {
  Schema a;
  a.real_vector("range", config::required, 2, "m",
                std::string("[min, max] of the box along ") + name)
      .integer("cells", 0, "uniform cells along this direction (0: stretched, give core/spacing)",
               {0, 100000})
      .real_vector("core", config::optional, 2, "m",
                   "[lo, hi] of the uniform core box (stretched grids)")
      .real("spacing", 0.0, "m", "cell size in the core box (stretched grids)",
            Range::non_negative())
      .real("growth", 1.05, "", "ratio of neighbouring cell sizes outside the core",
            Range::closed(1.0, 1.5))
      .real("max_spacing", 0.0, "m", "largest cell size outside the core (0: no cap)",
            Range::non_negative());
  return a;
}

Schema boundary_schema() {
  Schema wall, slip, periodic, inlet, pressure, windkessel, convective;
  wall.string("u", "0", "x velocity of the wall [m/s], formula of x, y, z, t")
      .string("v", "0", "y velocity of the wall [m/s], formula of x, y, z, t")
      .string("w", "0", "z velocity of the wall [m/s], formula of x, y, z, t");
  inlet
      .string("profile", "uniform", "shape of the normal velocity over the face",
              {"uniform", "parabolic", "table"})
      .string("table", "",
              "profile: table -- CSV with columns a, b, value (a, b: the two "
              "in-plane coordinates in x, y, z order)")
      .string("flow_rate", "", "flow rate into the domain [m^3/s], formula of t")
      .string("flow_rate_table", "", "flow rate [m^3/s] from a CSV with columns t, Q")
      .boolean("periodic_table", false, "repeat the flow-rate table with its own period")
      .string("mean_velocity", "", "mean normal velocity into the domain [m/s], formula of t")
      .string("u", "",
              "full inlet velocity [m/s], formula of x, y, z, t (with v, w; "
              "instead of a profile)")
      .string("v", "", "y velocity (with u, w)")
      .string("w", "", "z velocity (with u, v)");
  pressure.string("pressure", "0", "pressure on the face [Pa], formula of t");
  windkessel
      .real("proximal_resistance", 7.7e6, "Pa*s/m^3", "Rp (Laskey 1990, valve-data.md 3)",
            Range::non_negative())
      .real("compliance", 1.154e-8, "m^3/Pa", "C", Range::positive())
      .real("distal_resistance", 1.185e8, "Pa*s/m^3", "Rd", Range::positive())
      .real("venous_pressure", 0.0, "Pa", "distal (venous) pressure")
      .real("initial_pressure", 0.0, "Pa", "initial capacitor pressure");
  convective.real("velocity", 0.0, "m/s",
                  "convection speed of the outflow condition (0: the local normal velocity)",
                  Range::non_negative());
  Schema b;
  b.one_of("type", "boundary condition",
           {{"wall", wall},
            {"slip", slip},
            {"periodic", periodic},
            {"inlet", inlet},
            {"pressure", pressure},
            {"windkessel", windkessel},
            {"convective", convective}});
  return b;
}

}  // namespace

config::Schema fluid_case_schema() {
  Schema grid;
  grid.section("x", axis_schema("x"), "grid along x", config::required)
      .section("y", axis_schema("y"), "grid along y", config::required)
      .section("z", axis_schema("z"), "grid along z", config::required);
  Schema fluid;
  fluid
      .real("density", 1060.0, "kg/m^3", "fluid density (blood: 1050-1060, valve-data.md 3)",
            Range::positive())
      .real("viscosity", 3.5e-3, "Pa*s", "dynamic viscosity (blood: 3.5 mPa s, valve-data.md 3)",
            Range::positive());
  Schema boundaries;
  for (const char* side : {"xmin", "xmax", "ymin", "ymax", "zmin", "zmax"})
    boundaries.section(side, boundary_schema(), std::string("condition on the ") + side + " face",
                       config::required);
  Schema force;
  force.string("x", "0", "x acceleration [m/s^2], formula of x, y, z, t")
      .string("y", "0", "y acceleration [m/s^2]")
      .string("z", "0", "z acceleration [m/s^2]");
  Schema initial;
  initial.string("u", "0", "initial x velocity [m/s], formula of x, y, z")
      .string("v", "0", "initial y velocity [m/s]")
      .string("w", "0", "initial z velocity [m/s]")
      .string("p", "0", "initial pressure [Pa]");
  Schema time;
  time.real("end_time", config::required, "s", "simulated time to reach", Range::positive())
      .real("time_step", 0.0, "s", "fixed time step (0: adaptive from the CFL number)",
            Range::non_negative())
      .real("cfl", 0.5, "", "convective CFL number of adaptive steps", Range::open(0, 2))
      .real("max_time_step", 0.0, "s", "upper bound of adaptive steps (0: none)",
            Range::non_negative())
      .real("min_time_step", 0.0, "s",
            "lower bound of adaptive steps; a smaller step stops the "
            "run (0: none)",
            Range::non_negative())
      .real("initial_time_step", 0.0, "s",
            "first adaptive step when the fluid starts at rest (0: max_time_step)",
            Range::non_negative())
      .real("viscous_number", 0.0, "",
            "optional viscous bound dt <= viscous_number h_min^2 / nu (0: none; Crank-Nicolson "
            "is stable without it)",
            Range::non_negative())
      .real("max_growth", 1.2, "", "largest ratio of consecutive adaptive steps",
            Range::closed(1.0, 2.0))
      .real("steady_tolerance", 0.0, "1/s",
            "stop when max |du/dt| / U_ref falls below this (0: run to end_time)",
            Range::non_negative())
      .real("reference_velocity", 1.0, "m/s", "U_ref of the steady-state test", Range::positive())
      .integer("max_steps", 0, "stop after this many steps (0: no limit)", {0, 1000000000});
  Schema linear;
  linear
      .real("rtol", 1e-10, "", "residual tolerance relative to the right-hand side",
            Range::open(0, 1))
      .real("atol", 0.0, "",
            "absolute residual tolerance (0: none; the Poisson right-hand side "
            "scales with cell volumes, so keep it 0 in SI units)",
            Range::non_negative())
      .integer("max_iterations", 500, "iteration limit (a solve that hits it is an error)",
               {1, 100000});
  Schema poisson = linear;
  poisson.string("preconditioner", "auto",
                 "auto: BoomerAMG with immersed bodies, PFMG without; hypre PFMG / SMG "
                 "(structured multigrid), hypre BoomerAMG, or PETSc GAMG",
                 {"auto", "pfmg", "smg", "boomeramg", "gamg"});
  Schema helmholtz;
  helmholtz
      .real("rtol", 1e-12, "", "residual tolerance relative to the right-hand side",
            Range::open(0, 1))
      .real("atol", 0.0, "", "absolute residual tolerance (0: none)", Range::non_negative())
      .integer("max_iterations", 500, "iteration limit", {1, 100000});
  Schema immersed;
  immersed
      .string("reconstruction", "least-squares",
              "ghost values of immersed bodies: linear along the surface normal through "
              "one image point, quadratic through two, or least-squares (a quadratic fitted "
              "to the fluid points near the surface with the body's velocity on it; "
              "docs/immersed-boundaries.md)",
              {"linear", "quadratic", "least-squares"})
      .string("mass_balance", "cut-cell",
              "mass balance of the cells an immersed surface cuts, in the pressure Poisson "
              "problem: cut-cell (face apertures and the fluid part's mean velocity from "
              "the level set, and the flux of the body's motion; Seo & Mittal 2011) or "
              "staircase (whole cell faces; docs/immersed-boundaries.md)",
              {"cut-cell", "staircase"})
      .integer("close_gaps", 0,
               "coaptation: fluid cells in a run of at most this many cells along an axis "
               "between two body cells are taken as body, with their faces (gaps the grid "
               "does not resolve, e.g. between coapting leaflets; 0: off; "
               "docs/immersed-boundaries.md)",
               {0, 2})
      .boolean("traction_wall_gradient", true,
               "surface tractions: constrain the least-squares pressure fit's normal "
               "derivative at the surface by the normal momentum balance at a no-slip wall, "
               "dp/dn = (mu lap u + rho f - rho a_body) . n (docs/immersed-boundaries.md)");
  Schema solver;
  solver.section("poisson", poisson, "pressure Poisson solve (CG)")
      .section("immersed", immersed, "immersed-boundary reconstruction")
      .section("helmholtz", helmholtz, "implicit viscous solves (BiCGStab, Jacobi)")
      .string("petsc_options", "",
              "extra PETSc options, e.g. \"-poisson_ksp_monitor\" (prefixes poisson_, helmholtz_)");
  Schema probe;
  probe.string("name", config::required, "probe name (CSV column prefix)")
      .real_vector("point", config::required, 3, "m", "position");
  Schema plane;
  plane.string("name", config::required, "plane name")
      .string("axis", config::required, "normal direction", {"x", "y", "z"})
      .real("position", config::required, "m", "coordinate of the plane along its axis");
  Schema output;
  output.string("folder", "results", "output folder (relative to the case file)")
      .real("interval", 0.0, "s", "simulated time between field outputs (0: the last step only)",
            Range::non_negative())
      .boolean("fields", true, "write HDF5 + XDMF fields")
      .real("checkpoint_interval", 0.0, "s",
            "simulated time between checkpoints (0: the last step only)", Range::non_negative())
      .integer("log_interval", 10, "steps between progress lines", {1, 1000000})
      .list("probes", probe, "point probes of u, v, w, p (probes.csv)")
      .list("planes", plane, "plane averages of u, v, w, p (planes.csv)");
  Schema s;
  s.section("grid", grid, "the box and its grid", config::required)
      .section("fluid", fluid, "fluid properties")
      .section("boundaries", boundaries, "conditions on the six box faces", config::required)
      .section("body_force", force, "body force per unit mass")
      .section("initial", initial, "initial state")
      .section("time", time, "time stepping", config::required)
      .section("solver", solver, "linear solvers")
      .section("output", output, "results")
      .list("bodies", body_schema(),
            "immersed bodies: closed solids, vessel lumens and thin leaflets (sharp interface)")
      .string("restart_from", "", "checkpoint to continue from (relative to the case file)");
  return s;
}

}  // namespace valvesim::fluid
