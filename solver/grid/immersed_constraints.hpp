#pragma once
// Sharp-interface constraints of immersed bodies on the staggered (MAC) grid, as plain
// data exchanged between solver/ib (which builds them from level sets) and solver/fluid
// (which imposes them). Neither side knows the other: both include only this header.
//
// Point sets ("components"): 0, 1, 2 are the velocity components u, v, w (component c
// lives on the faces normal to direction c: x_c = face, other coordinates = cell
// centres), 3 are the pressure cells (cell centres). Indices are global grid indices
// (the same a PETSc DMDA uses), so a rank can address its owned points and its ghosts.
//
// Every point is one of
//  - kFluid: solved by the flow equations;
//  - kGhost: a velocity point next to a fluid point but not itself fluid; its value is
//    reconstructed along the surface normal, u = sum_m w_m u(index_m) + value (the
//    image-point interpolation with the body's velocity at the boundary point folded
//    into `value`);
//  - kSolid: inside a body (or outside the lumen); velocity = `value` (the body's
//    velocity there), and pressure cells are excluded from the Poisson problem.
// A velocity point is fluid only when both pressure cells beside it are fluid, and two
// fluid cells are coupled in the Poisson problem only through a fluid velocity point;
// so no flux crosses a body, however thin.
#include <array>
#include <cstdint>
#include <vector>

namespace valvesim::grid {

using GridIndex = std::array<int, 3>;

/// A box of global indices, lo inclusive, hi exclusive.
struct IndexBox {
  GridIndex lo{}, hi{};
  bool contains(const GridIndex& i) const {
    for (int d = 0; d < 3; ++d)
      if (i[d] < lo[d] || i[d] >= hi[d]) return false;
    return true;
  }
  long size() const {
    long n = 1;
    for (int d = 0; d < 3; ++d) n *= hi[d] > lo[d] ? hi[d] - lo[d] : 0;
    return n;
  }
  /// Linear index of i (x fastest).
  long linear(const GridIndex& i) const {
    return (i[0] - lo[0]) +
           static_cast<long>(hi[0] - lo[0]) *
               ((i[1] - lo[1]) + static_cast<long>(hi[1] - lo[1]) * (i[2] - lo[2]));
  }
};

/// Where one rank's points are: for each point set (0..2 velocity, 3 cells) the owned box
/// and the box of owned + ghost points the rank can read.
struct StaggeredLayout {
  std::array<IndexBox, 4> owned, readable;
};

enum class PointState : std::uint8_t { kFluid = 0, kGhost = 1, kSolid = 2 };

struct StencilTerm {
  GridIndex index{};
  double weight = 0;
};

/// One constrained (ghost or solid) owned velocity point of component c:
/// u(index) = sum_{m < terms} w_m u(index_m) + value, with the terms
/// ImmersedConstraints::terms[c][first + m] (a solid point has none). Stencil points are of
/// the same component and inside the layout's readable box. The terms are stored apart so
/// that the many solid points cost only this small record.
struct ConstrainedPoint {
  GridIndex index{};
  int first = 0;
  int terms = 0;
  double value = 0;
};

struct ImmersedConstraints {
  /// Per point set, the state of every point of layout.readable[c] (IndexBox::linear).
  std::array<std::vector<PointState>, 4> state;
  /// Per velocity component, the owned ghost and solid points ...
  std::array<std::vector<ConstrainedPoint>, 3> rows;
  /// ... and their reconstruction terms (ConstrainedPoint::first, terms).
  std::array<std::vector<StencilTerm>, 3> terms;
  /// Per velocity component, over layout.readable[c]: 1 at points inside a body (phi <= 0)
  /// between two fluid cells (the faces through which fluid could cross a thin body), and
  /// the body's velocity at every non-fluid point (0 at fluid points). The mass balance of a
  /// cell uses the body's velocity on the flagged faces, so the flux through a thin body is
  /// the body's own (zero when at rest); other constrained faces count with their values.
  std::array<std::vector<char>, 3> inside;
  std::array<std::vector<double>, 3> body_velocity;
  /// Cut-cell mass balance (Seo & Mittal 2011), empty for the staircase one. Per velocity
  /// component over layout.readable[c], the aperture: the fraction of the cell face at the
  /// point that lies in the fluid (1 away from bodies, 0 inside them). Per cell over
  /// layout.readable[3], boundary_flux: the volume flux [m^3/s] out of the cell's fluid
  /// part through the body surfaces in it (the body's velocity dotted into their area
  /// vector; 0 for bodies at rest). The mass balance of a cell is then
  ///   sum over its faces of area * flux(face) * (+-1) + boundary_flux = 0,
  /// flux = aperture * u_b + flux_weight * (u - u_b): the fluid part's fraction times its
  /// mean velocity, from the velocity varying linearly along the normal between the body's
  /// velocity u_b at the surface and the value u at the point (u_b: body_velocity, which
  /// cut cells also set at fluid points; flux_weight = 1 on whole fluid faces). The same
  /// weight on fluid and constrained faces keeps a row of cells along a wall balanced
  /// where its faces change state. The Poisson operator weighs each fluid face by its
  /// flux_weight.
  std::array<std::vector<double>, 3> aperture, flux_weight;
  std::vector<double> boundary_flux;
  /// Increases whenever the geometry (the states or stencils) changes, so the flow
  /// solver rebuilds its pressure operator only then (values alone may change freely).
  long geometry_version = 0;

  bool empty() const { return state[3].empty(); }
  bool cut_cell() const { return !aperture[0].empty(); }
  /// The first term of row r of component c.
  const StencilTerm* stencil(int c, const ConstrainedPoint& r) const {
    return terms[static_cast<std::size_t>(c)].data() + r.first;
  }
};

}  // namespace valvesim::grid
