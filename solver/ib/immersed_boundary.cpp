// ImmersedBoundary: level sets on the four staggered point sets, classification and the
// ghost-point reconstruction stencils (see immersed_boundary.hpp).
#include "solver/ib/immersed_boundary.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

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

  void evaluate(std::size_t b) {
    const Body& body = bodies[b];
    LevelSetSpec spec;
    spec.kind = body.kind;
    spec.half_thickness =
        body.kind == SurfaceKind::kThin
            ? (body.half_thickness > 0 ? body.half_thickness : default_half_thickness())
            : 0.0;
    for (int c = 0; c < 4; ++c) {
      spec.band = band_distance(box[c]);
      sets[b][c] = evaluate_level_set(distance[b], spec, block(c, box[c]));
    }
    dirty[b] = 0;
  }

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

grid::ImmersedConstraints ImmersedBoundary::Impl::build() {
  grid::ImmersedConstraints out;
  out.geometry_version = version;
  // Cell states on the cell evaluation box (it covers the cells beside every readable face).
  const IndexBox& cb = box[3];
  std::vector<char> cell_fluid(static_cast<std::size_t>(cb.size()), 1);
  for (long k = 0; k < cb.size(); ++k) {
    double v = std::numeric_limits<double>::infinity();
    for (std::size_t b = 0; b < bodies.size(); ++b)
      v = std::min(v, sets[b][3].phi[static_cast<std::size_t>(k)]);
    cell_fluid[static_cast<std::size_t>(k)] = v > 0;
  }
  {
    const IndexBox& r = layout.readable[3];
    out.state[3].resize(static_cast<std::size_t>(r.size()));
    GridIndex i;
    for (i[2] = r.lo[2]; i[2] < r.hi[2]; ++i[2])
      for (i[1] = r.lo[1]; i[1] < r.hi[1]; ++i[1])
        for (i[0] = r.lo[0]; i[0] < r.hi[0]; ++i[0])
          out.state[3][r.linear(i)] =
              cell_fluid[cb.linear(i)] ? PointState::kFluid : PointState::kSolid;
  }
  for (int c = 0; c < 3; ++c) {
    const IndexBox& r = layout.readable[c];
    auto& st = out.state[c];
    st.assign(static_cast<std::size_t>(r.size()), PointState::kSolid);
    GridIndex i;
    for (i[2] = r.lo[2]; i[2] < r.hi[2]; ++i[2])
      for (i[1] = r.lo[1]; i[1] < r.hi[1]; ++i[1])
        for (i[0] = r.lo[0]; i[0] < r.hi[0]; ++i[0]) {
          GridIndex below = i;
          below[c] -= 1;
          double hl = 0;
          for (int e = 0; e < 3; ++e) hl = std::max(hl, spacing_at(e, i[e]));
          // Box-face unknowns keep their boundary condition unless they lie in a body.
          const bool wall_face = !axes[c].periodic && (i[c] == 0 || i[c] == axes[c].cells());
          const double eps = wall_face ? 0.0 : options.min_fluid_distance;
          const bool f = phi[c][r.linear(i)] > eps * hl && cell_fluid[cb.linear(i)] &&
                         cell_fluid[cb.linear(below)];
          st[r.linear(i)] = f ? PointState::kFluid : PointState::kSolid;
        }
    // Ghosts: non-fluid points with a fluid neighbour (6-neighbourhood).
    std::vector<PointState> marked = st;
    for (i[2] = r.lo[2]; i[2] < r.hi[2]; ++i[2])
      for (i[1] = r.lo[1]; i[1] < r.hi[1]; ++i[1])
        for (i[0] = r.lo[0]; i[0] < r.hi[0]; ++i[0]) {
          if (st[r.linear(i)] == PointState::kFluid) continue;
          bool near = false;
          for (int d = 0; d < 3 && !near; ++d)
            for (int o : {-1, 1}) {
              GridIndex j = i;
              j[d] += o;
              if (r.contains(j) && st[r.linear(j)] == PointState::kFluid) near = true;
            }
          if (near) marked[r.linear(i)] = PointState::kGhost;
        }
    st = std::move(marked);
    // The body's velocity at every non-fluid point (the flux of the staircase faces).
    auto& bv = out.body_velocity[c];
    bv.assign(static_cast<std::size_t>(r.size()), 0.0);
    auto& in = out.inside[c];
    in.assign(static_cast<std::size_t>(r.size()), 0);
    for (i[2] = r.lo[2]; i[2] < r.hi[2]; ++i[2])
      for (i[1] = r.lo[1]; i[1] < r.hi[1]; ++i[1])
        for (i[0] = r.lo[0]; i[0] < r.hi[0]; ++i[0]) {
          const long at = r.linear(i);
          if (st[at] == PointState::kFluid) continue;
          bv[at] = body_velocity_at(c, i)[c];
          // Leak paths: faces inside a body with fluid cells on both sides (thin bodies).
          // Faces beside a solid cell keep their reconstructed values in the mass balance
          // (that carries the tangential motion of the wall; on the rotating-cylinder Couette
          // case the L2 order is 2.95 this way, 1.22 with the body's velocity there).
          GridIndex below = i;
          below[c] -= 1;
          in[at] = phi[c][at] <= 0 && cell_fluid[cb.linear(i)] && cell_fluid[cb.linear(below)];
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

    GridIndex p;
    for (p[2] = own.lo[2]; p[2] < own.hi[2]; ++p[2])
      for (p[1] = own.lo[1]; p[1] < own.hi[1]; ++p[1])
        for (p[0] = own.lo[0]; p[0] < own.hi[0]; ++p[0]) {
          const PointState s = st[r.linear(p)];
          if (s == PointState::kFluid) continue;
          grid::ConstrainedPoint row;
          row.index = p;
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
          if (s == PointState::kSolid || bp == nullptr) {
            row.value = bv[r.linear(p)];
            out.rows[c].push_back(row);
            continue;
          }
          const double d = bp->phi;
          const Eigen::Vector3d n = bp->normal;
          double h = 0;
          for (int e = 0; e < 3; ++e) h = std::max(h, spacing_at(e, p[e]));
          const Eigen::Vector3d xb = x - d * n;
          const double ub = surface_velocity(static_cast<std::size_t>(b), *bp, xb)[c];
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
          const double ratio = d / l;
          for (int m = 0; m < count; ++m) {
            if (terms[m].weight == 0) continue;
            row.stencil[row.terms++] = {terms[m].index, ratio * terms[m].weight / sum};
          }
          row.value = (1 - ratio) * ub;
          out.rows[c].push_back(row);
        }
  }
  return out;
}

ImmersedBoundary::ImmersedBoundary(std::array<grid::Axis, 3> axes, grid::StaggeredLayout layout,
                                   std::vector<Body> bodies, ImmersedOptions options)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.axes = std::move(axes);
  m.layout = layout;
  m.bodies = std::move(bodies);
  m.options = options;
  if (!(options.min_fluid_distance >= 0 && options.min_fluid_distance < 1)) {
    throw Error(fmt::format("min_fluid_distance {} is outside [0, 1)", options.min_fluid_distance),
                {}, "give a fraction of the local cell size, e.g. 0.25");
  }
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
  m.box[3] = cb;
}

ImmersedBoundary::~ImmersedBoundary() = default;
ImmersedBoundary::ImmersedBoundary(ImmersedBoundary&&) noexcept = default;
ImmersedBoundary& ImmersedBoundary::operator=(ImmersedBoundary&&) noexcept = default;

const std::vector<Body>& ImmersedBoundary::bodies() const { return impl_->bodies; }

double ImmersedBoundary::half_thickness(std::size_t b) const {
  const Body& body = impl_->bodies.at(b);
  if (body.kind != SurfaceKind::kThin) return 0;
  return body.half_thickness > 0 ? body.half_thickness : impl_->default_half_thickness();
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
const std::vector<double>& ImmersedBoundary::phi(int c) const { return impl_->phi.at(c); }
const std::vector<int>& ImmersedBoundary::owner(int c) const { return impl_->owner.at(c); }

}  // namespace valvesim::ib
