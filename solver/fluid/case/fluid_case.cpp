#include "solver/fluid/case/fluid_case.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <optional>

#include "common/config/describe.hpp"
#include "common/core/error.hpp"
#include "common/core/expression.hpp"
#include "common/core/log.hpp"
#include "common/core/progress.hpp"
#include "common/io/atomic_file.hpp"
#include "common/io/checksum.hpp"
#include "common/io/csv_writer.hpp"
#include "common/io/xdmf_writer.hpp"
#include "solver/fluid/boundary/profile_table.hpp"
#include "solver/fluid/boundary/waveform.hpp"
#include "solver/fluid/boundary/windkessel.hpp"

namespace valvesim::fluid {

namespace {

const char* kSides[] = {"xmin", "xmax", "ymin", "ymax", "zmin", "zmax"};

grid::Axis read_axis(const config::Node& a) {
  grid::AxisSpec s;
  const auto& r = a.real_vector("range");
  s.lo = r[0];
  s.hi = r[1];
  s.cells = static_cast<int>(a.integer("cells"));
  if (s.cells == 0) {
    if (!a.has("core")) {
      throw Error("neither `cells` nor a stretched core is given", a.where("cells"),
                  "give `cells: N` for a uniform grid, or `core: [lo, hi]` and `spacing: h`");
    }
    s.core_lo = a.real_vector("core")[0];
    s.core_hi = a.real_vector("core")[1];
    s.core_spacing = a.real("spacing");
    s.growth_ratio = a.real("growth");
    s.max_spacing = a.real("max_spacing");
  }
  return grid::make_axis(s, a.where());
}

// A formula of x, y, z, t (time-only when `time_only`).
Expression formula(const config::Node& n, const std::string& key, bool time_only = false) {
  Expression e(n.string(key), n.where(key));
  if (time_only && e.depends_on_position()) {
    throw Error("this formula may depend on t only", n.where(key),
                "remove x, y and z from the formula");
  }
  return e;
}

VectorField vector_formula(const config::Node& n, const char* a, const char* b, const char* c) {
  const Expression ex = formula(n, a), ey = formula(n, b), ez = formula(n, c);
  if (n.string(a) == "0" && n.string(b) == "0" && n.string(c) == "0") return {};
  return [ex, ey, ez](const Eigen::Vector3d& x, double t) {
    return Eigen::Vector3d(ex(x[0], x[1], x[2], t), ey(x[0], x[1], x[2], t),
                           ez(x[0], x[1], x[2], t));
  };
}

// Checkpoints: "<stem>.h5" (the fluid), companions "<stem>.<part>.h5" (the coupled state),
// the manifest "<stem>.checksums"; the one before is "<stem>.previous.*".
std::filesystem::path checkpoint_manifest(const std::filesystem::path& ckpt) {
  return ckpt.parent_path() / (ckpt.stem().string() + ".checksums");
}
std::filesystem::path previous_checkpoint(const std::filesystem::path& ckpt) {
  return ckpt.parent_path() / (ckpt.stem().string() + ".previous.h5");
}

// Keeps the current checkpoint as the previous one when its manifest verifies: removes the
// previous manifest, renames the files the current manifest lists, writes the previous
// manifest with the new names and removes the current one (a stop in between leaves no
// manifest that lists wrong files). A current checkpoint that does not verify (damaged, or
// the one a restart fell back from) is not kept: its manifest is removed and the new
// checkpoint overwrites its files, so the intact previous checkpoint stays.
void rotate_checkpoint(const std::filesystem::path& ckpt) {
  namespace fs = std::filesystem;
  const fs::path manifest = checkpoint_manifest(ckpt);
  std::error_code ec;
  if (!fs::exists(manifest, ec)) return;
  if (!io::verify_checksums(manifest).empty()) {
    fs::remove(manifest, ec);
    return;
  }
  const fs::path previous_manifest = checkpoint_manifest(previous_checkpoint(ckpt));
  fs::remove(previous_manifest, ec);
  const std::string from = ckpt.stem().string() + ".", to = ckpt.stem().string() + ".previous.";
  std::ifstream in(manifest);
  std::string line, text;
  while (std::getline(in, line)) {
    const auto at = line.rfind(' ');
    if (at == std::string::npos) continue;
    const std::string name = line.substr(at + 1);
    if (name.rfind(from, 0) != 0) continue;
    const std::string renamed = to + name.substr(from.size());
    fs::rename(ckpt.parent_path() / name, ckpt.parent_path() / renamed, ec);
    if (ec) {
      throw Error(
          "cannot keep the checkpoint file " + name + " as " + renamed + ": " + ec.message(),
          file_context(ckpt.parent_path() / name),
          "check the output folder's permissions and free space");
    }
    text += line.substr(0, at + 1) + renamed + "\n";
  }
  in.close();
  io::write_text_atomic(previous_manifest, text);
  fs::remove(manifest, ec);
}

// The checkpoint to restart from: `ckpt` when its manifest verifies; else the previous
// checkpoint when that one verifies (`ckpt` damaged, or without a manifest because the run
// stopped while writing it); `ckpt` unverified when neither has a manifest (written before
// checksums were added); else an error naming what is damaged.
std::filesystem::path verified_checkpoint(const std::filesystem::path& ckpt,
                                          const ErrorContext& where) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path manifest = checkpoint_manifest(ckpt);
  const fs::path previous = previous_checkpoint(ckpt);
  const fs::path previous_manifest = checkpoint_manifest(previous);
  const bool has_previous = fs::exists(previous_manifest, ec);
  std::string damage;
  if (fs::exists(manifest, ec)) {
    damage = io::verify_checksums(manifest);
    if (damage.empty()) {
      log::info("fluid: checkpoint {} verified ({})", ckpt.string(), manifest.filename().string());
      return ckpt;
    }
  } else if (!has_previous) {
    if (fs::exists(ckpt, ec)) {
      log::warn("fluid: {} has no checksum manifest ({}); restarting without verifying it",
                ckpt.string(), manifest.filename().string());
    }
    return ckpt;
  } else {
    damage = "no " + manifest.filename().string() + ": the run stopped while writing it";
  }
  if (has_previous && io::verify_checksums(previous_manifest).empty()) {
    log::warn("fluid: checkpoint {} is damaged ({}); continuing from the previous checkpoint {}",
              ckpt.string(), damage, previous.string());
    return previous;
  }
  throw Error(fmt::format("the checkpoint {} is damaged ({}) and there is no intact previous "
                          "checkpoint ({})",
                          ckpt.string(), damage, previous.filename().string()),
              where, "restart from another checkpoint, or run the case from the start");
}

// A step whose CFL number exceeds this is taken as a blow-up (docs/robustness.md).
constexpr double kBlowUpCfl = 10.0;

std::filesystem::path relative_to(const std::filesystem::path& case_file, const std::string& p) {
  const std::filesystem::path path(p);
  return path.is_absolute() ? path : case_file.parent_path() / path;
}

}  // namespace

struct FluidCase::Windkessel {
  int side = 0;
  Windkessel3 model;
  double flow = 0;  // outflow of the last step [m^3/s]
};

struct FluidCase::PressureFormula {
  int side = 0;
  Expression pressure;  // of t [Pa]
};

struct FluidCase::Outputs {
  std::unique_ptr<io::CsvWriter> probes, planes, steps, bodies;
  std::unique_ptr<io::XdmfSeriesWriter> xdmf;  // rank 0 only; fields are written by all ranks
};

FluidCase::FluidCase(const config::Node& fluid, const std::filesystem::path& case_file,
                     FluidRunOptions options)
    : node_(fluid), case_file_(case_file), options_(std::move(options)) {
  FluidModel m;
  const auto g = fluid.section("grid");
  m.axes = {read_axis(g.section("x")), read_axis(g.section("y")), read_axis(g.section("z"))};
  const auto f = fluid.section("fluid");
  m.density = f.real("density");
  m.viscosity = f.real("viscosity");
  const auto bs = fluid.section("boundaries");
  for (int s = 0; s < 6; ++s) {
    const auto b = bs.section(kSides[s]);
    const std::string& type = b.alternative();
    BoundaryCondition& bc = m.boundaries[s];
    const int d = s / 2;
    const bool periodic_type = type == "periodic";
    m.axes[d].periodic = m.axes[d].periodic || periodic_type;
    if (type == "wall") {
      bc.kind = BoundaryKind::kVelocity;
      bc.velocity = vector_formula(b, "u", "v", "w");
    } else if (type == "slip") {
      bc.kind = BoundaryKind::kSlip;
    } else if (type == "periodic") {
      bc.kind = BoundaryKind::kPeriodic;
    } else if (type == "pressure") {
      bc.kind = BoundaryKind::kPressure;
      Expression p = formula(b, "pressure", true);
      bc.pressure = p(0, 0, 0, 0);
      pressure_formulas_.push_back(std::make_unique<PressureFormula>(PressureFormula{s, p}));
    } else if (type == "windkessel") {
      bc.kind = BoundaryKind::kPressure;
      Windkessel3Parameters wp;
      wp.proximal_resistance = b.real("proximal_resistance");
      wp.compliance = b.real("compliance");
      wp.distal_resistance = b.real("distal_resistance");
      wp.venous_pressure = b.real("venous_pressure");
      wp.initial_capacitor_pressure = b.real("initial_pressure");
      auto wk = std::make_unique<Windkessel>(Windkessel{s, Windkessel3(wp, b.where()), 0.0});
      bc.pressure = wk->model.pressure(0.0);
      windkessels_.push_back(std::move(wk));
    } else if (type == "convective") {
      bc.kind = BoundaryKind::kConvective;
      bc.convective_velocity = b.real("velocity");
    } else if (type == "inlet") {
      bc.kind = BoundaryKind::kVelocity;
      const bool full = !b.string("u").empty() || !b.string("v").empty() || !b.string("w").empty();
      const int given = (b.string("flow_rate").empty() ? 0 : 1) +
                        (b.string("flow_rate_table").empty() ? 0 : 1) +
                        (b.string("mean_velocity").empty() ? 0 : 1) + (full ? 1 : 0);
      if (given != 1) {
        throw Error(
            "an inlet needs exactly one of flow_rate, flow_rate_table, mean_velocity "
            "or (u, v, w)",
            b.where(), "give one of them");
      }
      if (full) {
        for (const char* k : {"u", "v", "w"}) {
          if (b.string(k).empty()) {
            throw Error(fmt::format("the inlet velocity has no `{}`", k), b.where(k),
                        "give all three of u, v, w (\"0\" for none)");
          }
        }
        bc.velocity = vector_formula(b, "u", "v", "w");
        if (!bc.velocity)
          bc.velocity = [](const Eigen::Vector3d&, double) {
            return Eigen::Vector3d::Zero().eval();
          };
      } else {
        // The two in-plane directions, in x, y, z order.
        const int a0 = d == 0 ? 1 : 0, a1 = d == 2 ? 1 : 2;
        const grid::Axis ax0 = m.axes[a0], ax1 = m.axes[a1];
        const std::string& profile = b.string("profile");
        if (profile == "uniform") {
          bc.inlet_shape = [](const Eigen::Vector3d&) { return 1.0; };
        } else if (profile == "parabolic") {
          bc.inlet_shape = [a0, a1, ax0, ax1](const Eigen::Vector3d& x) {
            const double s0 = (x[a0] - ax0.lo()) / ax0.length();
            const double s1 = (x[a1] - ax1.lo()) / ax1.length();
            // Periodic in-plane directions stay uniform (a channel between two walls).
            const double f0 = ax0.periodic ? 1.0 : 4 * s0 * (1 - s0);
            const double f1 = ax1.periodic ? 1.0 : 4 * s1 * (1 - s1);
            return f0 * f1;
          };
        } else {
          if (b.string("table").empty()) {
            throw Error("profile: table needs a `table` file", b.where("table"),
                        "give the CSV with columns a, b, value");
          }
          const auto table = std::make_shared<ProfileTable>(
              ProfileTable::read(relative_to(case_file, b.string("table")), b.where("table")));
          bc.inlet_shape = [table, a0, a1](const Eigen::Vector3d& x) {
            return (*table)(x[a0], x[a1]);
          };
        }
        const double area = ax0.length() * ax1.length();
        if (!b.string("flow_rate").empty()) {
          const auto w = std::make_shared<Waveform>(
              Waveform::formula(b.string("flow_rate"), b.where("flow_rate")));
          bc.inlet_flow_rate = [w](double t) { return (*w)(t); };
        } else if (!b.string("flow_rate_table").empty()) {
          const auto w = std::make_shared<Waveform>(
              Waveform::table(relative_to(case_file, b.string("flow_rate_table")),
                              b.boolean("periodic_table"), b.where("flow_rate_table")));
          bc.inlet_flow_rate = [w](double t) { return (*w)(t); };
        } else {
          const auto w = std::make_shared<Waveform>(
              Waveform::formula(b.string("mean_velocity"), b.where("mean_velocity")));
          bc.inlet_flow_rate = [w, area](double t) { return (*w)(t)*area; };
        }
      }
    }
  }
  for (int d = 0; d < 3; ++d) {
    const bool lo = m.boundaries[2 * d].kind == BoundaryKind::kPeriodic;
    const bool hi = m.boundaries[2 * d + 1].kind == BoundaryKind::kPeriodic;
    if (lo != hi) {
      throw Error(fmt::format("only one face of direction {} is periodic", "xyz"[d]),
                  bs.where(kSides[2 * d + (lo ? 1 : 0)]), "make both faces periodic, or neither");
    }
    if (lo && m.axes[d].faces.size() < 3) {
      throw Error("a periodic direction needs at least 2 cells",
                  g.where(d == 0   ? "x"
                          : d == 1 ? "y"
                                   : "z"),
                  "give at least 2 cells");
    }
  }
  m.body_force = vector_formula(fluid.section("body_force"), "x", "y", "z");
  const auto init = fluid.section("initial");
  m.initial_velocity = vector_formula(init, "u", "v", "w");
  if (init.string("p") != "0") {
    const Expression p = formula(init, "p");
    m.initial_pressure = [p](const Eigen::Vector3d& x, double t) { return p(x[0], x[1], x[2], t); };
  }
  const auto sv = fluid.section("solver");
  const auto ps = sv.section("poisson");
  // auto: BoomerAMG with immersed bodies (PFMG does not converge on the cut-cell operator,
  // docs/verification.md), PFMG otherwise.
  const std::string pc = ps.string("preconditioner") != "auto" ? ps.string("preconditioner")
                         : fluid.list("bodies").empty()        ? "pfmg"
                                                               : "boomeramg";
  m.settings.poisson_pc = pc == "pfmg"        ? PoissonPreconditioner::kPfmg
                          : pc == "smg"       ? PoissonPreconditioner::kSmg
                          : pc == "boomeramg" ? PoissonPreconditioner::kBoomerAmg
                                              : PoissonPreconditioner::kGamg;
  m.settings.poisson = {ps.real("rtol"), ps.real("atol"),
                        static_cast<int>(ps.integer("max_iterations"))};
  const auto hs = sv.section("helmholtz");
  m.settings.helmholtz = {hs.real("rtol"), hs.real("atol"),
                          static_cast<int>(hs.integer("max_iterations"))};
  m.settings.petsc_options = sv.string("petsc_options");
  const auto out = fluid.section("output");
  output_folder_ = options_.output_folder.empty() ? relative_to(case_file, out.string("folder"))
                                                  : options_.output_folder;
  for (const auto& p : out.list("probes")) {
    const auto& x = p.real_vector("point");
    probes_.push_back({p.string("name"), Eigen::Vector3d(x[0], x[1], x[2]), {}, {}});
    for (int d = 0; d < 3; ++d) {
      if (x[d] < m.axes[d].lo() || x[d] > m.axes[d].hi()) {
        throw Error(fmt::format("probe point is outside the box along {}", "xyz"[d]),
                    p.where("point"), "give a point inside grid.x/y/z.range");
      }
    }
  }
  log::info(
      "fluid: grid {} x {} x {} = {} cells, spacing {:.3g}..{:.3g} m; rho {} kg/m^3, "
      "mu {} Pa s",
      m.axes[0].cells(), m.axes[1].cells(), m.axes[2].cells(),
      static_cast<long>(m.axes[0].cells()) * m.axes[1].cells() * m.axes[2].cells(),
      std::min({m.axes[0].min_width(), m.axes[1].min_width(), m.axes[2].min_width()}),
      std::max({m.axes[0].max_width(), m.axes[1].max_width(), m.axes[2].max_width()}), m.density,
      m.viscosity);
  log::info(
      "fluid: Poisson by CG + {} (rtol {:g}, atol {:g}, at most {} iterations); viscous "
      "solves by GMRES + Jacobi (rtol {:g})",
      pc, m.settings.poisson.rtol, m.settings.poisson.atol, m.settings.poisson.max_iterations,
      m.settings.helmholtz.rtol);
  bodies_ = std::make_unique<ImmersedBodies>(fluid.list("bodies"));
  {
    const std::string rec = sv.section("immersed").string("reconstruction");
    bodies_->set_reconstruction(rec == "least-squares" ? ib::Reconstruction::kLeastSquares
                                : rec == "quadratic"   ? ib::Reconstruction::kQuadratic
                                                       : ib::Reconstruction::kLinear);
  }
  bodies_->set_cut_cell(sv.section("immersed").string("mass_balance") == "cut-cell");
  bodies_->set_close_gaps(static_cast<int>(sv.section("immersed").integer("close_gaps")));
  bodies_->set_traction_wall_gradient(sv.section("immersed").boolean("traction_wall_gradient"));
  bodies_->configure(m);
  solver_ = std::make_unique<FluidSolver>(std::move(m), options_.comm);
}

FluidCase::~FluidCase() = default;

std::filesystem::path FluidCase::restart_path() const {
  const std::string restart = node_.string("restart_from");
  return restart.empty() ? std::filesystem::path() : relative_to(case_file_, restart);
}

void FluidCase::run(CoupledStep* coupled) {
  FluidSolver& s = *solver_;
  const auto time = node_.section("time");
  const auto out = node_.section("output");
  const bool root = s.rank() == 0;
  const bool files = options_.write_files;
  const double end_time = time.real("end_time");
  const double fixed_dt = time.real("time_step");
  const double cfl = time.real("cfl");
  const double max_dt = time.real("max_time_step") > 0 ? time.real("max_time_step")
                                                       : std::numeric_limits<double>::infinity();
  const double min_dt = time.real("min_time_step");
  const double growth = time.real("max_growth");
  // Optional viscous bound dt <= viscous_number * h_min^2 / nu (Crank-Nicolson needs none).
  double viscous_dt = std::numeric_limits<double>::infinity();
  if (time.real("viscous_number") > 0) {
    const auto& ax = s.model().axes;
    const double h = std::min({ax[0].min_width(), ax[1].min_width(), ax[2].min_width()});
    viscous_dt = time.real("viscous_number") * h * h * s.model().density / s.model().viscosity;
  }
  const double steady_tol = time.real("steady_tolerance");
  const double uref = time.real("reference_velocity");
  const long max_steps = time.integer("max_steps");
  const double interval = out.real("interval");
  const double ckpt_interval = out.real("checkpoint_interval");
  const long log_interval = out.integer("log_interval");

  const std::string restart = node_.string("restart_from");
  std::filesystem::path restarted_from;  // the checkpoint this run continues from, if any
  if (restart.empty()) {
    bodies_->attach(s, 0.0);
    s.initialize(0.0);
  } else {
    // Rank 0 checks the checkpoint and every rank takes its choice (0: as given, 1: the
    // previous one, 2: neither is intact), so that all open the same files together.
    std::filesystem::path path = relative_to(case_file_, restart);
    std::optional<Error> damaged;
    double choice = 0;
    if (root) {
      try {
        choice = verified_checkpoint(path, node_.where("restart_from")) == path ? 0 : 1;
      } catch (const Error& e) {
        damaged = e;
        choice = 2;
      }
    }
    s.broadcast_from_root(&choice, 1);
    if (choice == 2) {
      if (damaged) throw *damaged;
      throw Error("rank 0 found the checkpoint damaged", node_.where("restart_from"),
                  "see rank 0's message");
    }
    if (choice == 1) path = previous_checkpoint(path);
    restarted_from = path;
    std::vector<std::string> keys;
    for (const auto& wk : windkessels_) {
      keys.push_back(std::string("windkessel_pc_") + kSides[wk->side]);
      keys.push_back(std::string("windkessel_flow_") + kSides[wk->side]);
    }
    const auto extras = s.read_checkpoint(path, keys, {"previous_time_step"});
    for (std::size_t i = 0; i < windkessels_.size(); ++i) {
      windkessels_[i]->model.restore_state({extras[2 * i]});
      windkessels_[i]->flow = extras[2 * i + 1];
    }
    // The adaptive step grows from the last one taken, as in the uninterrupted run.
    if (std::isfinite(extras[keys.size()])) previous_dt_ = extras[keys.size()];
    log::info("fluid: continuing from {} at t = {:.6g} s (step {})", path.string(), s.time(),
              s.step_count());
    if (coupled) coupled->restore(path, *bodies_);
    bodies_->attach(s, s.time());
  }
  if (coupled) coupled->attached(s, *bodies_, !restart.empty());
  for (auto& wk : windkessels_) {
    if (restart.empty()) wk->flow = s.outflow(Side(wk->side));
    s.boundary(Side(wk->side)).pressure = wk->model.pressure(wk->flow);
  }

  outputs_ = std::make_unique<Outputs>();
  std::vector<Eigen::Vector3d> points;
  for (const auto& p : probes_) points.push_back(p.point);
  const auto planes = out.list("planes");
  if (files) {
    io::create_folder(output_folder_);  // every rank: a failure stops them all
    if (root) {
      io::write_text_atomic(output_folder_ / "resolved.yaml", config::resolved_yaml(node_));
      std::vector<std::string> cols = {"step",
                                       "t [s]",
                                       "dt [s]",
                                       "cfl",
                                       "poisson_iterations",
                                       "poisson_residual",
                                       "helmholtz_iterations_u",
                                       "helmholtz_iterations_v",
                                       "helmholtz_iterations_w",
                                       "max_divergence",
                                       "max_du_dt [m/s^2]"};
      // A restart into the folder of the run it continues keeps that run's rows up to the
      // checkpoint, so the tables stay whole (as the XDMF series does).
      auto table = [&](const char* name, const std::vector<std::string>& columns,
                       std::size_t time_column) {
        const std::filesystem::path path = output_folder_ / name;
        const auto old = restart.empty() ? std::vector<std::vector<double>>{}
                                         : io::rows_until(path, columns, time_column, s.time());
        auto w = std::make_unique<io::CsvWriter>(path, columns);
        for (const auto& row : old) w->row(row);
        return w;
      };
      outputs_->steps = table("steps.csv", cols, 1);
      if (!bodies_->empty()) {
        std::vector<std::string> bc = {"t [s]"};
        for (const auto& b : node_.list("bodies"))
          if (b.section("output").boolean("loads")) {
            for (const char* q : {"Fx [N]", "Fy [N]", "Fz [N]", "Mx [N m]", "My [N m]", "Mz [N m]"})
              bc.push_back(b.string("name") + " " + q);
            if (b.section("output").has("control_volume"))
              for (const char* q : {"cv Fx [N]", "cv Fy [N]", "cv Fz [N]"})
                bc.push_back(b.string("name") + " " + q);
          }
        outputs_->bodies = table("bodies.csv", bc, 0);
      }
      if (!probes_.empty()) {
        std::vector<std::string> pc = {"t [s]"};
        for (const auto& p : probes_)
          for (const char* q : {"u [m/s]", "v [m/s]", "w [m/s]", "p [Pa]"})
            pc.push_back(p.name + " " + q);
        outputs_->probes = table("probes.csv", pc, 0);
      }
      if (!planes.empty()) {
        std::vector<std::string> pc = {"t [s]"};
        for (const auto& p : planes)
          for (const char* q : {"u [m/s]", "v [m/s]", "w [m/s]", "p [Pa]"})
            pc.push_back(p.string("name") + " mean " + q);
        outputs_->planes = table("planes.csv", pc, 0);
      }
    }
    if (out.boolean("fields") && root) {
      outputs_->xdmf = std::make_unique<io::XdmfSeriesWriter>(
          restart.empty() ? io::XdmfSeriesWriter(output_folder_ / "fluid.xdmf")
                          : io::XdmfSeriesWriter::resume(output_folder_ / "fluid.xdmf", s.time()));
    }
  }
  auto record = [&]() {
    const auto values = points.empty() ? std::vector<Eigen::Vector4d>{} : s.sample(points);
    for (std::size_t i = 0; i < probes_.size(); ++i) {
      probes_[i].time.push_back(s.time());
      probes_[i].value.push_back(values[i]);
    }
    std::vector<Eigen::Vector4d> pav;
    for (const auto& p : planes) {
      const int axis = p.string("axis")[0] - 'x';
      pav.push_back(s.plane_average(axis, p.real("position")));
    }
    if (!bodies_->empty()) {
      loads_ = bodies_->loads(s);
      load_times_.push_back(s.time());
      load_history_.push_back(loads_);
    }
    if (!files || !root) return;
    if (outputs_->bodies) {
      std::vector<double> row = {s.time()};
      for (const auto& l : loads_) {
        row.insert(row.end(), l.force.data(), l.force.data() + 3);
        row.insert(row.end(), l.moment.data(), l.moment.data() + 3);
        if (l.has_control_volume)
          row.insert(row.end(), l.control_volume_force.data(), l.control_volume_force.data() + 3);
      }
      outputs_->bodies->row(row);
    }
    if (outputs_->probes) {
      std::vector<double> row = {s.time()};
      for (const auto& v : values) row.insert(row.end(), v.data(), v.data() + 4);
      outputs_->probes->row(row);
    }
    if (outputs_->planes) {
      std::vector<double> row = {s.time()};
      for (const auto& v : pav) row.insert(row.end(), v.data(), v.data() + 4);
      outputs_->planes->row(row);
    }
  };
  double last_field_time = -1;
  auto write_fields = [&]() {
    if (!files || !out.boolean("fields")) return;
    last_field_time = s.time();
    // Named by step number, so a restarted run continues the same series.
    const std::string name = fmt::format("fields_{:06d}.h5", s.step_count());
    std::vector<std::pair<std::string, std::vector<double>>> extra;
    if (!bodies_->empty()) {
      extra.emplace_back("level_set", bodies_->level_set(s));
      bodies_->write_surfaces(s, output_folder_, s.step_count(), !restart.empty());
    }
    s.write_fields(output_folder_ / name, extra);
    if (coupled) coupled->write_fields();
    if (root) {
      io::XdmfStep st;
      st.time = s.time();
      st.h5_file = name;
      st.node_coordinates = {"/grid/x", "/grid/y", "/grid/z"};
      st.cells = {s.model().axes[0].cells(), s.model().axes[1].cells(), s.model().axes[2].cells()};
      using C = io::XdmfAttribute::Center;
      st.attributes = {{"velocity", C::kCell, 3, "/fields/velocity"},
                       {"pressure", C::kCell, 1, "/fields/pressure"},
                       {"vorticity", C::kCell, 3, "/fields/vorticity"},
                       {"q_criterion", C::kCell, 1, "/fields/q_criterion"}};
      if (!bodies_->empty())
        st.attributes.push_back({"level_set", C::kCell, 1, "/fields/level_set"});
      outputs_->xdmf->add_step(st);
    }
  };
  double last_checkpoint_time = -1;
  bool warned_cfl = false;
  // Appended to the fix of an error that stops the run.
  auto resume_hint = [&]() {
    return last_checkpoint_time >= 0
               ? fmt::format(
                     "; the last checkpoint, {} (t = {:.6g} s), is intact: continue "
                     "from it with restart_from after the change",
                     (output_folder_ / "checkpoint.h5").string(), last_checkpoint_time)
           : !restarted_from.empty()
               ? fmt::format(
                     "; the checkpoint this run started from, {}, is intact: "
                     "continue from it with restart_from after the change",
                     restarted_from.string())
               : std::string("; this run wrote no checkpoint yet (output.checkpoint_interval)");
  };
  auto write_checkpoint = [&]() {
    if (!files || s.time() == last_checkpoint_time) return;  // this state is saved already
    last_checkpoint_time = s.time();
    std::vector<std::pair<std::string, double>> extras;
    extras.emplace_back("previous_time_step", previous_dt_);
    for (const auto& wk : windkessels_) {
      extras.emplace_back(std::string("windkessel_pc_") + kSides[wk->side],
                          wk->model.save_state()[0]);
      extras.emplace_back(std::string("windkessel_flow_") + kSides[wk->side], wk->flow);
    }
    const auto ckpt = output_folder_ / "checkpoint.h5";
    // Rank 0's file work may fail (a full disk): every rank learns it and stops, instead of
    // the others waiting in the next collective.
    auto agree = [&](const std::function<void()>& work) {
      std::optional<Error> failure;
      try {
        work();
      } catch (const Error& e) {
        failure = e;
      }
      double failed = failure ? 1 : 0;
      s.sum_over_ranks(&failed, 1);
      if (failed > 0) {
        if (failure) throw *failure;
        throw Error("another rank could not write the checkpoint", file_context(ckpt),
                    "see that rank's message");
      }
    };
    agree([&] {
      if (root) rotate_checkpoint(ckpt);  // before the collective write below begins
    });
    s.write_checkpoint(ckpt, extras);
    std::vector<std::filesystem::path> written = {ckpt};
    agree([&] {
      if (coupled) {
        for (const auto& f : coupled->write_checkpoint(ckpt)) written.push_back(f);
      }
      // The manifest last: a checkpoint without one is incomplete.
      if (root) io::write_checksums(checkpoint_manifest(ckpt), written);
    });
  };
  if (restart.empty()) {
    record();
    if (interval > 0) write_fields();
  }
  double next_output = interval > 0 ? (std::floor(s.time() / interval + 1e-9) + 1) * interval
                                    : std::numeric_limits<double>::infinity();
  double next_ckpt = ckpt_interval > 0
                         ? (std::floor(s.time() / ckpt_interval + 1e-9) + 1) * ckpt_interval
                         : std::numeric_limits<double>::infinity();
  double& dt_prev = previous_dt_;  // 0 at the start; restored on restart
  const auto wall0 = std::chrono::steady_clock::now();
  const long step0 = s.step_count();
  const double time0 = s.time();
  while (s.time() < end_time * (1 - 1e-12)) {
    if (max_steps > 0 && s.step_count() - step0 >= max_steps) break;
    double dt = fixed_dt;
    if (dt <= 0) {
      dt = std::min({max_dt, viscous_dt, s.cfl_time_step(cfl)});
      if (dt_prev > 0) dt = std::min(dt, growth * dt_prev);
      if (!std::isfinite(dt)) {
        dt = time.real("initial_time_step") > 0 ? time.real("initial_time_step") : max_dt;
        if (!std::isfinite(dt)) {
          throw Error("the fluid is at rest and no first time step is given",
                      time.where("initial_time_step"),
                      "give time.initial_time_step or time.max_time_step, or a fixed time_step");
        }
      }
      if (dt < min_dt) {
        throw Error(fmt::format("the adaptive time step {:.3e} s fell below min_time_step at t = "
                                "{:.6g} s",
                                dt, s.time()),
                    time.where("min_time_step"),
                    "the flow is accelerating beyond what the grid resolves: refine the grid, "
                    "check the inflow, or lower min_time_step");
      }
      // Land on output times and on the end time.
      const double target = std::min({end_time, next_output, next_ckpt});
      if (s.time() + dt > target * (1 - 1e-12))
        dt = target - s.time();
      else if (s.time() + 1.5 * dt > target)
        dt = 0.5 * (target - s.time());
    } else if (s.time() + dt > end_time * (1 + 1e-12)) {
      dt = end_time - s.time();
    }
    for (auto& wk : windkessels_)
      s.boundary(Side(wk->side)).pressure = wk->model.pressure(wk->flow);
    for (auto& pf : pressure_formulas_)
      s.boundary(Side(pf->side)).pressure = pf->pressure(0, 0, 0, s.time() + dt);
    bodies_->advance(s, s.time() + dt);
    try {
      last_ = coupled ? coupled->step(dt) : s.step(dt);
    } catch (const Error& e) {
      // The step failed (non-finite flow, the coupling or the solid gave up): say where the
      // run can continue from. The failed step wrote nothing.
      throw Error(e.problem(), e.where(),
                  e.fix().empty() ? resume_hint().substr(2) : e.fix() + resume_hint());
    }
    // A CFL number far beyond AB2's stability limit (~0.5-0.7) is a blow-up under way: stop
    // before the flow turns non-finite, while the last checkpoint is the last good state.
    if (last_.cfl > kBlowUpCfl) {
      throw Error(fmt::format("the flow is blowing up: CFL {:.3g} at step {} (t = {:.6g} s); "
                              "Adams-Bashforth convection is stable to CFL ~0.5-0.7",
                              last_.cfl, s.step_count(), s.time()),
                  fixed_dt > 0 ? time.where("time_step") : time.where("cfl"),
                  (fixed_dt > 0 ? std::string("lower time.time_step or let time.cfl set the step")
                                : std::string("lower time.cfl or time.max_time_step")) +
                      ", refine the grid where the flow is fast, or check the inflow" +
                      resume_hint());
    }
    if (last_.cfl > 1 && !warned_cfl && root) {
      warned_cfl = true;
      log::warn(
          "fluid: CFL {:.3g} at step {} (t = {:.6g} s) is above 1; Adams-Bashforth "
          "convection is stable to ~0.5-0.7: expect the flow to blow up unless the step "
          "is lowered",
          last_.cfl, s.step_count(), s.time());
    }
    dt_prev = dt;
    for (auto& wk : windkessels_) {
      const double q = s.outflow(Side(wk->side));
      wk->model.advance(wk->flow, q, dt);
      wk->flow = q;
    }
    record();
    if (files && root) {
      outputs_->steps->row({static_cast<double>(s.step_count()), s.time(), dt, last_.cfl,
                            static_cast<double>(last_.poisson_iterations), last_.poisson_residual,
                            static_cast<double>(last_.helmholtz_iterations[0]),
                            static_cast<double>(last_.helmholtz_iterations[1]),
                            static_cast<double>(last_.helmholtz_iterations[2]),
                            last_.max_divergence, last_.max_change});
    }
    const bool last_step = s.time() >= end_time * (1 - 1e-12);
    // Wall seconds left at the rate so far (the log line and the terminal's status line).
    const auto eta_seconds = [&] {
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
      const double rate = s.time() > time0 ? wall / (s.time() - time0) : 0;
      return std::max(0.0, (end_time - s.time()) * rate);
    };
    if ((s.step_count() - step0) % log_interval == 0 || last_step) {
      log::info(
          "fluid: step {} t = {:.6g} s dt = {:.3e} CFL {:.3f} | Poisson {} it ({:.1e}) | "
          "Helmholtz {}/{}/{} it | div {:.1e} | du/dt {:.2e}{}{} | ETA {:.0f} s",
          s.step_count(), s.time(), dt, last_.cfl, last_.poisson_iterations, last_.poisson_residual,
          last_.helmholtz_iterations[0], last_.helmholtz_iterations[1],
          last_.helmholtz_iterations[2], last_.max_divergence, last_.max_change,
          last_.enclosed_cells > 0 ? fmt::format(" | {} enclosed cells", last_.enclosed_cells)
                                   : std::string(),
          coupled ? " | " + coupled->progress() : std::string(), eta_seconds());
    }
    if (root && log::progress_enabled()) {
      // The status line of a terminal, every step (docs/run.md).
      const long eta = std::lround(eta_seconds());
      const std::string& stage = log::progress_stage();
      log::progress(fmt::format(
          "{}{}t = {:.4g} / {:.4g} ms ({:.0f} %) | step {} | dt {:.2e} s | ETA {}:{:02d}:{:02d}{}",
          stage, stage.empty() ? "" : " | ", s.time() * 1e3, end_time * 1e3,
          100 * s.time() / end_time, s.step_count(), dt, eta / 3600, (eta / 60) % 60, eta % 60,
          coupled ? " | " + coupled->progress() : std::string()));
    }
    if (s.time() >= next_output * (1 - 1e-12)) {
      write_fields();
      next_output += interval;
    }
    if (s.time() >= next_ckpt * (1 - 1e-12)) {
      write_checkpoint();
      next_ckpt += ckpt_interval;
    }
    if (steady_tol > 0 && last_.max_change / uref < steady_tol) {
      steady_ = true;
      log::info("fluid: steady state at t = {:.6g} s (max |du/dt| / U = {:.2e} < {:.2e})", s.time(),
                last_.max_change / uref, steady_tol);
      break;
    }
  }
  log::progress_done();
  if (last_field_time != s.time()) write_fields();
  write_checkpoint();
  if (coupled) coupled->finish();
  if (files && root) {
    outputs_->steps->close();
    if (outputs_->probes) outputs_->probes->close();
    if (outputs_->planes) outputs_->planes->close();
    if (outputs_->bodies) outputs_->bodies->close();
  }
}

}  // namespace valvesim::fluid
