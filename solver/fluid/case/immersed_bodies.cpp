#include "solver/fluid/case/immersed_bodies.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <optional>

#include "common/core/error.hpp"
#include "common/core/expression.hpp"
#include "common/core/log.hpp"
#include "common/io/pvd_writer.hpp"
#include "common/mesh/surface_mesh.hpp"
#include "solver/fluid/flow_view.hpp"
#include "solver/ib/immersed_boundary.hpp"
#include "solver/ib/traction.hpp"

namespace valvesim::fluid {

namespace {

using config::Range;
using config::Schema;

Eigen::Vector3d vec3(const config::Node& n, const std::string& key) {
  const auto& v = n.real_vector(key);
  return {v[0], v[1], v[2]};
}

Expression time_formula(const config::Node& n, const std::string& key) {
  Expression e(n.string(key), n.where(key));
  if (e.depends_on_position()) {
    throw Error("this formula may depend on t only", n.where(key),
                "remove x, y and z from the formula");
  }
  return e;
}

mesh::SurfaceMesh read_shape(const config::Node& s) {
  const std::string& type = s.alternative();
  if (type == "solid") return {};  // given by the coupling (ImmersedBodies::set_surface)
  if (type == "file") {
    return mesh::read_surface(s.input_file("path").string());
  }
  if (type == "sphere") {
    return mesh::make_sphere_surface(vec3(s, "center"), s.real("radius"),
                                     static_cast<int>(s.integer("subdivisions")));
  }
  if (type == "cylinder" || type == "tube") {
    return mesh::make_cylinder_surface(vec3(s, "base"), vec3(s, "axis"), s.real("radius"),
                                       s.real("length"), static_cast<int>(s.integer("segments")),
                                       static_cast<int>(s.integer("rings")), type == "cylinder");
  }
  return mesh::make_plate_surface(vec3(s, "origin"), vec3(s, "edge_u"), vec3(s, "edge_v"),
                                  static_cast<int>(s.integer("nu")),
                                  static_cast<int>(s.integer("nv")));
}

}  // namespace

config::Schema body_schema() {
  Schema file, sphere, cylinder, plate, solid;
  file.string("path", config::required,
              "surface file (.stl, .vtp, .vtu or .msh), relative to the case file");
  sphere.real_vector("center", std::vector<double>{0, 0, 0}, 3, "m", "centre")
      .real("radius", config::required, "m", "radius", Range::positive())
      .integer("subdivisions", 4, "icosphere refinement (20 * 4^s triangles)", {0, 9});
  cylinder.real_vector("base", std::vector<double>{0, 0, 0}, 3, "m", "centre of the first end")
      .real_vector("axis", std::vector<double>{0, 0, 1}, 3, "", "direction of the axis")
      .real("radius", config::required, "m", "radius", Range::positive())
      .real("length", config::required, "m", "length along the axis", Range::positive())
      .integer("segments", 128, "segments around", {3, 1000000})
      .integer("rings", 1, "segments along", {1, 1000000});
  plate.real_vector("origin", config::required, 3, "m", "first corner")
      .real_vector("edge_u", config::required, 3, "m", "first edge (vector)")
      .real_vector("edge_v", config::required, 3, "m", "second edge (vector)")
      .integer("nu", 16, "divisions along edge_u", {1, 1000000})
      .integer("nv", 16, "divisions along edge_v", {1, 1000000});
  Schema surface;
  surface.one_of("type",
                 "where the surface comes from (solid: the wetted surface of the solid section "
                 "in a fluid-structure case, moved by the coupling; see coupling.interface)",
                 {{"file", file},
                  {"sphere", sphere},
                  {"cylinder", cylinder},
                  {"tube", cylinder},
                  {"plate", plate},
                  {"solid", solid}});
  Schema fixed, rigid, deforming, state;
  fixed
      .string("u", "0",
              "x velocity of the surface in place [m/s], formula of x, y, z, t: a surface "
              "sliding along itself, e.g. a cylinder turning about its own axis")
      .string("v", "0", "y velocity of the surface in place [m/s]")
      .string("w", "0", "z velocity of the surface in place [m/s]");
  rigid
      .real_vector("center", std::vector<double>{0, 0, 0}, 3, "m",
                   "point the rotation turns about (moves with the translation)")
      .string("x", "0", "translation along x [m], formula of t")
      .string("y", "0", "translation along y [m], formula of t")
      .string("z", "0", "translation along z [m], formula of t")
      .real_vector("axis", std::vector<double>{0, 0, 1}, 3, "", "rotation axis")
      .string("angle", "0", "rotation angle about the axis [rad], formula of t");
  state.real("time", config::required, "s", "time of this state")
      .string("path", config::required,
              "surface file with the same vertices and triangles as the body, relative to the "
              "case file");
  deforming.list("states", state, "surfaces at increasing times (linear in between)",
                 config::required);
  Schema motion;
  motion.one_of("type", "how the body moves",
                {{"fixed", fixed}, {"rigid", rigid}, {"deforming", deforming}});
  Schema output;
  output.boolean("surfaces", true, "write the surface with its traction fields (.vtp series)")
      .boolean("loads", true,
               "compute the force and moment every step (bodies.csv; false saves the traction "
               "fits, e.g. for a vessel wall of many triangles)")
      .real_vector("moment_center", std::vector<double>{0, 0, 0}, 3, "m",
                   "point the moment is taken about")
      .real_vector("control_volume", config::optional, 6, "m",
                   "box [xmin, xmax, ymin, ymax, zmin, zmax] holding this body and no other: "
                   "the force is also computed from the momentum balance over the cells whose "
                   "centres lie inside it (bodies.csv columns 'NAME cv Fx [N]' ...), an "
                   "independent check of the traction force");
  Schema b;
  b.string("name", config::required, "body name (files and CSV columns)")
      .string("kind", "solid",
              "solid: a closed body, fluid outside; lumen: a vessel wall, fluid inside (may be "
              "cut by the box faces); thin: an open surface such as a leaflet, fluid on both "
              "sides",
              {"solid", "lumen", "thin"})
      .real("thickness", 0.0, "m",
            "thin: numerical thickness (0: two cells; give at least two cells)",
            Range::non_negative())
      .section("surface", surface, "the surface", config::required)
      .section("motion", motion, "motion (left out: fixed)", config::optional)
      .section("output", output, "what is written for this body");
  return b;
}

struct ImmersedBodies::Impl {
  struct Entry {
    std::string name;
    ib::SurfaceKind kind = ib::SurfaceKind::kSolid;
    double thickness = 0;
    mesh::SurfaceMesh reference;   // at t = 0 (rigid) / first state (deforming)
    std::string motion = "fixed";  // fixed | rigid | deforming | coupled
    ErrorContext where;            // of the body's surface section
    // coupled: the current vertex velocities and accelerations (set_surface)
    Eigen::Matrix3Xd coupled_velocity, coupled_acceleration;
    // rigid
    Eigen::Vector3d center = Eigen::Vector3d::Zero(), axis = Eigen::Vector3d::UnitZ();
    std::vector<Expression> translation;
    std::vector<Expression> angle;  // 0 or 1 entries
    // fixed with a sliding surface velocity (empty: at rest)
    std::vector<Expression> sliding;
    // deforming
    std::vector<double> times;
    std::vector<Eigen::Matrix3Xd> states;
    bool write_surface = true;
    bool loads = true;
    Eigen::Vector3d moment_center = Eigen::Vector3d::Zero();
    std::vector<double> control_volume;  // [xmin, xmax, ymin, ymax, zmin, zmax] or empty
    std::unique_ptr<io::PvdWriter> pvd;
  };
  std::vector<Entry> entries;
  std::unique_ptr<ib::ImmersedBoundary> ib;
  // The flow at the previous loads() with a control volume (its d/dt term).
  std::optional<FluidSolver::LocalFields> cv_old;
  ib::Reconstruction reconstruction = ib::Reconstruction::kLeastSquares;
  bool cut_cell = true;
  int close_gaps = 0;
  bool wall_gradient = true;
  double cv_old_time = 0;
  Eigen::Vector2d timing = Eigen::Vector2d::Zero();

  Eigen::Vector3d displacement(const Entry& e, double t) const {
    return {e.translation[0](0, 0, 0, t), e.translation[1](0, 0, 0, t),
            e.translation[2](0, 0, 0, t)};
  }
  double angle(const Entry& e, double t) const { return e.angle[0](0, 0, 0, t); }

  /// Vertices and vertex velocities of entry e at time t.
  std::pair<Eigen::Matrix3Xd, Eigen::Matrix3Xd> placement(const Entry& e, double t) const {
    if (e.motion == "rigid") {
      const Eigen::Matrix3d rot = Eigen::AngleAxisd(angle(e, t), e.axis).toRotationMatrix();
      const Eigen::Vector3d d = displacement(e, t);
      Eigen::Matrix3Xd x =
          (rot * (e.reference.points.colwise() - e.center)).colwise() + (e.center + d);
      Eigen::Matrix3Xd v(3, x.cols());
      const auto field = rigid_field(e, t);
      for (Eigen::Index k = 0; k < x.cols(); ++k) v.col(k) = field(x.col(k));
      return {x, v};
    }
    if (e.motion == "deforming") {
      const auto& ts = e.times;
      if (t <= ts.front()) return {e.states.front(), Eigen::Matrix3Xd::Zero(3, e.states[0].cols())};
      if (t >= ts.back()) return {e.states.back(), Eigen::Matrix3Xd::Zero(3, e.states[0].cols())};
      const auto k =
          static_cast<std::size_t>(std::upper_bound(ts.begin(), ts.end(), t) - ts.begin()) - 1;
      const double w = (t - ts[k]) / (ts[k + 1] - ts[k]);
      return {(1 - w) * e.states[k] + w * e.states[k + 1],
              (e.states[k + 1] - e.states[k]) / (ts[k + 1] - ts[k])};
    }
    if (e.motion == "coupled") return {e.reference.points, e.coupled_velocity};
    return {e.reference.points, {}};
  }

  /// Tractions on the bodies with wanted(k) (the others left empty), collective.
  std::vector<ib::SurfaceTractions> tractions(
      const FluidSolver& solver, const std::function<bool(std::size_t)>& wanted) const {
    const auto fields = solver.local_fields();
    const auto layout = solver.layout();
    const ib::FlowView view = flow_view(solver, fields, layout);
    std::vector<ib::SurfaceTractions> out(entries.size());
    for (std::size_t k = 0; k < entries.size(); ++k) {
      if (!wanted(k)) continue;
      ib::TractionOptions o;
      o.wall_pressure_gradient = wall_gradient;
      o.moment_center = entries[k].moment_center;
      out[k] = ib::compute_tractions(view, ib->bodies()[k], ib->half_thickness(k), o);
    }
    return out;
  }

  /// The velocity field a body's surface has at time t (empty: use vertex velocities).
  std::function<Eigen::Vector3d(const Eigen::Vector3d&)> surface_field(const Entry& e,
                                                                       double t) const {
    if (e.motion == "rigid") return rigid_field(e, t);
    if (!e.sliding.empty()) {
      const auto u = e.sliding;
      return [u, t](const Eigen::Vector3d& x) -> Eigen::Vector3d {
        return {u[0](x[0], x[1], x[2], t), u[1](x[0], x[1], x[2], t), u[2](x[0], x[1], x[2], t)};
      };
    }
    return {};
  }

  /// The acceleration of the surface's material points at time t (empty: none): the rate
  /// of the surface velocity following a point, [u(x + u d, t + d) - u(x - u d, t - d)] / 2d
  /// (for a rigid motion dV/dt + alpha x r + omega x (omega x r); for a sliding surface the
  /// centripetal part of its motion along a curved surface).
  std::function<Eigen::Vector3d(const Eigen::Vector3d&)> acceleration_field(const Entry& e,
                                                                            double t) const {
    auto now = surface_field(e, t);
    if (!now) return {};
    const double d = 1e-4 * std::max(1.0, std::abs(t));
    auto before = surface_field(e, t - d), after = surface_field(e, t + d);
    return [now, before, after, d](const Eigen::Vector3d& x) -> Eigen::Vector3d {
      const Eigen::Vector3d u = now(x);
      return (after(x + d * u) - before(x - d * u)) / (2 * d);
    };
  }

  /// The rigid-motion velocity field at time t: V + omega x (x - c(t)), rates by central
  /// differences of the formulas.
  std::function<Eigen::Vector3d(const Eigen::Vector3d&)> rigid_field(const Entry& e,
                                                                     double t) const {
    const double h = 1e-6 * std::max(1.0, std::abs(t));
    const Eigen::Vector3d vel = (displacement(e, t + h) - displacement(e, t - h)) / (2 * h);
    const Eigen::Vector3d omega = (angle(e, t + h) - angle(e, t - h)) / (2 * h) * e.axis;
    const Eigen::Vector3d c = e.center + displacement(e, t);
    return [vel, omega, c](const Eigen::Vector3d& x) -> Eigen::Vector3d {
      return vel + omega.cross(x - c);
    };
  }
};

ImmersedBodies::ImmersedBodies(const std::vector<config::Node>& bodies)
    : impl_(std::make_unique<Impl>()) {
  std::map<std::string, int> names;
  for (const auto& b : bodies) {
    Impl::Entry e;
    e.name = b.string("name");
    if (names[e.name]++ > 0) {
      throw Error(fmt::format("two bodies are named '{}'", e.name), b.where("name"),
                  "give each body its own name");
    }
    const std::string& kind = b.string("kind");
    e.kind = kind == "solid"   ? ib::SurfaceKind::kSolid
             : kind == "lumen" ? ib::SurfaceKind::kLumen
                               : ib::SurfaceKind::kThin;
    e.thickness = b.real("thickness");
    if (e.kind != ib::SurfaceKind::kThin && e.thickness > 0) {
      throw Error("only thin bodies have a thickness", b.where("thickness"),
                  "remove `thickness`, or make the body `kind: thin`");
    }
    const auto s = b.section("surface");
    e.reference = read_shape(s);
    e.where = b.where("surface");
    if (s.alternative() == "solid") {
      if (b.has("motion")) {
        throw Error(fmt::format("body '{}' takes its surface from the solid and cannot have a "
                                "motion",
                                e.name),
                    b.where("motion"), "remove `motion:`; the coupling moves this body");
      }
      e.motion = "coupled";
    }
    // A solid body's surface is closed (oriented outward here), or open with its edges
    // outside the box: a wall that divides the box, fluid on the side its normals point
    // to (checked against the grid in attach()).
    if (e.kind == ib::SurfaceKind::kSolid && e.motion != "coupled" && mesh::is_closed(e.reference))
      mesh::orient_outward(e.reference);
    if (e.motion != "coupled")
      e.motion = b.has("motion") ? b.section("motion").alternative() : "fixed";
    if (e.motion == "fixed" && b.has("motion")) {
      const auto m = b.section("motion");
      if (m.string("u") != "0" || m.string("v") != "0" || m.string("w") != "0") {
        for (const char* k : {"u", "v", "w"}) e.sliding.emplace_back(m.string(k), m.where(k));
      }
    }
    if (e.motion == "rigid") {
      const auto m = b.section("motion");
      e.center = vec3(m, "center");
      e.axis = vec3(m, "axis");
      if (!(e.axis.norm() > 0)) {
        throw Error("the rotation axis is zero", m.where("axis"), "give a non-zero axis");
      }
      e.axis.normalize();
      for (const char* k : {"x", "y", "z"}) e.translation.push_back(time_formula(m, k));
      e.angle.push_back(time_formula(m, "angle"));
    } else if (e.motion == "deforming") {
      const auto m = b.section("motion");
      for (const auto& st : m.list("states")) {
        const double t = st.real("time");
        if (!e.times.empty() && !(t > e.times.back())) {
          throw Error("the state times must increase", st.where("time"),
                      "list the states in increasing time");
        }
        const auto surf = mesh::read_surface(st.input_file("path").string());
        if (surf.triangles != e.reference.triangles && !e.states.empty()) {
          throw Error(
              fmt::format("state '{}' has other triangles than the first state", st.string("path")),
              st.where("path"), "give every state with the same vertices and triangles");
        }
        if (e.states.empty()) {
          if (surf.points.cols() != e.reference.points.cols() ||
              surf.triangles != e.reference.triangles) {
            throw Error(fmt::format("state '{}' does not have the body's vertices and triangles",
                                    st.string("path")),
                        st.where("path"),
                        "give the states with the connectivity of the body's surface");
          }
        }
        e.times.push_back(t);
        e.states.push_back(surf.points);
      }
      if (e.states.size() < 2) {
        throw Error("a deforming body needs at least two states", m.where("states"),
                    "give the surface at two or more times");
      }
    }
    const auto o = b.section("output");
    e.write_surface = o.boolean("surfaces");
    e.loads = o.boolean("loads");
    e.moment_center = vec3(o, "moment_center");
    if (o.has("control_volume")) {
      e.control_volume = o.real_vector("control_volume");
      for (int d = 0; d < 3; ++d)
        if (!(e.control_volume[2 * d] < e.control_volume[2 * d + 1])) {
          throw Error(
              fmt::format("the control volume of body '{}' is empty along {}: [{}, {}]", e.name,
                          "xyz"[d], e.control_volume[2 * d], e.control_volume[2 * d + 1]),
              o.where("control_volume"), "give [xmin, xmax, ymin, ymax, zmin, zmax]");
        }
      if (!e.loads) {
        throw Error(fmt::format("body '{}' has a control volume but loads: false", e.name),
                    o.where("control_volume"), "set output.loads: true or drop control_volume");
      }
    }
    impl_->entries.push_back(std::move(e));
  }
}

ImmersedBodies::~ImmersedBodies() = default;

void ImmersedBodies::set_reconstruction(ib::Reconstruction r) { impl_->reconstruction = r; }
void ImmersedBodies::set_traction_wall_gradient(bool on) { impl_->wall_gradient = on; }
void ImmersedBodies::set_cut_cell(bool on) { impl_->cut_cell = on; }
void ImmersedBodies::set_close_gaps(int cells) { impl_->close_gaps = cells; }

bool ImmersedBodies::empty() const { return impl_->entries.empty(); }
std::size_t ImmersedBodies::size() const { return impl_->entries.size(); }

void ImmersedBodies::configure(FluidModel& model) const {
  if (!empty()) model.settings.ghost_width = std::max(model.settings.ghost_width, 3);
}

std::size_t ImmersedBodies::index(const std::string& name) const {
  for (std::size_t k = 0; k < impl_->entries.size(); ++k)
    if (impl_->entries[k].name == name) return k;
  std::string names;
  for (const auto& e : impl_->entries) names += (names.empty() ? "" : ", ") + e.name;
  throw Error(fmt::format("there is no body named '{}'", name), {},
              "use one of the bodies: " + (names.empty() ? std::string("(none)") : names));
}

bool ImmersedBodies::coupled(std::size_t k) const {
  return impl_->entries.at(k).motion == "coupled";
}

const std::string& ImmersedBodies::name(std::size_t k) const { return impl_->entries.at(k).name; }

ib::SurfaceKind ImmersedBodies::kind(std::size_t k) const { return impl_->entries.at(k).kind; }

const ErrorContext& ImmersedBodies::where(std::size_t k) const {
  return impl_->entries.at(k).where;
}

void ImmersedBodies::set_surface(std::size_t k, const mesh::SurfaceMesh& surface,
                                 const Eigen::Matrix3Xd& velocity,
                                 const Eigen::Matrix3Xd& acceleration) {
  auto& e = impl_->entries.at(k);
  if (e.motion != "coupled") {
    throw Error(fmt::format("body '{}' does not take its surface from the solid", e.name), e.where,
                "give it `surface: {type: solid}`");
  }
  if (impl_->ib) {
    throw Error("ImmersedBodies::set_surface after attach()", {},
                "move an attached coupled body through its ib::ImmersedBoundary");
  }
  e.reference = surface;
  e.coupled_velocity = velocity;
  e.coupled_acceleration = acceleration;
}

ib::ImmersedBoundary& ImmersedBodies::immersed_boundary() {
  if (!impl_->ib) {
    throw Error("ImmersedBodies::immersed_boundary() before attach()", {},
                "attach the bodies first");
  }
  return *impl_->ib;
}

void ImmersedBodies::attach(FluidSolver& solver, double t) {
  Impl& m = *impl_;
  if (m.entries.empty()) return;
  std::vector<ib::Body> bodies;
  const auto& axes = solver.model().axes;
  for (const auto& e : m.entries) {
    if (e.kind == ib::SurfaceKind::kSolid) {
      // An open solid surface must end outside the box by the ghost layers (3 cells).
      for (const std::int32_t v : mesh::boundary_vertices(e.reference)) {
        const Eigen::Vector3d x = e.reference.points.col(v);
        bool outside = false;
        for (int d = 0; d < 3; ++d) {
          const grid::Axis& a = axes[static_cast<std::size_t>(d)];
          const double margin = 3 * std::max(a.width(0), a.width(a.cells() - 1));
          outside = outside || x[d] <= a.lo() - margin || x[d] >= a.hi() + margin;
        }
        if (!outside) {
          throw Error(
              fmt::format("the surface of solid body '{}' is open and has an edge inside the box "
                          "at ({:.6g}, {:.6g}, {:.6g})",
                          e.name, x[0], x[1], x[2]),
              e.where,
              "close the surface (every edge shared by two triangles); or, for a wall that "
              "divides the box (fluid on the side its normals point to), let its edges reach "
              "3 cells beyond the box faces; or use kind: thin (fluid on both sides)");
        }
      }
    }
    if (e.motion == "coupled" && e.reference.num_triangles() == 0) {
      throw Error(fmt::format("body '{}' takes its surface from the solid, but this is not a "
                              "fluid-structure case",
                              e.name),
                  e.where,
                  "add `solid:` and `coupling:` sections (coupling.body: " + e.name +
                      "), or give the body a surface of its own");
    }
    ib::Body b;
    b.name = e.name;
    b.kind = e.kind;
    b.half_thickness = 0.5 * e.thickness;
    b.surface = e.reference;
    auto [x, v] = m.placement(e, t);
    b.surface.points = x;
    b.vertex_velocity = v;
    b.velocity_field = m.surface_field(e, t);
    b.acceleration_field = m.acceleration_field(e, t);
    if (e.motion == "coupled") b.vertex_acceleration = e.coupled_acceleration;
    bodies.push_back(std::move(b));
  }
  ib::ImmersedOptions options;
  options.reconstruction = m.reconstruction;
  options.cut_cell = m.cut_cell;
  options.close_gaps_cells = m.close_gaps;
  m.ib = std::make_unique<ib::ImmersedBoundary>(solver.model().axes, solver.layout(),
                                                std::move(bodies), options);
  solver.set_immersed(m.ib->constraints());
  m.timing = {m.ib->timing().level_set, m.ib->timing().constraints};
  for (std::size_t k = 0; k < m.entries.size(); ++k) {
    const auto& e = m.entries[k];
    log::info("fluid: body '{}' ({}, {} triangles, {}{})", e.name,
              e.kind == ib::SurfaceKind::kSolid   ? "solid"
              : e.kind == ib::SurfaceKind::kLumen ? "lumen"
                                                  : "thin",
              e.reference.num_triangles(), e.motion,
              e.kind == ib::SurfaceKind::kThin
                  ? fmt::format(", numerical thickness {:.3g} m", 2 * m.ib->half_thickness(k))
                  : std::string());
  }
}

void ImmersedBodies::advance(FluidSolver& solver, double t) {
  Impl& m = *impl_;
  if (!m.ib) return;
  bool moved = false;
  for (std::size_t k = 0; k < m.entries.size(); ++k) {
    const auto& e = m.entries[k];
    if (e.motion == "coupled") continue;  // moved by the coupling
    if (e.motion == "fixed") {
      if (e.sliding.empty()) continue;
      m.ib->set_velocity_field(k, m.surface_field(e, t));  // same geometry, new velocities
      m.ib->set_acceleration(k, {}, m.acceleration_field(e, t));
      moved = true;
      continue;
    }
    auto [x, v] = m.placement(e, t);
    m.ib->move_body(k, x, v);
    if (e.motion == "rigid") m.ib->set_velocity_field(k, m.rigid_field(e, t));
    m.ib->set_acceleration(k, {}, m.acceleration_field(e, t));
    moved = true;
  }
  if (!moved) return;
  solver.set_immersed(m.ib->constraints());
  m.timing = {m.ib->timing().level_set, m.ib->timing().constraints};
}

std::vector<BodyLoad> ImmersedBodies::loads(const FluidSolver& solver) {
  Impl& m = *impl_;
  std::vector<BodyLoad> out;
  if (!m.ib) return out;
  const auto tr = m.tractions(solver, [&m](std::size_t k) { return m.entries[k].loads; });
  std::vector<double> sums;
  for (const auto& t : tr) {
    sums.insert(sums.end(), t.force.data(), t.force.data() + 3);
    sums.insert(sums.end(), t.moment.data(), t.moment.data() + 3);
  }
  // Control volumes: cells whose centres lie in the box; d/dt from the previous call.
  const bool any_cv = std::any_of(m.entries.begin(), m.entries.end(),
                                  [](const Impl::Entry& e) { return !e.control_volume.empty(); });
  std::vector<double> cv(3 * m.entries.size(), 0.0);
  if (any_cv) {
    FluidSolver::LocalFields fields = solver.local_fields();
    const auto layout = solver.layout();
    const auto& axes = solver.model().axes;
    const ib::FlowView view = flow_view(solver, fields, layout);
    const double dt = solver.time() - m.cv_old_time;
    const bool unsteady = m.cv_old.has_value() && dt > 0;
    for (std::size_t k = 0; k < m.entries.size(); ++k) {
      const auto& box = m.entries[k].control_volume;
      if (box.empty()) continue;
      grid::GridIndex lo{}, hi{};
      for (int d = 0; d < 3; ++d) {
        const grid::Axis& a = axes[static_cast<std::size_t>(d)];
        lo[d] = a.cells();
        hi[d] = 0;
        for (int i = 0; i < a.cells(); ++i)
          if (a.center(i) >= box[2 * d] && a.center(i) <= box[2 * d + 1]) {
            lo[d] = std::min(lo[d], i);
            hi[d] = std::max(hi[d], i + 1);
          }
        if (lo[d] >= hi[d]) {
          throw Error(fmt::format("the control volume of body '{}' holds no cell centre along {}",
                                  m.entries[k].name, "xyz"[d]),
                      {}, "widen output.control_volume to at least one cell");
        }
      }
      const Eigen::Vector3d f =
          ib::control_volume_force(view, unsteady ? &m.cv_old->values : nullptr, dt, lo, hi);
      for (int d = 0; d < 3; ++d) cv[3 * k + static_cast<std::size_t>(d)] = f[d];
    }
    if (!m.cv_old || dt > 0) {
      m.cv_old = std::move(fields);
      m.cv_old_time = solver.time();
    }
    sums.insert(sums.end(), cv.begin(), cv.end());
  }
  solver.sum_over_ranks(sums.data(), static_cast<int>(sums.size()));
  const std::size_t cv0 = 6 * m.entries.size();
  for (std::size_t k = 0; k < m.entries.size(); ++k) {
    if (!m.entries[k].loads) continue;
    BodyLoad l;
    l.name = m.entries[k].name;
    l.force = Eigen::Vector3d(sums[6 * k], sums[6 * k + 1], sums[6 * k + 2]);
    l.moment = Eigen::Vector3d(sums[6 * k + 3], sums[6 * k + 4], sums[6 * k + 5]);
    if (!m.entries[k].control_volume.empty()) {
      l.has_control_volume = true;
      l.control_volume_force =
          Eigen::Vector3d(sums[cv0 + 3 * k], sums[cv0 + 3 * k + 1], sums[cv0 + 3 * k + 2]);
    }
    out.push_back(l);
  }
  return out;
}

void ImmersedBodies::write_surfaces(const FluidSolver& solver, const std::filesystem::path& folder,
                                    long step, bool resume) {
  Impl& m = *impl_;
  if (!m.ib) return;
  const auto all = m.tractions(solver, [&m](std::size_t k) { return m.entries[k].write_surface; });
  for (std::size_t k = 0; k < m.entries.size(); ++k) {
    auto& e = m.entries[k];
    if (!e.write_surface) continue;
    const auto& tr = all[k];
    const auto nt = static_cast<Eigen::Index>(m.ib->bodies()[k].surface.num_triangles());
    // Each triangle is evaluated by exactly one rank: the sum merges the parts.
    std::vector<double> merged(static_cast<std::size_t>(nt) * 10, 0.0);
    for (int side = 0; side < 2; ++side) {
      for (Eigen::Index t = 0; t < nt; ++t) {
        if (!tr.valid[side][static_cast<std::size_t>(t)]) continue;
        for (int c = 0; c < 3; ++c)
          merged[static_cast<std::size_t>(t * 10 + side * 4 + c)] = tr.traction[side](c, t);
        merged[static_cast<std::size_t>(t * 10 + side * 4 + 3)] = tr.pressure[side][t];
        merged[static_cast<std::size_t>(t * 10 + 8 + side)] = 1;
      }
    }
    solver.sum_over_ranks(merged.data(), static_cast<int>(merged.size()));
    if (solver.rank() != 0) continue;
    mesh::SurfaceFields f;
    for (int side = 0; side < 2; ++side) {
      if (e.kind == ib::SurfaceKind::kSolid && side == 1) continue;  // inside: no fluid
      if (e.kind == ib::SurfaceKind::kLumen && side == 0) continue;  // outside: no fluid
      Eigen::MatrixXd trac(3, nt), pres(1, nt), valid(1, nt);
      for (Eigen::Index t = 0; t < nt; ++t) {
        for (int c = 0; c < 3; ++c)
          trac(c, t) = merged[static_cast<std::size_t>(t * 10 + side * 4 + c)];
        pres(0, t) = merged[static_cast<std::size_t>(t * 10 + side * 4 + 3)];
        valid(0, t) = merged[static_cast<std::size_t>(t * 10 + 8 + side)];
      }
      const std::string suffix =
          e.kind == ib::SurfaceKind::kThin ? (side == 0 ? "_front" : "_back") : "";
      f.cell_data["traction" + suffix] = trac;
      f.cell_data["pressure" + suffix] = pres;
      f.cell_data["evaluated" + suffix] = valid;
    }
    const auto file = folder / fmt::format("body_{}_{:06d}.vtp", e.name, step);
    mesh::write_surface_vtp(file.string(), m.ib->bodies()[k].surface, f);
    if (!e.pvd) {
      const auto pvd = folder / fmt::format("body_{}.pvd", e.name);
      e.pvd = std::make_unique<io::PvdWriter>(resume && std::filesystem::exists(pvd)
                                                  ? io::PvdWriter::resume(pvd, solver.time())
                                                  : io::PvdWriter(pvd));
    }
    if (e.pvd->entries().empty() || e.pvd->entries().back().time < solver.time())
      e.pvd->add(solver.time(), file);
  }
}

double ImmersedBodies::surface_pressure(const FluidSolver& solver, const std::string& name,
                                        const Eigen::Vector3d& x) {
  Impl& m = *impl_;
  std::size_t k = 0;
  while (k < m.entries.size() && m.entries[k].name != name) ++k;
  if (!m.ib || k == m.entries.size()) {
    throw Error(fmt::format("there is no body named '{}'", name), {},
                "use the name of one of the case's bodies");
  }
  const auto one = m.tractions(solver, [k](std::size_t j) { return j == k; });
  const auto& surface = m.ib->bodies()[k].surface;
  const auto& tr = one[k];
  // The nearest evaluated triangle over all ranks: (distance, pressure) reduced by min.
  double best = std::numeric_limits<double>::infinity(), value = 0;
  for (std::size_t t = 0; t < surface.num_triangles(); ++t) {
    for (int side = 0; side < 2; ++side) {
      if (!tr.valid[side][t]) continue;
      const auto& tri = surface.triangles[t];
      const Eigen::Vector3d c =
          (surface.points.col(tri[0]) + surface.points.col(tri[1]) + surface.points.col(tri[2])) /
          3.0;
      const double d = (c - x).norm();
      if (d < best) {
        best = d;
        value = tr.pressure[side][static_cast<Eigen::Index>(t)];
      }
    }
  }
  // Gather (distance, value) of every rank and take the nearest (each triangle has one owner).
  std::vector<double> all(static_cast<std::size_t>(solver.ranks()) * 2, 0.0);
  all[static_cast<std::size_t>(solver.rank()) * 2] = best;
  all[static_cast<std::size_t>(solver.rank()) * 2 + 1] = value;
  solver.sum_over_ranks(all.data(), static_cast<int>(all.size()));
  double out = 0;
  double nearest = std::numeric_limits<double>::infinity();
  for (int r = 0; r < solver.ranks(); ++r) {
    if (all[static_cast<std::size_t>(r) * 2] < nearest) {
      nearest = all[static_cast<std::size_t>(r) * 2];
      out = all[static_cast<std::size_t>(r) * 2 + 1];
    }
  }
  return out;
}

std::vector<double> ImmersedBodies::level_set(const FluidSolver& solver) const {
  const Impl& m = *impl_;
  const auto layout = solver.layout();
  const auto& own = layout.owned[3];
  std::vector<double> out;
  out.reserve(static_cast<std::size_t>(own.size()));
  const auto& phi = m.ib ? m.ib->phi(3) : std::vector<double>{};
  grid::GridIndex i;
  for (i[2] = own.lo[2]; i[2] < own.hi[2]; ++i[2])
    for (i[1] = own.lo[1]; i[1] < own.hi[1]; ++i[1])
      for (i[0] = own.lo[0]; i[0] < own.hi[0]; ++i[0])
        out.push_back(phi.empty() ? 0.0 : phi[layout.readable[3].linear(i)]);
  return out;
}

Eigen::Vector2d ImmersedBodies::last_timing() const { return impl_->timing; }

}  // namespace valvesim::fluid
