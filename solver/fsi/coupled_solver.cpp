// The strongly coupled partitioned step (see coupled_solver.hpp).
#include "solver/fsi/coupled_solver.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <limits>

#include "common/core/error.hpp"
#include "common/core/log.hpp"
#include "solver/fluid/flow_view.hpp"
#include "solver/ib/traction.hpp"

namespace valvesim::fsi {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

CoupledSolver::CoupledSolver(fluid::FluidSolver& fluid, ib::ImmersedBoundary& bodies,
                             std::size_t body, SolidPart solid, Interface interface,
                             CouplingSettings settings)
    : fluid_(fluid),
      bodies_(bodies),
      body_(body),
      solid_(solid),
      interface_(std::move(interface)),
      settings_(std::move(settings)),
      nodes_(interface_.nodes()),
      accelerator_(settings_.accelerator, static_cast<Eigen::Index>(3 * nodes_.size())),
      root_(fluid.rank() == 0) {
  if (body_ >= bodies_.bodies().size()) {
    throw Error(fmt::format("fsi::CoupledSolver: body {} of {}", body_, bodies_.bodies().size()),
                {}, "give the index of the flexible body in the ImmersedBoundary");
  }
  const auto& surface = bodies_.bodies()[body_].surface;
  if (surface.num_points() != interface_.num_vertices() ||
      surface.num_triangles() != interface_.num_triangles()) {
    throw Error(
        fmt::format("fsi::CoupledSolver: body '{}' has {} vertices and {} triangles, "
                    "the interface {} and {}",
                    bodies_.bodies()[body_].name, surface.num_points(), surface.num_triangles(),
                    interface_.num_vertices(), interface_.num_triangles()),
        {}, "build the body's surface from the interface (Interface::surface())");
  }
  if (!solid_.model || !solid_.system || !solid_.integrator || !solid_.state) {
    throw Error("fsi::CoupledSolver: the solid part is incomplete", {},
                "set model, system, integrator and state");
  }
  if (solid_.model->num_dofs() != 3 * interface_.num_solid_nodes()) {
    throw Error(fmt::format("fsi::CoupledSolver: the solid has {} dofs, the interface was "
                            "built on a mesh of {} nodes",
                            solid_.model->num_dofs(), interface_.num_solid_nodes()),
                {}, "build the interface on the solid model's mesh");
  }
  if (!(settings_.max_subiterations > 0)) {
    throw Error(fmt::format("fsi coupling: max_subiterations = {}", settings_.max_subiterations),
                {}, "give at least 1");
  }
  if (!(settings_.tolerance > 0) || !(settings_.absolute_tolerance >= 0)) {
    throw Error(fmt::format("fsi coupling: tolerance {} / absolute_tolerance {}",
                            settings_.tolerance, settings_.absolute_tolerance),
                {}, "give a positive relative tolerance and a non-negative absolute one");
  }
  d_ = gather(solid_.state->u);
  v_ = gather(solid_.state->v);
  a_ = gather(solid_.state->a);
  broadcast(d_);
  broadcast(v_);
  broadcast(a_);
}

Eigen::VectorXd CoupledSolver::gather(const Eigen::VectorXd& full) const {
  Eigen::VectorXd out(static_cast<Eigen::Index>(3 * nodes_.size()));
  for (std::size_t k = 0; k < nodes_.size(); ++k)
    out.segment<3>(static_cast<Eigen::Index>(3 * k)) = full.segment<3>(3 * nodes_[k]);
  return out;
}

Eigen::VectorXd CoupledSolver::scatter(const Eigen::VectorXd& d) const {
  Eigen::VectorXd out = Eigen::VectorXd::Zero(3 * interface_.num_solid_nodes());
  for (std::size_t k = 0; k < nodes_.size(); ++k)
    out.segment<3>(3 * nodes_[k]) = d.segment<3>(static_cast<Eigen::Index>(3 * k));
  return out;
}

void CoupledSolver::broadcast(Eigen::VectorXd& v) const {
  fluid_.broadcast_from_root(v.data(), static_cast<int>(v.size()));
}

void CoupledSolver::set_added_mass_springs(const mesh::SurfaceMesh& surface, double dt) const {
  // Area vectors S of the nodes: the consistent nodal forces of a unit normal traction.
  const auto nt = static_cast<Eigen::Index>(surface.num_triangles());
  std::vector<Eigen::Matrix3Xd> unit(1, Eigen::Matrix3Xd(3, nt));
  for (Eigen::Index t = 0; t < nt; ++t)
    unit[0].col(t) = mesh::triangle_normal(surface, static_cast<std::size_t>(t));
  const Eigen::VectorXd area = gather(interface_.nodal_forces(surface, unit));
  // Newmark: the acceleration of the step changes by c0 du for a change du of the end
  // displacement, so the added mass m acts as the stiffness m c0 on it.
  const double c0 = 1.0 / (solid_.integrator->beta() * dt * dt);
  const double scale = c0 * fluid_.model().density * settings_.added_mass_length;
  auto& springs = solid_.model->nodal_springs;
  springs.assign(nodes_.size(), {});
  for (std::size_t k = 0; k < nodes_.size(); ++k) {
    const Eigen::Vector3d s = area.segment<3>(static_cast<Eigen::Index>(3 * k));
    springs[k].node = nodes_[k];
    if (s.norm() > 0) springs[k].stiffness = scale * s * s.transpose() / s.norm();
  }
}

void CoupledSolver::place_body(const Eigen::VectorXd& trial, double dt) {
  const double beta = solid_.integrator->beta(), gamma = solid_.integrator->gamma();
  const Eigen::VectorXd acc = (trial - d_ - dt * v_) / (beta * dt * dt) - (0.5 / beta - 1) * a_;
  const Eigen::VectorXd vel = v_ + dt * ((1 - gamma) * a_ + gamma * acc);
  const mesh::SurfaceMesh surface = interface_.surface(scatter(trial));
  bodies_.move_body(body_, surface.points, interface_.vertex_values(scatter(vel)));
  bodies_.set_acceleration(body_, interface_.vertex_values(scatter(acc)));
}

CouplingStepStats CoupledSolver::step(double dt) {
  CouplingStepStats stats = try_step(dt);
  if (stats.failed) {
    throw Error(stats.failure, {},
                stats.solid_failed
                    ? "reduce the time step or check the solid's material and constraints"
                    : "raise max_subiterations, loosen the tolerance, reduce the time step or use "
                      "another accelerator (iqn-ils)");
  }
  return stats;
}

CouplingStepStats CoupledSolver::try_step(double dt) {
  if (!(dt > 0)) {
    throw Error(fmt::format("fsi coupling: time step {}", dt), {}, "give a positive time step");
  }
  CouplingStepStats stats;
  stats.dt = dt;
  const fluid::FluidSolver::State fluid_start = fluid_.state();
  // The body where the fluid sees it at the start (restored when the step fails).
  const ib::Body& body_now = bodies_.bodies()[body_];
  const Eigen::Matrix3Xd start_points = body_now.surface.points;
  const Eigen::Matrix3Xd start_velocity = body_now.vertex_velocity;
  const Eigen::Matrix3Xd start_acceleration = body_now.vertex_acceleration;
  // The interface added mass (rank 0, which advances the solid): springs of this step,
  // one per interface node in nodes_' order.
  if (root_ && settings_.added_mass_length > 0) set_added_mass_springs(body_now.surface, dt);
  const auto fail = [&](std::string why) {
    solid_.model->nodal_springs.clear();
    fluid_.set_keep_preconditioner(false);
    fluid_.restore(fluid_start);
    bodies_.move_body(body_, start_points, start_velocity);
    bodies_.set_acceleration(body_, start_acceleration);
    accelerator_.begin_step();
    stats.failed = true;
    stats.failure = std::move(why);
    stats.time = fluid_.time() + dt;
    return stats;
  };
  const solid::SolidState solid_start = *solid_.state;
  // The step's start time, the same on every rank (the solid advances on rank 0 only, so
  // the other ranks' solid state keeps its first time).
  const double start_time = fluid_.time();
  solid::SolidState trial_state;
  accelerator_.begin_step();
  Eigen::VectorXd trial = d_ + dt * v_ + 0.5 * dt * dt * a_;  // predictor
  broadcast(trial);
  const auto layout = fluid_.layout();
  const std::size_t ntri = interface_.num_triangles();
  const int n = static_cast<int>(trial.size());
  for (int k = 0; k < settings_.max_subiterations; ++k) {
    // Fluid on the trial interface, from the start of the step.
    auto t0 = std::chrono::steady_clock::now();
    if (k > 0) fluid_.restore(fluid_start);
    stats.seconds_restore += seconds_since(t0);
    t0 = std::chrono::steady_clock::now();
    // A proposal the accelerator extrapolated too far can fold the surface so that it no
    // longer separates fluid from body (the level set reports it): that fails the step,
    // as a failed solid step does, so the time step is halved. The level sets are each
    // rank's own work; all ranks learn of a failure before the collective set-up.
    std::string invalid_surface;
    grid::ImmersedConstraints constraints;
    try {
      place_body(trial, dt);
      constraints = bodies_.constraints();
    } catch (const Error& e) {
      invalid_surface = e.what();
    }
    double invalid = invalid_surface.empty() ? 0 : 1;
    fluid_.sum_over_ranks(&invalid, 1);
    if (invalid > 0) {
      return fail(fmt::format(
          "the interface proposed in coupling subiteration {} at t = {:.6g} s (dt {:.3g} s) is "
          "not a valid immersed surface{}",
          k + 1, start_time, dt,
          invalid_surface.empty() ? " (on another rank)" : ": " + invalid_surface));
    }
    fluid_.set_immersed(std::move(constraints));
    stats.seconds_geometry += seconds_since(t0);
    t0 = std::chrono::steady_clock::now();
    stats.fluid = fluid_.step(dt);
    // Later subiterations keep the Poisson preconditioner of this step's first geometry
    // (a fresh one every step, so a restarted run repeats the same solves).
    if (k == 0) fluid_.set_keep_preconditioner(true);
    stats.seconds_fluid += seconds_since(t0);
    t0 = std::chrono::steady_clock::now();
    // Tractions on the body, summed over the ranks (each evaluates its own triangles).
    const auto fields = fluid_.local_fields();
    const ib::FlowView view = fluid::flow_view(fluid_, fields, layout);
    const ib::SurfaceTractions tr = ib::compute_tractions(
        view, bodies_.bodies()[body_], bodies_.half_thickness(body_), settings_.traction);
    std::vector<double> packed(8 * ntri);  // 2 x (3 traction + 1 valid) per triangle
    for (std::size_t t = 0; t < ntri; ++t)
      for (int s = 0; s < 2; ++s) {
        for (int c = 0; c < 3; ++c)
          packed[8 * t + 4 * s + c] = tr.traction[s](c, static_cast<Eigen::Index>(t));
        packed[8 * t + 4 * s + 3] = tr.valid[s][t];
      }
    fluid_.sum_over_ranks(packed.data(), static_cast<int>(packed.size()));
    std::vector<Eigen::Matrix3Xd> traction(2, Eigen::Matrix3Xd(3, static_cast<Eigen::Index>(ntri)));
    std::vector<std::vector<char>> valid(2, std::vector<char>(ntri, 0));
    for (std::size_t t = 0; t < ntri; ++t)
      for (int s = 0; s < 2; ++s) {
        for (int c = 0; c < 3; ++c)
          traction[s](c, static_cast<Eigen::Index>(t)) = packed[8 * t + 4 * s + c];
        valid[s][t] = packed[8 * t + 4 * s + 3] > 0.5 ? 1 : 0;
      }
    const mesh::SurfaceMesh& surface = bodies_.bodies()[body_].surface;
    stats.force = interface_.total_force(surface, traction, valid);
    // Every rank takes part when any logs at debug level: the fit's diagnostics are summed.
    double wanted = log::debug_enabled() ? 1.0 : 0.0;
    fluid_.sum_over_ranks(&wanted, 1);
    if (wanted > 0) {
      Eigen::Index worst = 0;
      int worst_side = 0;
      double largest = -1;
      for (int s = 0; s < 2; ++s)
        for (Eigen::Index t = 0; t < traction[s].cols(); ++t)
          if (valid[s][static_cast<std::size_t>(t)] && traction[s].col(t).norm() > largest) {
            largest = traction[s].col(t).norm();
            worst = t;
            worst_side = s;
          }
      const auto& tri = surface.triangles[static_cast<std::size_t>(worst)];
      const Eigen::Vector3d c =
          (surface.points.col(tri[0]) + surface.points.col(tri[1]) + surface.points.col(tri[2])) /
          3.0;
      // Its normal part (about -p) and the rest (shear), on the side's normal.
      const Eigen::Vector3d nrm = (worst_side == 0 ? 1.0 : -1.0) *
                                  mesh::triangle_normal(surface, static_cast<std::size_t>(worst));
      const Eigen::Vector3d tw = traction[worst_side].col(worst);
      // What its pressure fit saw, from the rank that evaluated it.
      const auto& fi = tr.pressure_fit[worst_side][static_cast<std::size_t>(worst)];
      const bool mine = tr.valid[worst_side][static_cast<std::size_t>(worst)] != 0;
      // ... and the cells closed as unresolved gaps (solver.immersed.close_gaps), all ranks.
      double seen[6] = {mine ? fi.order + 1.0 : 0.0, mine ? double(fi.samples) : 0.0,
                        mine ? fi.p_min : 0.0,       mine ? fi.p_max : 0.0,
                        mine ? fi.radius : 0.0,      double(bodies_.closed_cells())};
      fluid_.sum_over_ranks(seen, 6);
      if (root_)
        log::debug(
            "  coupling: largest traction {:.3e} Pa on triangle {} side {} at ({:.4g}, "
            "{:.4g}, {:.4g}): normal part {:.3e} Pa, tangential {:.3e} Pa; pressure fit of "
            "order {} on {} cells within {:.3g} m, p {:.3e} to {:.3e} Pa; {} cells closed as "
            "unresolved gaps",
            largest, worst, worst_side, c[0], c[1], c[2], tw.dot(nrm),
            (tw - tw.dot(nrm) * nrm).norm(), static_cast<int>(seen[0]) - 1,
            static_cast<int>(seen[1]), seen[4], seen[2], seen[3], static_cast<long>(seen[5]));
    }
    stats.seconds_tractions += seconds_since(t0);

    // Solid on rank 0; its output, the convergence decision and the next proposal are
    // broadcast: [converged, failed, residual ratio, omega, next trial].
    t0 = std::chrono::steady_clock::now();
    Eigen::VectorXd message = Eigen::VectorXd::Zero(4 + n);
    message[3] = std::numeric_limits<double>::quiet_NaN();
    std::string reason;
    if (root_) {
      solid_.model->nodal_force_field = interface_.nodal_forces(surface, traction, valid);
      // The added mass's springs are tied to the interface the fluid saw in this subiteration.
      auto& springs = solid_.model->nodal_springs;
      for (std::size_t j = 0; j < springs.size(); ++j)
        springs[j].target = trial.segment<3>(static_cast<Eigen::Index>(3 * j));
      solid::StepInfo info;
      // From the second subiteration on, Newton starts from the previous subiteration's
      // solution of this step (the loads change little between subiterations).
      const Eigen::VectorXd previous = k > 0 ? trial_state.u : Eigen::VectorXd();
      if (!solid_.integrator->advance(solid_start, dt, trial_state, info, reason,
                                      k > 0 ? &previous : nullptr)) {
        message[1] = 1;
      } else {
        stats.solid_iterations = info.iterations;
        stats.solid_step = info;
        const Eigen::VectorXd x = gather(trial_state.u);
        const double residual = (x - trial).norm();
        const double scale = x.norm();
        const double rms = residual / std::sqrt(static_cast<double>(n));
        message[2] = scale > 0 ? residual / scale : std::numeric_limits<double>::infinity();
        const bool converged =
            residual <= settings_.tolerance * scale || rms <= settings_.absolute_tolerance;
        message[0] = converged ? 1 : 0;
        if (log::debug_enabled() && n >= 3) {
          // Where the subiterations disagree most: the interface node and its motion.
          Eigen::Index worst = 0;
          double largest = -1;
          for (Eigen::Index j = 0; j + 2 < n; j += 3) {
            const double r = (x.segment<3>(j) - trial.segment<3>(j)).norm();
            if (r > largest) {
              largest = r;
              worst = j / 3;
            }
          }
          const std::int32_t node = nodes_[static_cast<std::size_t>(worst)];
          const Eigen::Vector3d at = solid_.model->mesh.points.col(node);
          const Eigen::Vector3d force = solid_.model->nodal_force_field.segment<3>(3 * node);
          log::debug(
              "  coupling: residual RMS {:.3e} m, largest {:.3e} m at solid node {} ({:.4g}, "
              "{:.4g}, {:.4g}), displacement {:.3e} m, fluid force there ({:.3e}, {:.3e}, "
              "{:.3e}) N",
              rms, largest, node, at[0], at[1], at[2], x.segment<3>(3 * worst).norm(), force[0],
              force[1], force[2]);
        }
        stats.seconds_solid += seconds_since(t0);
        t0 = std::chrono::steady_clock::now();
        if (!converged && k + 1 < settings_.max_subiterations) {
          message.segment(4, n) = accelerator_.next(trial, x);
          message[3] = accelerator_.last().omega;
        }
      }
    }
    broadcast(message);
    stats.seconds_accelerator += seconds_since(t0);
    stats.subiterations = k + 1;
    if (message[1] != 0) {
      stats.solid_failed = true;
      return fail(
          fmt::format("the solid step from t = {:.6g} s (dt {:.3g} s) failed in "
                      "coupling subiteration {}{}",
                      start_time, dt, k + 1, root_ ? ": " + reason : ""));
    }
    stats.residuals.push_back(message[2]);
    if (root_)
      log::debug(
          "  coupling subiteration {}: residual {:.3e}, |F| {:.4e} N, solid {} it, "
          "omega {:.3g}; fluid: Poisson {} it, div {:.1e}, du/dt {:.2e}, {} enclosed cells",
          k + 1, message[2], stats.force.norm(), stats.solid_iterations, message[3],
          stats.fluid.poisson_iterations, stats.fluid.max_divergence, stats.fluid.max_change,
          stats.fluid.enclosed_cells);
    if (message[0] != 0) {
      stats.converged = true;
      break;
    }
    if (k + 1 == settings_.max_subiterations) break;
    stats.omegas.push_back(message[3]);
    trial = message.segment(4, n);
  }
  fluid_.set_keep_preconditioner(false);
  solid_.model->nodal_springs.clear();
  if (!stats.converged) {
    const std::string what = fmt::format(
        "the coupling did not converge in {} subiterations at t = {:.6g} s (dt {:.3g} s)",
        settings_.max_subiterations, fluid_.time(), dt);
    if (settings_.error_on_max_subiterations) return fail(what);
    if (root_) log::warn("{}; accepting the last subiteration", what);
  }
  // Accept the last subiteration: the solid's step (rank 0), broadcast kinematics.
  Eigen::VectorXd kin(3 * trial.size());
  if (root_) {
    solid_.integrator->accept();
    *solid_.state = trial_state;
    kin << gather(trial_state.u), gather(trial_state.v), gather(trial_state.a);
  }
  broadcast(kin);
  d_ = kin.segment(0, n);
  v_ = kin.segment(n, n);
  a_ = kin.segment(2 * n, n);
  accelerator_.end_step();
  stats.time = fluid_.time();
  if (root_ && log::debug_enabled())
    log::debug("  coupling: accepted interface max |d| {:.3e} m, |v| {:.3e} m/s, |a| {:.3e} m/s^2",
               d_.cwiseAbs().maxCoeff(), v_.cwiseAbs().maxCoeff(), a_.cwiseAbs().maxCoeff());
  return stats;
}

}  // namespace valvesim::fsi
