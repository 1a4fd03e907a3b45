#pragma once
// ImmersedBoundary — immersed bodies on the staggered Cartesian grid of the flow solver
// (thesis sec. 2.1): level sets of the bodies' surfaces on the four point sets (u, v, w
// faces and pressure cells) of one rank, classification of every point as fluid / ghost /
// solid, and the ghost-point reconstruction along the surface normal, handed to the flow
// solver as grid::ImmersedConstraints.
//
// Level sets: exact CGAL queries only at the cell centres (evaluate_level_set, band of
// `band_cells`); each face set is interpolated from the two cells beside each face, which
// costs one query set instead of four. Interpolated are the smooth signed quantity s
// (phi for closed surfaces, side * distance to the mid-surface for thin ones) and its unit
// gradient; phi, the normal and the closest point (x - s g) follow, with an error of
// h^2 / 8 times the curvature of the surface (second order, like the reconstruction). A face
// whose two cells have closest points more than 1.5 cells apart or gradients more than
// ~37 degrees apart (a medial axis, a free edge of a thin surface, two bodies close
// together) gets its own exact query.
//
// Reconstruction (Mittal et al. 2008, staggered form): a constrained velocity point X with
// signed distance d (phi, > 0 in the fluid) and unit normal n has the boundary point
// B = X - d n on the zero level set and the image point I = B + l n in the fluid, with
// l = max(|d|, h) for d <= 0 (the mirror image, at least one cell out) and l = d + h for
// d > 0 (h: the largest local spacing). Linear variation along the normal gives
//   u(X) = u_B + (d / l) (u(I) - u_B),
// u(I) trilinear in the 8 surrounding points of the same component (fluid or ghost; l
// grows by h/2 up to 3 times while a solid point is among them, then solid points are
// dropped and the weights renormalised). u_B is the body's velocity at B. Solid points
// take the body's velocity at their own position (the closest surface point's velocity
// in the band, the rigid-motion field beyond it, zero without one).
//
// Least-squares reconstruction (the option kLeastSquares): the value at X comes from the
// quadratic q(r) = u_B + sum_k c_k phi_k(r), r = (x - B) / h, phi the 9 non-constant
// monomials of degree <= 2, fitted by weighted least squares (weights 1 / (1/4 + |r|^2)) to
// the fluid points of the same component within reconstruction_radius_cells * h of B on
// the fluid side ((x - B).n > -tol, tol = h / 2, for a thin body at most its half
// thickness, so the other face is never reached): u(X) = u_B + phi(r_X)^T (A^T W A)^-1
// A^T W (u - u_B), a fixed linear combination of fluid values plus a multiple of u_B. It is
// exact for every quadratic velocity field (the linear and quadratic reconstructions are
// not, since their image values come from trilinear interpolation), so the viscous term
// beside the wall and the pressure that balances it converge at second order. Where the
// points (at least 1.5 per coefficient) do not determine the quadratic (the Cholesky
// factor of A^T W A has a pivot below 1e-5 of the largest), the ball grows once by 1.5,
// then the linear reconstruction is used. Candidates lie within the layout's
// ghost width (in indices) of the constrained point, so each rank builds the serial rows.
//
// Periodic directions: the level sets are evaluated at the unwrapped coordinates of the
// periodic ghost images, so a body that crosses a periodic face must include its periodic
// images (or extend beyond the face, as a vessel or cylinder along that axis does).
//
// Physics only: no MPI and no I/O. Each rank builds the constraints of its own points; the
// level sets are deterministic, so neighbouring ranks agree on the states of shared ghosts.
#include <Eigen/Core>
#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "common/mesh/surface_mesh.hpp"
#include "solver/grid/axis.hpp"
#include "solver/grid/immersed_constraints.hpp"
#include "solver/ib/level_set.hpp"

namespace valvesim::ib {

struct Body {
  std::string name;
  SurfaceKind kind = SurfaceKind::kSolid;
  mesh::SurfaceMesh surface;  ///< current position of the surface
  /// kThin: half of the numerical thickness [m]; 0 chooses one local cell (a thickness of
  /// two cells, the least that keeps a closed leaflet from leaking).
  double half_thickness = 0;
  /// Velocity of the surface points [m/s], one column per vertex (empty: at rest) ...
  Eigen::Matrix3Xd vertex_velocity;
  /// ... or, when set, the velocity field of a rigid motion (used instead, exact at B).
  std::function<Eigen::Vector3d(const Eigen::Vector3d& x)> velocity_field;
  /// Acceleration of the surface points [m/s^2], per vertex (empty: none) or as a field
  /// (used instead when set); the tractions' wall pressure gradient uses it.
  Eigen::Matrix3Xd vertex_acceleration;
  std::function<Eigen::Vector3d(const Eigen::Vector3d& x)> acceleration_field;
};

enum class Reconstruction { kLinear, kQuadratic, kLeastSquares };

struct ImmersedOptions {
  /// Half-width of the exact level-set band of the cell centres, in cells (at least 2: the
  /// face sets derived from it are exact to band - 1/2 cell, the ghost reconstruction
  /// needs about 1.25 cells).
  double band_cells = 2.5;
  /// Velocity points closer to the surface than this fraction of the local spacing are
  /// reconstructed (like ghosts) instead of solved (box-face unknowns excepted: they keep
  /// their boundary condition unless they lie in a body). Negative: automatic, 0.25 for the
  /// linear and quadratic reconstructions (it keeps tiny distances from spoiling the fluid
  /// stencils next to them: on the Couette case the L2 order from 24 to 48 cells was 1.48
  /// with 0 and 2.95 with 0.25) and 0 for the least-squares one. Such a point lies between
  /// two fluid cells, but the projection does not correct it: its reconstructed value (from
  /// fluid points the projection did correct) enters the next step's mass balance, and in a
  /// fluid wedge between two bodies that feedback grew (the pressure alternated and grew
  /// 1.6 times per step, whatever the time step; with 0 it stays bounded, and the
  /// least-squares rows need no protection from tiny distances: Couette L2 order 2.64).
  double min_fluid_distance = -1;
  /// How a constrained velocity point gets its value (see the header comment):
  /// kLinear along the normal through one image point; kQuadratic along the normal through
  /// two image points one cell apart (falls back to linear where the second image point's
  /// stencil holds a solid point); kLeastSquares a weighted least-squares quadratic in the
  /// fluid points near B with the value u_B at B (falls back to linear where they do not
  /// determine a quadratic).
  Reconstruction reconstruction = Reconstruction::kLeastSquares;
  /// kLeastSquares: fluid points within this many local cells of B (at least 1.5).
  double reconstruction_radius_cells = 2.5;
  /// Cut-cell mass balance in the pressure Poisson problem and the velocity correction
  /// (Seo & Mittal 2011): face apertures from the level set, linear across each face, and
  /// the flux of the body's motion through the surface in each cut cell (see
  /// grid::ImmersedConstraints::aperture). Off: the staircase balance of whole cell faces
  /// (the drag of a sphere at D/h = 10 is 5 % low with it; docs/immersed-boundaries.md).
  bool cut_cell = true;
  /// Coaptation: fluid cells in a run of at most this many cells along an axis, with
  /// non-fluid cells of the domain at both ends, are taken as body, with their faces (a
  /// morphological closing of the bodies, axis by axis). Two sheets, or a sheet and a wall,
  /// closer than the numerical thickness plus this many cells leave a gap the grid does not
  /// resolve: its discrete squeeze flow is an artefact of the numerical thickness
  /// (docs/immersed-boundaries.md, "Closing unresolved gaps"). 0 (default): off; at most 2
  /// (a fluid cell beside a closed one then lies within 1.5 cells of a body cell, inside
  /// the level-set band, where its boundary flux is formed). Cells
  /// beyond a box face (not periodic) are neither closed nor ends of a closed run.
  int close_gaps_cells = 0;
};

/// Fraction of the rectangle [-a, a] x [-b, b] (a, b > 0) where c + p x + q y > 0: the
/// aperture of a cell face under a level set that is linear across it (exact for it).
double positive_fraction(double c, double p, double q, double a, double b);
/// Mean over that rectangle of max(c + p x + q y, 0): the fluid part's mean level set
/// times its fraction.
double positive_moment(double c, double p, double q, double a, double b);

/// Cost of the last update(), in seconds (this rank).
struct ImmersedTiming {
  double level_set = 0;    ///< tree rebuilds + level-set evaluations
  double constraints = 0;  ///< classification + reconstruction stencils
};

class ImmersedBoundary {
 public:
  ImmersedBoundary(std::array<grid::Axis, 3> axes, grid::StaggeredLayout layout,
                   std::vector<Body> bodies, ImmersedOptions options = {});
  ~ImmersedBoundary();
  ImmersedBoundary(ImmersedBoundary&&) noexcept;
  ImmersedBoundary& operator=(ImmersedBoundary&&) noexcept;

  const std::vector<Body>& bodies() const;
  /// The half thickness used for body b (kThin; the default when the body gave 0).
  double half_thickness(std::size_t b) const;
  /// Moves body b (same connectivity) with the given vertex velocities (empty: at rest,
  /// unless the body has a velocity_field). The next constraints() recomputes its level set.
  void move_body(std::size_t b, const Eigen::Matrix3Xd& points,
                 const Eigen::Matrix3Xd& vertex_velocity = {});
  /// Replaces the rigid-motion velocity field of body b.
  void set_velocity_field(std::size_t b,
                          std::function<Eigen::Vector3d(const Eigen::Vector3d& x)> field);
  /// Sets the acceleration of body b's surface points: per vertex (empty: at rest) or as a
  /// field (used instead when set). Only the tractions use it; the constraints do not change.
  void set_acceleration(std::size_t b, const Eigen::Matrix3Xd& vertex_acceleration,
                        std::function<Eigen::Vector3d(const Eigen::Vector3d& x)> field = {});

  /// The constraints of the current geometry and body velocities (level sets recomputed
  /// when a body moved since the last call).
  grid::ImmersedConstraints constraints();
  const ImmersedTiming& timing() const;
  /// Owned cells closed as unresolved gaps (ImmersedOptions::close_gaps_cells) by the last
  /// constraints().
  long closed_cells() const;

  /// Combined level set (min over bodies) of point set c (0..2 faces, 3 cells) on the
  /// layout's readable box of c, after constraints().
  const std::vector<double>& phi(int c) const;
  /// Index of the body that decides each point of set c (-1: none within the band).
  const std::vector<int>& owner(int c) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Coordinate of index i of an axis for a point set that lives on faces (face = true) or
/// cell centres, for any integer i (ghosts beyond a wall continue the end spacing;
/// periodic axes repeat).
double node_coordinate(const grid::Axis& axis, int i, bool face);

}  // namespace valvesim::ib
