// ImmersedBoundary: level sets on the four staggered point sets, classification and the
// ghost-point reconstruction stencils (see immersed_boundary.hpp).
#include "solver/ib/immersed_boundary.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "common/core/error.hpp"

namespace valvesim::ib {

namespace {

using grid::GridIndex;
using grid::IndexBox;
using grid::PointState;

int floor_div(int a, int b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

/// The wrapped index of a periodic axis (identity otherwise).
int wrap(const grid::Axis& a, int i) {
  if (!a.periodic) return i;
  const int n = a.cells();
  return i - floor_div(i, n) * n;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

double node_coordinate(const grid::Axis& a, int i, bool face) {
  const int n = a.cells();
  if (a.periodic) {
    const int k = floor_div(i, n);
    const int r = i - k * n;
    return (face ? a.faces[r] : a.center(r)) + k * a.length();
  }
  if (face) {
    if (i < 0) return a.faces[0] + i * a.width(0);
    if (i > n) return a.faces[n] + (i - n) * a.width(n - 1);
    return a.faces[i];
  }
  if (i < 0) return a.center(0) + i * a.width(0);
  if (i >= n) return a.center(n - 1) + (i - n + 1) * a.width(n - 1);
  return a.center(i);
}

struct ImmersedBoundary::Impl {
  std::array<grid::Axis, 3> axes;
  grid::StaggeredLayout layout;
  std::vector<Body> bodies;
  ImmersedOptions options;
  std::vector<SurfaceDistance> distance;
  std::vector<char> dirty;
  // Level sets per body and point set (0..2 on readable[c], 3 on cell_box).
  std::vector<std::array<LevelSet, 4>> sets;
  std::array<IndexBox, 4> box;             // evaluation boxes
  std::array<std::vector<double>, 4> phi;  // combined, on layout.readable[c]
  std::array<std::vector<int>, 4> owner;
  ImmersedTiming timing;
  std::vector<char> cell_fluid_buffer;  // reused by build()
  std::vector<char> closed;             // cells of box[3] closed as unresolved gaps
  long closed_count = 0;                // of them, within the owned cells
  long version = 0;
  bool built = false;

  double spacing_at(int d, int i) const {
    const grid::Axis& a = axes[d];
    const int k = std::clamp(wrap(a, i), 0, a.cells() - 1);
    return a.width(k);
  }

  NodeBlock block(int c, const IndexBox& b) const {
    NodeBlock nb;
    std::vector<double>* out[3] = {&nb.x, &nb.y, &nb.z};
    for (int d = 0; d < 3; ++d) {
      for (int i = b.lo[d]; i < b.hi[d]; ++i)
        out[d]->push_back(node_coordinate(axes[d], i, d == c));
    }
    return nb;
  }

  double band_distance(const IndexBox& b) const {
    double h = 0;
    for (int d = 0; d < 3; ++d)
      for (int i = b.lo[d]; i < b.hi[d]; ++i) h = std::max(h, spacing_at(d, i));
    return options.band_cells * h;
  }

  double default_half_thickness() const {
    double h = 0;
    for (int d = 0; d < 3; ++d) h = std::max(h, axes[d].min_width());
    return h;
  }

  /// The half thickness of body b (kThin: its own or the default; other kinds 0).
  double half_thickness_of(std::size_t b) const {
    const Body& body = bodies[b];
    if (body.kind != SurfaceKind::kThin) return 0;
    return body.half_thickness > 0 ? body.half_thickness : default_half_thickness();
  }

  LevelSetSpec spec_of(std::size_t b, const IndexBox& on) const {
    LevelSetSpec spec;
    spec.kind = bodies[b].kind;
    spec.half_thickness = half_thickness_of(b);
    spec.band = band_distance(on);
    return spec;
  }

  // The cell-centre level set by exact queries; the three face sets from it.
  void evaluate(std::size_t b) {
    evaluate_level_set(distance[b], spec_of(b, box[3]), block(3, box[3]), sets[b][3]);
    for (int c = 0; c < 3; ++c) derive_face_set(b, c, sets[b][c]);
    dirty[b] = 0;
  }

  void derive_face_set(std::size_t b, int c, LevelSet& out) const;

  Eigen::Vector3d surface_velocity(std::size_t b, const BandPoint& bp,
                                   const Eigen::Vector3d& at) const {
    const Body& body = bodies[b];
    if (body.velocity_field) return body.velocity_field(at);
    if (body.vertex_velocity.cols() == 0 || bp.triangle < 0) return Eigen::Vector3d::Zero();
    const auto& t = body.surface.triangles[static_cast<std::size_t>(bp.triangle)];
    return bp.barycentric[0] * body.vertex_velocity.col(t[0]) +
           bp.barycentric[1] * body.vertex_velocity.col(t[1]) +
           bp.barycentric[2] * body.vertex_velocity.col(t[2]);
  }

  Eigen::Vector3d position(int c, const GridIndex& i) const {
    Eigen::Vector3d x;
    for (int d = 0; d < 3; ++d) x[d] = node_coordinate(axes[d], i[d], d == c);
    return x;
  }

  /// Valid stencil index range of set c in direction d (interpolation nodes that hold
  /// meaningful values: the unknowns and, across walls, the mirrored boundary ghosts).
  std::pair<int, int> valid_range(int c, int d) const {
    const IndexBox& r = layout.readable[c];
    if (axes[d].periodic) return {r.lo[d], r.hi[d] - 1};
    const int n = axes[d].cells();
    const int lo = d == c ? 0 : -1;
    const int hi = d == c ? n : n;
    return {std::max(lo, r.lo[d]), std::min(hi, r.hi[d] - 1)};
  }

  void combine() {
    for (int c = 0; c < 4; ++c) {
      const IndexBox& r = layout.readable[c];
      phi[c].assign(static_cast<std::size_t>(r.size()), std::numeric_limits<double>::infinity());
      owner[c].assign(static_cast<std::size_t>(r.size()), -1);
      GridIndex i;
      for (i[2] = r.lo[2]; i[2] < r.hi[2]; ++i[2])
        for (i[1] = r.lo[1]; i[1] < r.hi[1]; ++i[1])
          for (i[0] = r.lo[0]; i[0] < r.hi[0]; ++i[0]) {
            const long at = r.linear(i);
            const long src = box[c].linear(i);
            for (std::size_t b = 0; b < bodies.size(); ++b) {
              const double v = sets[b][c].phi[static_cast<std::size_t>(src)];
              if (v < phi[c][at]) {
                phi[c][at] = v;
                owner[c][at] = static_cast<int>(b);
              }
            }
          }
    }
  }

  grid::ImmersedConstraints build();
  void close_gaps(std::vector<char>& cell_fluid);
  template <class LocalH>
  void cut_cells(grid::ImmersedConstraints& out, const LocalH& local_h) const;

  /// The velocity of the body that decides point i of set c, at the point itself (the
  /// closest surface point's velocity within the band, the rigid-motion field beyond it).
  Eigen::Vector3d body_velocity_at(int c, const GridIndex& i) const {
    const IndexBox& r = layout.readable[c];
    const int b = owner[c][r.linear(i)];
    if (b < 0) return Eigen::Vector3d::Zero();
    const auto bi = static_cast<std::size_t>(b);
    const LevelSet& ls = sets[bi][c];
    const int k = ls.band_of[static_cast<std::size_t>(box[c].linear(i))];
    if (k >= 0) return surface_velocity(bi, ls.band[static_cast<std::size_t>(k)], position(c, i));
    if (bodies[bi].velocity_field) return bodies[bi].velocity_field(position(c, i));
    return Eigen::Vector3d::Zero();
  }
};

// The level set of face set c of body b from the cell-centre set (see the header): per
// face, the two cells beside it along c. The smooth signed quantity s (phi for closed
// surfaces; for a thin surface the signed distance to the mid-surface, side * distance)
// and its gradient g are interpolated linearly to the face; phi, the normal and the
// closest point follow from them. Where the two cells' closest points lie apart or their
// gradients disagree (near a medial axis, beyond a thin surface's free edge, between two
// sheets), the face gets its own exact query instead.
void ImmersedBoundary::Impl::derive_face_set(std::size_t b, int c, LevelSet& out) const {
  const LevelSet& cells = sets[b][3];
  const IndexBox& cb = box[3];
  const IndexBox& fb = box[c];
  const LevelSetSpec spec = spec_of(b, fb);
  const bool thin = spec.kind == SurfaceKind::kThin;
  const double ht = spec.half_thickness;
  const double band = spec.band;
  const SurfaceDistance& surface = distance[b];

  // Along c: the centre of the cell below each face, the gap to the one above and the
  // weight of the one above.
  const int n0 = fb.lo[c], nc = fb.hi[c] - fb.lo[c];
  std::vector<double> x_below(static_cast<std::size_t>(nc)), w_above(x_below.size()),
      gap(x_below.size());
  for (int k = 0; k < nc; ++k) {
    const int i = n0 + k;
    const double x1 = node_coordinate(axes[c], i - 1, false);
    const double x2 = node_coordinate(axes[c], i, false);
    x_below[k] = x1;
    w_above[k] = (node_coordinate(axes[c], i, true) - x1) / (x2 - x1);
    gap[k] = x2 - x1;
  }
  std::array<std::vector<double>, 3> coord;
  for (int d = 0; d < 3; ++d)
    for (int i = fb.lo[d]; i < fb.hi[d]; ++i)
      coord[d].push_back(node_coordinate(axes[d], i, d == c));

  // s and g of a cell band point.
  const auto signed_value = [&](const BandPoint& p) {
    return thin ? p.side * (p.phi + ht) : p.phi;
  };
  const auto gradient = [&](const BandPoint& p) {
    return thin ? Eigen::Vector3d(p.side * p.normal) : p.normal;
  };

  const std::size_t total = static_cast<std::size_t>(fb.size());
  out.phi.assign(total, 0);
  out.band_of.assign(total, -1);
  out.band.clear();
  GridIndex step{};
  step[c] = 1;
  const long cell_stride = cb.linear(step) - cb.linear(GridIndex{});
  GridIndex i;
  std::size_t n = 0;
  for (i[2] = fb.lo[2]; i[2] < fb.hi[2]; ++i[2])
    for (i[1] = fb.lo[1]; i[1] < fb.hi[1]; ++i[1]) {
      GridIndex row_start = i;
      row_start[0] = fb.lo[0];
      long above = cb.linear(row_start);
      for (i[0] = fb.lo[0]; i[0] < fb.hi[0]; ++i[0], ++n, ++above) {
        const long below = above - cell_stride;
        const int k1 = cells.band_of[static_cast<std::size_t>(below)];
        const int k2 = cells.band_of[static_cast<std::size_t>(above)];
        const std::size_t a = static_cast<std::size_t>(i[c] - n0);
        const Eigen::Vector3d x(coord[0][static_cast<std::size_t>(i[0] - fb.lo[0])],
                                coord[1][static_cast<std::size_t>(i[1] - fb.lo[1])],
                                coord[2][static_cast<std::size_t>(i[2] - fb.lo[2])]);
        bool exact = false;
        if (k1 < 0 || k2 < 0) {
          // At most one cell within the band: the face is at least band - gap / 2 from the
          // surface, on the side of the cell beyond the band.
          const double p1 = cells.phi[static_cast<std::size_t>(below)];
          const double p2 = cells.phi[static_cast<std::size_t>(above)];
          const double far = k1 < 0 ? p1 : p2;
          if (k1 < 0 && k2 < 0 && (p1 > 0) != (p2 > 0)) {
            exact = true;  // cannot happen for a separating surface; be safe
          } else {
            out.phi[n] = far > 0 ? band : -band;
            continue;
          }
        }
        BandPoint f;
        if (!exact) {
          const BandPoint& q1 = cells.band[static_cast<std::size_t>(k1)];
          const BandPoint& q2 = cells.band[static_cast<std::size_t>(k2)];
          const double s1 = signed_value(q1), s2 = signed_value(q2);
          const Eigen::Vector3d g1 = gradient(q1), g2 = gradient(q2);
          Eigen::Vector3d x1 = x, x2 = x;
          x1[c] = x_below[a];
          x2[c] = x_below[a] + gap[a];
          const Eigen::Vector3d p1 = x1 - s1 * g1, p2 = x2 - s2 * g2;
          if ((p1 - p2).norm() > 1.5 * gap[a] || g1.dot(g2) < 0.8) {
            exact = true;
          } else {
            const double w2 = w_above[a], w1 = 1 - w2;
            const double sv = w1 * s1 + w2 * s2;
            const Eigen::Vector3d g = (w1 * g1 + w2 * g2).normalized();
            const double sign = sv >= 0 ? 1.0 : -1.0;
            f.phi = thin ? std::abs(sv) - ht : sv;
            f.normal = thin ? Eigen::Vector3d(sign * g) : g;
            f.side = spec.kind == SurfaceKind::kLumen ? -sign : sign;
            f.triangle = std::abs(s1) <= std::abs(s2) ? q1.triangle : q2.triangle;
            f.barycentric = surface.barycentric(f.triangle, x - sv * g);
          }
        }
        if (exact) f = query_band_point(surface, spec, x);
        out.phi[n] = std::clamp(f.phi, -band, band);
        if (std::abs(f.phi) > band) continue;
        f.node = static_cast<std::int32_t>(n);
        out.band_of[n] = static_cast<std::int32_t>(out.band.size());
        out.band.push_back(f);
      }
    }
}

// Closing of unresolved gaps (ImmersedOptions::close_gaps_cells): along each axis, a run
// of at most w fluid cells between two non-fluid cells of the domain is closed. The
// decision reads the level set's cell states only (not the closed ones), so it does not
// depend on the order of the axes; a run that reaches the end of the evaluation box is
// kept, and the box reaches w + 1 cells beyond every cell the constraints read, so each
// rank decides its readable cells as a single rank would.
void ImmersedBoundary::Impl::close_gaps(std::vector<char>& cell_fluid) {
  const IndexBox& cb = box[3];
  const int w = options.close_gaps_cells;
  closed.assign(cell_fluid.size(), 0);
  for (int d = 0; d < 3; ++d) {
    const int e1 = (d + 1) % 3, e2 = (d + 2) % 3;
    GridIndex step{};
    step[d] = 1;
    const long stride = cb.linear(step) - cb.linear(GridIndex{});
    const grid::Axis& axis = axes[d];
    // Bounding cells must be cells of the domain: beyond a box face (not periodic) lies a
    // boundary condition, not a body.
    const int first = axis.periodic ? cb.lo[d] : std::max(cb.lo[d], 0);
    const int last = axis.periodic ? cb.hi[d] - 1 : std::min(cb.hi[d] - 1, axis.cells() - 1);
    // Rows of the domain only: a cell beyond a box face is not closed (a closed cell there
    // would close the box face's unknown beside it).
    const auto range = [&](int e) {
      const grid::Axis& a = axes[e];
      return a.periodic ? std::pair{cb.lo[e], cb.hi[e]}
                        : std::pair{std::max(cb.lo[e], 0), std::min(cb.hi[e], a.cells())};
    };
    const auto [lo1, hi1] = range(e1);
    const auto [lo2, hi2] = range(e2);
    GridIndex i;
    for (i[e2] = lo2; i[e2] < hi2; ++i[e2])
      for (i[e1] = lo1; i[e1] < hi1; ++i[e1]) {
        i[d] = first;
        const long base = cb.linear(i);
        const auto fluid = [&](int k) {
          return cell_fluid[static_cast<std::size_t>(base + (k - first) * stride)] != 0;
        };
        int k = first;
        while (k <= last) {
          if (!fluid(k)) {
            ++k;
            continue;
          }
          int end = k;
          while (end <= last && fluid(end)) ++end;  // the run [k, end)
          if (k > first && end <= last && end - k <= w) {
            for (int j = k; j < end; ++j)
              closed[static_cast<std::size_t>(base + (j - first) * stride)] = 1;
          }
          k = end;
        }
      }
  }
  closed_count = 0;
  const IndexBox& own = layout.owned[3];
  for (std::size_t k = 0; k < cell_fluid.size(); ++k) {
    if (!closed[k]) continue;
    cell_fluid[k] = 0;
  }
  GridIndex i;
  for (i[2] = own.lo[2]; i[2] < own.hi[2]; ++i[2])
    for (i[1] = own.lo[1]; i[1] < own.hi[1]; ++i[1])
      for (i[0] = own.lo[0]; i[0] < own.hi[0]; ++i[0])
        closed_count += closed[static_cast<std::size_t>(cb.linear(i))];
}

grid::ImmersedConstraints ImmersedBoundary::Impl::build() {
  grid::ImmersedConstraints out;
  out.geometry_version = version;
  // Cell states on the cell evaluation box (it covers the cells beside every readable face).
  const IndexBox& cb = box[3];
  std::vector<char>& cell_fluid = cell_fluid_buffer;
  cell_fluid.resize(static_cast<std::size_t>(cb.size()));
  for (std::size_t k = 0; k < cell_fluid.size(); ++k) {
    double v = std::numeric_limits<double>::infinity();
    for (std::size_t b = 0; b < bodies.size(); ++b) v = std::min(v, sets[b][3].phi[k]);
    cell_fluid[k] = v > 0;
  }
  if (options.close_gaps_cells > 0) close_gaps(cell_fluid);
  // Local spacing per axis over the cell box (which covers every readable index).
  std::array<std::vector<double>, 3> spacing;
  for (int d = 0; d < 3; ++d)
    for (int k = cb.lo[d]; k < cb.hi[d]; ++k) spacing[d].push_back(spacing_at(d, k));
  const auto local_h = [&](const GridIndex& i) {
    return std::max({spacing[0][static_cast<std::size_t>(i[0] - cb.lo[0])],
                     spacing[1][static_cast<std::size_t>(i[1] - cb.lo[1])],
                     spacing[2][static_cast<std::size_t>(i[2] - cb.lo[2])]});
  };
  {
    const IndexBox& r = layout.readable[3];
    out.state[3].resize(static_cast<std::size_t>(r.size()));
    GridIndex i;
    for (i[2] = r.lo[2]; i[2] < r.hi[2]; ++i[2])
      for (i[1] = r.lo[1]; i[1] < r.hi[1]; ++i[1]) {
        i[0] = r.lo[0];
        const long at = r.linear(i), from = cb.linear(i);
        for (long k = 0; k < r.hi[0] - r.lo[0]; ++k)
          out.state[3][static_cast<std::size_t>(at + k)] =
              cell_fluid[static_cast<std::size_t>(from + k)] ? PointState::kFluid
                                                             : PointState::kSolid;
      }
  }
  for (int c = 0; c < 3; ++c) {
    const IndexBox& r = layout.readable[c];
    auto& st = out.state[c];
    st.assign(static_cast<std::size_t>(r.size()), PointState::kSolid);
    const std::vector<double>& ph = phi[c];
    GridIndex step{};
    step[c] = 1;
    const long cell_stride = cb.linear(step) - cb.linear(GridIndex{});
    const int nx = r.hi[0] - r.lo[0];
    GridIndex i;
    for (i[2] = r.lo[2]; i[2] < r.hi[2]; ++i[2])
      for (i[1] = r.lo[1]; i[1] < r.hi[1]; ++i[1]) {
        i[0] = r.lo[0];
        const long row = r.linear(i), cell_row = cb.linear(i);
        for (int x = 0; x < nx; ++x, ++i[0]) {
          const auto at = static_cast<std::size_t>(row + x);
          const auto above = static_cast<std::size_t>(cell_row + x);
          const auto below = static_cast<std::size_t>(cell_row + x - cell_stride);
          if (!cell_fluid[above] || !cell_fluid[below]) continue;
          // Box-face unknowns keep their boundary condition unless they lie in a body.
          const bool wall_face = !axes[c].periodic && (i[c] == 0 || i[c] == axes[c].cells());
          const double eps = wall_face ? 0.0 : options.min_fluid_distance;
          if (ph[at] > eps * local_h(i)) st[at] = PointState::kFluid;
        }
      }
    // Ghosts: non-fluid points with a fluid neighbour (6-neighbourhood), marked in place
    // (only fluid states are read). Every non-fluid point also gets the body's velocity
    // (the flux of the staircase faces) and the leak-path flag.
    auto& bv = out.body_velocity[c];
    bv.assign(static_cast<std::size_t>(r.size()), 0.0);
    auto& in = out.inside[c];
    in.assign(static_cast<std::size_t>(r.size()), 0);
    const long stride[3] = {1, nx, static_cast<long>(nx) * (r.hi[1] - r.lo[1])};
    for (i[2] = r.lo[2]; i[2] < r.hi[2]; ++i[2])
      for (i[1] = r.lo[1]; i[1] < r.hi[1]; ++i[1]) {
        i[0] = r.lo[0];
        const long row = r.linear(i), cell_row = cb.linear(i);
        for (int x = 0; x < nx; ++x, ++i[0]) {
          const long at = row + x;
          if (st[static_cast<std::size_t>(at)] == PointState::kFluid) continue;
          bool near = false;
          for (int d = 0; d < 3 && !near; ++d) {
            if (i[d] > r.lo[d] &&
                st[static_cast<std::size_t>(at - stride[d])] == PointState::kFluid)
              near = true;
            if (i[d] + 1 < r.hi[d] &&
                st[static_cast<std::size_t>(at + stride[d])] == PointState::kFluid)
              near = true;
          }
          if (near) st[static_cast<std::size_t>(at)] = PointState::kGhost;
          bv[static_cast<std::size_t>(at)] = body_velocity_at(c, i)[c];
          // Leak paths: faces inside a body with fluid cells on both sides (thin bodies).
          // Faces beside a solid cell keep their reconstructed values in the mass balance
          // (that carries the tangential motion of the wall; on the rotating-cylinder Couette
          // case the L2 order is 2.95 this way, 1.22 with the body's velocity there).
          in[static_cast<std::size_t>(at)] =
              ph[static_cast<std::size_t>(at)] <= 0 &&
              cell_fluid[static_cast<std::size_t>(cell_row + x)] &&
              cell_fluid[static_cast<std::size_t>(cell_row + x - cell_stride)];
        }
      }

    // Rows of the owned ghost and solid points.
    const IndexBox& own = layout.owned[c];
    std::array<std::vector<double>, 3> coord;  // coordinates over the readable range
    for (int d = 0; d < 3; ++d)
      for (int k = r.lo[d]; k < r.hi[d]; ++k)
        coord[d].push_back(node_coordinate(axes[d], k, d == c));
    std::array<std::pair<int, int>, 3> valid;
    for (int d = 0; d < 3; ++d) valid[d] = valid_range(c, d);

    auto interpolate = [&](const Eigen::Vector3d& xi, std::array<grid::StencilTerm, 8>& terms,
                           int& count, bool& touches_solid) {
      std::array<int, 3> base{};
      std::array<double, 3> t{};
      for (int d = 0; d < 3; ++d) {
        const auto& cd = coord[d];
        const int lo = valid[d].first, hi = valid[d].second;  // stencil spans base, base+1
        const auto first = cd.begin() + (lo - r.lo[d]);
        const auto last = cd.begin() + (hi - r.lo[d]) + 1;
        int k = static_cast<int>(std::upper_bound(first, last, xi[d]) - cd.begin()) - 1 + r.lo[d];
        k = std::clamp(k, lo, std::max(lo, hi - 1));
        base[d] = k;
        const double x0 = cd[k - r.lo[d]];
        const double x1 = k + 1 <= hi ? cd[k + 1 - r.lo[d]] : x0 + 1;
        t[d] = hi > lo ? (xi[d] - x0) / (x1 - x0) : 0.0;
      }
      count = 0;
      touches_solid = false;
      for (int m = 0; m < 8; ++m) {
        GridIndex j;
        double w = 1;
        for (int d = 0; d < 3; ++d) {
          const int bit = (m >> d) & 1;
          j[d] = base[d] + bit;
          w *= bit ? t[d] : 1 - t[d];
        }
        if (std::abs(w) < 1e-12) continue;
        if (!r.contains(j) || j[0] > valid[0].second || j[1] > valid[1].second ||
            j[2] > valid[2].second || st[r.linear(j)] == PointState::kSolid) {
          touches_solid = true;
          w = 0;  // dropped below when no retry helps
        }
        terms[count++] = {j, w};
      }
    };

    // Least-squares reconstruction (see the header): the terms of row (fluid points near xb
    // and their weights) and its value, or false where they do not determine a quadratic.
    using Vector9 = Eigen::Matrix<double, 9, 1>;
    std::vector<std::pair<GridIndex, Vector9>> near;  // candidate and its weighted monomials
    std::array<std::vector<double>, 3> offset;        // candidate coordinate - xb, per axis
    // The candidates lie within `reach` indices of the constrained point (the ghost width
    // of the layout), so every rank reads all of them and builds the serial row.
    int reach = std::numeric_limits<int>::max();
    for (int e = 0; e < 3; ++e) reach = std::min({reach, own.lo[e] - r.lo[e], r.hi[e] - own.hi[e]});
    auto least_squares = [&](const GridIndex& at, const Eigen::Vector3d& xb,
                             const Eigen::Vector3d& n, double d, double h, double ub, double tol,
                             grid::ConstrainedPoint& row, std::vector<grid::StencilTerm>& flat) {
      const auto monomials = [](const Eigen::Vector3d& q) {
        Vector9 v;
        v << q[0], q[1], q[2], q[0] * q[1], q[0] * q[2], q[1] * q[2], q[0] * q[0], q[1] * q[1],
            q[2] * q[2];
        return v;
      };
      const double radius0 = options.reconstruction_radius_cells * h;
      for (const double radius : {radius0, 1.5 * radius0}) {
        near.clear();
        std::array<int, 3> lo{}, hi{};
        for (int e = 0; e < 3; ++e) {
          const auto& cd = coord[e];
          const int first =
              static_cast<int>(std::lower_bound(cd.begin(), cd.end(), xb[e] - radius) - cd.begin());
          const int last =
              static_cast<int>(std::upper_bound(cd.begin(), cd.end(), xb[e] + radius) - cd.begin());
          lo[e] = std::max({valid[e].first, first + r.lo[e], at[e] - reach});
          hi[e] = std::min({valid[e].second, last - 1 + r.lo[e], at[e] + reach});
          offset[e].clear();
          for (int k = lo[e]; k <= hi[e]; ++k) offset[e].push_back(coord[e][k - r.lo[e]] - xb[e]);
        }
        const double r2 = radius * radius, inv_h = 1 / h;
        Eigen::Matrix<double, 9, 9> normal = Eigen::Matrix<double, 9, 9>::Zero();
        GridIndex j;
        for (j[2] = lo[2]; j[2] <= hi[2]; ++j[2]) {
          const double dz = offset[2][static_cast<std::size_t>(j[2] - lo[2])];
          for (j[1] = lo[1]; j[1] <= hi[1]; ++j[1]) {
            const double dy = offset[1][static_cast<std::size_t>(j[1] - lo[1])];
            const double ryz = dy * dy + dz * dz, nyz = dy * n[1] + dz * n[2];
            if (ryz > r2) continue;
            j[0] = lo[0];
            const long base = r.linear(j);
            for (int k = 0; k <= hi[0] - lo[0]; ++k) {
              const double dx = offset[0][static_cast<std::size_t>(k)];
              if (ryz + dx * dx > r2 || dx * n[0] + nyz <= -tol) continue;
              if (st[static_cast<std::size_t>(base + k)] != PointState::kFluid) continue;
              const Eigen::Vector3d q = Eigen::Vector3d(dx, dy, dz) * inv_h;
              const double w = 1.0 / (0.25 + q.squaredNorm());
              const Vector9 v = monomials(q);
              normal.selfadjointView<Eigen::Lower>().rankUpdate(v, w);
              GridIndex jk = j;
              jk[0] += k;
              near.emplace_back(jk, w * v);
            }
          }
        }
        if (2 * near.size() < 3 * 9) continue;  // under 1.5 points per coefficient
        Eigen::LLT<Eigen::Matrix<double, 9, 9>> llt(normal);
        if (llt.info() != Eigen::Success) continue;
        const auto lii = llt.matrixLLT().diagonal();
        if (!(lii.minCoeff() > 1e-5 * lii.maxCoeff())) continue;
        const Vector9 y = llt.solve(monomials(d * n / h));
        row.first = static_cast<int>(flat.size());
        row.terms = 0;
        double total = 0;
        for (const auto& [index, wv] : near) {
          const double w = wv.dot(y);
          flat.push_back({index, w});
          ++row.terms;
          total += w;
        }
        row.value = (1 - total) * ub;
        return true;
      }
      return false;
    };

    GridIndex p;
    for (p[2] = own.lo[2]; p[2] < own.hi[2]; ++p[2])
      for (p[1] = own.lo[1]; p[1] < own.hi[1]; ++p[1])
        for (p[0] = own.lo[0]; p[0] < own.hi[0]; ++p[0]) {
          const PointState s = st[r.linear(p)];
          if (s == PointState::kFluid) continue;
          grid::ConstrainedPoint row;
          row.index = p;
          if (s == PointState::kSolid) {  // the body's velocity (no fluid neighbour)
            row.value = bv[static_cast<std::size_t>(r.linear(p))];
            out.rows[c].push_back(row);
            continue;
          }
          const Eigen::Vector3d x = position(c, p);
          const int b = owner[c][r.linear(p)];
          const BandPoint* bp = nullptr;
          if (b >= 0) {
            const long src = box[c].linear(p);
            const int k =
                sets[static_cast<std::size_t>(b)][c].band_of[static_cast<std::size_t>(src)];
            if (k >= 0)
              bp = &sets[static_cast<std::size_t>(b)][c].band[static_cast<std::size_t>(k)];
          }
          if (bp == nullptr) {
            row.value = bv[static_cast<std::size_t>(r.linear(p))];
            out.rows[c].push_back(row);
            continue;
          }
          const double d = bp->phi;
          const Eigen::Vector3d n = bp->normal;
          const double h = local_h(p);
          const Eigen::Vector3d xb = x - d * n;
          const double ub = surface_velocity(static_cast<std::size_t>(b), *bp, xb)[c];
          if (options.reconstruction == Reconstruction::kLeastSquares) {
            const auto bi = static_cast<std::size_t>(b);
            const double tol = bodies[bi].kind == SurfaceKind::kThin
                                   ? std::min(0.5 * h, half_thickness_of(bi))
                                   : 0.5 * h;
            if (least_squares(p, xb, n, d, h, ub, tol, row, out.terms[c])) {
              out.rows[c].push_back(row);
              continue;
            }
          }
          double l = d <= 0 ? std::max(-d, h) : d + h;
          std::array<grid::StencilTerm, 8> terms{};
          int count = 0;
          bool solid = true;
          for (int attempt = 0; attempt < 4 && solid; ++attempt, l += 0.5 * h)
            interpolate(xb + l * n, terms, count, solid);
          l -= 0.5 * h;  // the image distance of the last attempt
          double sum = 0;
          for (int m = 0; m < count; ++m) sum += terms[m].weight;
          if (!(sum > 1e-8)) {  // no usable fluid point: the boundary value itself
            row.value = ub;
            out.rows[c].push_back(row);
            continue;
          }
          auto& flat = out.terms[c];
          row.first = static_cast<int>(flat.size());
          const auto add = [&](const std::array<grid::StencilTerm, 8>& t, int used, double total,
                               double factor) {
            for (int m = 0; m < used; ++m) {
              if (t[m].weight == 0) continue;
              flat.push_back({t[m].index, factor * t[m].weight / total});
              ++row.terms;
            }
          };
          if (options.reconstruction == Reconstruction::kQuadratic) {
            // A second image point one cell further out: quadratic along the normal through
            // u_B (s = 0), u(I1) (s = l) and u(I2) (s = l2), evaluated at s = d.
            std::array<grid::StencilTerm, 8> terms2{};
            int count2 = 0;
            bool solid2 = true;
            double l2 = l + h;
            for (int attempt = 0; attempt < 3 && solid2; ++attempt, l2 += 0.5 * h)
              interpolate(xb + l2 * n, terms2, count2, solid2);
            l2 -= 0.5 * h;
            double sum2 = 0;
            for (int m = 0; m < count2; ++m) sum2 += terms2[m].weight;
            if (!solid2 && sum2 > 1e-8) {
              const double w0 = (d - l) * (d - l2) / (l * l2);
              const double w1 = d * (d - l2) / (l * (l - l2));
              const double w2 = d * (d - l) / (l2 * (l2 - l));
              add(terms, count, sum, w1);
              add(terms2, count2, sum2, w2);
              row.value = w0 * ub;
              out.rows[c].push_back(row);
              continue;
            }
          }
          const double ratio = d / l;
          add(terms, count, sum, ratio);
          row.value = (1 - ratio) * ub;
          out.rows[c].push_back(row);
        }
  }
  if (options.cut_cell) cut_cells(out, local_h);
  return out;
}

// Apertures of the faces and the boundary flux of the cells (grid::ImmersedConstraints):
// within the band, the deciding body's phi is taken linear across each face (its value and
// unit gradient at the face point), so the aperture is exact for a plane and second order
// for a curved surface, and it varies continuously as a body moves.
template <class LocalH>
void ImmersedBoundary::Impl::cut_cells(grid::ImmersedConstraints& out,
                                       const LocalH& local_h) const {
  // The largest spacing: points farther than it from every surface skip local_h.
  double h_max = 0;
  for (int d = 0; d < 3; ++d)
    for (int k = 0; k < axes[d].cells(); ++k) h_max = std::max(h_max, axes[d].width(k));
  for (int c = 0; c < 3; ++c) {
    const IndexBox& r = layout.readable[c];
    auto& ap = out.aperture[c];
    ap.assign(static_cast<std::size_t>(r.size()), 1.0);
    auto& fw = out.flux_weight[c];
    fw.assign(static_cast<std::size_t>(r.size()), 1.0);
    const int e1 = (c + 1) % 3, e2 = (c + 2) % 3;
    GridIndex i;
    for (i[2] = r.lo[2]; i[2] < r.hi[2]; ++i[2])
      for (i[1] = r.lo[1]; i[1] < r.hi[1]; ++i[1])
        for (i[0] = r.lo[0]; i[0] < r.hi[0]; ++i[0]) {
          const auto at = static_cast<std::size_t>(r.linear(i));
          const double ph = phi[c][at];
          const int b = owner[c][at];
          double a = ph > 0 ? 1.0 : 0.0;
          if (b >= 0 && std::abs(ph) < h_max && std::abs(ph) < local_h(i)) {
            const LevelSet& ls = sets[static_cast<std::size_t>(b)][c];
            const int k = ls.band_of[static_cast<std::size_t>(box[c].linear(i))];
            if (k >= 0) {
              const Eigen::Vector3d& n = ls.band[static_cast<std::size_t>(k)].normal;
              const double ha = 0.5 * spacing_at(e1, i[e1]), hb = 0.5 * spacing_at(e2, i[e2]);
              a = positive_fraction(ph, n[e1], n[e2], ha, hb);
              // The velocity varies linearly along the normal from the body's velocity at
              // the surface (phi = 0) through u at phi = ph (a ghost's reconstruction; the
              // wall layer at a fluid point), so the mean over the fluid part (mean phi =
              // moment / a) is u_b + (moment / a / ph)(u - u_b).
              fw[at] = std::abs(ph) > 1e-9 * local_h(i)
                           ? positive_moment(ph, n[e1], n[e2], ha, hb) / ph
                           : 0.0;
              if (a > 0 && a < 1 && out.state[c][at] == PointState::kFluid)
                out.body_velocity[c][at] = body_velocity_at(c, i)[c];
            }
          }
          if (!closed.empty()) {  // a face of a closed gap's cell is a face of the body
            GridIndex below = i;
            --below[c];
            if (closed[static_cast<std::size_t>(box[3].linear(i))] ||
                closed[static_cast<std::size_t>(box[3].linear(below))])
              a = 0;
          }
          ap[at] = a;
          if (a == 0) fw[at] = 0;  // whole faces inside a body: no flux
        }
  }
  const IndexBox& r = layout.readable[3];
  out.boundary_flux.assign(static_cast<std::size_t>(r.size()), 0.0);
  GridIndex i;
  for (i[2] = r.lo[2]; i[2] < r.hi[2]; ++i[2])
    for (i[1] = r.lo[1]; i[1] < r.hi[1]; ++i[1])
      for (i[0] = r.lo[0]; i[0] < r.hi[0]; ++i[0]) {
        const auto at = static_cast<std::size_t>(r.linear(i));
        if (out.state[3][at] != PointState::kFluid || owner[3][at] < 0) continue;
        // A cut face lies within a cell of the surface: cells beyond the band have none.
        if (sets[static_cast<std::size_t>(owner[3][at])][3]
                .band_of[static_cast<std::size_t>(box[3].linear(i))] < 0)
          continue;
        // The area vector of the fluid part's faces; the body surface in the cell closes it.
        Eigen::Vector3d area = Eigen::Vector3d::Zero();
        bool cut = false, complete = true;
        for (int d = 0; d < 3; ++d) {
          const double face_area =
              spacing_at((d + 1) % 3, i[(d + 1) % 3]) * spacing_at((d + 2) % 3, i[(d + 2) % 3]);
          GridIndex up = i;
          ++up[d];
          const IndexBox& f = layout.readable[d];
          if (!f.contains(i) || !f.contains(up)) {
            complete = false;
            break;
          }
          const double lo = out.aperture[d][static_cast<std::size_t>(f.linear(i))];
          const double hi = out.aperture[d][static_cast<std::size_t>(f.linear(up))];
          if (lo < 1 || hi < 1) cut = true;
          area[d] = (hi - lo) * face_area;
        }
        if (!complete || !cut) continue;
        const Eigen::Vector3d ub = body_velocity_at(3, i);
        out.boundary_flux[at] = -ub.dot(area);
      }
}

double positive_moment(double c, double p, double q, double a, double b) {
  // One sign over the whole face: the mean of the linear function, or nothing. (The closed
  // forms below would lose everything to cancellation for a plane nearly parallel to the
  // face, c / |q| ~ 1e16, e.g. at the pole of a sphere centred on a grid line.)
  const double spread = std::abs(p) * a + std::abs(q) * b;
  if (c >= spread) return c;
  if (c <= -spread) return 0.0;
  if (std::abs(p) > std::abs(q)) {
    std::swap(p, q);
    std::swap(a, b);
  }
  // int over y of max(c' + q y, 0) = (H2(c' + |q| b) - H2(c' - |q| b)) / |q| with
  // H2(u) = max(u, 0)^2 / 2, c' = c + p x; over x with H3(u) = max(u, 0)^3 / 6.
  const double aq = std::abs(q);
  const auto h2 = [](double u) { return u > 0 ? 0.5 * u * u : 0.0; };
  const auto h3 = [](double u) { return u > 0 ? u * u * u / 6.0 : 0.0; };
  double integral;
  if (std::abs(p) * a < 1e-6 * (std::abs(c) + aq * b)) {
    integral = 2 * a * (h2(c + aq * b) - h2(c - aq * b)) / aq;
  } else {
    integral = (h3(c + aq * b + p * a) - h3(c + aq * b - p * a) - h3(c - aq * b + p * a) +
                h3(c - aq * b - p * a)) /
               (aq * p);
  }
  return std::max(integral / (4 * a * b), 0.0);
}

double positive_fraction(double c, double p, double q, double a, double b) {
  const double spread = std::abs(p) * a + std::abs(q) * b;  // see positive_moment
  if (c >= spread) return c > 0 ? 1.0 : 0.0;
  if (c <= -spread) return 0.0;
  if (std::abs(p) > std::abs(q)) {
    std::swap(p, q);
    std::swap(a, b);
  }
  // For each x the length in y where the function is positive is clamp(alpha + beta x, 0,
  // 2b); integrate that over [-a, a] with the antiderivative G of clamp(u, 0, H).
  const double alpha = b + c / std::abs(q), beta = p / std::abs(q), height = 2 * b;
  const auto antiderivative = [height](double u) {
    if (u <= 0) return 0.0;
    if (u <= height) return 0.5 * u * u;
    return 0.5 * height * height + height * (u - height);
  };
  double integral;
  if (std::abs(beta) < 1e-9) {
    integral = 2 * a * std::clamp(alpha, 0.0, height);
  } else {
    integral = (antiderivative(alpha + beta * a) - antiderivative(alpha - beta * a)) / beta;
  }
  return std::clamp(integral / (4 * a * b), 0.0, 1.0);
}

ImmersedBoundary::ImmersedBoundary(std::array<grid::Axis, 3> axes, grid::StaggeredLayout layout,
                                   std::vector<Body> bodies, ImmersedOptions options)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.axes = std::move(axes);
  m.layout = layout;
  m.bodies = std::move(bodies);
  m.options = options;
  if (!(options.min_fluid_distance < 1)) {
    throw Error(fmt::format("min_fluid_distance {} is not below 1", options.min_fluid_distance), {},
                "give a fraction of the local cell size, e.g. 0.25 (negative: automatic)");
  }
  if (m.options.min_fluid_distance < 0)
    m.options.min_fluid_distance =
        options.reconstruction == Reconstruction::kLeastSquares ? 0.0 : 0.25;
  if (!(options.band_cells >= 2)) {
    throw Error(fmt::format("the level-set band of {} cells is too narrow", options.band_cells), {},
                "use a band of at least 2 cells (the ghost reconstruction needs 2)");
  }
  for (const Body& b : m.bodies) {
    if (b.vertex_velocity.cols() != 0 &&
        b.vertex_velocity.cols() != static_cast<Eigen::Index>(b.surface.num_points())) {
      throw Error(fmt::format("body '{}' has {} vertex velocities for {} vertices", b.name,
                              b.vertex_velocity.cols(), b.surface.num_points()));
    }
    m.distance.emplace_back(b.surface);
  }
  m.dirty.assign(m.bodies.size(), 1);
  m.sets.resize(m.bodies.size());
  for (int c = 0; c < 3; ++c) m.box[c] = layout.readable[c];
  // Cells: every cell beside a readable face of any component, and the readable cells.
  IndexBox cb = layout.readable[3];
  for (int c = 0; c < 3; ++c)
    for (int d = 0; d < 3; ++d) {
      cb.lo[d] = std::min(cb.lo[d], layout.readable[c].lo[d] - 1);
      cb.hi[d] = std::max(cb.hi[d], layout.readable[c].hi[d] + 1);
    }
  if (options.close_gaps_cells < 0 || options.close_gaps_cells > 2) {
    throw Error(fmt::format("close_gaps_cells {} is outside 0..2", options.close_gaps_cells), {},
                "give the widest gap to close in cells (1: gaps of one cell; 0: off)");
  }
  // Closing decides a cell from the runs through it: w + 1 more cells each side.
  const int margin = options.close_gaps_cells > 0 ? options.close_gaps_cells + 1 : 0;
  for (int d = 0; d < 3; ++d) {
    cb.lo[d] -= margin;
    cb.hi[d] += margin;
  }
  m.box[3] = cb;
}

ImmersedBoundary::~ImmersedBoundary() = default;
ImmersedBoundary::ImmersedBoundary(ImmersedBoundary&&) noexcept = default;
ImmersedBoundary& ImmersedBoundary::operator=(ImmersedBoundary&&) noexcept = default;

const std::vector<Body>& ImmersedBoundary::bodies() const { return impl_->bodies; }

double ImmersedBoundary::half_thickness(std::size_t b) const {
  if (b >= impl_->bodies.size()) throw std::out_of_range("ImmersedBoundary::half_thickness");
  return impl_->half_thickness_of(b);
}

void ImmersedBoundary::move_body(std::size_t b, const Eigen::Matrix3Xd& points,
                                 const Eigen::Matrix3Xd& vertex_velocity) {
  Impl& m = *impl_;
  Body& body = m.bodies.at(b);
  if (points.cols() != body.surface.points.cols()) {
    throw Error(fmt::format("body '{}' moved with {} points, its surface has {}", body.name,
                            points.cols(), body.surface.points.cols()),
                {}, "give the same vertices in the same order (same connectivity)");
  }
  if (vertex_velocity.cols() != 0 && vertex_velocity.cols() != points.cols()) {
    throw Error(fmt::format("body '{}' has {} vertex velocities for {} vertices", body.name,
                            vertex_velocity.cols(), points.cols()));
  }
  body.surface.points = points;
  body.vertex_velocity = vertex_velocity;
  m.distance[b].update_points(points);
  m.dirty[b] = 1;
}

void ImmersedBoundary::set_velocity_field(
    std::size_t b, std::function<Eigen::Vector3d(const Eigen::Vector3d& x)> field) {
  impl_->bodies.at(b).velocity_field = std::move(field);
}

void ImmersedBoundary::set_acceleration(
    std::size_t b, const Eigen::Matrix3Xd& vertex_acceleration,
    std::function<Eigen::Vector3d(const Eigen::Vector3d& x)> field) {
  Body& body = impl_->bodies.at(b);
  if (vertex_acceleration.cols() != 0 && vertex_acceleration.cols() != body.surface.points.cols()) {
    throw Error(fmt::format("body '{}' has {} vertex accelerations for {} vertices", body.name,
                            vertex_acceleration.cols(), body.surface.points.cols()));
  }
  body.vertex_acceleration = vertex_acceleration;
  body.acceleration_field = std::move(field);
}

grid::ImmersedConstraints ImmersedBoundary::constraints() {
  Impl& m = *impl_;
  const auto t0 = std::chrono::steady_clock::now();
  bool moved = !m.built;
  for (std::size_t b = 0; b < m.bodies.size(); ++b) {
    if (!m.dirty[b]) continue;
    m.evaluate(b);
    moved = true;
  }
  if (moved) {
    m.combine();
    ++m.version;
    m.built = true;
  }
  m.timing.level_set = moved ? seconds_since(t0) : 0.0;
  const auto t1 = std::chrono::steady_clock::now();
  grid::ImmersedConstraints c = m.build();
  m.timing.constraints = seconds_since(t1);
  return c;
}

const ImmersedTiming& ImmersedBoundary::timing() const { return impl_->timing; }
long ImmersedBoundary::closed_cells() const { return impl_->closed_count; }
const std::vector<double>& ImmersedBoundary::phi(int c) const { return impl_->phi.at(c); }
const std::vector<int>& ImmersedBoundary::owner(int c) const { return impl_->owner.at(c); }

}  // namespace valvesim::ib
