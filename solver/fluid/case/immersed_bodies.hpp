#pragma once
// ImmersedBodies — the `bodies:` list of a fluid case (docs/fluid-case-format.md): surfaces
// from files or built-in shapes, their kind (solid body, vessel lumen, thin leaflet), their
// motion (fixed, rigid with translation/rotation formulas of t, or deforming between given
// states), and the outputs: the level set beside the flow fields, each body's surface with
// its traction fields (.vtp series), and force/moment histories (bodies.csv).
//
// This is case-layer glue between the flow solver (solver/fluid) and the immersed
// boundaries (solver/ib); neither of those knows the other.
#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "common/config/node.hpp"
#include "common/config/schema.hpp"
#include "solver/fluid/fluid_solver.hpp"
#include "solver/ib/immersed_boundary.hpp"

namespace valvesim::fluid {

/// Schema of one item of the `bodies:` list.
config::Schema body_schema();

/// Force and moment on one body (the fluid on the body), summed over the ranks.
struct BodyLoad {
  std::string name;
  Eigen::Vector3d force = Eigen::Vector3d::Zero();   ///< [N]
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();  ///< about the body's moment_center [N m]
  /// With output.control_volume: the force from the momentum balance over that box [N]
  /// (steady form at the first call, then with d/dt from the previous call).
  bool has_control_volume = false;
  Eigen::Vector3d control_volume_force = Eigen::Vector3d::Zero();
};

class ImmersedBodies {
 public:
  /// Reads and checks the bodies (surfaces are loaded here); throws Error naming the
  /// file, line and field.
  /// Relative surface paths are taken from the case file's folder (config::Node::input_file).
  explicit ImmersedBodies(const std::vector<config::Node>& bodies);
  /// The ghost reconstruction (before attach(); default least-squares).
  void set_reconstruction(ib::Reconstruction r);
  /// Cut-cell (default) or staircase mass balance of the cut cells (before attach()).
  void set_cut_cell(bool on);
  /// ib::ImmersedOptions::close_gaps_cells (0: off).
  void set_close_gaps(int cells);
  /// Tractions with the wall pressure gradient condition (default) or the plain pressure fit.
  void set_traction_wall_gradient(bool on);
  ~ImmersedBodies();

  bool empty() const;
  std::size_t size() const;  ///< number of bodies
  /// Index of the body named `name` in list order; throws Error naming the bodies.
  std::size_t index(const std::string& name) const;
  const std::string& name(std::size_t k) const;
  ib::SurfaceKind kind(std::size_t k) const;
  /// Where body k's surface is given in the case file.
  const ErrorContext& where(std::size_t k) const;
  /// True for a body with `surface: {type: solid}` (fluid-structure cases).
  bool coupled(std::size_t k) const;
  /// The surface of coupled body k and its vertex velocities and accelerations (empty:
  /// at rest), before attach(); afterwards solver/fsi moves it through immersed_boundary().
  void set_surface(std::size_t k, const mesh::SurfaceMesh& surface,
                   const Eigen::Matrix3Xd& velocity = {},
                   const Eigen::Matrix3Xd& acceleration = {});
  /// The immersed boundary of the attached bodies (in list order).
  ib::ImmersedBoundary& immersed_boundary();
  /// Sets what the flow solver needs for bodies (ghost layers) before it is created.
  void configure(FluidModel& model) const;
  /// Places the bodies at time t and imposes them on the solver.
  void attach(FluidSolver& solver, double t);
  /// Moves the moving bodies to time t (the end of the coming step) and re-imposes them.
  void advance(FluidSolver& solver, double t);
  /// Loads on every body whose output.loads is on, in list order (collective).
  std::vector<BodyLoad> loads(const FluidSolver& solver);
  /// Writes each body's surface with its traction fields to folder/body_<name>_<step>.vtp
  /// and adds it to folder/body_<name>.pvd (collective; rank 0 writes).
  void write_surfaces(const FluidSolver& solver, const std::filesystem::path& folder, long step,
                      bool resume);
  /// The fluid pressure on the surface of body `name` at the fluid-side face of the triangle
  /// whose centroid is nearest to `x` (collective; the same on every rank).
  double surface_pressure(const FluidSolver& solver, const std::string& name,
                          const Eigen::Vector3d& x);
  /// The level set (min over bodies; > 0 in the fluid) at this rank's owned cells.
  std::vector<double> level_set(const FluidSolver& solver) const;
  /// Seconds of the last regeneration (level sets) and constraint build on this rank.
  Eigen::Vector2d last_timing() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace valvesim::fluid
