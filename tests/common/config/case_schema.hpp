#pragma once
// A case-file schema shaped like valvesim's, shared by the config tests.
#include <algorithm>
#include <cmath>
#include <string>

#include "common/config/config.hpp"
#include "common/core/error.hpp"

namespace valvesim::config::testing {

inline Schema case_schema() {
  Schema fung;
  fung.real("c", 10e3, "Pa", "Fung stiffness parameter", Range::positive())
      .real_vector("b", {1.0, 2.0, 0.5}, 3, "", "Fung exponents b1, b2, b3", Range::non_negative());
  Schema svk;
  svk.real("E", required, "Pa", "Young's modulus", Range::positive())
      .real("nu", 0.45, "", "Poisson's ratio", Range{-1.0, 0.5, false, false});
  Schema material;
  material.real("rho", 1100.0, "kg/m^3", "leaflet density", Range::positive())
      .one_of("type", "constitutive law of the leaflets", {{"fung", fung}, {"svk", svk}})
      .boolean("incompressible", false, "enforce incompressibility");

  Schema load;
  load.string("name", required, "node set the load acts on")
      .string("kind", "pressure", "kind of load", {"pressure", "traction"})
      .real("value", 0.0, "Pa", "load magnitude")
      .real("ramp_time", optional, "s", "time over which the load is ramped up", Range::positive());

  Schema solid;
  solid.real("thickness", 0.5e-3, "m", "leaflet thickness", Range::positive())
      .integer("gauss_points", 2, "Gauss points through the thickness", {1, 5})
      .real("E11E11", 0.0, "Pa", "fibre-fibre modulus")
      .section("material", material, "leaflet material")
      .list("loads", load, "loads on the leaflets");

  Schema fluid;
  fluid.real("viscosity", 3.5e-3, "Pa*s", "dynamic viscosity of blood", Range::positive())
      .real("density", 1060.0, "kg/m^3", "blood density", Range::positive())
      .real("inflow", 450e-6, "m^3/s", "peak inflow rate", Range::non_negative());

  Schema time;
  time.real("dt", 1e-4, "s", "time step", Range::positive())
      .real("end", required, "s", "end time", Range::positive())
      .real("rho_inf", 0.5, "", "spectral radius at infinite frequency", Range::closed(0.0, 1.0));

  Schema monitor;
  monitor.integer("every", 10, "write every n-th step", {1, 1000000})
      .string("file", "monitor.csv", "output file");

  Schema root;
  root.string("name", "valve", "case name")
      .string("mesh", required, "path of the leaflet mesh")
      .boolean("restart", false, "continue from the last checkpoint")
      .string_list("outputs", {"displacement", "stress"}, "fields written to the results")
      .real_vector("axis", {0, 0, 1}, 3, "", "valve axis (unit vector)")
      .real("opening_angle", 0.5, "rad", "initial opening angle", Range::closed(0.0, 1.6))
      .section("solid", solid, "leaflet structural model")
      .section("fluid", fluid, "blood flow model")
      .section("time", time, "time integration", required)
      .section("monitor", monitor, "probe output", optional);
  return root;
}

/// A complete, valid case file for case_schema().
inline const char* const kMinimalCase =
    "mesh: leaflets.msh\n"
    "time:\n"
    "  end: 0.8 s\n"
    "solid:\n"
    "  material: {type: fung}\n";

/// Relative comparison to 1e-12 (exact zero compared absolutely).
inline bool close(double a, double b) {
  const double scale = std::max(std::abs(a), std::abs(b));
  return std::abs(a - b) <= 1e-12 * (scale > 0.0 ? scale : 1.0);
}

}  // namespace valvesim::config::testing
