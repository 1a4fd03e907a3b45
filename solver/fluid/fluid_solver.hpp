#pragma once
// valvesim::fluid::FluidSolver — incompressible Navier-Stokes on a staggered (MAC)
// Cartesian grid, distributed over MPI with PETSc DMDA (thesis section 2.1, eq. 1-9).
//
// One step (incremental pressure-correction projection, second order in time):
//   (u* - u^n)/dt = -[(1 + r/2) N(u^n) - (r/2) N(u^(n-1))] - G p^n / rho + f
//                   + (nu/2) L (u* + u^n),                 r = dt / dt_old (AB2, CN)
//   L_h phi = div u* / dt,   u^(n+1) = u* - dt G phi,   p^(n+1) = p^n + rho phi
// with u* taking the boundary values of t^(n+1). N is the second-order central
// convection operator in divergence form (with immersed bodies, minus u times the divergence
// of the advecting velocities: the advective form). PETSc types stay in the .cpp (pimpl): this
// header is cheap to include. Collective: every rank calls every member function.
#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "solver/fluid/fluid_model.hpp"
#include "solver/grid/immersed_constraints.hpp"

namespace valvesim::fluid {

struct StepStats {
  double dt = 0;
  int poisson_iterations = 0;
  double poisson_residual = 0;
  std::array<int, 3> helmholtz_iterations{};
  double max_divergence = 0;  ///< max |div u| h / U_ref after the projection
  double cfl = 0;             ///< convective CFL number of the step
  double max_change = 0;      ///< max |u^(n+1) - u^n| / dt [m/s^2] (steady-state test)
  /// Fluid cells left out of the pressure solve: pockets the immersed bodies enclose, which
  /// no chain of fluid faces joins to a pressure boundary (0 without pressure boundaries).
  long enclosed_cells = 0;
};

/// Error norms of the velocity against an exact solution, over all owned faces.
struct ErrorNorms {
  double l2 = 0;        ///< volume-weighted RMS of the component errors [m/s]
  double max = 0;       ///< max abs [m/s]
  double l2_exact = 0;  ///< volume-weighted RMS of the exact velocity [m/s]
};

/// Which ranks share the grid: all of PETSc's world, or this rank alone (e.g. to compare a
/// 2-rank run with a serial one inside one program).
enum class Communicator { kWorld, kSelf };

class FluidSolver {
 public:
  explicit FluidSolver(FluidModel model, Communicator comm = Communicator::kWorld);
  ~FluidSolver();
  FluidSolver(const FluidSolver&) = delete;
  FluidSolver& operator=(const FluidSolver&) = delete;

  const FluidModel& model() const;
  /// Mutable boundary data (e.g. a Windkessel-driven outlet pressure between steps).
  BoundaryCondition& boundary(Side s);

  /// This rank's owned and readable (owned + ghost) global index boxes of the velocity
  /// components and the pressure cells (for building immersed-boundary constraints).
  grid::StaggeredLayout layout() const;
  /// Imposes immersed bodies (see grid/immersed_constraints.hpp) from now on: ghost and
  /// solid velocity points become constraint rows of the momentum systems, solid cells
  /// leave the Poisson problem. Call before initialize() and again whenever the bodies
  /// move (before step(); the values are those of the step's end time). The pressure
  /// operator is rebuilt only when geometry_version changes. Needs
  /// settings.ghost_width >= 3. An empty argument removes all bodies.
  void set_immersed(grid::ImmersedConstraints constraints);
  const grid::ImmersedConstraints& immersed() const;
  /// The current staggered velocity components and the pressure on this rank's readable
  /// boxes (owned points and ghosts, boundary ghosts filled), for surface tractions computed
  /// outside the solver. Index values[c] with layout().readable[c].linear().
  struct LocalFields {
    std::array<std::vector<double>, 4> values;  ///< u, v, w [m/s], p [Pa]
  };
  LocalFields local_fields() const;

  /// Sets the initial state at time t0 (initial velocity projected onto the discretely
  /// divergence-free fields, initial pressure as given).
  void initialize(double t0);
  /// Advances one step of size dt. Throws valvesim::Error on a non-finite state or a
  /// linear solver that does not converge.
  StepStats step(double dt);
  /// The largest dt allowed by the convective CFL number `cfl` (inf for a fluid at rest).
  double cfl_time_step(double cfl) const;

  double time() const;
  long step_count() const;
  long total_cells() const;
  int rank() const;
  int ranks() const;
  /// Overwrites `values` on every rank with rank 0's values.
  void broadcast_from_root(double* values, int count) const;
  /// Replaces `values` on every rank by their sum over the ranks.
  void sum_over_ranks(double* values, int count) const;

  /// Flow rate through a box face [m^3/s], positive out of the domain.
  double outflow(Side s) const;
  /// Velocity and pressure at points (trilinear interpolation on the staggered grid);
  /// points outside the box throw. Same result on every rank.
  std::vector<Eigen::Vector4d> sample(const std::vector<Eigen::Vector3d>& points) const;
  ErrorNorms velocity_error(const VectorField& exact) const;
  /// Pressure error against `exact` after removing the mean of both (volume-weighted RMS).
  double pressure_error(const ScalarField& exact) const;
  double max_divergence() const;
  /// Max |difference| of the velocity components and of the pressure [Pa] between two
  /// solvers on the same grid and communicator (restart and rank-count checks).
  Eigen::Vector2d max_difference(const FluidSolver& other) const;
  /// Area-weighted mean of velocity and pressure over the plane x_d = position (the cell
  /// layer that contains it).
  Eigen::Vector4d plane_average(int direction, double position) const;

  /// Cell-centred fields (velocity, pressure, vorticity, Q-criterion) and the node
  /// coordinates to an HDF5 file (parallel; written to a temporary name, then renamed).
  /// `extra`: further cell-centred scalars (e.g. the immersed bodies' level set), each with
  /// one value per owned cell in the order of layout().owned[3] (x fastest).
  void write_fields(
      const std::filesystem::path& h5,
      const std::vector<std::pair<std::string, std::vector<double>>>& extra = {}) const;
  /// The solver's state in memory: this rank's owned field values, the time and step
  /// history, and the immersed constraints in effect. restore() returns the solver to it
  /// bitwise (the same solver object, any number of times): a strongly coupled FSI step
  /// advances the flow from the start-of-step state in every subiteration.
  struct State {
    std::array<std::vector<double>, 3> u, convection;  ///< owned values, PETSc order
    std::vector<double> p, phi;                        ///< pressure, last pressure increment
    double time = 0, dt_old = 0;
    long steps = 0;
    bool have_old = false;
    std::array<double, 6> pressure_now{};
    grid::ImmersedConstraints immersed;
    std::array<std::vector<char>, 3> fresh;  ///< points uncovered since the last step
    bool any_fresh = false;
  };
  State state() const;
  /// While true, a change of the immersed geometry refills the Poisson operator but keeps
  /// its preconditioner (e.g. BoomerAMG's hierarchy) from the last set-up, as for the
  /// subiterations of a coupled step, whose geometries differ little; false (the default)
  /// sets it up again for every new geometry. CG stays convergent either way (the kept
  /// preconditioner is still symmetric positive definite); only the iteration count moves.
  void set_keep_preconditioner(bool keep);
  /// Throws when `s` was taken from a solver with another grid or rank layout.
  void restore(const State& s);

  /// Everything needed to continue bitwise on the same rank count, plus named scalars of
  /// the caller (e.g. Windkessel states) stored as attributes of /state.
  void write_checkpoint(const std::filesystem::path& h5,
                        const std::vector<std::pair<std::string, double>>& extras = {}) const;
  /// Restores the state; returns the values of `extra_keys` in order (an absent key is an
  /// error naming the file), then those of `optional_keys` (NaN where absent: values that
  /// older checkpoints did not store).
  std::vector<double> read_checkpoint(const std::filesystem::path& h5,
                                      const std::vector<std::string>& extra_keys = {},
                                      const std::vector<std::string>& optional_keys = {});

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Initialises PETSc (and MPI) once per process; finalises at exit. Options: argv.
void ensure_petsc(int* argc = nullptr, char*** argv = nullptr);

}  // namespace valvesim::fluid
