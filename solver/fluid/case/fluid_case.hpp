#pragma once
// FluidCase — a flow case from the `fluid:` section of a case file: builds the grid,
// boundary conditions, forcing and initial state, runs the time loop (fixed or CFL-
// adaptive steps, until end_time or a steady state), and writes HDF5 + XDMF fields,
// probe / plane / step histories (CSV) and checkpoints. This is the I/O layer of
// solver/fluid; the solver below it owns none. Format: docs/fluid-case-format.md.
#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "common/config/node.hpp"
#include "common/config/schema.hpp"
#include "solver/fluid/case/immersed_bodies.hpp"
#include "solver/fluid/fluid_solver.hpp"

namespace valvesim::fluid {

/// Schema of the `fluid:` section.
config::Schema fluid_case_schema();

struct FluidRunOptions {
  std::filesystem::path output_folder;  ///< overrides output.folder when not empty
  bool write_files = true;              ///< false: run in memory only (verification)
  Communicator comm = Communicator::kWorld;
};

struct FluidProbeHistory {
  std::string name;
  Eigen::Vector3d point;
  std::vector<double> time;
  std::vector<Eigen::Vector4d> value;  ///< u, v, w [m/s], p [Pa]
};

/// A fluid-structure case drives the fluid's time loop through this hook (solver/fsi's
/// FsiCase): FluidCase keeps the grid, the time steps, the fluid's outputs and checkpoints;
/// the coupling advances each step and adds its own state and files. Every member is
/// called on every rank (collective).
class CoupledStep {
 public:
  virtual ~CoupledStep() = default;
  /// Restart: after the fluid checkpoint is read, before the bodies are attached (place the
  /// coupled bodies with ImmersedBodies::set_surface).
  virtual void restore(const std::filesystem::path& fluid_checkpoint, ImmersedBodies& bodies) = 0;
  /// The bodies are attached and the fluid is initialised or restored.
  virtual void attached(FluidSolver& solver, ImmersedBodies& bodies, bool restarted) = 0;
  /// One coupled step of size dt (the prescribed bodies are already at t + dt); returns the
  /// fluid statistics of the accepted subiteration.
  virtual StepStats step(double dt) = 0;
  /// Appended to the fluid's progress line.
  virtual std::string progress() const = 0;
  /// Beside the fluid's fields and checkpoint.
  virtual void write_fields() = 0;
  /// Writes the coupled state beside `fluid_checkpoint`; returns the files it wrote (on the
  /// rank that wrote them; empty elsewhere) for the checkpoint's checksum manifest.
  virtual std::vector<std::filesystem::path> write_checkpoint(
      const std::filesystem::path& fluid_checkpoint) = 0;
  /// End of the run: summaries, files closed.
  virtual void finish() = 0;
};

class FluidCase {
 public:
  /// Builds the model; throws valvesim::Error naming file, line and field for bad input.
  FluidCase(const config::Node& fluid, const std::filesystem::path& case_file,
            FluidRunOptions options = {});
  ~FluidCase();

  /// Runs the time loop (from the checkpoint given by `restart_from`, if any); with
  /// `coupled`, each step is its step (fluid-structure cases).
  void run(CoupledStep* coupled = nullptr);
  /// The immersed bodies (before run(): set the surfaces of coupled bodies).
  ImmersedBodies& bodies() { return *bodies_; }
  /// The checkpoint this run restarts from (empty: none), resolved against the case file.
  std::filesystem::path restart_path() const;

  FluidSolver& solver() { return *solver_; }
  const FluidSolver& solver() const { return *solver_; }
  const std::vector<FluidProbeHistory>& probes() const { return probes_; }
  const std::filesystem::path& output_folder() const { return output_folder_; }
  /// True when the run stopped because the steady-state criterion was met.
  bool reached_steady_state() const { return steady_; }
  /// Last step's statistics.
  const StepStats& last_step() const { return last_; }
  /// Force and moment on each immersed body after the last step (empty without bodies).
  const std::vector<BodyLoad>& body_loads() const { return loads_; }
  /// Times of every recorded step and the body loads then (as bodies.csv has them).
  const std::vector<double>& body_load_times() const { return load_times_; }
  const std::vector<std::vector<BodyLoad>>& body_load_history() const { return load_history_; }
  /// Fluid pressure on body `name`'s surface nearest to x (collective).
  double surface_pressure(const std::string& name, const Eigen::Vector3d& x) {
    return bodies_->surface_pressure(*solver_, name, x);
  }

 private:
  struct Outputs;
  config::Node node_;
  std::filesystem::path case_file_, output_folder_;
  FluidRunOptions options_;
  std::unique_ptr<FluidSolver> solver_;
  std::vector<FluidProbeHistory> probes_;
  StepStats last_;
  std::vector<BodyLoad> loads_;
  std::vector<double> load_times_;
  std::vector<std::vector<BodyLoad>> load_history_;
  bool steady_ = false;
  double previous_dt_ = 0;  ///< the last adaptive step (checkpointed: it bounds the next one)
  std::unique_ptr<Outputs> outputs_;
  struct Windkessel;
  std::vector<std::unique_ptr<Windkessel>> windkessels_;
  struct PressureFormula;
  std::vector<std::unique_ptr<PressureFormula>> pressure_formulas_;
  std::unique_ptr<ImmersedBodies> bodies_;
};

}  // namespace valvesim::fluid
