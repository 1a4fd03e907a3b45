// Closing of unresolved gaps (ib::ImmersedOptions::close_gaps_cells): two thin plates whose
// numerical thicknesses leave a gap of one cell between them (coapting leaflets) get that
// gap's cells and faces as body, a wider gap and a cell beside a box face are kept, and the
// cut-cell balance of a uniform flow moving with the plates stays exact with the closed gap
// (the geometric conservation law of docs/immersed-boundaries.md).
#include <gtest/gtest.h>

#include <array>
#include <cstdio>

#include "common/core/error.hpp"
#include "common/mesh/surface_mesh.hpp"
#include "solver/ib/immersed_boundary.hpp"
#include "tests/ib/serial_layout.hpp"

using namespace valvesim;
using valvesim::test::serial_layout;

namespace {

constexpr int kN = 20;              // cells per axis of the unit box
constexpr double kH = 1.0 / kN;     // cell size
constexpr double kHalf = 0.6 * kH;  // half of the plates' numerical thickness

const std::array<grid::Axis, 3>& unit_box() {
  static const std::array<grid::Axis, 3> axes = {
      grid::uniform_axis(0, 1, kN), grid::uniform_axis(0, 1, kN), grid::uniform_axis(0, 1, kN)};
  return axes;
}

// A thin plate x = x0 spanning the box in y and z (reaching beyond its faces).
ib::Body plate_at(double x0, const std::string& name) {
  ib::Body b;
  b.name = name;
  b.kind = ib::SurfaceKind::kThin;
  b.half_thickness = kHalf;
  b.surface = mesh::make_plate_surface(Eigen::Vector3d(x0, -0.5, -0.5), Eigen::Vector3d(0, 2, 0),
                                       Eigen::Vector3d(0, 0, 2), 4, 4);
  return b;
}

ib::ImmersedOptions closing(int cells) {
  ib::ImmersedOptions o;
  o.close_gaps_cells = cells;
  return o;
}

grid::PointState cell_state(const grid::ImmersedConstraints& c, const grid::StaggeredLayout& l,
                            int i) {
  return c.state[3][static_cast<std::size_t>(l.readable[3].linear({i, kN / 2, kN / 2}))];
}

// Cells of the column (j, k) = (n/2, n/2) as a string: '.' fluid, '#' not.
std::string column(const grid::ImmersedConstraints& c, const grid::StaggeredLayout& l) {
  std::string s;
  for (int i = 0; i < kN; ++i) s += cell_state(c, l, i) == grid::PointState::kFluid ? '.' : '#';
  return s;
}

}  // namespace

TEST(GapClosing, AGapOfOneCellBetweenTwoPlatesIsClosedAndAWiderOneIsKept) {
  const auto& axes = unit_box();
  const grid::StaggeredLayout layout = serial_layout(axes);
  // Plates 1.8 h apart around the cell centre x = 0.525 (cell 10): their faces leave the
  // fluid gap (0.51, 0.54), 0.6 h wide, which holds that one cell centre.
  const double centre = 10.5 * kH, s1 = 2 * kHalf + 0.6 * kH;
  // A plate whose thickness covers cells 1 and 2 (centres 0.075, 0.125), and one beyond
  // the box face x = 0 that covers the ghost cell -1 (centre -0.025): cell 0 lies between
  // two non-fluid cells, but one of them is beyond the box face, not in the domain, so
  // cell 0 stays fluid.
  const ib::Body wall_side = plate_at(0.1, "beside the box face");
  const ib::Body beyond = plate_at(-0.02, "beyond the box face");
  {
    const std::vector<ib::Body> plates = {plate_at(centre - s1 / 2, "a"),
                                          plate_at(centre + s1 / 2, "b"), wall_side, beyond};
    ib::ImmersedBoundary open(axes, layout, plates);
    ib::ImmersedBoundary closed(axes, layout, plates, closing(1));
    const grid::ImmersedConstraints co = open.constraints(), cc = closed.constraints();
    std::printf("one-cell gap, not closed: %s\n             closed:     %s (%ld cells)\n",
                column(co, layout).c_str(), column(cc, layout).c_str(), closed.closed_cells());
    EXPECT_EQ(cell_state(co, layout, 10), grid::PointState::kFluid);
    EXPECT_EQ(cell_state(cc, layout, 10), grid::PointState::kSolid);
    EXPECT_EQ(cell_state(cc, layout, 0), grid::PointState::kFluid);  // beside the box face
    EXPECT_EQ(open.closed_cells(), 0);
    EXPECT_EQ(closed.closed_cells(), kN * kN);  // the whole layer i = 10
    // The closed cells' faces are body: not fluid, no aperture (cut-cell balance).
    for (int c = 0; c < 3; ++c) {
      for (int lo = 0; lo < 2; ++lo) {
        grid::GridIndex f{10, kN / 2, kN / 2};
        f[c] += lo;
        const auto k = static_cast<std::size_t>(layout.readable[c].linear(f));
        EXPECT_NE(cc.state[c][k], grid::PointState::kFluid) << "component " << c;
        EXPECT_EQ(cc.aperture[c][k], 0.0) << "component " << c;
      }
    }
    // Every other cell is as without closing.
    long differ = 0;
    const grid::IndexBox& cells = layout.readable[3];
    grid::GridIndex i;
    for (i[2] = 0; i[2] < kN; ++i[2])
      for (i[1] = 0; i[1] < kN; ++i[1])
        for (i[0] = 0; i[0] < kN; ++i[0]) {
          if (i[0] == 10) continue;
          const auto k = static_cast<std::size_t>(cells.linear(i));
          differ += co.state[3][k] != cc.state[3][k];
        }
    EXPECT_EQ(differ, 0);
  }
  {
    // A gap 1.6 h wide around the face x = 0.55 holds the centres of cells 10 and 11: kept
    // by close_gaps_cells = 1, closed by 2.
    const double s2 = 2 * kHalf + 1.6 * kH;
    const std::vector<ib::Body> plates = {plate_at(0.55 - s2 / 2, "a"),
                                          plate_at(0.55 + s2 / 2, "b")};
    ib::ImmersedBoundary one(axes, layout, plates, closing(1));
    ib::ImmersedBoundary two(axes, layout, plates, closing(2));
    const grid::ImmersedConstraints c1 = one.constraints(), c2 = two.constraints();
    std::printf("two-cell gap, close 1: %s (%ld cells)\n              close 2: %s (%ld cells)\n",
                column(c1, layout).c_str(), one.closed_cells(), column(c2, layout).c_str(),
                two.closed_cells());
    const std::string kept = column(c1, layout);
    EXPECT_EQ(kept.substr(9, 4), "#..#");
    EXPECT_EQ(one.closed_cells(), 0);
    EXPECT_EQ(two.closed_cells(), 2L * kN * kN);
    EXPECT_EQ(column(c2, layout).substr(9, 4), "####");
  }
  EXPECT_THROW(ib::ImmersedBoundary(axes, layout, {wall_side}, closing(3)), Error);
}

TEST(GapClosing, UniformFlowMovingWithThePlatesStaysDivergenceFreeAcrossAClosedGap) {
  // Both plates and the fluid translate at U: every fluid cell's cut-cell balance
  // sum_f A flux_f (+-1) + boundary_flux vanishes, the faces of the closed gap included
  // (they are body faces: no aperture, their motion in the cell's boundary flux).
  const auto& axes = unit_box();
  const grid::StaggeredLayout layout = serial_layout(axes);
  const Eigen::Vector3d velocity(0.6, -0.3, 0.2);
  const double centre = 10.5 * kH, s1 = 2 * kHalf + 0.6 * kH;
  std::vector<ib::Body> plates = {plate_at(centre - s1 / 2 + 0.13 * kH, "a"),
                                  plate_at(centre + s1 / 2 + 0.13 * kH, "b")};
  // Tilt them, so that their faces cut cells, b more than a: a wedge whose gap widens from
  // below a cell to about three cells along y, so that fluid cells lie beside closed ones.
  for (std::size_t b = 0; b < plates.size(); ++b) {
    Eigen::Matrix3Xd& x = plates[b].surface.points;
    for (Eigen::Index j = 0; j < x.cols(); ++j) x(0, j) += (b == 0 ? 0.02 : 0.14) * (x(1, j) - 0.2);
  }
  for (ib::Body& p : plates)
    p.velocity_field = [velocity](const Eigen::Vector3d&) { return velocity; };
  ib::ImmersedBoundary bodies(axes, layout, plates, closing(1));
  ib::ImmersedBoundary open(axes, layout, plates);
  const grid::ImmersedConstraints c = bodies.constraints(), co = open.constraints();
  ASSERT_GT(bodies.closed_cells(), 0);
  double worst = 0;
  int beside_closed = 0;
  const grid::IndexBox& cells = layout.readable[3];
  grid::GridIndex i;
  for (i[2] = 0; i[2] < kN; ++i[2])
    for (i[1] = 0; i[1] < kN; ++i[1])
      for (i[0] = 0; i[0] < kN; ++i[0]) {
        const auto k = static_cast<std::size_t>(cells.linear(i));
        if (c.state[3][k] != grid::PointState::kFluid) continue;
        const double balance = test::uniform_flow_balance(c, layout, velocity, kH, i);
        bool beside = false;  // a closed cell beside it
        for (int d = 0; d < 3; ++d)
          for (int o : {-1, 1}) {
            grid::GridIndex j = i;
            j[d] += o;
            if (j[d] < 0 || j[d] >= kN) continue;
            const auto kj = static_cast<std::size_t>(cells.linear(j));
            beside = beside || (co.state[3][kj] == grid::PointState::kFluid &&
                                c.state[3][kj] != grid::PointState::kFluid);
          }
        beside_closed += beside;
        worst = std::max(worst, std::abs(balance));
      }
  std::printf("%ld closed cells; %d fluid cells beside them; worst balance %.2e m^3/s\n",
              bodies.closed_cells(), beside_closed, worst);
  EXPECT_GT(beside_closed, 0);
  EXPECT_LT(worst, 1e-14 * velocity.norm() * kH * kH);
}
