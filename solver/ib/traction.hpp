#pragma once
// Surface tractions of immersed bodies (thesis sec. 2.1, eq. 12-13): on each fluid side of
// every surface triangle, the traction t = (-p I + 2 mu D) n exerted by the fluid on the
// body, from least-squares quadratic fits of p and of each velocity component on the
// fluid points of that side near the triangle's centroid; per-triangle fields for the solid
// and ParaView, and the integrated force and moment. Also the force on the bodies inside a
// box from a control-volume momentum balance, the independent check of the tractions.
//
// Physics only (no MPI, no I/O): each rank evaluates the triangle sides whose evaluation
// point lies in its owned cells, with the fit points the serial run uses, and returns its
// part; the caller sums force/moment over the ranks and merges the per-side fields by their
// valid flags (exactly one rank evaluates each side).
#include <Eigen/Core>
#include <array>
#include <functional>
#include <vector>

#include "solver/grid/axis.hpp"
#include "solver/grid/immersed_constraints.hpp"
#include "solver/ib/immersed_boundary.hpp"

namespace valvesim::ib {

/// The flow on one rank's readable boxes (as FluidSolver::local_fields gives it).
struct FlowView {
  const std::array<grid::Axis, 3>* axes = nullptr;
  const grid::StaggeredLayout* layout = nullptr;
  const grid::ImmersedConstraints* constraints = nullptr;      ///< point states
  const std::array<std::vector<double>, 4>* values = nullptr;  ///< u, v, w [m/s], p [Pa]
  double viscosity = 0;                                        ///< dynamic [Pa s]
  double density = 0;                                          ///< [kg/m^3]
  /// Body force per unit mass [m/s^2] at the current time (empty: none).
  std::function<Eigen::Vector3d(const Eigen::Vector3d& x)> body_force;
};

struct TractionOptions {
  double fit_radius_cells = 2.5;  ///< fluid points within this many cells of the surface point
  Eigen::Vector3d moment_center = Eigen::Vector3d::Zero();
  /// Constrain the pressure fit's normal derivative at the surface point by the normal
  /// momentum balance at a no-slip wall, dp/dn = (mu lap u + rho f - rho a_body) . n,
  /// with lap u from the quadratic velocity fits.
  bool wall_pressure_gradient = true;
};

/// Side 0 is the side the triangle normals point to, side 1 the other. A side without fluid
/// (the inside of a solid body, the outside of a lumen) has zero traction and valid = 0.
struct SurfaceTractions {
  std::array<Eigen::Matrix3Xd, 2> traction;  ///< per triangle [Pa], force per area on the body
  std::array<Eigen::VectorXd, 2> pressure;   ///< per triangle, fitted p at the surface [Pa]
  std::array<std::vector<char>, 2> valid;    ///< 1 where the side was evaluated
  std::vector<char> owned;                   ///< triangles with a side evaluated here
  /// What the pressure fit of a side saw (diagnostics: where a surface pressure stands out).
  struct FitInfo {
    int order = -1;    ///< 2 quadratic, 1 linear, 0 constant, -1 not evaluated
    int samples = 0;   ///< fluid cells fitted
    double p_min = 0;  ///< their smallest and largest pressure [Pa]
    double p_max = 0;
    double radius = 0;  ///< the ball they came from [m]
  };
  std::array<std::vector<FitInfo>, 2> pressure_fit;  ///< per triangle
  Eigen::Vector3d force = Eigen::Vector3d::Zero();   ///< this rank's part [N]
  Eigen::Vector3d moment =
      Eigen::Vector3d::Zero();  ///< this rank's part, about moment_center [N m]
};

/// Tractions on `body` (its current surface; kThin: evaluated on the two faces of the
/// numerical thickness, half_thickness as ImmersedBoundary used it).
SurfaceTractions compute_tractions(const FlowView& flow, const Body& body, double half_thickness,
                                   const TractionOptions& options = {});

/// This rank's part of the force exerted by the fluid on everything inside the box of cells
/// [lo, hi) (global cell indices), by the momentum balance over the box:
///   F = -d/dt int rho u dV - oint (rho u (u.n) + p n - tau n) dA,
/// with d/dt from the previous velocity `values_old` taken dt earlier (nullptr: steady).
Eigen::Vector3d control_volume_force(const FlowView& flow,
                                     const std::array<std::vector<double>, 4>* values_old,
                                     double dt, const grid::GridIndex& lo,
                                     const grid::GridIndex& hi);

}  // namespace valvesim::ib
