// The flow solver's implementation: PETSc DMDA fields, KSP solves, staggered stencils.
// Index conventions (global indices, as PETSc's DMDAVecGetArray gives them):
//   cell (i, j, k) spans [faces_x[i], faces_x[i+1]] x ...; velocity component c lives on
//   the faces normal to c: index i_c in direction c is the face faces_c[i_c] (0..N in a
//   walled direction, so each component has its own DMDA with one more point there),
//   and the cell centre in the other two directions. Ghost layers (width 1) hold the
//   boundary conditions: mirrored cell centres outside walls, periodic images otherwise.
#include "solver/fluid/fluid_solver.hpp"

#include <petscdmda.h>
#include <petscksp.h>
#include <petscviewerhdf5.h>

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>

#include "common/core/error.hpp"
#include "common/core/log.hpp"

namespace valvesim::fluid {

const char* side_name(Side s) {
  static const char* names[] = {"xmin", "xmax", "ymin", "ymax", "zmin", "zmax"};
  return names[static_cast<int>(s)];
}

namespace {

void check(PetscErrorCode code, const char* what) {
  if (code != 0) {
    const char* text = nullptr;
    PetscErrorMessage(code, &text, nullptr);
    throw Error(fmt::format("PETSc failed in {}: {}", what, text ? text : "unknown error"));
  }
}
#define VS_PETSC(expr) check((expr), #expr)

// Geometry of one direction with `g` ghost layers on each side (the DMs' ghost width):
// beyond a wall the widths mirror the first cells, across a periodic face they wrap.
struct AxisGeometry {
  int n = 0;
  int g = 1;
  bool periodic = false;
  std::vector<double> faces;  // n + 1
  std::vector<double> cw;     // widths of cells -g..n+g-1 (offset g)
  std::vector<double> cc;     // centres of cells -g..n+g-1 (offset g)
  std::vector<double> ff;     // faces -g..n+g (offset g)

  AxisGeometry(const grid::Axis& a, int ghosts)
      : n(a.cells()), g(std::max(1, ghosts)), periodic(a.periodic), faces(a.faces) {
    cw.resize(static_cast<std::size_t>(n + 2 * g));
    cc.resize(cw.size());
    ff.resize(static_cast<std::size_t>(n + 2 * g + 1));
    const auto width_of = [&](int i) {  // cell i of -g..n+g-1
      if (i >= 0 && i < n) return a.width(i);
      if (periodic) return a.width(((i % n) + n) % n);
      const int m = i < 0 ? -i - 1 : 2 * n - 1 - i;  // mirror image
      return a.width(std::clamp(m, 0, n - 1));
    };
    for (int i = -g; i < n + g; ++i) cw[static_cast<std::size_t>(i + g)] = width_of(i);
    for (int i = 0; i <= n; ++i)
      ff[static_cast<std::size_t>(i + g)] = faces[static_cast<std::size_t>(i)];
    for (int i = -1; i >= -g; --i)
      ff[static_cast<std::size_t>(i + g)] = ff[static_cast<std::size_t>(i + g + 1)] - w(i);
    for (int i = n + 1; i <= n + g; ++i)
      ff[static_cast<std::size_t>(i + g)] = ff[static_cast<std::size_t>(i + g - 1)] + w(i - 1);
    for (int i = -g; i < n + g; ++i) cc[static_cast<std::size_t>(i + g)] = 0.5 * (f(i) + f(i + 1));
    for (int i = 0; i < n; ++i) cc[static_cast<std::size_t>(i + g)] = a.center(i);
  }
  double w(int i) const { return cw[static_cast<std::size_t>(i + g)]; }
  double c(int i) const { return cc[static_cast<std::size_t>(i + g)]; }
  // Face i (the left face of cell i); defined for -g..n+g.
  double f(int i) const { return ff[static_cast<std::size_t>(i + g)]; }
  // Number of face unknowns of the component normal to this direction.
  int face_points() const { return periodic ? n : n + 1; }
};

using Index = std::array<PetscInt, 3>;

inline Index shifted(Index i, int d, int o) {
  i[d] += o;
  return i;
}

struct Field3 {
  PetscScalar*** a = nullptr;
  double& operator()(const Index& i) const { return a[i[2]][i[1]][i[0]]; }
};

// The owned box of a DMDA (begin, end exclusive) and its ghosted box.
struct Box {
  Index lo{}, hi{}, glo{}, ghi{};
};

Box box_of(DM dm) {
  PetscInt xs, ys, zs, xm, ym, zm, gxs, gys, gzs, gxm, gym, gzm;
  VS_PETSC(DMDAGetCorners(dm, &xs, &ys, &zs, &xm, &ym, &zm));
  VS_PETSC(DMDAGetGhostCorners(dm, &gxs, &gys, &gzs, &gxm, &gym, &gzm));
  return {{xs, ys, zs},
          {xs + xm, ys + ym, zs + zm},
          {gxs, gys, gzs},
          {gxs + gxm, gys + gym, gzs + gzm}};
}

template <class F>
void for_box(const Index& lo, const Index& hi, F&& f) {
  Index i;
  for (i[2] = lo[2]; i[2] < hi[2]; ++i[2])
    for (i[1] = lo[1]; i[1] < hi[1]; ++i[1])
      for (i[0] = lo[0]; i[0] < hi[0]; ++i[0]) f(i);
}

// The owned points whose index in direction d is `layer` (nothing when not owned here).
template <class F>
void for_owned_layer(const Box& b, int d, int layer, F&& f) {
  if (layer < b.lo[d] || layer >= b.hi[d]) return;
  Index lo = b.lo, hi = b.hi;
  lo[d] = layer;
  hi[d] = layer + 1;
  for_box(lo, hi, f);
}

// The points of the ghosted box whose index in direction d is `layer` (nothing when this
// rank's ghosted box does not reach it).
template <class F>
void for_layer(const Box& b, int d, int layer, F&& f) {
  if (layer < b.glo[d] || layer >= b.ghi[d]) return;
  Index lo = b.glo, hi = b.ghi;
  lo[d] = layer;
  hi[d] = layer + 1;
  for_box(lo, hi, f);
}

}  // namespace

void ensure_petsc(int* argc, char*** argv) {
  PetscBool initialised = PETSC_FALSE;
  PetscInitialized(&initialised);
  if (initialised) return;
  VS_PETSC(PetscInitialize(argc, argv, nullptr, nullptr));
  std::atexit([] { PetscFinalize(); });
}

struct FluidSolver::Impl {
  FluidModel model;
  MPI_Comm comm = MPI_COMM_NULL;
  std::vector<AxisGeometry> ax;
  double nu = 0;
  // DMs: index 0..2 velocity components, 3 cells. `ghosted` for fields with ghost layers
  // (box stencil); `op[3]` for the Poisson operator and cell-centred output (star stencil,
  // no ghost layer at walls).
  std::array<DM, 4> ghosted{}, op{};
  DM dm_vec3 = nullptr;  // cell-centred 3-vectors for output
  std::array<Vec, 3> u{}, u_local{}, n_old{}, n_new{}, rhs_u{};
  Vec p = nullptr, p_local = nullptr, phi = nullptr, phi_local = nullptr, rhs_p = nullptr;
  Mat poisson = nullptr;
  std::array<Mat, 3> helmholtz{};  // shell matrices I - theta L
  struct MomentumContext {
    Impl* impl = nullptr;
    int component = 0;
  };
  std::array<std::unique_ptr<MomentumContext>, 3> momentum_contexts;
  double momentum_theta = 0;
  KSP ksp_poisson = nullptr;
  std::array<KSP, 3> ksp_helmholtz{};
  MatNullSpace nullspace = nullptr;
  double helmholtz_dt = -1;
  double cached_rate = 0;  // convective rate of the velocity after step cached_rate_step
  long cached_rate_step = -1;
  double time = 0;
  long steps = 0;
  double dt_old = 0;
  bool have_old = false;
  std::array<double, 6> inlet_integral{};  // integral of the inlet shape over the face
  std::array<double, 6> pressure_now{};    // boundary pressure of the current p (kinematic)
  bool pressure_boundary = false;
  int rank = 0, size = 1;
  // Immersed bodies (empty: none). poisson_version: the geometry the Poisson operator was
  // built for; active_cell: owned cells of the Poisson problem (not solid, not isolated).
  grid::ImmersedConstraints ib;
  long poisson_version = -1;
  // The geometry changed since the operator was filled: refill before the next solve (a
  // coupled subiteration restores the start-of-step geometry and sets its own at once).
  bool poisson_stale = false;
  std::vector<char> active_cell;
  // Fluid cells that no chain of fluid faces joins to a pressure boundary (pockets the
  // bodies enclose), summed over the ranks at the last fill of the Poisson operator.
  long enclosed_cells = 0;
  std::vector<char> connected_cells();
  // Velocity points that became fluid at the last set_immersed (a body moved away), over
  // readable[c]; the next step advances them with N^n alone (no N^(n-1) exists there).
  std::array<std::vector<char>, 3> fresh;
  bool any_fresh = false;
  void clear_freshly_uncovered(const grid::ImmersedConstraints& next);
  grid::IndexBox readable_box(int c) const {
    const Box b = box_of(ghosted[c]);
    grid::IndexBox r;
    for (int d = 0; d < 3; ++d) {
      r.lo[d] = static_cast<int>(b.glo[d]);
      r.hi[d] = static_cast<int>(b.ghi[d]);
    }
    return r;
  }
  std::array<grid::IndexBox, 4> readable{};
  /// State of point i of set c (fluid when there are no bodies).
  grid::PointState state(int c, const Index& i) const {
    if (ib.empty()) return grid::PointState::kFluid;
    const grid::GridIndex g{static_cast<int>(i[0]), static_cast<int>(i[1]), static_cast<int>(i[2])};
    if (!readable[c].contains(g)) return grid::PointState::kFluid;
    return ib.state[c][readable[c].linear(g)];
  }
  bool fluid(int c, const Index& i) const { return state(c, i) == grid::PointState::kFluid; }
  /// Weight of the velocity at point i of component c in the flux through its cell face
  /// (grid::ImmersedConstraints::flux_weight; 1 without cut cells).
  double flux_weight(int c, const Index& i) const {
    if (!ib.cut_cell()) return 1.0;
    const grid::GridIndex g{static_cast<int>(i[0]), static_cast<int>(i[1]), static_cast<int>(i[2])};
    if (!readable[c].contains(g)) return 1.0;
    return ib.flux_weight[c][readable[c].linear(g)];
  }
  static Index to_index(const grid::GridIndex& g) { return {g[0], g[1], g[2]}; }
  void fill_poisson();

  Impl(FluidModel m, Communicator c);
  ~Impl();

  const BoundaryCondition& bc(int s) const { return model.boundaries[s]; }
  bool walled(int d) const { return !ax[d].periodic; }

  // Position of component c (0..2) or of a cell centre (c = 3) at index i.
  Eigen::Vector3d position(int c, const Index& i) const {
    Eigen::Vector3d x;
    for (int d = 0; d < 3; ++d) x[d] = d == c ? ax[d].f(i[d]) : ax[d].c(i[d]);
    return x;
  }
  // Boundary value of the normal component on side s at position x (time t).
  double normal_velocity(int s, const Eigen::Vector3d& x, double t) const;
  Eigen::Vector3d wall_velocity(int s, const Eigen::Vector3d& x, double t) const;

  void create_dms();
  void create_vectors();
  void build_poisson();
  void assemble_momentum_operators();
  void apply_momentum(int c, Vec x, Vec y);
  void momentum_diagonal(int c, Vec diag);
  void balance_convective_outflow();
  void build_helmholtz(double dt);
  void compute_inlet_integrals();

  // Ghost exchange plus boundary ghosts for the velocity at time t.
  void update_velocity_ghosts(double t);
  void fill_velocity_ghosts(int c, Field3 a, double t) const;
  void update_cell_ghosts(Vec global, Vec local, bool is_phi, const std::array<double, 6>& bval);
  void convection(int c, const std::array<Field3, 3>& uu, Field3 out) const;
  double laplacian(int c, const Field3& a, const Index& i) const;
  double convective_rate(const std::array<Field3, 3>& uu) const;
  /// The convective rate of the current velocity (cached per step).
  double current_convective_rate();
  /// Coefficient of the neighbour i + o e_d in the Laplacian of component c (3: cells).
  double laplacian_coefficient(int c, int d, int k, int o) const;
  /// True on the boundary-face unknowns of component c (its walled faces 0 and n).
  bool boundary_face(int c, const Index& i) const {
    return !ax[c].periodic && (i[c] == 0 || i[c] == ax[c].n);
  }
  /// Area of the face normal to d of the cell column through index i.
  double face_area(int d, const Index& i) const {
    double a = 1;
    for (int e = 0; e < 3; ++e)
      if (e != d) a *= ax[e].w(i[e]);
    return a;
  }
  /// The side of a boundary-face unknown of component c.
  int face_side(int c, const Index& i) const { return 2 * c + (i[c] == ax[c].n ? 1 : 0); }
  void project(double dt, StepStats& st);
  double divergence(const std::array<Field3, 3>& uu, const Index& i) const;
  double reduce_sum(double v) const;
  double reduce_max(double v) const;
  /// `floor`: the round-off level of b (a breakdown with a residual near it is convergence).
  int solve(KSP ksp, Vec b, Vec x, const char* what, double* residual, double floor = 0);
};

FluidSolver::Impl::Impl(FluidModel m, Communicator c)
    : model(std::move(m)),
      comm((ensure_petsc(), c == Communicator::kSelf ? PETSC_COMM_SELF : PETSC_COMM_WORLD)) {
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  for (int d = 0; d < 3; ++d) {
    ax.emplace_back(model.axes[d], model.settings.ghost_width);
    const bool plo = model.boundaries[2 * d].kind == BoundaryKind::kPeriodic;
    const bool phi_ = model.boundaries[2 * d + 1].kind == BoundaryKind::kPeriodic;
    if (plo != phi_ || plo != ax[d].periodic) {
      throw Error(fmt::format("direction {} is periodic on one side only (or the grid axis "
                              "disagrees)",
                              "xyz"[d]),
                  {}, "make both faces of a direction periodic, or neither");
    }
    if (ax[d].n < 2) throw Error(fmt::format("direction {} has fewer than 2 cells", "xyz"[d]));
  }
  nu = model.viscosity / model.density;
  for (int s = 0; s < 6; ++s) {
    if (bc(s).kind == BoundaryKind::kPressure) pressure_boundary = true;
    pressure_now[s] = bc(s).pressure / model.density;
  }
  if (!model.settings.petsc_options.empty()) {
    VS_PETSC(PetscOptionsInsertString(nullptr, model.settings.petsc_options.c_str()));
  }
  create_dms();
  create_vectors();
  for (int k = 0; k < 4; ++k) readable[k] = readable_box(k);
  compute_inlet_integrals();
  build_poisson();
  assemble_momentum_operators();
}

FluidSolver::Impl::~Impl() {
  auto vd = [](Vec& v) {
    if (v) VecDestroy(&v);
  };
  for (int c = 0; c < 3; ++c) {
    vd(u[c]);
    vd(u_local[c]);
    vd(n_old[c]);
    vd(n_new[c]);
    vd(rhs_u[c]);
    if (helmholtz[c]) MatDestroy(&helmholtz[c]);
    if (ksp_helmholtz[c]) KSPDestroy(&ksp_helmholtz[c]);
  }
  vd(p);
  vd(p_local);
  vd(phi);
  vd(phi_local);
  vd(rhs_p);
  if (poisson) MatDestroy(&poisson);
  if (ksp_poisson) KSPDestroy(&ksp_poisson);
  if (nullspace) MatNullSpaceDestroy(&nullspace);
  for (int c = 0; c < 4; ++c) {
    if (ghosted[c]) DMDestroy(&ghosted[c]);
    if (op[c]) DMDestroy(&op[c]);
  }
  if (dm_vec3) DMDestroy(&dm_vec3);
}

void FluidSolver::Impl::create_dms() {
  // The cell DM decides the partition; the face DMs take the same ranges, with the last
  // rank of a walled direction owning the extra face.
  DMBoundaryType bt_ghost[3], bt_op[3];
  for (int d = 0; d < 3; ++d) {
    bt_ghost[d] = ax[d].periodic ? DM_BOUNDARY_PERIODIC : DM_BOUNDARY_GHOSTED;
    bt_op[d] = ax[d].periodic ? DM_BOUNDARY_PERIODIC : DM_BOUNDARY_NONE;
  }
  const PetscInt width = std::max(1, model.settings.ghost_width);
  VS_PETSC(DMDACreate3d(comm, bt_ghost[0], bt_ghost[1], bt_ghost[2], DMDA_STENCIL_BOX, ax[0].n,
                        ax[1].n, ax[2].n, PETSC_DECIDE, PETSC_DECIDE, PETSC_DECIDE, 1, width,
                        nullptr, nullptr, nullptr, &ghosted[3]));
  VS_PETSC(DMSetUp(ghosted[3]));
  PetscInt m[3];
  VS_PETSC(DMDAGetInfo(ghosted[3], nullptr, nullptr, nullptr, nullptr, &m[0], &m[1], &m[2], nullptr,
                       nullptr, nullptr, nullptr, nullptr, nullptr));
  const PetscInt* lr[3];
  VS_PETSC(DMDAGetOwnershipRanges(ghosted[3], &lr[0], &lr[1], &lr[2]));
  std::array<std::vector<PetscInt>, 3> ranges;
  for (int d = 0; d < 3; ++d) ranges[d].assign(lr[d], lr[d] + m[d]);
  auto make = [&](int c, DMBoundaryType* bt, DMDAStencilType st, PetscInt dof, PetscInt sw,
                  DM* out) {
    std::array<std::vector<PetscInt>, 3> r = ranges;
    PetscInt n[3] = {ax[0].n, ax[1].n, ax[2].n};
    if (c < 3 && !ax[c].periodic) {
      r[c].back() += 1;
      n[c] += 1;
    }
    VS_PETSC(DMDACreate3d(comm, bt[0], bt[1], bt[2], st, n[0], n[1], n[2], m[0], m[1], m[2], dof,
                          sw, r[0].data(), r[1].data(), r[2].data(), out));
    VS_PETSC(DMSetUp(*out));
  };
  for (int c = 0; c < 3; ++c) {
    make(c, bt_ghost, DMDA_STENCIL_BOX, 1, width, &ghosted[c]);
  }
  make(3, bt_op, DMDA_STENCIL_STAR, 1, 1, &op[3]);
  make(3, bt_op, DMDA_STENCIL_STAR, 3, 1, &dm_vec3);
}

void FluidSolver::Impl::create_vectors() {
  for (int c = 0; c < 3; ++c) {
    VS_PETSC(DMCreateGlobalVector(ghosted[c], &u[c]));
    VS_PETSC(DMCreateLocalVector(ghosted[c], &u_local[c]));
    VS_PETSC(VecDuplicate(u[c], &n_old[c]));
    VS_PETSC(VecDuplicate(u[c], &n_new[c]));
    VS_PETSC(VecDuplicate(u[c], &rhs_u[c]));
    VS_PETSC(VecSet(n_old[c], 0.0));
  }
  VS_PETSC(DMCreateGlobalVector(ghosted[3], &p));
  VS_PETSC(DMCreateLocalVector(ghosted[3], &p_local));
  VS_PETSC(VecDuplicate(p, &phi));
  VS_PETSC(VecDuplicate(p, &rhs_p));
  VS_PETSC(DMCreateLocalVector(ghosted[3], &phi_local));
  VS_PETSC(VecSet(p, 0.0));
  VS_PETSC(VecSet(phi, 0.0));
}

double FluidSolver::Impl::reduce_sum(double v) const {
  double out = 0;
  MPI_Allreduce(&v, &out, 1, MPI_DOUBLE, MPI_SUM, comm);
  return out;
}

double FluidSolver::Impl::reduce_max(double v) const {
  double out = 0;
  MPI_Allreduce(&v, &out, 1, MPI_DOUBLE, MPI_MAX, comm);
  return out;
}

void FluidSolver::Impl::compute_inlet_integrals() {
  const Box cells = box_of(ghosted[3]);
  for (int s = 0; s < 6; ++s) {
    if (bc(s).kind != BoundaryKind::kVelocity || !bc(s).inlet_flow_rate) continue;
    if (!bc(s).inlet_shape) {
      throw Error(
          fmt::format("the inlet on {} has a flow rate but no profile", side_name(Side(s))));
    }
    const int d = s / 2;
    const int face = (s % 2) ? ax[d].n : 0;
    double sum = 0;
    for_owned_layer(cells, d, (s % 2) ? ax[d].n - 1 : 0, [&](const Index& i) {
      Eigen::Vector3d x = position(3, i);
      x[d] = ax[d].faces[face];
      sum += bc(s).inlet_shape(x) * face_area(d, i);
    });
    inlet_integral[s] = reduce_sum(sum);
    if (!(std::abs(inlet_integral[s]) > 0)) {
      throw Error(fmt::format("the inlet profile on {} integrates to zero over the face",
                              side_name(Side(s))),
                  {}, "give a profile that is positive somewhere on the inlet");
    }
  }
}

Eigen::Vector3d FluidSolver::Impl::wall_velocity(int s, const Eigen::Vector3d& x, double t) const {
  const auto& b = bc(s);
  if (b.kind != BoundaryKind::kVelocity) return Eigen::Vector3d::Zero();
  if (b.inlet_flow_rate) {
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    const int d = s / 2;
    const double into = (s % 2) ? -1.0 : 1.0;
    v[d] = into * b.inlet_shape(x) * b.inlet_flow_rate(t) / inlet_integral[s];
    return v;
  }
  return b.velocity ? b.velocity(x, t) : Eigen::Vector3d::Zero();
}

double FluidSolver::Impl::normal_velocity(int s, const Eigen::Vector3d& x, double t) const {
  return wall_velocity(s, x, t)[s / 2];
}

void FluidSolver::Impl::fill_velocity_ghosts(int c, Field3 a, double t) const {
  const Box b = box_of(ghosted[c]);
  for (int s = 0; s < 6; ++s) {
    const int d = s / 2;
    if (ax[d].periodic) continue;
    const bool high = s % 2;
    const BoundaryKind kind = bc(s).kind;
    if (d == c) {
      // Only the ghost beyond the boundary face; the boundary face itself is an unknown
      // (set by the Helmholtz rows), extrapolated here for completeness.
      for_layer(b, d, high ? ax[d].n + 1 : -1,
                [&](const Index& i) { a(i) = a(shifted(i, d, high ? -1 : 1)); });
      continue;
    }
    for_layer(b, d, high ? ax[d].n : -1, [&](const Index& i) {
      const Index in = shifted(i, d, high ? -1 : 1);
      if (kind == BoundaryKind::kVelocity) {
        Eigen::Vector3d x = position(c, i);
        x[d] = ax[d].faces[high ? ax[d].n : 0];
        a(i) = 2 * wall_velocity(s, x, t)[c] - a(in);
      } else {
        a(i) = a(in);
      }
    });
  }
}

void FluidSolver::Impl::update_velocity_ghosts(double t) {
  for (int c = 0; c < 3; ++c) {
    VS_PETSC(DMGlobalToLocalBegin(ghosted[c], u[c], INSERT_VALUES, u_local[c]));
    VS_PETSC(DMGlobalToLocalEnd(ghosted[c], u[c], INSERT_VALUES, u_local[c]));
    Field3 a;
    VS_PETSC(DMDAVecGetArray(ghosted[c], u_local[c], &a.a));
    fill_velocity_ghosts(c, a, t);
    VS_PETSC(DMDAVecRestoreArray(ghosted[c], u_local[c], &a.a));
  }
}

void FluidSolver::Impl::update_cell_ghosts(Vec global, Vec local, bool dirichlet_values,
                                           const std::array<double, 6>& bval) {
  VS_PETSC(DMGlobalToLocalBegin(ghosted[3], global, INSERT_VALUES, local));
  VS_PETSC(DMGlobalToLocalEnd(ghosted[3], global, INSERT_VALUES, local));
  Field3 a;
  VS_PETSC(DMDAVecGetArray(ghosted[3], local, &a.a));
  const Box b = box_of(ghosted[3]);
  for (int s = 0; s < 6; ++s) {
    const int d = s / 2;
    if (ax[d].periodic) continue;
    const bool high = s % 2;
    const bool dir = bc(s).kind == BoundaryKind::kPressure;
    for_layer(b, d, high ? ax[d].n : -1, [&](const Index& i) {
      const double in = a(shifted(i, d, high ? -1 : 1));
      a(i) = dir ? 2 * (dirichlet_values ? bval[s] : 0.0) - in : in;
    });
  }
  VS_PETSC(DMDAVecRestoreArray(ghosted[3], local, &a.a));
}

double FluidSolver::Impl::laplacian_coefficient(int c, int d, int k, int o) const {
  const AxisGeometry& g = ax[d];
  // Component c lives on faces in its own direction and at cell centres in the others.
  if (d == c) return 1.0 / ((o > 0 ? g.w(k) : g.w(k - 1)) * (g.c(k) - g.c(k - 1)));
  return 1.0 / ((o > 0 ? g.c(k + 1) - g.c(k) : g.c(k) - g.c(k - 1)) * g.w(k));
}

double FluidSolver::Impl::laplacian(int c, const Field3& a, const Index& i) const {
  double sum = 0;
  const double uc = a(i);
  for (int d = 0; d < 3; ++d) {
    for (int o : {-1, 1}) sum += laplacian_coefficient(c, d, i[d], o) * (a(shifted(i, d, o)) - uc);
  }
  return sum;
}

void FluidSolver::Impl::convection(int c, const std::array<Field3, 3>& uu, Field3 out) const {
  const Box b = box_of(ghosted[c]);
  const AxisGeometry& gc = ax[c];
  for_box(b.lo, b.hi, [&](const Index& i) {
    const int ic = i[c];
    if (boundary_face(c, i)) {
      out(i) = 0;
      return;
    }
    double sum = 0, div = 0;
    for (int d = 0; d < 3; ++d) {
      const AxisGeometry& gd = ax[d];
      if (d == c) {
        const double a0 = 0.5 * (uu[c](shifted(i, c, -1)) + uu[c](i));
        const double a1 = 0.5 * (uu[c](i) + uu[c](shifted(i, c, 1)));
        sum += (a1 * a1 - a0 * a0) / (gc.c(ic) - gc.c(ic - 1));
        div += (a1 - a0) / (gc.c(ic) - gc.c(ic - 1));
        continue;
      }
      const int j = i[d];
      // Weight of the point at index ic (vs ic-1) when interpolating u_d, which lives at
      // cell centres in direction c, to the face ic.
      const double wc = (gc.f(ic) - gc.c(ic - 1)) / (gc.c(ic) - gc.c(ic - 1));
      auto edge = [&](int jf) {  // flux u_c u_d at face jf in direction d
        const Index at = shifted(i, d, jf - j);
        const Index below = shifted(at, d, -1);
        const double wd = (gd.f(jf) - gd.c(jf - 1)) / (gd.c(jf) - gd.c(jf - 1));
        const double uc_e = uu[c](below) + wd * (uu[c](at) - uu[c](below));
        const double ud_e =
            uu[d](shifted(at, c, -1)) + wc * (uu[d](at) - uu[d](shifted(at, c, -1)));
        return std::array<double, 2>{uc_e * ud_e, ud_e};
      };
      const auto hi = edge(j + 1), lo = edge(j);
      sum += (hi[0] - lo[0]) / gd.w(j);
      div += (hi[1] - lo[1]) / gd.w(j);
    }
    // Next to immersed bodies the momentum cell's faces carry ghost values, whose
    // divergence is not zero (the projection makes the cut cells' balance vanish, not the
    // whole faces'): the divergence form would add u div there, which a body moving at U
    // through fluid at rest feels as a source ~U div (the translating sphere's front
    // boundary layer came out 25 % slower at h / 2 from the wall). Subtracting it leaves the
    // advective form u . grad u, invariant under a uniform change of frame; elsewhere div
    // is the projection's residual and this changes nothing.
    out(i) = ib.empty() ? sum : sum - uu[c](i) * div;
  });
}

double FluidSolver::Impl::divergence(const std::array<Field3, 3>& uu, const Index& i) const {
  double div = 0;
  if (ib.empty()) {
    for (int d = 0; d < 3; ++d) div += (uu[d](shifted(i, d, 1)) - uu[d](i)) / ax[d].w(i[d]);
    return div;
  }
  // Cut cells: the fluid part's mean velocity times its fraction. Staircase: faces inside a
  // body between two fluid cells carry the body's velocity (no flux through a body at rest).
  auto face = [&](int d, const Index& j) {
    const grid::GridIndex g{static_cast<int>(j[0]), static_cast<int>(j[1]), static_cast<int>(j[2])};
    if (!readable[d].contains(g)) return uu[d](j);
    const long k = readable[d].linear(g);
    if (ib.cut_cell()) {  // the mean velocity of the face's fluid part
      const double ub = ib.body_velocity[d][k];
      return ib.aperture[d][k] * ub + ib.flux_weight[d][k] * (uu[d](j) - ub);
    }
    if (ib.state[d][k] == grid::PointState::kFluid) return uu[d](j);
    return ib.inside[d][k] ? ib.body_velocity[d][k] : uu[d](j);
  };
  for (int d = 0; d < 3; ++d) div += (face(d, shifted(i, d, 1)) - face(d, i)) / ax[d].w(i[d]);
  if (ib.cut_cell()) {
    const grid::GridIndex g{static_cast<int>(i[0]), static_cast<int>(i[1]), static_cast<int>(i[2])};
    if (readable[3].contains(g))
      div +=
          ib.boundary_flux[readable[3].linear(g)] / (ax[0].w(i[0]) * ax[1].w(i[1]) * ax[2].w(i[2]));
  }
  return div;
}

// With a pressure boundary: which owned cells (in for_box order over op[3]'s box) a chain of
// fluid faces joins to a pressure face. The others (fluid pockets the bodies enclose, e.g.
// between two leaflets and the wall at a commissure, where the leaflets' numerical
// thickness leaves a few cells) form pure-Neumann blocks of the Poisson problem whose
// right-hand side, the motion of the bodies around them, need not sum to zero: the Krylov
// solve then has no solution there, and its iterate feeds arbitrary pressures into the
// tractions (docs/immersed-boundaries.md). A flood fill within each rank from the cells on
// a pressure face, then across the ranks through the ghost cells until nothing changes.
std::vector<char> FluidSolver::Impl::connected_cells() {
  const Box b = box_of(op[3]);
  const Index n{b.hi[0] - b.lo[0], b.hi[1] - b.lo[1], b.hi[2] - b.lo[2]};
  std::vector<char> reached(static_cast<std::size_t>(n[0] * n[1] * n[2]), 0);
  const auto owned = [&](const Index& i) {
    for (int d = 0; d < 3; ++d)
      if (i[d] < b.lo[d] || i[d] >= b.hi[d]) return false;
    return true;
  };
  const auto linear = [&](const Index& i) {
    return static_cast<std::size_t>(((i[2] - b.lo[2]) * n[1] + (i[1] - b.lo[1])) * n[0] +
                                    (i[0] - b.lo[0]));
  };
  // The face between cell i and its neighbour in direction d, side o, lets fluid through.
  const auto open = [&](const Index& i, int d, int o) {
    const Index f = o > 0 ? shifted(i, d, 1) : i;
    return fluid(d, f) && flux_weight(d, f) > 0;
  };
  std::vector<Index> stack;
  for_box(b.lo, b.hi, [&](const Index& i) {
    if (!fluid(3, i)) return;
    for (int d = 0; d < 3; ++d) {
      if (ax[d].periodic) continue;
      for (int o : {-1, 1}) {
        const int nb = static_cast<int>(i[d]) + o;
        if (nb >= 0 && nb < ax[d].n) continue;
        if (bc(2 * d + (o > 0 ? 1 : 0)).kind != BoundaryKind::kPressure || !open(i, d, o)) continue;
        if (!reached[linear(i)]) {
          reached[linear(i)] = 1;
          stack.push_back(i);
        }
      }
    }
  });
  const auto flood = [&] {
    while (!stack.empty()) {
      const Index i = stack.back();
      stack.pop_back();
      for (int d = 0; d < 3; ++d)
        for (int o : {-1, 1}) {
          const Index j = shifted(i, d, o);
          if (!owned(j) || reached[linear(j)] || !fluid(3, j) || !open(i, d, o)) continue;
          reached[linear(j)] = 1;
          stack.push_back(j);
        }
    }
  };
  flood();
  if (size > 1) {
    Vec global, local;
    VS_PETSC(VecDuplicate(p, &global));
    VS_PETSC(VecDuplicate(p_local, &local));
    for (;;) {
      Field3 g;
      VS_PETSC(DMDAVecGetArray(ghosted[3], global, &g.a));
      for_box(b.lo, b.hi, [&](const Index& i) { g(i) = reached[linear(i)]; });
      VS_PETSC(DMDAVecRestoreArray(ghosted[3], global, &g.a));
      VS_PETSC(DMGlobalToLocalBegin(ghosted[3], global, INSERT_VALUES, local));
      VS_PETSC(DMGlobalToLocalEnd(ghosted[3], global, INSERT_VALUES, local));
      Field3 l;
      VS_PETSC(DMDAVecGetArrayRead(ghosted[3], local, &l.a));
      double added = 0;
      for_box(b.lo, b.hi, [&](const Index& i) {
        if (reached[linear(i)] || !fluid(3, i)) return;
        for (int d = 0; d < 3; ++d)
          for (int o : {-1, 1}) {
            const Index j = shifted(i, d, o);
            if (owned(j) || reached[linear(i)]) continue;
            if (!ax[d].periodic && (j[d] < 0 || j[d] >= ax[d].n)) continue;
            if (l(j) > 0.5 && fluid(3, j) && open(i, d, o)) {
              reached[linear(i)] = 1;
              stack.push_back(i);
              added += 1;
            }
          }
      });
      VS_PETSC(DMDAVecRestoreArrayRead(ghosted[3], local, &l.a));
      flood();
      if (reduce_sum(added) == 0) break;
    }
    VS_PETSC(VecDestroy(&global));
    VS_PETSC(VecDestroy(&local));
  }
  return reached;
}

// Fills the Poisson operator (V-weighted negative Laplacian of the cells; rows of solid or
// isolated cells, and with a pressure boundary those of enclosed pockets, are the identity)
// and its null space. Two cells are coupled only through a
// fluid velocity point, so immersed bodies are Neumann boundaries of phi.
void FluidSolver::Impl::fill_poisson() {
  VS_PETSC(MatZeroEntries(poisson));
  const Box b = box_of(op[3]);
  active_cell.assign(
      static_cast<std::size_t>((b.hi[0] - b.lo[0]) * (b.hi[1] - b.lo[1]) * (b.hi[2] - b.lo[2])), 1);
  long cell = 0;
  bool any_inactive = false;
  // With a pressure boundary, pockets no fluid face joins to it are left out (phi = 0: their
  // pressure stays, their velocities are not projected).
  const std::vector<char> connected =
      pressure_boundary && !ib.empty() ? connected_cells() : std::vector<char>();
  double enclosed = 0;
  // The operator's largest face weight (the cut-cell flux weight moment / phi, >= 1 on a
  // fluid face, large where phi at the face is a small fraction of the cell): its
  // condition grows with it (logged at debug level).
  double largest_weight = 0, heavy_faces = 0;
  for_box(b.lo, b.hi, [&](const Index& i) {
    MatStencil row{}, cols[7]{};
    PetscScalar vals[7];
    row.i = i[0];
    row.j = i[1];
    row.k = i[2];
    int n = 1;
    double diag = 0;
    double vol = 1;
    for (int d = 0; d < 3; ++d) vol *= ax[d].w(i[d]);
    bool cell_fluid = fluid(3, i);
    if (cell_fluid && !connected.empty() && !connected[static_cast<std::size_t>(cell)]) {
      cell_fluid = false;
      enclosed += 1;
    }
    for (int d = 0; d < 3 && cell_fluid; ++d) {
      const AxisGeometry& g = ax[d];
      const double area = vol / g.w(i[d]);
      for (int o : {-1, 1}) {
        const int nb = i[d] + o;
        const double dist = o > 0 ? g.c(nb) - g.c(i[d]) : g.c(i[d]) - g.c(nb);
        const Index f = o > 0 ? shifted(i, d, 1) : i;
        if (!fluid(d, f)) continue;  // closed by a body
        const double coef = area * flux_weight(d, f) / dist;
        largest_weight = std::max(largest_weight, flux_weight(d, f));
        const bool outside = !g.periodic && (nb < 0 || nb >= g.n);
        if (flux_weight(d, f) > 4 && (o > 0 || outside)) heavy_faces += 1;  // once per face
        if (outside) {
          const int s = 2 * d + (o > 0 ? 1 : 0);
          if (bc(s).kind == BoundaryKind::kPressure) diag += 2 * coef;  // phi = value on the face
          continue;
        }
        Index j = shifted(i, d, o);
        cols[n].i = j[0];
        cols[n].j = j[1];
        cols[n].k = j[2];
        vals[n] = -coef;
        diag += coef;
        ++n;
      }
    }
    if (diag == 0) {  // a solid cell, or one no fluid face reaches: phi = 0 there
      n = 1;
      diag = 1;
      active_cell[cell] = 0;
      any_inactive = true;
    }
    ++cell;
    cols[0] = row;
    vals[0] = diag;
    VS_PETSC(MatSetValuesStencil(poisson, 1, &row, n, cols, vals, ADD_VALUES));
  });
  VS_PETSC(MatAssemblyBegin(poisson, MAT_FINAL_ASSEMBLY));
  VS_PETSC(MatAssemblyEnd(poisson, MAT_FINAL_ASSEMBLY));
  enclosed_cells = connected.empty() ? 0 : static_cast<long>(reduce_sum(enclosed));
  if (!ib.empty() && ib.cut_cell()) {
    largest_weight = reduce_max(largest_weight);
    heavy_faces = reduce_sum(heavy_faces);
    if (rank == 0)
      log::debug("fluid: Poisson operator: largest face flux weight {:.3g}, {:.0f} faces above 4",
                 largest_weight, heavy_faces);
  }
  if (nullspace) {
    VS_PETSC(MatSetNullSpace(poisson, nullptr));
    VS_PETSC(MatNullSpaceDestroy(&nullspace));
  }
  if (!pressure_boundary) {
    // The constants on the active cells (all cells without bodies).
    if (!reduce_max(any_inactive ? 1.0 : 0.0)) {
      VS_PETSC(MatNullSpaceCreate(comm, PETSC_TRUE, 0, nullptr, &nullspace));
    } else {
      Vec ones;
      VS_PETSC(VecDuplicate(p, &ones));
      PetscScalar* v = nullptr;
      VS_PETSC(VecGetArray(ones, &v));
      for (std::size_t k = 0; k < active_cell.size(); ++k) v[k] = active_cell[k];
      VS_PETSC(VecRestoreArray(ones, &v));
      VS_PETSC(VecNormalize(ones, nullptr));
      VS_PETSC(MatNullSpaceCreate(comm, PETSC_FALSE, 1, &ones, &nullspace));
      VS_PETSC(VecDestroy(&ones));
    }
    VS_PETSC(MatSetNullSpace(poisson, nullspace));
  }
  poisson_version = ib.geometry_version;
}

void FluidSolver::Impl::build_poisson() {
  const auto pc = model.settings.poisson_pc;
  const bool structured = pc == PoissonPreconditioner::kPfmg || pc == PoissonPreconditioner::kSmg;
  VS_PETSC(DMSetMatType(op[3], structured ? MATHYPRESTRUCT : MATAIJ));
  VS_PETSC(DMCreateMatrix(op[3], &poisson));
  fill_poisson();
  VS_PETSC(KSPCreate(comm, &ksp_poisson));
  VS_PETSC(KSPSetOptionsPrefix(ksp_poisson, "poisson_"));
  VS_PETSC(KSPSetOperators(ksp_poisson, poisson, poisson));
  VS_PETSC(KSPSetType(ksp_poisson, KSPCG));
  PC p_c;
  VS_PETSC(KSPGetPC(ksp_poisson, &p_c));
  switch (pc) {
    case PoissonPreconditioner::kPfmg:
      VS_PETSC(PCSetType(p_c, PCPFMG));
      break;
    case PoissonPreconditioner::kSmg:
      VS_PETSC(PCSetType(p_c, PCSMG));
      break;
    case PoissonPreconditioner::kBoomerAmg:
      VS_PETSC(PCSetType(p_c, PCHYPRE));
      VS_PETSC(PCHYPRESetType(p_c, "boomeramg"));
      break;
    case PoissonPreconditioner::kGamg:
      VS_PETSC(PCSetType(p_c, PCGAMG));
      break;
  }
  const auto& ls = model.settings.poisson;
  VS_PETSC(KSPSetTolerances(ksp_poisson, ls.rtol, ls.atol, PETSC_DEFAULT, ls.max_iterations));
  VS_PETSC(KSPSetInitialGuessNonzero(ksp_poisson, PETSC_TRUE));
  VS_PETSC(KSPSetNormType(ksp_poisson, KSP_NORM_UNPRECONDITIONED));
  // PETSc's default test: rtol relative to |b| (not to the warm start's initial residual).
  VS_PETSC(KSPSetFromOptions(ksp_poisson));
  VS_PETSC(KSPSetUp(ksp_poisson));
}

// The momentum operators M_c = I - theta L_c (theta = nu dt / 2) are matrix-free (PETSc
// shell matrices): applying one exchanges the ghost layer, sets the homogeneous ghost
// relations (-u next to velocity faces, u next to zero-gradient faces; the boundary values
// are in the right-hand side) and evaluates the same stencil as the explicit half of
// Crank-Nicolson. Boundary-face rows are the identity (u_b - u_inner on pressure faces).
// Jacobi takes the diagonal from momentum_diagonal(). No matrix is stored, and a new dt
// only changes theta.
void FluidSolver::Impl::apply_momentum(int c, Vec x, Vec y) {
  VS_PETSC(DMGlobalToLocalBegin(ghosted[c], x, INSERT_VALUES, u_local[c]));
  VS_PETSC(DMGlobalToLocalEnd(ghosted[c], x, INSERT_VALUES, u_local[c]));
  Field3 a, out;
  VS_PETSC(DMDAVecGetArray(ghosted[c], u_local[c], &a.a));
  const Box b = box_of(ghosted[c]);
  for (int s = 0; s < 6; ++s) {
    const int d = s / 2;
    if (ax[d].periodic || d == c) continue;
    const bool high = s % 2;
    const double sign = bc(s).kind == BoundaryKind::kVelocity ? -1.0 : 1.0;
    for_layer(b, d, high ? ax[d].n : -1,
              [&](const Index& i) { a(i) = sign * a(shifted(i, d, high ? -1 : 1)); });
  }
  VS_PETSC(DMDAVecGetArray(ghosted[c], y, &out.a));
  for_box(b.lo, b.hi, [&](const Index& i) {
    const int k = i[c];
    if (boundary_face(c, i)) {
      const int s = face_side(c, i);
      out(i) = a(i);
      if (bc(s).kind == BoundaryKind::kPressure) out(i) -= a(shifted(i, c, k == 0 ? 1 : -1));
      return;
    }
    out(i) = a(i) - momentum_theta * laplacian(c, a, i);
  });
  // Immersed ghost and solid points: u - sum w u(stencil).
  for (const auto& row : ib.rows[c]) {
    const Index i = to_index(row.index);
    const grid::StencilTerm* st = ib.stencil(c, row);
    double v = a(i);
    for (int m = 0; m < row.terms; ++m) v -= st[m].weight * a(to_index(st[m].index));
    out(i) = v;
  }
  VS_PETSC(DMDAVecRestoreArray(ghosted[c], y, &out.a));
  VS_PETSC(DMDAVecRestoreArray(ghosted[c], u_local[c], &a.a));
}

void FluidSolver::Impl::momentum_diagonal(int c, Vec diag) {
  Field3 out;
  VS_PETSC(DMDAVecGetArray(ghosted[c], diag, &out.a));
  const Box b = box_of(ghosted[c]);
  for_box(b.lo, b.hi, [&](const Index& i) {
    if (boundary_face(c, i)) {
      out(i) = 1;
      return;
    }
    double ldiag = 0;
    for (int d = 0; d < 3; ++d) {
      const AxisGeometry& g = ax[d];
      const int k = i[d];
      for (int o : {-1, 1}) {
        const double coef = laplacian_coefficient(c, d, k, o);
        ldiag -= coef;
        const int nb = k + o;
        if (d != c && !g.periodic && (nb < 0 || nb >= g.n)) {
          const int s = 2 * d + (o > 0 ? 1 : 0);
          ldiag += coef * (bc(s).kind == BoundaryKind::kVelocity ? -1.0 : 1.0);
        }
      }
    }
    out(i) = 1 - momentum_theta * ldiag;
  });
  for (const auto& row : ib.rows[c]) {
    const grid::StencilTerm* st = ib.stencil(c, row);
    double d = 1;
    for (int m = 0; m < row.terms; ++m)
      if (st[m].index == row.index) d -= st[m].weight;
    out(to_index(row.index)) = d;
  }
  VS_PETSC(DMDAVecRestoreArray(ghosted[c], diag, &out.a));
}

void FluidSolver::Impl::assemble_momentum_operators() {
  for (int c = 0; c < 3; ++c) {
    PetscInt local = 0, global = 0;
    VS_PETSC(VecGetLocalSize(u[c], &local));
    VS_PETSC(VecGetSize(u[c], &global));
    auto* ctx = new MomentumContext{this, c};
    momentum_contexts[c].reset(ctx);
    VS_PETSC(MatCreateShell(comm, local, local, global, global, ctx, &helmholtz[c]));
    VS_PETSC(MatShellSetOperation(helmholtz[c], MATOP_MULT,
                                  reinterpret_cast<void (*)(void)>(+[](Mat A, Vec x, Vec y) {
                                    void* ctxp = nullptr;
                                    PetscCall(MatShellGetContext(A, &ctxp));
                                    auto* mc = static_cast<MomentumContext*>(ctxp);
                                    try {
                                      mc->impl->apply_momentum(mc->component, x, y);
                                    } catch (const std::exception&) {
                                      return PetscErrorCode(PETSC_ERR_LIB);
                                    }
                                    return PetscErrorCode(0);
                                  })));
    VS_PETSC(MatShellSetOperation(helmholtz[c], MATOP_GET_DIAGONAL,
                                  reinterpret_cast<void (*)(void)>(+[](Mat A, Vec d) {
                                    void* ctxp = nullptr;
                                    PetscCall(MatShellGetContext(A, &ctxp));
                                    auto* mc = static_cast<MomentumContext*>(ctxp);
                                    try {
                                      mc->impl->momentum_diagonal(mc->component, d);
                                    } catch (const std::exception&) {
                                      return PetscErrorCode(PETSC_ERR_LIB);
                                    }
                                    return PetscErrorCode(0);
                                  })));
    VS_PETSC(KSPCreate(comm, &ksp_helmholtz[c]));
    VS_PETSC(KSPSetOptionsPrefix(ksp_helmholtz[c], "helmholtz_"));
    // BiCGStab: few work vectors, and robust where stretched cells make the viscous
    // systems stiff (GMRES(5) with Jacobi stagnated there; bench/README.md).
    VS_PETSC(KSPSetType(ksp_helmholtz[c], KSPBCGS));
    PC pc;
    VS_PETSC(KSPGetPC(ksp_helmholtz[c], &pc));
    VS_PETSC(PCSetType(pc, PCJACOBI));
    const auto& ls = model.settings.helmholtz;
    VS_PETSC(
        KSPSetTolerances(ksp_helmholtz[c], ls.rtol, ls.atol, PETSC_DEFAULT, ls.max_iterations));
    VS_PETSC(KSPSetInitialGuessNonzero(ksp_helmholtz[c], PETSC_TRUE));
    VS_PETSC(KSPSetNormType(ksp_helmholtz[c], KSP_NORM_UNPRECONDITIONED));
    VS_PETSC(KSPSetFromOptions(ksp_helmholtz[c]));
  }
}

// Without a pressure face the boundary fluxes of u* must balance (the Poisson problem has
// the constants as its null space): convective-outlet faces get one uniform correction of
// their normal velocity so that the net outflow matches the prescribed inflow.
void FluidSolver::Impl::balance_convective_outflow() {
  bool any = false;
  for (int s = 0; s < 6; ++s) any = any || bc(s).kind == BoundaryKind::kConvective;
  if (!any) return;
  double net = 0, area_conv = 0;
  auto visit = [&](bool apply, double delta) {
    for (int c = 0; c < 3; ++c) {
      if (ax[c].periodic) continue;
      Field3 r;
      VS_PETSC(DMDAVecGetArray(ghosted[c], rhs_u[c], &r.a));
      const Box b = box_of(ghosted[c]);
      for (int hi = 0; hi < 2; ++hi) {
        const int s = 2 * c + hi;
        const double sign = hi ? 1.0 : -1.0;
        for_owned_layer(b, c, hi ? ax[c].n : 0, [&](const Index& i) {
          const double area = face_area(c, i);
          // Only fluid points carry the correction (immersed solid points stay at rest).
          const bool conv = bc(s).kind == BoundaryKind::kConvective && fluid(c, i);
          if (apply) {
            if (conv) r(i) += sign * delta;
          } else {
            net += sign * r(i) * area;
            if (conv) area_conv += area;
          }
        });
      }
      VS_PETSC(DMDAVecRestoreArray(ghosted[c], rhs_u[c], &r.a));
    }
  };
  visit(false, 0);
  net = reduce_sum(net);
  area_conv = reduce_sum(area_conv);
  if (area_conv > 0) visit(true, -net / area_conv);
}

void FluidSolver::Impl::build_helmholtz(double dt) {
  if (helmholtz_dt == dt) return;
  momentum_theta = 0.5 * nu * dt;
  for (int c = 0; c < 3; ++c) {
    // A new theta: assembling bumps the matrix state, so Jacobi takes the new diagonal.
    VS_PETSC(MatAssemblyBegin(helmholtz[c], MAT_FINAL_ASSEMBLY));
    VS_PETSC(MatAssemblyEnd(helmholtz[c], MAT_FINAL_ASSEMBLY));
    VS_PETSC(KSPSetOperators(ksp_helmholtz[c], helmholtz[c], helmholtz[c]));
  }
  helmholtz_dt = dt;
}

int FluidSolver::Impl::solve(KSP ksp, Vec b, Vec x, const char* what, double* residual,
                             double floor) {
  VS_PETSC(KSPSolve(ksp, b, x));
  KSPConvergedReason reason;
  VS_PETSC(KSPGetConvergedReason(ksp, &reason));
  PetscInt its = 0;
  VS_PETSC(KSPGetIterationNumber(ksp, &its));
  PetscReal rn = 0;
  VS_PETSC(KSPGetResidualNorm(ksp, &rn));
  if (residual) *residual = rn;
  if (reason == KSP_DIVERGED_BREAKDOWN || reason == KSP_DIVERGED_INDEFINITE_PC ||
      reason == KSP_DIVERGED_INDEFINITE_MAT || reason == KSP_DIVERGED_BREAKDOWN_BICG) {
    // A Krylov breakdown at round-off level (the residual already within a small factor of
    // the requested tolerance) is convergence, not failure.
    PetscReal rtol = 0, atol = 0, bnorm = 0;
    VS_PETSC(KSPGetTolerances(ksp, &rtol, &atol, nullptr, nullptr));
    VS_PETSC(VecNorm(b, NORM_2, &bnorm));
    if (rn <= 100 * std::max({atol, rtol * bnorm, floor})) {
      log::debug(
          "{} solve: Krylov breakdown at round-off (residual {:.3e}, |b| {:.3e}), "
          "accepted",
          what, rn, bnorm);
      return its;
    }
  }
  if (reason == KSP_DIVERGED_BREAKDOWN || reason == KSP_DIVERGED_BREAKDOWN_BICG ||
      reason == KSP_DIVERGED_ITS) {
    // BiCGStab can break down on special right-hand sides (e.g. a start from rest where
    // only a few boundary rows are non-zero), or stall with an erratic residual (near-wall
    // reconstruction rows of a body moving fast: 6.9e-9 after 100 iterations, 4.1e-5 after
    // 150, 1.9e-10 after 500, against 1.7e-13 asked): solve this system once more with
    // GMRES, from the last iterate.
    KSPType type = nullptr;
    VS_PETSC(KSPGetType(ksp, &type));
    if (type && std::string(type) == KSPBCGS) {
      log::debug("{} solve: BiCGStab {} (residual {:.3e} after {} iterations); retrying with GMRES",
                 what, reason == KSP_DIVERGED_ITS ? "reached its iteration limit" : "broke down",
                 rn, its);
      VS_PETSC(KSPSetType(ksp, KSPGMRES));
      VS_PETSC(KSPSolve(ksp, b, x));
      VS_PETSC(KSPGetConvergedReason(ksp, &reason));
      VS_PETSC(KSPGetIterationNumber(ksp, &its));
      VS_PETSC(KSPGetResidualNorm(ksp, &rn));
      if (residual) *residual = rn;
      VS_PETSC(KSPSetType(ksp, KSPBCGS));
    }
  }
  if (reason < 0) {
    throw Error(fmt::format("the {} solve did not converge at t = {:.6g} s (PETSc reason {}, {} "
                            "iterations, residual {:.3e})",
                            what, time, static_cast<int>(reason), its, rn),
                {},
                "reduce the time step, check the boundary conditions, or raise "
                "solver.max_iterations");
  }
  return its;
}

// Projection: solve for phi, correct u, update p. dt > 0 (the initial projection passes
// the step's dt as 1 and does not touch p).
void FluidSolver::Impl::project(double dt, StepStats& st) {
  if (poisson_stale) {
    fill_poisson();
    poisson_stale = false;
  }
  // rhs = -V div(u*) / dt (the Poisson matrix is the negative Laplacian times V).
  std::array<Field3, 3> uu;
  for (int c = 0; c < 3; ++c) {
    VS_PETSC(DMGlobalToLocalBegin(ghosted[c], u[c], INSERT_VALUES, u_local[c]));
    VS_PETSC(DMGlobalToLocalEnd(ghosted[c], u[c], INSERT_VALUES, u_local[c]));
    VS_PETSC(DMDAVecGetArrayRead(ghosted[c], u_local[c], &uu[c].a));
  }
  // Boundary values of phi on pressure faces: the change of the boundary pressure.
  std::array<double, 6> phib{};
  for (int s = 0; s < 6; ++s)
    if (bc(s).kind == BoundaryKind::kPressure)
      phib[s] = bc(s).pressure / model.density - pressure_now[s];
  Field3 r;
  VS_PETSC(DMDAVecGetArray(ghosted[3], rhs_p, &r.a));
  const Box b = box_of(ghosted[3]);
  long cell = 0;
  double roundoff2 = 0;
  for_box(b.lo, b.hi, [&](const Index& i) {
    if (!active_cell[cell++]) {
      r(i) = 0;
      return;
    }
    double vol = 1;
    for (int d = 0; d < 3; ++d) vol *= ax[d].w(i[d]);
    double val = -vol * divergence(uu, i) / dt;
    double terms = 0;  // size of the fluxes whose sum is val: its round-off scale
    for (int d = 0; d < 3; ++d)
      terms += (std::abs(uu[d](shifted(i, d, 1))) + std::abs(uu[d](i))) * vol / ax[d].w(i[d]);
    roundoff2 += terms * terms / (dt * dt);
    for (int d = 0; d < 3; ++d) {
      if (ax[d].periodic) continue;
      for (int hi = 0; hi < 2; ++hi) {
        const int s = 2 * d + hi;
        if (bc(s).kind != BoundaryKind::kPressure) continue;
        if (i[d] != (hi ? ax[d].n - 1 : 0)) continue;
        const double area = vol / ax[d].w(i[d]) * flux_weight(d, hi ? shifted(i, d, 1) : i);
        val += 2 * area / ax[d].w(i[d]) * phib[s];
      }
    }
    r(i) = val;
  });
  VS_PETSC(DMDAVecRestoreArray(ghosted[3], rhs_p, &r.a));
  for (int c = 0; c < 3; ++c) VS_PETSC(DMDAVecRestoreArrayRead(ghosted[c], u_local[c], &uu[c].a));
  if (nullspace) VS_PETSC(MatNullSpaceRemove(nullspace, rhs_p));
  {
    // Warm start from the last increment unless it is worse than zero (after a jump of the
    // boundary pressure, or when bodies moved, the last phi can be far off).
    Vec res;
    VS_PETSC(VecDuplicate(rhs_p, &res));
    VS_PETSC(MatMult(poisson, phi, res));
    VS_PETSC(VecAYPX(res, -1.0, rhs_p));
    PetscReal rn = 0, bn = 0;
    VS_PETSC(VecNorm(res, NORM_2, &rn));
    VS_PETSC(VecNorm(rhs_p, NORM_2, &bn));
    VS_PETSC(VecDestroy(&res));
    if (rn > bn) VS_PETSC(VecSet(phi, 0.0));
  }
  const double floor = 1e-15 * std::sqrt(reduce_sum(roundoff2));
  st.poisson_iterations =
      solve(ksp_poisson, rhs_p, phi, "pressure Poisson", &st.poisson_residual, floor);
  st.enclosed_cells = enclosed_cells;
  update_cell_ghosts(phi, phi_local, true, phib);
  Field3 ph;
  VS_PETSC(DMDAVecGetArrayRead(ghosted[3], phi_local, &ph.a));
  for (int c = 0; c < 3; ++c) {
    Field3 a;
    VS_PETSC(DMDAVecGetArray(ghosted[c], u[c], &a.a));
    const Box bc_box = box_of(ghosted[c]);
    const AxisGeometry& g = ax[c];
    for_box(bc_box.lo, bc_box.hi, [&](const Index& i) {
      const int k = i[c];
      if (!g.periodic && (k == 0 || k == g.n)) {
        const int s = 2 * c + (k == g.n ? 1 : 0);
        if (bc(s).kind != BoundaryKind::kPressure) return;
      }
      if (!fluid(c, i)) return;  // immersed ghost/solid points keep their constraint values
      a(i) -= dt * (ph(i) - ph(shifted(i, c, -1))) / (g.c(k) - g.c(k - 1));
    });
    VS_PETSC(DMDAVecRestoreArray(ghosted[c], u[c], &a.a));
  }
  VS_PETSC(DMDAVecRestoreArrayRead(ghosted[3], phi_local, &ph.a));
}

grid::StaggeredLayout FluidSolver::layout() const {
  grid::StaggeredLayout l;
  for (int c = 0; c < 4; ++c) {
    const Box b = box_of(impl_->ghosted[c]);
    for (int d = 0; d < 3; ++d) {
      l.owned[c].lo[d] = static_cast<int>(b.lo[d]);
      l.owned[c].hi[d] = static_cast<int>(b.hi[d]);
    }
    l.readable[c] = impl_->readable[c];
  }
  return l;
}

// Points a moving body uncovered (non-fluid before, fluid in `next`): velocity points keep
// their last (reconstructed or body) value and are flagged, so the next step uses N^n alone
// there; pressure cells, which the Poisson problem excluded, take the mean pressure of their
// neighbouring cells that were fluid before and still are (the pressure the momentum
// equation of the neighbouring faces sees next).
void FluidSolver::Impl::clear_freshly_uncovered(const grid::ImmersedConstraints& next) {
  // Flags of an earlier change since the last step stay (two moves between steps).
  const bool keep = any_fresh;
  for (int c = 0; c < 3; ++c) {
    const auto& was = ib.state[c];
    const auto& now = next.state[c];
    if (!keep) fresh[c].assign(now.size(), 0);
    for (std::size_t k = 0; k < now.size(); ++k)
      if (was[k] != grid::PointState::kFluid && now[k] == grid::PointState::kFluid) {
        fresh[c][k] = 1;
        any_fresh = true;
      }
  }
  update_cell_ghosts(p, p_local, true, pressure_now);
  Field3 pl, pg;
  VS_PETSC(DMDAVecGetArrayRead(ghosted[3], p_local, &pl.a));
  VS_PETSC(DMDAVecGetArray(ghosted[3], p, &pg.a));
  const grid::IndexBox& r = readable[3];
  const Box b = box_of(ghosted[3]);
  for_box(b.lo, b.hi, [&](const Index& i) {
    const grid::GridIndex g{static_cast<int>(i[0]), static_cast<int>(i[1]), static_cast<int>(i[2])};
    const long k = r.linear(g);
    if (!(ib.state[3][k] != grid::PointState::kFluid &&
          next.state[3][k] == grid::PointState::kFluid))
      return;
    double sum = 0;
    int count = 0;
    for (int d = 0; d < 3; ++d)
      for (int o : {-1, 1}) {
        grid::GridIndex j = g;
        j[d] += o;
        if (!r.contains(j)) continue;
        const long kj = r.linear(j);
        if (ib.state[3][kj] != grid::PointState::kFluid ||
            next.state[3][kj] != grid::PointState::kFluid)
          continue;
        sum += pl(to_index(j));
        ++count;
      }
    if (count > 0) pg(i) = sum / count;
  });
  VS_PETSC(DMDAVecRestoreArray(ghosted[3], p, &pg.a));
  VS_PETSC(DMDAVecRestoreArrayRead(ghosted[3], p_local, &pl.a));
}

void FluidSolver::set_immersed(grid::ImmersedConstraints constraints) {
  Impl& m = *impl_;
  if (!constraints.empty()) {
    if (m.model.settings.ghost_width < 3) {
      throw Error("immersed bodies need 3 ghost layers of the velocity fields", {},
                  "set FluidModel.settings.ghost_width = 3 before creating the flow solver");
    }
    for (int c = 0; c < 4; ++c) {
      if (static_cast<long>(constraints.state[c].size()) != m.readable[c].size() ||
          (c < 3 &&
           (static_cast<long>(constraints.body_velocity[c].size()) != m.readable[c].size() ||
            static_cast<long>(constraints.inside[c].size()) != m.readable[c].size() ||
            (constraints.cut_cell() &&
             (static_cast<long>(constraints.aperture[c].size()) != m.readable[c].size() ||
              static_cast<long>(constraints.flux_weight[c].size()) != m.readable[c].size())))) ||
          (c == 3 && constraints.cut_cell() &&
           static_cast<long>(constraints.boundary_flux.size()) != m.readable[3].size())) {
        throw Error(
            fmt::format("immersed-boundary states of point set {} cover {} points, the "
                        "rank reads {}",
                        c, constraints.state[c].size(), m.readable[c].size()));
      }
    }
  }
  const bool rebuild =
      constraints.empty() != m.ib.empty() || constraints.geometry_version != m.ib.geometry_version;
  if (rebuild && !constraints.empty() && !m.ib.empty() && m.steps > 0)
    m.clear_freshly_uncovered(constraints);
  m.ib = std::move(constraints);
  if (rebuild) {
    m.poisson_stale = true;  // refilled before the next pressure solve
    m.helmholtz_dt = -1;     // new constraint rows: the Jacobi diagonal changes
  }
}

void FluidSolver::set_keep_preconditioner(bool keep) {
  Impl& m = *impl_;
  if (m.ksp_poisson)
    VS_PETSC(KSPSetReusePreconditioner(m.ksp_poisson, keep ? PETSC_TRUE : PETSC_FALSE));
}

const grid::ImmersedConstraints& FluidSolver::immersed() const { return impl_->ib; }

FluidSolver::LocalFields FluidSolver::local_fields() const {
  Impl& m = *impl_;
  m.update_velocity_ghosts(m.time);
  m.update_cell_ghosts(m.p, m.p_local, true, m.pressure_now);
  LocalFields out;
  for (int c = 0; c < 4; ++c) {
    Field3 a;
    Vec v = c < 3 ? m.u_local[c] : m.p_local;
    VS_PETSC(DMDAVecGetArrayRead(m.ghosted[c], v, &a.a));
    const Box b = box_of(m.ghosted[c]);
    out.values[c].resize(static_cast<std::size_t>(m.readable[c].size()));
    const double scale = c < 3 ? 1.0 : m.model.density;
    for_box(b.glo, b.ghi, [&](const Index& i) {
      const grid::GridIndex g{static_cast<int>(i[0]), static_cast<int>(i[1]),
                              static_cast<int>(i[2])};
      out.values[c][m.readable[c].linear(g)] = scale * a(i);
    });
    VS_PETSC(DMDAVecRestoreArrayRead(m.ghosted[c], v, &a.a));
  }
  return out;
}

FluidSolver::FluidSolver(FluidModel model, Communicator comm)
    : impl_(std::make_unique<Impl>(std::move(model), comm)) {}
FluidSolver::~FluidSolver() = default;

const FluidModel& FluidSolver::model() const { return impl_->model; }
BoundaryCondition& FluidSolver::boundary(Side s) { return impl_->model.boundary(s); }
double FluidSolver::time() const { return impl_->time; }
long FluidSolver::step_count() const { return impl_->steps; }
long FluidSolver::total_cells() const {
  return static_cast<long>(impl_->ax[0].n) * impl_->ax[1].n * impl_->ax[2].n;
}
int FluidSolver::rank() const { return impl_->rank; }
int FluidSolver::ranks() const { return impl_->size; }
void FluidSolver::broadcast_from_root(double* values, int count) const {
  MPI_Bcast(values, count, MPI_DOUBLE, 0, impl_->comm);
}
void FluidSolver::sum_over_ranks(double* values, int count) const {
  MPI_Allreduce(MPI_IN_PLACE, values, count, MPI_DOUBLE, MPI_SUM, impl_->comm);
}

void FluidSolver::initialize(double t0) {
  Impl& m = *impl_;
  m.time = t0;
  m.steps = 0;
  m.cached_rate_step = -1;
  m.have_old = false;
  for (int c = 0; c < 3; ++c) {
    Field3 a;
    VS_PETSC(DMDAVecGetArray(m.ghosted[c], m.u[c], &a.a));
    const Box b = box_of(m.ghosted[c]);
    for_box(b.lo, b.hi, [&](const Index& i) {
      const Eigen::Vector3d x = m.position(c, i);
      double v = m.model.initial_velocity ? m.model.initial_velocity(x, t0)[c] : 0.0;
      const int k = i[c];
      if (!m.ax[c].periodic && (k == 0 || k == m.ax[c].n)) {
        const int s = 2 * c + (k == m.ax[c].n ? 1 : 0);
        if (m.bc(s).kind == BoundaryKind::kVelocity) v = m.normal_velocity(s, x, t0);
        if (m.bc(s).kind == BoundaryKind::kSlip) v = 0;
      }
      a(i) = v;
    });
    for (const auto& row : m.ib.rows[c]) a(Impl::to_index(row.index)) = row.value;
    VS_PETSC(DMDAVecRestoreArray(m.ghosted[c], m.u[c], &a.a));
  }
  Field3 pa;
  VS_PETSC(DMDAVecGetArray(m.ghosted[3], m.p, &pa.a));
  const Box b = box_of(m.ghosted[3]);
  for_box(b.lo, b.hi, [&](const Index& i) {
    pa(i) = m.model.initial_pressure
                ? m.model.initial_pressure(m.position(3, i), t0) / m.model.density
                : 0.0;
  });
  VS_PETSC(DMDAVecRestoreArray(m.ghosted[3], m.p, &pa.a));
  // The face value of the initial pressure on pressure faces (its mean over the face): the
  // first step's increment then brings p to the prescribed boundary value.
  for (int side = 0; side < 6; ++side) {
    const int d = side / 2;
    m.pressure_now[side] = 0;
    if (m.bc(side).kind != BoundaryKind::kPressure || !m.model.initial_pressure) continue;
    const int k = (side % 2) ? m.ax[d].n - 1 : 0;
    double sum = 0, area = 0;
    for_owned_layer(b, d, k, [&](const Index& i) {
      Eigen::Vector3d x = m.position(3, i);
      x[d] = m.ax[d].faces[(side % 2) ? m.ax[d].n : 0];
      const double a = m.face_area(d, i);
      sum += a * m.model.initial_pressure(x, t0);
      area += a;
    });
    m.pressure_now[side] = m.reduce_sum(sum) / m.reduce_sum(area) / m.model.density;
  }
  // Make the initial velocity discretely divergence-free (phi is a potential with phi = 0
  // on pressure faces, p unchanged).
  StepStats st;
  std::array<double, 6> saved_pressure;
  for (int side = 0; side < 6; ++side) {
    saved_pressure[side] = m.model.boundaries[side].pressure;
    m.model.boundaries[side].pressure = m.pressure_now[side] * m.model.density;
  }
  m.project(1.0, st);
  for (int side = 0; side < 6; ++side) m.model.boundaries[side].pressure = saved_pressure[side];
  VS_PETSC(VecSet(m.phi, 0.0));
  log::debug("fluid: initial projection took {} Poisson iterations", st.poisson_iterations);
}

// max over cells of sum_d |u_d| / h_d (cell-centred |u_d|), over all ranks; from ghosted
// local arrays of the current velocity.
double FluidSolver::Impl::convective_rate(const std::array<Field3, 3>& uu) const {
  double rate = 0;
  const Box b = box_of(ghosted[3]);
  for_box(b.lo, b.hi, [&](const Index& i) {
    double r = 0;
    for (int d = 0; d < 3; ++d)
      r += 0.5 * std::abs(uu[d](i) + uu[d](shifted(i, d, 1))) / ax[d].w(i[d]);
    rate = std::max(rate, r);
  });
  return reduce_max(rate);
}

double FluidSolver::Impl::current_convective_rate() {
  if (cached_rate_step == steps) return cached_rate;  // computed at the end of the last step
  update_velocity_ghosts(time);
  std::array<Field3, 3> uu;
  for (int c = 0; c < 3; ++c) VS_PETSC(DMDAVecGetArrayRead(ghosted[c], u_local[c], &uu[c].a));
  cached_rate = convective_rate(uu);
  for (int c = 0; c < 3; ++c) VS_PETSC(DMDAVecRestoreArrayRead(ghosted[c], u_local[c], &uu[c].a));
  cached_rate_step = steps;
  return cached_rate;
}

double FluidSolver::cfl_time_step(double cfl) const {
  const double rate = impl_->current_convective_rate();
  return rate > 0 ? cfl / rate : std::numeric_limits<double>::infinity();
}

StepStats FluidSolver::step(double dt) {
  Impl& m = *impl_;
  if (!(dt > 0) || !std::isfinite(dt)) throw Error(fmt::format("invalid time step {}", dt));
  StepStats st;
  st.dt = dt;
  const double t0 = m.time, t1 = m.time + dt;
  m.build_helmholtz(dt);
  m.update_velocity_ghosts(t0);
  m.update_cell_ghosts(m.p, m.p_local, true, m.pressure_now);
  std::array<Field3, 3> uu;
  for (int c = 0; c < 3; ++c) VS_PETSC(DMDAVecGetArrayRead(m.ghosted[c], m.u_local[c], &uu[c].a));
  // Convection at t^n and the CFL number.
  for (int c = 0; c < 3; ++c) {
    Field3 out;
    VS_PETSC(DMDAVecGetArray(m.ghosted[c], m.n_new[c], &out.a));
    m.convection(c, uu, out);
    VS_PETSC(DMDAVecRestoreArray(m.ghosted[c], m.n_new[c], &out.a));
  }
  st.cfl = (m.cached_rate_step == m.steps ? m.cached_rate : m.convective_rate(uu)) * dt;
  const double ratio = m.have_old ? dt / m.dt_old : 0.0;
  const double a_new = 1 + 0.5 * ratio, a_old = -0.5 * ratio;
  const double theta = 0.5 * m.nu * dt;
  Field3 pl;
  VS_PETSC(DMDAVecGetArrayRead(m.ghosted[3], m.p_local, &pl.a));
  for (int c = 0; c < 3; ++c) {
    Field3 r, nn, no;
    VS_PETSC(DMDAVecGetArray(m.ghosted[c], m.rhs_u[c], &r.a));
    VS_PETSC(DMDAVecGetArrayRead(m.ghosted[c], m.n_new[c], &nn.a));
    VS_PETSC(DMDAVecGetArrayRead(m.ghosted[c], m.n_old[c], &no.a));
    const Box b = box_of(m.ghosted[c]);
    const AxisGeometry& gc = m.ax[c];
    for_box(b.lo, b.hi, [&](const Index& i) {
      const int k = i[c];
      const Eigen::Vector3d x = m.position(c, i);
      if (!gc.periodic && (k == 0 || k == gc.n)) {
        const int s = 2 * c + (k == gc.n ? 1 : 0);
        switch (m.bc(s).kind) {
          case BoundaryKind::kVelocity:
            r(i) = m.normal_velocity(s, x, t1);
            break;
          case BoundaryKind::kConvective: {
            const Index in = shifted(i, c, k == 0 ? 1 : -1);
            double uc = m.bc(s).convective_velocity;
            if (uc <= 0) uc = std::abs(uu[c](i));
            const double h = k == 0 ? gc.w(0) : gc.w(gc.n - 1);
            r(i) = uu[c](i) - dt * uc * (uu[c](i) - uu[c](in)) / h;
            break;
          }
          default:
            r(i) = 0;  // slip: 0; pressure outlet: u_b - u_inner = 0
        }
        return;
      }
      double conv = a_new * nn(i) + a_old * no(i);
      if (m.any_fresh) {
        const grid::GridIndex g{static_cast<int>(i[0]), static_cast<int>(i[1]),
                                static_cast<int>(i[2])};
        if (m.fresh[c][static_cast<std::size_t>(m.readable[c].linear(g))]) conv = nn(i);
      }
      const double gradp = (pl(i) - pl(shifted(i, c, -1))) / (gc.c(k) - gc.c(k - 1));
      const double f = m.model.body_force ? m.model.body_force(x, t0 + 0.5 * dt)[c] : 0.0;
      double val = uu[c](i) + dt * (-conv - gradp + f) + theta * m.laplacian(c, uu[c], i);
      // Boundary values of t^(n+1) in the ghosts folded into the matrix (2 * value).
      for (int d = 0; d < 3; ++d) {
        if (d == c || m.ax[d].periodic) continue;
        const AxisGeometry& g = m.ax[d];
        for (int hi = 0; hi < 2; ++hi) {
          const int s = 2 * d + hi;
          if (i[d] != (hi ? g.n - 1 : 0) || m.bc(s).kind != BoundaryKind::kVelocity) continue;
          const int kk = i[d];
          const double coef =
              1.0 / ((hi ? g.c(kk + 1) - g.c(kk) : g.c(kk) - g.c(kk - 1)) * g.w(kk));
          Eigen::Vector3d xb = x;
          xb[d] = g.faces[hi ? g.n : 0];
          val += theta * coef * 2 * m.wall_velocity(s, xb, t1)[c];
        }
      }
      r(i) = val;
    });
    for (const auto& row : m.ib.rows[c]) r(Impl::to_index(row.index)) = row.value;
    VS_PETSC(DMDAVecRestoreArrayRead(m.ghosted[c], m.n_old[c], &no.a));
    VS_PETSC(DMDAVecRestoreArrayRead(m.ghosted[c], m.n_new[c], &nn.a));
    VS_PETSC(DMDAVecRestoreArray(m.ghosted[c], m.rhs_u[c], &r.a));
  }
  VS_PETSC(DMDAVecRestoreArrayRead(m.ghosted[3], m.p_local, &pl.a));
  for (int c = 0; c < 3; ++c)
    VS_PETSC(DMDAVecRestoreArrayRead(m.ghosted[c], m.u_local[c], &uu[c].a));
  if (!m.pressure_boundary) m.balance_convective_outflow();
  // N^(n-1) is used up: its vectors keep u^n for the steady-state measure.
  for (int c = 0; c < 3; ++c) VS_PETSC(VecCopy(m.u[c], m.n_old[c]));
  for (int c = 0; c < 3; ++c) {
    double res = 0;
    st.helmholtz_iterations[c] =
        m.solve(m.ksp_helmholtz[c], m.rhs_u[c], m.u[c], "momentum (Helmholtz)", &res);
  }
  m.project(dt, st);
  // p^(n+1) = p^n + phi (kinematic); pressure faces take their new values.
  VS_PETSC(VecAXPY(m.p, 1.0, m.phi));
  for (int s = 0; s < 6; ++s)
    if (m.bc(s).kind == BoundaryKind::kPressure)
      m.pressure_now[s] = m.bc(s).pressure / m.model.density;
  for (int c = 0; c < 3; ++c) {
    VS_PETSC(VecAXPY(m.n_old[c], -1.0, m.u[c]));
    PetscReal change = 0;
    VS_PETSC(VecNorm(m.n_old[c], NORM_INFINITY, &change));
    if (log::debug_enabled()) {  // where the velocity changed most (this rank's part)
      Field3 du;
      VS_PETSC(DMDAVecGetArrayRead(m.ghosted[c], m.n_old[c], &du.a));
      const Box b = box_of(m.ghosted[c]);
      double largest = -1;
      Index at{};
      for_box(b.lo, b.hi, [&](const Index& i) {
        if (std::abs(du(i)) > largest) {
          largest = std::abs(du(i));
          at = i;
        }
      });
      VS_PETSC(DMDAVecRestoreArrayRead(m.ghosted[c], m.n_old[c], &du.a));
      const Eigen::Vector3d x = m.position(c, at);
      // Beside immersed bodies also the point's state (0 fluid, 1 ghost, 2 solid) and, with
      // the cut-cell balance, its face aperture and flux weight.
      std::string where;
      if (!m.ib.empty()) {
        const grid::GridIndex g{static_cast<int>(at[0]), static_cast<int>(at[1]),
                                static_cast<int>(at[2])};
        if (m.readable[c].contains(g)) {
          const long k = m.readable[c].linear(g);
          where = fmt::format(", state {}", static_cast<int>(m.ib.state[c][k]));
          if (m.ib.cut_cell())
            where += fmt::format(", aperture {:.3g}, flux weight {:.3g}", m.ib.aperture[c][k],
                                 m.ib.flux_weight[c][k]);
        }
      }
      log::debug(
          "fluid: step {} component {}: largest |du/dt| {:.3e} at index ({}, {}, {}), x = ({:.4g}, "
          "{:.4g}, {:.4g}){}",
          m.steps + 1, "uvw"[c], largest / dt, at[0], at[1], at[2], x[0], x[1], x[2], where);
    }
    std::swap(m.n_old[c], m.n_new[c]);
    st.max_change = std::max(st.max_change, static_cast<double>(change) / dt);
  }
  m.have_old = true;
  m.any_fresh = false;
  m.dt_old = dt;
  m.time = t1;
  ++m.steps;
  st.max_divergence = max_divergence();  // leaves the ghosts of u^(n+1) in u_local
  {
    std::array<Field3, 3> un;
    for (int c = 0; c < 3; ++c) VS_PETSC(DMDAVecGetArrayRead(m.ghosted[c], m.u_local[c], &un[c].a));
    m.cached_rate = m.convective_rate(un);  // for the next step's CFL bound
    m.cached_rate_step = m.steps;
    for (int c = 0; c < 3; ++c)
      VS_PETSC(DMDAVecRestoreArrayRead(m.ghosted[c], m.u_local[c], &un[c].a));
  }
  PetscReal norm = 0;
  VS_PETSC(VecNorm(m.p, NORM_INFINITY, &norm));
  double unorm = 0;
  for (int c = 0; c < 3; ++c) {
    PetscReal un = 0;
    VS_PETSC(VecNorm(m.u[c], NORM_INFINITY, &un));
    unorm = std::max(unorm, static_cast<double>(un));
  }
  if (!std::isfinite(norm) || !std::isfinite(unorm)) {
    throw Error(fmt::format("the flow became non-finite at step {} (t = {:.6g} s, CFL {:.3g})",
                            m.steps, m.time, st.cfl),
                {}, "reduce the time step (time.cfl or time.max_dt) or refine the grid");
  }
  return st;
}

double FluidSolver::max_divergence() const {
  Impl& m = *impl_;
  m.update_velocity_ghosts(m.time);
  std::array<Field3, 3> uu;
  for (int c = 0; c < 3; ++c) VS_PETSC(DMDAVecGetArrayRead(m.ghosted[c], m.u_local[c], &uu[c].a));
  double worst = 0, umax = 0;
  const Box b = box_of(m.ghosted[3]);
  // Over the cells of the pressure problem (enclosed pockets are left out of it).
  std::size_t cell = 0;
  for_box(b.lo, b.hi, [&](const Index& i) {
    const bool active = m.active_cell.empty() || m.active_cell[cell++];
    if (!m.fluid(3, i) || !active) return;
    double h = std::numeric_limits<double>::infinity();
    for (int d = 0; d < 3; ++d) {
      h = std::min(h, m.ax[d].w(i[d]));
      umax = std::max(umax, std::abs(uu[d](i)));
    }
    worst = std::max(worst, std::abs(m.divergence(uu, i)) * h);
  });
  for (int c = 0; c < 3; ++c)
    VS_PETSC(DMDAVecRestoreArrayRead(m.ghosted[c], m.u_local[c], &uu[c].a));
  worst = m.reduce_max(worst);
  umax = m.reduce_max(umax);
  return umax > 0 ? worst / umax : worst;
}

Eigen::Vector2d FluidSolver::max_difference(const FluidSolver& other) const {
  const Impl& a = *impl_;
  const Impl& b = *other.impl_;
  Eigen::Vector2d out(0, 0);
  Vec work;
  for (int c = 0; c < 4; ++c) {
    Vec x = c < 3 ? a.u[c] : a.p, y = c < 3 ? b.u[c] : b.p;
    VS_PETSC(VecDuplicate(x, &work));
    VS_PETSC(VecWAXPY(work, -1.0, y, x));
    PetscReal n = 0;
    VS_PETSC(VecNorm(work, NORM_INFINITY, &n));
    VS_PETSC(VecDestroy(&work));
    if (c < 3)
      out[0] = std::max(out[0], static_cast<double>(n));
    else
      out[1] = n * a.model.density;
  }
  return out;
}

double FluidSolver::outflow(Side side) const {
  Impl& m = *impl_;
  const int s = static_cast<int>(side), d = s / 2;
  if (m.ax[d].periodic) return 0;
  const int k = (s % 2) ? m.ax[d].n : 0;
  Field3 a;
  VS_PETSC(DMDAVecGetArrayRead(m.ghosted[d], m.u[d], &a.a));
  const Box b = box_of(m.ghosted[d]);
  double sum = 0;
  for_owned_layer(b, d, k, [&](const Index& i) { sum += a(i) * m.face_area(d, i); });
  VS_PETSC(DMDAVecRestoreArrayRead(m.ghosted[d], m.u[d], &a.a));
  return m.reduce_sum(sum) * ((s % 2) ? 1.0 : -1.0);
}

ErrorNorms FluidSolver::velocity_error(const VectorField& exact) const {
  const Impl& m = *impl_;
  double e2 = 0, x2 = 0, emax = 0, vol = 0;
  for (int c = 0; c < 3; ++c) {
    Field3 a;
    VS_PETSC(DMDAVecGetArrayRead(m.ghosted[c], m.u[c], &a.a));
    const Box b = box_of(m.ghosted[c]);
    for_box(b.lo, b.hi, [&](const Index& i) {
      if (!m.fluid(c, i)) return;  // errors over the fluid points only
      double w = 1;
      for (int d = 0; d < 3; ++d) {
        const AxisGeometry& g = m.ax[d];
        if (d == c) {
          const int k = i[d];
          const double lo = g.periodic || k > 0 ? g.c(k - 1) : g.faces[0];
          const double hi = g.periodic || k < g.n ? g.c(k) : g.faces[g.n];
          w *= hi - lo;
        } else {
          w *= g.w(i[d]);
        }
      }
      const double ex = exact(m.position(c, i), m.time)[c];
      const double e = a(i) - ex;
      e2 += w * e * e;
      x2 += w * ex * ex;
      emax = std::max(emax, std::abs(e));
      if (c == 0) vol += w;
    });
    VS_PETSC(DMDAVecRestoreArrayRead(m.ghosted[c], m.u[c], &a.a));
  }
  vol = m.reduce_sum(vol);
  ErrorNorms n;
  n.l2 = std::sqrt(m.reduce_sum(e2) / vol);
  n.l2_exact = std::sqrt(m.reduce_sum(x2) / vol);
  n.max = m.reduce_max(emax);
  return n;
}

double FluidSolver::pressure_error(const ScalarField& exact) const {
  const Impl& m = *impl_;
  Field3 a;
  VS_PETSC(DMDAVecGetArrayRead(m.ghosted[3], m.p, &a.a));
  const Box b = box_of(m.ghosted[3]);
  double sp = 0, se = 0, vol = 0;
  auto volume = [&](const Index& i) { return m.ax[0].w(i[0]) * m.ax[1].w(i[1]) * m.ax[2].w(i[2]); };
  for_box(b.lo, b.hi, [&](const Index& i) {
    if (!m.fluid(3, i)) return;
    const double w = volume(i);
    sp += w * a(i) * m.model.density;
    se += w * exact(m.position(3, i), m.time);
    vol += w;
  });
  vol = m.reduce_sum(vol);
  const double mp = m.reduce_sum(sp) / vol, me = m.reduce_sum(se) / vol;
  double e2 = 0;
  for_box(b.lo, b.hi, [&](const Index& i) {
    if (!m.fluid(3, i)) return;
    const double e = (a(i) * m.model.density - mp) - (exact(m.position(3, i), m.time) - me);
    e2 += volume(i) * e * e;
  });
  VS_PETSC(DMDAVecRestoreArrayRead(m.ghosted[3], m.p, &a.a));
  return std::sqrt(m.reduce_sum(e2) / vol);
}

std::vector<Eigen::Vector4d> FluidSolver::sample(const std::vector<Eigen::Vector3d>& points) const {
  Impl& m = *impl_;
  m.update_velocity_ghosts(m.time);
  m.update_cell_ghosts(m.p, m.p_local, true, m.pressure_now);
  std::vector<double> out(4 * points.size(), 0.0);
  const Box cells = box_of(m.ghosted[3]);
  std::array<Field3, 4> arr;
  for (int c = 0; c < 3; ++c) VS_PETSC(DMDAVecGetArrayRead(m.ghosted[c], m.u_local[c], &arr[c].a));
  VS_PETSC(DMDAVecGetArrayRead(m.ghosted[3], m.p_local, &arr[3].a));
  for (std::size_t q = 0; q < points.size(); ++q) {
    const Eigen::Vector3d& x = points[q];
    Index cell;
    bool mine = true;
    for (int d = 0; d < 3; ++d) {
      const auto& f = m.ax[d].faces;
      if (x[d] < f.front() - 1e-12 * m.ax[d].w(0) || x[d] > f.back() + 1e-12 * m.ax[d].w(0)) {
        throw Error(
            fmt::format("sample point ({}, {}, {}) is outside the fluid box", x[0], x[1], x[2]), {},
            "give probe points inside the box");
      }
      int i = static_cast<int>(std::upper_bound(f.begin(), f.end(), x[d]) - f.begin()) - 1;
      i = std::clamp(i, 0, m.ax[d].n - 1);
      cell[d] = i;
      mine = mine && i >= cells.lo[d] && i < cells.hi[d];
    }
    if (!mine) continue;
    for (int c = 0; c < 4; ++c) {
      Index base;
      std::array<double, 3> w;
      for (int d = 0; d < 3; ++d) {
        const AxisGeometry& g = m.ax[d];
        const int i = cell[d];
        if (d == c) {
          base[d] = i;
          w[d] = (x[d] - g.f(i)) / (g.f(i + 1) - g.f(i));
        } else {
          const int i0 = x[d] < g.c(i) ? i - 1 : i;
          base[d] = i0;
          w[d] = (x[d] - g.c(i0)) / (g.c(i0 + 1) - g.c(i0));
        }
      }
      double v = 0;
      for (int corner = 0; corner < 8; ++corner) {
        Index j = base;
        double wt = 1;
        for (int d = 0; d < 3; ++d) {
          const int bit = (corner >> d) & 1;
          j[d] += bit;
          wt *= bit ? w[d] : 1 - w[d];
        }
        if (wt != 0) v += wt * arr[c](j);
      }
      out[4 * q + c] = c == 3 ? v * m.model.density : v;
    }
  }
  for (int c = 0; c < 3; ++c)
    VS_PETSC(DMDAVecRestoreArrayRead(m.ghosted[c], m.u_local[c], &arr[c].a));
  VS_PETSC(DMDAVecRestoreArrayRead(m.ghosted[3], m.p_local, &arr[3].a));
  std::vector<double> all(out.size(), 0.0);
  MPI_Allreduce(out.data(), all.data(), static_cast<int>(out.size()), MPI_DOUBLE, MPI_SUM, m.comm);
  std::vector<Eigen::Vector4d> result(points.size());
  for (std::size_t q = 0; q < points.size(); ++q)
    result[q] = Eigen::Vector4d(all[4 * q], all[4 * q + 1], all[4 * q + 2], all[4 * q + 3]);
  return result;
}

Eigen::Vector4d FluidSolver::plane_average(int d, double position) const {
  Impl& m = *impl_;
  const auto& f = m.ax[d].faces;
  int layer = static_cast<int>(std::upper_bound(f.begin(), f.end(), position) - f.begin()) - 1;
  layer = std::clamp(layer, 0, m.ax[d].n - 1);
  m.update_velocity_ghosts(m.time);
  std::array<Field3, 3> uu;
  for (int c = 0; c < 3; ++c) VS_PETSC(DMDAVecGetArrayRead(m.ghosted[c], m.u_local[c], &uu[c].a));
  Field3 pa;
  VS_PETSC(DMDAVecGetArrayRead(m.ghosted[3], m.p, &pa.a));
  const Box b = box_of(m.ghosted[3]);
  double sums[5] = {0, 0, 0, 0, 0};
  for_owned_layer(b, d, layer, [&](const Index& i) {
    if (!m.fluid(3, i)) return;  // the fluid part of the plane
    const double area = m.face_area(d, i);
    for (int c = 0; c < 3; ++c) sums[c] += area * 0.5 * (uu[c](i) + uu[c](shifted(i, c, 1)));
    sums[3] += area * pa(i) * m.model.density;
    sums[4] += area;
  });
  for (int c = 0; c < 3; ++c)
    VS_PETSC(DMDAVecRestoreArrayRead(m.ghosted[c], m.u_local[c], &uu[c].a));
  VS_PETSC(DMDAVecRestoreArrayRead(m.ghosted[3], m.p, &pa.a));
  double all[5];
  MPI_Allreduce(sums, all, 5, MPI_DOUBLE, MPI_SUM, m.comm);
  return Eigen::Vector4d(all[0], all[1], all[2], all[3]) / all[4];
}

}  // namespace valvesim::fluid

namespace valvesim::fluid {

namespace {

// A 1-D vector with all entries on rank 0 (for coordinate arrays in HDF5 files).
void view_rank0_array(MPI_Comm comm, PetscViewer viewer, const char* name,
                      const std::vector<double>& values, int rank) {
  Vec v;
  const PetscInt n = static_cast<PetscInt>(values.size());
  VS_PETSC(VecCreateMPI(comm, rank == 0 ? n : 0, n, &v));
  if (rank == 0) {
    PetscScalar* a;
    VS_PETSC(VecGetArray(v, &a));
    std::copy(values.begin(), values.end(), a);
    VS_PETSC(VecRestoreArray(v, &a));
  }
  VS_PETSC(PetscObjectSetName(reinterpret_cast<PetscObject>(v), name));
  VS_PETSC(VecView(v, viewer));
  VS_PETSC(VecDestroy(&v));
}

void view_named(PetscViewer viewer, Vec v, const char* name) {
  VS_PETSC(PetscObjectSetName(reinterpret_cast<PetscObject>(v), name));
  VS_PETSC(VecView(v, viewer));
}

void load_named(PetscViewer viewer, Vec v, const char* name) {
  VS_PETSC(PetscObjectSetName(reinterpret_cast<PetscObject>(v), name));
  VS_PETSC(VecLoad(v, viewer));
}

std::string temporary_name(const std::filesystem::path& path) { return path.string() + ".partial"; }

// All ranks: open the temporary file, run `body`, close, rename on rank 0.
template <class F>
void write_h5_atomically(MPI_Comm comm, const std::filesystem::path& path, int rank, F&& body) {
  // Every rank tries (a folder that cannot be made makes the collective open below fail on
  // all ranks, not a throw on rank 0 alone that would leave the others waiting).
  if (path.has_parent_path()) {
    std::error_code ec;
    std::filesystem::create_directories(path.parent_path(), ec);
  }
  MPI_Barrier(comm);
  const std::string tmp = temporary_name(path);
  PetscViewer viewer;
  VS_PETSC(PetscViewerHDF5Open(comm, tmp.c_str(), FILE_MODE_WRITE, &viewer));
  body(viewer);
  VS_PETSC(PetscViewerDestroy(&viewer));
  MPI_Barrier(comm);
  if (rank == 0) std::filesystem::rename(tmp, path);
  MPI_Barrier(comm);
}

}  // namespace

void FluidSolver::write_fields(
    const std::filesystem::path& h5,
    const std::vector<std::pair<std::string, std::vector<double>>>& extra) const {
  Impl& m = *impl_;
  const long owned_cells = layout().owned[3].size();
  for (const auto& [name, values] : extra) {
    if (static_cast<long>(values.size()) != owned_cells) {
      throw Error(fmt::format("output field '{}' has {} values for {} owned cells", name,
                              values.size(), owned_cells));
    }
  }
  m.update_velocity_ghosts(m.time);
  // Cell-centred velocity, vorticity, Q and pressure.
  Vec vel, vort, q, pressure;
  VS_PETSC(DMCreateGlobalVector(m.dm_vec3, &vel));
  VS_PETSC(VecDuplicate(vel, &vort));
  VS_PETSC(DMCreateGlobalVector(m.op[3], &q));
  VS_PETSC(VecDuplicate(q, &pressure));
  std::array<Field3, 3> uu;
  for (int c = 0; c < 3; ++c) VS_PETSC(DMDAVecGetArrayRead(m.ghosted[c], m.u_local[c], &uu[c].a));
  PetscScalar ****va, ****wa;
  Field3 qa, pa, pin;
  VS_PETSC(DMDAVecGetArrayDOF(m.dm_vec3, vel, &va));
  VS_PETSC(DMDAVecGetArrayDOF(m.dm_vec3, vort, &wa));
  VS_PETSC(DMDAVecGetArray(m.op[3], q, &qa.a));
  VS_PETSC(DMDAVecGetArray(m.op[3], pressure, &pa.a));
  VS_PETSC(DMDAVecGetArrayRead(m.ghosted[3], m.p, &pin.a));
  const Box b = box_of(m.ghosted[3]);
  for_box(b.lo, b.hi, [&](const Index& i) {
    // Cell-centre average of component c at the cell i + o e_d (o in -1, 0, 1).
    auto centre = [&](int c, Index j) { return 0.5 * (uu[c](j) + uu[c](shifted(j, c, 1))); };
    Eigen::Matrix3d grad;  // grad(c, d) = d u_c / d x_d
    for (int c = 0; c < 3; ++c) {
      for (int d = 0; d < 3; ++d) {
        const AxisGeometry& g = m.ax[d];
        if (c == d) {
          grad(c, d) = (uu[c](shifted(i, c, 1)) - uu[c](i)) / g.w(i[d]);
        } else {
          grad(c, d) = (centre(c, shifted(i, d, 1)) - centre(c, shifted(i, d, -1))) /
                       (g.c(i[d] + 1) - g.c(i[d] - 1));
        }
      }
      va[i[2]][i[1]][i[0]][c] = centre(c, i);
    }
    const Eigen::Matrix3d s = 0.5 * (grad + grad.transpose());
    const Eigen::Matrix3d w = 0.5 * (grad - grad.transpose());
    wa[i[2]][i[1]][i[0]][0] = grad(2, 1) - grad(1, 2);
    wa[i[2]][i[1]][i[0]][1] = grad(0, 2) - grad(2, 0);
    wa[i[2]][i[1]][i[0]][2] = grad(1, 0) - grad(0, 1);
    qa(i) = 0.5 * (w.squaredNorm() - s.squaredNorm());
    pa(i) = pin(i) * m.model.density;
  });
  VS_PETSC(DMDAVecRestoreArrayRead(m.ghosted[3], m.p, &pin.a));
  VS_PETSC(DMDAVecRestoreArray(m.op[3], pressure, &pa.a));
  VS_PETSC(DMDAVecRestoreArray(m.op[3], q, &qa.a));
  VS_PETSC(DMDAVecRestoreArrayDOF(m.dm_vec3, vort, &wa));
  VS_PETSC(DMDAVecRestoreArrayDOF(m.dm_vec3, vel, &va));
  for (int c = 0; c < 3; ++c)
    VS_PETSC(DMDAVecRestoreArrayRead(m.ghosted[c], m.u_local[c], &uu[c].a));
  write_h5_atomically(m.comm, h5, m.rank, [&](PetscViewer v) {
    VS_PETSC(PetscViewerHDF5PushGroup(v, "/grid"));
    view_rank0_array(m.comm, v, "x", m.ax[0].faces, m.rank);
    view_rank0_array(m.comm, v, "y", m.ax[1].faces, m.rank);
    view_rank0_array(m.comm, v, "z", m.ax[2].faces, m.rank);
    VS_PETSC(PetscViewerHDF5PopGroup(v));
    VS_PETSC(PetscViewerHDF5PushGroup(v, "/fields"));
    view_named(v, vel, "velocity");
    view_named(v, pressure, "pressure");
    view_named(v, vort, "vorticity");
    view_named(v, q, "q_criterion");
    for (const auto& [name, values] : extra) {
      Vec e;
      VS_PETSC(VecDuplicate(q, &e));
      PetscScalar* a = nullptr;
      VS_PETSC(VecGetArray(e, &a));
      std::copy(values.begin(), values.end(), a);
      VS_PETSC(VecRestoreArray(e, &a));
      view_named(v, e, name.c_str());
      VecDestroy(&e);
    }
    VS_PETSC(PetscViewerHDF5PopGroup(v));
    const double t = m.time;
    VS_PETSC(PetscViewerHDF5WriteAttribute(v, "/fields", "time", PETSC_DOUBLE, &t));
  });
  VecDestroy(&vel);
  VecDestroy(&vort);
  VecDestroy(&q);
  VecDestroy(&pressure);
}

namespace {

std::vector<double> owned_values(Vec v) {
  PetscInt n = 0;
  VS_PETSC(VecGetLocalSize(v, &n));
  const PetscScalar* a = nullptr;
  VS_PETSC(VecGetArrayRead(v, &a));
  std::vector<double> out(a, a + n);
  VS_PETSC(VecRestoreArrayRead(v, &a));
  return out;
}

void set_owned_values(Vec v, const std::vector<double>& values, const char* what) {
  PetscInt n = 0;
  VS_PETSC(VecGetLocalSize(v, &n));
  if (static_cast<std::size_t>(n) != values.size()) {
    throw Error(fmt::format("FluidSolver::restore: the state holds {} values of {} where this "
                            "rank owns {}",
                            values.size(), what, n),
                {}, "restore a state taken from this solver (same grid and ranks)");
  }
  PetscScalar* a = nullptr;
  VS_PETSC(VecGetArray(v, &a));
  std::copy(values.begin(), values.end(), a);
  VS_PETSC(VecRestoreArray(v, &a));
}

}  // namespace

FluidSolver::State FluidSolver::state() const {
  const Impl& m = *impl_;
  State s;
  for (int c = 0; c < 3; ++c) {
    s.u[c] = owned_values(m.u[c]);
    s.convection[c] = owned_values(m.n_old[c]);
  }
  s.p = owned_values(m.p);
  s.phi = owned_values(m.phi);
  s.time = m.time;
  s.dt_old = m.dt_old;
  s.steps = m.steps;
  s.have_old = m.have_old;
  s.pressure_now = m.pressure_now;
  s.immersed = m.ib;
  s.fresh = m.fresh;
  s.any_fresh = m.any_fresh;
  return s;
}

void FluidSolver::restore(const State& s) {
  Impl& m = *impl_;
  const char* names[] = {"u", "v", "w"};
  for (int c = 0; c < 3; ++c) {
    set_owned_values(m.u[c], s.u[c], names[c]);
    set_owned_values(m.n_old[c], s.convection[c], "the convection term");
  }
  set_owned_values(m.p, s.p, "p");
  set_owned_values(m.phi, s.phi, "the pressure increment");
  m.time = s.time;
  m.dt_old = s.dt_old;
  m.steps = s.steps;
  m.have_old = s.have_old;
  m.pressure_now = s.pressure_now;
  m.cached_rate_step = -1;
  m.fresh = s.fresh;
  m.any_fresh = s.any_fresh;
  const bool rebuild =
      s.immersed.empty() != m.ib.empty() || s.immersed.geometry_version != m.ib.geometry_version;
  m.ib = s.immersed;
  if (rebuild) {
    m.poisson_stale = true;
    m.helmholtz_dt = -1;
  }
}

void FluidSolver::write_checkpoint(
    const std::filesystem::path& h5,
    const std::vector<std::pair<std::string, double>>& extras) const {
  const Impl& m = *impl_;
  write_h5_atomically(m.comm, h5, m.rank, [&](PetscViewer v) {
    VS_PETSC(PetscViewerHDF5PushGroup(v, "/state"));
    const char* names[] = {"u", "v", "w"};
    const char* nnames[] = {"convection_u", "convection_v", "convection_w"};
    for (int c = 0; c < 3; ++c) {
      view_named(v, m.u[c], names[c]);
      view_named(v, m.n_old[c], nnames[c]);
    }
    view_named(v, m.p, "p");
    view_named(v, m.phi, "phi");
    VS_PETSC(PetscViewerHDF5PopGroup(v));
    const double t = m.time, dto = m.dt_old;
    const PetscInt steps = static_cast<PetscInt>(m.steps), old = m.have_old ? 1 : 0;
    VS_PETSC(PetscViewerHDF5WriteAttribute(v, "/state", "time", PETSC_DOUBLE, &t));
    VS_PETSC(PetscViewerHDF5WriteAttribute(v, "/state", "dt_old", PETSC_DOUBLE, &dto));
    VS_PETSC(PetscViewerHDF5WriteAttribute(v, "/state", "steps", PETSC_INT, &steps));
    VS_PETSC(PetscViewerHDF5WriteAttribute(v, "/state", "have_old", PETSC_INT, &old));
    for (int s = 0; s < 6; ++s) {
      const std::string key = std::string("pressure_") + side_name(Side(s));
      VS_PETSC(PetscViewerHDF5WriteAttribute(v, "/state", key.c_str(), PETSC_DOUBLE,
                                             &m.pressure_now[s]));
    }
    for (const auto& [key, value] : extras) {
      const std::string k = "extra_" + key;
      VS_PETSC(PetscViewerHDF5WriteAttribute(v, "/state", k.c_str(), PETSC_DOUBLE, &value));
    }
  });
}

std::vector<double> FluidSolver::read_checkpoint(const std::filesystem::path& h5,
                                                 const std::vector<std::string>& extra_keys,
                                                 const std::vector<std::string>& optional_keys) {
  Impl& m = *impl_;
  if (!std::filesystem::exists(h5)) {
    throw Error(fmt::format("checkpoint {} does not exist", h5.string()), {},
                "give the path of a checkpoint written by this case");
  }
  PetscViewer v;
  VS_PETSC(PetscViewerHDF5Open(m.comm, h5.c_str(), FILE_MODE_READ, &v));
  VS_PETSC(PetscViewerHDF5PushGroup(v, "/state"));
  const char* names[] = {"u", "v", "w"};
  const char* nnames[] = {"convection_u", "convection_v", "convection_w"};
  try {
    for (int c = 0; c < 3; ++c) {
      load_named(v, m.u[c], names[c]);
      load_named(v, m.n_old[c], nnames[c]);
    }
    load_named(v, m.p, "p");
    load_named(v, m.phi, "phi");
  } catch (const Error& e) {
    PetscViewerDestroy(&v);
    throw Error(
        fmt::format("checkpoint {} does not match this case's grid: {}", h5.string(), e.what()), {},
        "restart with the case file (and grid) that wrote the checkpoint");
  }
  VS_PETSC(PetscViewerHDF5PopGroup(v));
  double t = 0, dto = 0;
  PetscInt steps = 0, old = 0;
  VS_PETSC(PetscViewerHDF5ReadAttribute(v, "/state", "time", PETSC_DOUBLE, nullptr, &t));
  VS_PETSC(PetscViewerHDF5ReadAttribute(v, "/state", "dt_old", PETSC_DOUBLE, nullptr, &dto));
  VS_PETSC(PetscViewerHDF5ReadAttribute(v, "/state", "steps", PETSC_INT, nullptr, &steps));
  VS_PETSC(PetscViewerHDF5ReadAttribute(v, "/state", "have_old", PETSC_INT, nullptr, &old));
  for (int s = 0; s < 6; ++s) {
    const std::string key = std::string("pressure_") + side_name(Side(s));
    VS_PETSC(PetscViewerHDF5ReadAttribute(v, "/state", key.c_str(), PETSC_DOUBLE, nullptr,
                                          &m.pressure_now[s]));
  }
  std::vector<double> extras;
  for (const auto& key : extra_keys) {
    const std::string k = "extra_" + key;
    PetscBool has = PETSC_FALSE;
    VS_PETSC(PetscViewerHDF5HasAttribute(v, "/state", k.c_str(), &has));
    if (!has) {
      PetscViewerDestroy(&v);
      throw Error(fmt::format("checkpoint {} has no value '{}'", h5.string(), key), {},
                  "restart with the case file that wrote the checkpoint");
    }
    double value = 0;
    VS_PETSC(PetscViewerHDF5ReadAttribute(v, "/state", k.c_str(), PETSC_DOUBLE, nullptr, &value));
    extras.push_back(value);
  }
  for (const auto& key : optional_keys) {
    const std::string k = "extra_" + key;
    PetscBool has = PETSC_FALSE;
    VS_PETSC(PetscViewerHDF5HasAttribute(v, "/state", k.c_str(), &has));
    double value = std::numeric_limits<double>::quiet_NaN();
    if (has)
      VS_PETSC(PetscViewerHDF5ReadAttribute(v, "/state", k.c_str(), PETSC_DOUBLE, nullptr, &value));
    extras.push_back(value);
  }
  VS_PETSC(PetscViewerDestroy(&v));
  m.time = t;
  m.cached_rate_step = -1;
  m.dt_old = dto;
  m.steps = steps;
  m.have_old = old != 0;
  return extras;
}

}  // namespace valvesim::fluid
