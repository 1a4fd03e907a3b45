#include "solver/solid/case/solid_case.hpp"

#include <fmt/format.h>
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <iterator>
#include <map>
#include <numeric>
#include <set>

#include "common/config/describe.hpp"
#include "common/core/error.hpp"
#include "common/core/expression.hpp"
#include "common/core/log.hpp"
#include "common/io/atomic_file.hpp"
#include "common/io/csv_writer.hpp"
#include "common/io/hdf5_file.hpp"
#include "common/io/pvd_writer.hpp"
#include "common/io/vtu_writer.hpp"
#include "common/mesh/checks.hpp"
#include "common/mesh/generators.hpp"
#include "common/mesh/readers.hpp"
#include "common/mesh/selection.hpp"

namespace valvesim::solid {
namespace {

Eigen::Vector3d vec3(const std::vector<double>& v) { return Eigen::Vector3d(v[0], v[1], v[2]); }

int tensor_slot(const std::string& comp) {
  static const std::map<std::string, int> slots = {{"11", 0}, {"22", 1}, {"33", 2},
                                                   {"12", 3}, {"13", 4}, {"23", 5}};
  return slots.at(comp);
}

std::vector<int> integer_list(const config::Node& n, const std::string& key) {
  std::vector<int> out;
  for (double v : n.real_vector(key)) {
    if (v != std::floor(v) || v < 0) {
      throw Error("expects non-negative integers (0-based ids)", n.where(key),
                  "write whole numbers such as [0, 1, 5, 4]");
    }
    out.push_back(static_cast<int>(v));
  }
  return out;
}

mesh::VolumeMesh build_mesh(const config::Node& m) {
  const std::string& type = m.alternative();
  if (type == "plate") {
    mesh::PlateSpec s;
    s.Lx = m.real("length_x");
    s.Ly = m.real("length_y");
    s.thickness = m.real("thickness");
    s.nx = static_cast<int>(m.integer("nx"));
    s.ny = static_cast<int>(m.integer("ny"));
    s.nz = static_cast<int>(m.integer("nz"));
    s.origin = vec3(m.real_vector("origin"));
    return mesh::make_plate(s);
  }
  if (type == "annular_plate") {
    mesh::AnnularSpec s;
    s.r_inner = m.real("inner_radius");
    s.r_outer = m.real("outer_radius");
    if (!(s.r_outer > s.r_inner)) {
      throw Error("outer_radius must exceed inner_radius", m.where("outer_radius"),
                  "swap the radii");
    }
    s.theta0 = m.real("theta0");
    s.theta1 = m.real("theta1");
    s.thickness = m.real("thickness");
    s.nr = static_cast<int>(m.integer("nr"));
    s.ntheta = static_cast<int>(m.integer("ntheta"));
    s.nz = static_cast<int>(m.integer("nz"));
    s.closed = m.boolean("closed");
    return mesh::make_annular_plate(s);
  }
  if (type == "cylinder_segment") {
    mesh::CylinderSpec s;
    s.radius = m.real("radius");
    s.length = m.real("length");
    s.theta0 = m.real("theta0");
    s.theta1 = m.real("theta1");
    s.thickness = m.real("thickness");
    s.ncirc = static_cast<int>(m.integer("ncirc"));
    s.naxial = static_cast<int>(m.integer("naxial"));
    s.nz = static_cast<int>(m.integer("nz"));
    return mesh::make_cylinder_segment(s);
  }
  if (type == "hemisphere") {
    mesh::HemisphereSpec s;
    s.radius = m.real("radius");
    s.thickness = m.real("thickness");
    s.hole_angle = m.real("hole_angle");
    s.phi0 = m.real("phi0");
    s.phi1 = m.real("phi1");
    s.nmerid = static_cast<int>(m.integer("nmerid"));
    s.ncirc = static_cast<int>(m.integer("ncirc"));
    s.nz = static_cast<int>(m.integer("nz"));
    return mesh::make_hemisphere(s);
  }
  if (type == "extruded_quads") {
    const auto& pts = m.real_vector("points");
    if (pts.size() % 2 != 0 || pts.empty()) {
      throw Error("expects an even number of coordinates (x0, y0, x1, y1, ...)", m.where("points"),
                  "give two coordinates per point");
    }
    Eigen::Matrix2Xd p(2, pts.size() / 2);
    for (std::size_t i = 0; i < pts.size() / 2; ++i)
      p.col(static_cast<Eigen::Index>(i)) << pts[2 * i], pts[2 * i + 1];
    const auto ids = integer_list(m, "quads");
    if (ids.size() % 4 != 0 || ids.empty()) {
      throw Error("expects 4 point indexes per quad", m.where("quads"),
                  "give a multiple of 4 indexes");
    }
    std::vector<std::array<int, 4>> quads;
    for (std::size_t i = 0; i < ids.size(); i += 4) {
      for (int k = 0; k < 4; ++k) {
        if (ids[i + k] >= p.cols()) {
          throw Error("point index " + std::to_string(ids[i + k]) + " does not exist (there are " +
                          std::to_string(p.cols()) + " points)",
                      m.where("quads"), "use 0-based indexes of the points list");
        }
      }
      quads.push_back({ids[i], ids[i + 1], ids[i + 2], ids[i + 3]});
    }
    return mesh::make_extruded_quads(p, quads, m.real("thickness"),
                                     static_cast<int>(m.integer("nz")));
  }
  // file
  const std::filesystem::path path = m.input_file("path");
  mesh::VolumeMesh mesh = mesh::read_mesh(path.string());
  static const std::map<std::string, double> scale = {
      {"m", 1.0}, {"cm", 1e-2}, {"mm", 1e-3}, {"um", 1e-6}};
  mesh.points *= scale.at(m.string("length_unit"));
  return mesh;
}

std::string available(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s.empty() ? "(none)" : s;
}

template <class Map>
std::vector<std::string> keys_of(const Map& m) {
  std::vector<std::string> k;
  for (const auto& [name, v] : m) k.push_back(name);
  return k;
}

// Sets defined in the case file, by geometry.
void add_sets(const config::Node& solid, mesh::VolumeMesh& mesh) {
  for (const auto& f : solid.list("face_sets")) {
    const std::string& name = f.string("name");
    const double tol = f.real("tolerance");
    std::vector<mesh::FaceRef> faces;
    if (f.alternative() == "box") {
      faces = mesh::boundary_faces_in_box(mesh, vec3(f.real_vector("min")),
                                          vec3(f.real_vector("max")), tol);
    } else if (f.alternative() == "union") {
      for (const std::string& part : f.string_list("sets")) {
        const auto it = mesh.face_sets.find(part);
        if (it == mesh.face_sets.end()) {
          throw Error("face set '" + part + "' does not exist (yet)", f.where("sets"),
                      "use one of: " + available(keys_of(mesh.face_sets)) +
                          " (face sets listed before this one)");
        }
        faces.insert(faces.end(), it->second.begin(), it->second.end());
      }
      std::sort(faces.begin(), faces.end(), [](const mesh::FaceRef& a, const mesh::FaceRef& b) {
        return a.cell != b.cell ? a.cell < b.cell : a.face < b.face;
      });
      faces.erase(std::unique(faces.begin(), faces.end(),
                              [](const mesh::FaceRef& a, const mesh::FaceRef& b) {
                                return a.cell == b.cell && a.face == b.face;
                              }),
                  faces.end());
    } else {
      const Eigen::Vector3d nrm = vec3(f.real_vector("normal"));
      if (nrm.norm() == 0)
        throw Error("normal must not be zero", f.where("normal"), "give a direction");
      faces =
          mesh::boundary_faces_on_plane(mesh, vec3(f.real_vector("point")), nrm.normalized(), tol);
    }
    if (faces.empty()) {
      throw Error("face set '" + name + "' selects no boundary face", f.where(),
                  "check the region against the mesh extent (coordinates in m) or raise tolerance");
    }
    mesh.face_sets[name] = faces;
  }
  for (const auto& s : solid.list("node_sets")) {
    const std::string& name = s.string("name");
    const double tol = s.real("tolerance");
    std::vector<std::int32_t> nodes;
    const std::string& how = s.alternative();
    if (how == "box") {
      nodes = mesh::nodes_in_box(mesh, vec3(s.real_vector("min")), vec3(s.real_vector("max")), tol);
    } else if (how == "plane") {
      const Eigen::Vector3d nrm = vec3(s.real_vector("normal"));
      if (nrm.norm() == 0)
        throw Error("normal must not be zero", s.where("normal"), "give a direction");
      nodes = mesh::nodes_on_plane(mesh, vec3(s.real_vector("point")), nrm.normalized(), tol);
    } else if (how == "cylinder") {
      nodes = mesh::nodes_on_cylinder(mesh, vec3(s.real_vector("axis_point")),
                                      vec3(s.real_vector("axis_direction")).normalized(),
                                      s.real("radius"), tol);
    } else if (how == "ids") {
      for (int id : integer_list(s, "ids")) {
        if (id >= static_cast<int>(mesh.num_nodes())) {
          throw Error("node id " + std::to_string(id) + " does not exist (the mesh has " +
                          std::to_string(mesh.num_nodes()) + " nodes)",
                      s.where("ids"), "use 0-based node ids");
        }
        nodes.push_back(id);
      }
      std::sort(nodes.begin(), nodes.end());
      nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
    } else if (how == "intersection") {
      const auto& names = s.string_list("sets");
      if (names.empty())
        throw Error("no sets to intersect", s.where("sets"), "list two or more node sets");
      for (std::size_t k = 0; k < names.size(); ++k) {
        const auto it = mesh.node_sets.find(names[k]);
        if (it == mesh.node_sets.end()) {
          throw Error("node set '" + names[k] + "' does not exist", s.where("sets"),
                      "define it earlier under node_sets or use a set of the mesh");
        }
        if (k == 0) {
          nodes = it->second;
        } else {
          std::vector<std::int32_t> both;
          std::set_intersection(nodes.begin(), nodes.end(), it->second.begin(), it->second.end(),
                                std::back_inserter(both));
          nodes = both;
        }
      }
    } else {
      const auto it = mesh.face_sets.find(s.string("face_set"));
      if (it == mesh.face_sets.end()) {
        throw Error("face set '" + s.string("face_set") + "' does not exist", s.where("face_set"),
                    "define it under face_sets or use a face set of the mesh");
      }
      nodes = mesh::nodes_of_faces(mesh, it->second);
    }
    if (nodes.empty()) {
      throw Error("node set '" + name + "' selects no node", s.where(),
                  "check the region against the mesh extent (coordinates in m) or raise tolerance");
    }
    mesh.node_sets[name] = nodes;
  }
}

const std::vector<std::int32_t>& find_node_set(const mesh::VolumeMesh& mesh, const config::Node& n,
                                               const std::string& key) {
  const auto it = mesh.node_sets.find(n.string(key));
  if (it == mesh.node_sets.end()) {
    throw Error(
        "node set '" + n.string(key) + "' does not exist", n.where(key),
        "use one of: " + available(keys_of(mesh.node_sets)) + " — or define it under node_sets");
  }
  return it->second;
}

const std::vector<mesh::FaceRef>& find_face_set(const mesh::VolumeMesh& mesh, const config::Node& n,
                                                const std::string& key) {
  const auto it = mesh.face_sets.find(n.string(key));
  if (it == mesh.face_sets.end()) {
    throw Error(
        "face set '" + n.string(key) + "' does not exist", n.where(key),
        "use one of: " + available(keys_of(mesh.face_sets)) + " — or define it under face_sets");
  }
  return it->second;
}

std::vector<std::int32_t> find_cells(const mesh::VolumeMesh& mesh, const config::Node& n,
                                     const std::string& key) {
  if (n.string(key) == "all") {
    std::vector<std::int32_t> all(mesh.num_cells());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<std::int32_t>(i);
    return all;
  }
  const auto it = mesh.cell_sets.find(n.string(key));
  if (it == mesh.cell_sets.end()) {
    throw Error("cell set '" + n.string(key) + "' does not exist", n.where(key),
                "use \"all\" or one of: " + available(keys_of(mesh.cell_sets)));
  }
  return it->second;
}

std::unique_ptr<Material> build_material(const config::Node& m) {
  const std::string& type = m.alternative();
  const double rho = m.real("density");
  if (type == "svk") return make_svk({m.real("youngs_modulus"), m.real("poisson_ratio"), rho});
  if (type == "neo_hooke")
    return make_neo_hooke({m.real("youngs_modulus"), m.real("poisson_ratio"), rho});
  FungParameters p;
  p.c = m.real("c");
  p.bulk_modulus = m.real("bulk_modulus");
  p.density = rho;
  p.a.setZero();
  for (const auto& mono : fung_monomials()) {
    const double q = m.real(mono);
    const int a = tensor_slot(mono.substr(1, 2));
    const int b = tensor_slot(mono.substr(4, 2));
    if (a == b) {
      p.a(a, a) += q;
    } else {
      p.a(a, b) += 0.5 * q;
      p.a(b, a) += 0.5 * q;
    }
  }
  // Q must be positive definite in the in-plane block for a stable tissue law.
  Eigen::SelfAdjointEigenSolver<Matrix6d> eig(p.a);
  if (eig.eigenvalues().minCoeff() < -1e-12 * std::max(1.0, eig.eigenvalues().maxCoeff())) {
    throw Error("the Fung quadratic form Q is not positive semi-definite (smallest eigenvalue " +
                    fmt::format("{:.4g}", eig.eigenvalues().minCoeff()) + ")",
                m.where(), "check the signs and sizes of the coupling terms such as E11E22");
  }
  return make_fung(p);
}

Eigen::Matrix3d frame_from_fibre(const Eigen::Vector3d& fibre_in,
                                 const Eigen::Vector3d& normal_in) {
  Eigen::Vector3d n = normal_in.normalized();
  Eigen::Vector3d f = fibre_in - fibre_in.dot(n) * n;
  if (f.norm() < 1e-8 * fibre_in.norm()) {
    throw Error("the fibre direction is normal to the shell", {},
                "choose a fibre direction in the shell's plane");
  }
  f.normalize();
  Eigen::Matrix3d r;
  r.col(0) = f;
  r.col(1) = n.cross(f);
  r.col(2) = n;
  return r;
}

// Shell normal of a hex (zeta direction at its centre).
Eigen::Vector3d cell_normal(const Matrix38& x) {
  const Eigen::Vector3d bottom = 0.25 * (x.col(0) + x.col(1) + x.col(2) + x.col(3));
  const Eigen::Vector3d top = 0.25 * (x.col(4) + x.col(5) + x.col(6) + x.col(7));
  return (top - bottom).normalized();
}

Amplitude amplitude_of(const config::Node& n, bool dynamic) {
  if (!n.has("amplitude")) return dynamic ? constant_amplitude() : linear_amplitude();
  Expression e(n.string("amplitude"), n.where("amplitude"));
  if (e.depends_on_position()) {
    throw Error("an amplitude may depend on t only", n.where("amplitude"),
                "move the dependence on x, y, z into the load's distribution");
  }
  return [e](double t) { return e(0, 0, 0, t); };
}

std::array<bool, 3> components(const config::Node& n) {
  std::array<bool, 3> c = {false, false, false};
  const std::string& s = n.string("components");
  if (s.empty())
    throw Error("no component given", n.where("components"), "write any of x, y, z, e.g. \"xz\"");
  for (char ch : s) {
    if (ch < 'x' || ch > 'z') {
      throw Error("unknown component '" + std::string(1, ch) + "'", n.where("components"),
                  "write any of x, y, z, e.g. \"xz\"");
    }
    c[ch - 'x'] = true;
  }
  return c;
}

// The columns of a plane-strain slab: nodes of the set whose reference coordinates differ
// only along `axis` (within 1e-9 of the mesh size) tie their two in-plane components.
DofTie plane_strain_tie(const mesh::VolumeMesh& mesh, const std::vector<std::int32_t>& nodes,
                        int axis, const std::string& name) {
  const auto& pts = mesh.points;
  const double size =
      std::max((pts.rowwise().maxCoeff() - pts.rowwise().minCoeff()).maxCoeff(), 1e-300);
  const double tol = 1e-9 * size;
  const int a = (axis + 1) % 3, b = (axis + 2) % 3;
  // Sorted by the first in-plane coordinate; nodes within tol of each other in both in-plane
  // coordinates are joined (a window of the sorted order: no rounding to a key).
  std::vector<std::int32_t> order(nodes);
  std::sort(order.begin(), order.end(),
            [&](std::int32_t p, std::int32_t q) { return pts(a, p) < pts(a, q); });
  std::vector<std::size_t> root(order.size());
  std::iota(root.begin(), root.end(), std::size_t{0});
  const auto find = [&](std::size_t i) {
    while (root[i] != i) i = root[i] = root[root[i]];
    return i;
  };
  for (std::size_t k = 0; k < order.size(); ++k)
    for (std::size_t m = k + 1; m < order.size() && pts(a, order[m]) - pts(a, order[k]) <= tol; ++m)
      if (std::abs(pts(b, order[m]) - pts(b, order[k])) <= tol) {
        const std::size_t r1 = find(k), r2 = find(m);
        root[std::max(r1, r2)] = std::min(r1, r2);
      }
  DofTie tie;
  tie.name = name.empty() ? std::string("plane_strain") : name;
  tie.components = {axis != 0, axis != 1, axis != 2};
  std::map<std::size_t, std::vector<std::int32_t>> groups;
  for (std::size_t k = 0; k < order.size(); ++k) groups[find(k)].push_back(order[k]);
  for (auto& [r, g] : groups)
    if (g.size() > 1) tie.groups.push_back(std::move(g));
  return tie;
}

// A static analysis needs constraints that remove all six rigid-body motions; with
// a free motion the tangent is singular and the direct solver returns an arbitrary
// drift. Checks the rank of the rigid motions restricted to the constrained dofs.
void check_rigid_body_modes(const SolidModel& model, const SolidSystem& system,
                            const ErrorContext& where) {
  const auto& pts = model.mesh.points;
  const Eigen::Vector3d centre = pts.rowwise().mean();
  const double size =
      std::max((pts.rowwise().maxCoeff() - pts.rowwise().minCoeff()).norm(), 1e-300);
  std::vector<int> fixed;
  for (int i = 0; i < system.num_dofs(); ++i) {
    if (system.equations()[i] < 0) fixed.push_back(i);
  }
  Eigen::MatrixXd r(static_cast<Eigen::Index>(fixed.size()), 6);
  for (std::size_t k = 0; k < fixed.size(); ++k) {
    const int node = fixed[k] / 3, comp = fixed[k] % 3;
    const Eigen::Vector3d x = (pts.col(node) - centre) / size;
    for (int m = 0; m < 3; ++m) {
      r(static_cast<Eigen::Index>(k), m) = comp == m ? 1.0 : 0.0;
      const Eigen::Vector3d rot = Eigen::Vector3d::Unit(m).cross(x);
      r(static_cast<Eigen::Index>(k), 3 + m) = rot(comp);
    }
  }
  std::string motion;
  if (fixed.empty()) {
    motion = "every rigid-body motion";
  } else {
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(r, Eigen::ComputeFullV);
    const auto& sv = svd.singularValues();
    const Eigen::Index rank = (sv.array() > 1e-8 * std::max(sv(0), 1e-300)).count();
    if (rank >= 6) return;
    const Eigen::VectorXd v = svd.matrixV().col(5);
    const char* names[6] = {"translation along x", "translation along y", "translation along z",
                            "rotation about x",    "rotation about y",    "rotation about z"};
    for (int m = 0; m < 6; ++m) {
      if (std::abs(v(m)) > 0.3)
        motion += (motion.empty() ? "" : " combined with ") + std::string(names[m]);
    }
  }
  throw Error("the constraints leave the body free to move rigidly (" + motion +
                  "), so the static problem has no "
                  "unique solution",
              where,
              "constrain that motion, e.g. fix the component on a node set or add symmetry planes");
}

}  // namespace

struct SolidCase::Output {
  std::filesystem::path folder;
  std::unique_ptr<io::PvdWriter> pvd;
  std::unique_ptr<io::CsvWriter> probes_csv;
  std::unique_ptr<io::CsvWriter> convergence_csv;
  int vtu_count = 0;
};

SolidCase::SolidCase(const config::Node& solid, const std::filesystem::path& case_file,
                     SolidRunOptions options)
    : node_(solid),
      case_file_(case_file),
      options_(std::move(options)),
      model_(std::make_unique<SolidModel>()) {
  SolidModel& model = *model_;
  model.mesh = build_mesh(solid.section("mesh"));
  mesh::check_mesh(model.mesh, case_file_.string());
  add_sets(solid, model.mesh);
  const auto analysis = solid.section("analysis");
  analysis_type_ = analysis.alternative();
  const bool dynamic = analysis_type_ == "dynamic" || analysis_type_ == "coupled";

  std::map<std::string, const Material*> materials;
  for (const auto& m : solid.list("materials")) {
    if (materials.count(m.string("name"))) {
      throw Error("material '" + m.string("name") + "' is defined twice", m.where("name"),
                  "give each material its own name");
    }
    model.materials.push_back(build_material(m));
    materials[m.string("name")] = model.materials.back().get();
    if (dynamic && m.real("density") <= 0) {
      throw Error("a dynamic analysis needs a positive density", m.where("density"),
                  "set density (kg/m^3) for material '" + m.string("name") + "'");
    }
  }
  const Kinematics kin =
      solid.string("kinematics") == "linear" ? Kinematics::kLinear : Kinematics::kNonlinear;
  model.elements.assign(model.mesh.num_cells(), ElementSetup{});
  std::vector<char> assigned(model.mesh.num_cells(), 0);
  for (const auto& sec : solid.list("sections")) {
    const auto it = materials.find(sec.string("material"));
    if (it == materials.end()) {
      throw Error("material '" + sec.string("material") + "' is not defined", sec.where("material"),
                  "use one of: " + available(keys_of(materials)));
    }
    ElementSetup setup;
    setup.material = it->second;
    setup.kinematics = kin;
    const std::string& el = sec.string("element");
    setup.formulation = el == "hex8"       ? ElementFormulation::kHex8
                        : el == "hex8_eas" ? ElementFormulation::kHex8Eas
                                           : ElementFormulation::kSolidShell;
    const auto cells = find_cells(model.mesh, sec, "cells");
    std::string rule = "none";
    config::Node fibre = sec;
    if (sec.has("fibre")) {
      fibre = sec.section("fibre");
      rule = fibre.alternative();
    } else if (it->second->anisotropic()) {
      throw Error(
          "material '" + sec.string("material") + "' is anisotropic and needs a material frame",
          sec.where(),
          "add fibre: {rule: circumferential, axis_direction: [0, 0, 1]} or rule: constant");
    }
    if (rule == "mesh" && model.mesh.fibres.size() != model.mesh.num_cells()) {
      throw Error("fibre rule 'mesh' but the mesh carries no per-cell fibres", fibre.where("rule"),
                  "give the mesh a cell array 'fibre' or use rule: constant / circumferential");
    }
    for (auto c : cells) {
      if (assigned[c]) {
        throw Error("cell " + std::to_string(c) + " belongs to two sections", sec.where("cells"),
                    "make the cell sets of the sections disjoint");
      }
      assigned[c] = 1;
      ElementSetup s = setup;
      if (rule != "none") {
        const Matrix38 x = element_coordinates(model.mesh, static_cast<std::size_t>(c));
        const Eigen::Vector3d nrm = cell_normal(x);
        Eigen::Vector3d dir;
        if (rule == "constant") {
          dir = vec3(fibre.real_vector("direction"));
        } else if (rule == "circumferential") {
          const Eigen::Vector3d axis = vec3(fibre.real_vector("axis_direction")).normalized();
          const Eigen::Vector3d centre = x.rowwise().mean();
          const Eigen::Vector3d rel = centre - vec3(fibre.real_vector("axis_point"));
          dir = axis.cross(rel);
          if (dir.norm() < 1e-12) {
            throw Error("cell " + std::to_string(c) + " lies on the fibre axis",
                        fibre.where("axis_point"), "move the axis off the mesh");
          }
        } else {
          dir = model.mesh.fibres[c];
        }
        try {
          s.frame = frame_from_fibre(dir, nrm);
        } catch (const Error& e) {
          throw Error(e.problem() + " in cell " + std::to_string(c), fibre.where(), e.fix());
        }
      }
      model.elements[c] = s;
    }
  }
  for (std::size_t c = 0; c < assigned.size(); ++c) {
    if (!assigned[c]) {
      throw Error("cell " + std::to_string(c) + " has no section", solid.where("sections"),
                  "cover every cell: e.g. one section with cells: all");
    }
  }

  for (const auto& c : solid.list("constraints")) {
    DisplacementConstraint dc;
    dc.name = c.string("name");
    dc.nodes = find_node_set(model.mesh, c, "nodes");
    const std::string& type = c.alternative();
    if (type == "symmetry") {
      dc.fixed[c.string("normal")[0] - 'x'] = true;
      model.constraints.push_back(dc);
    } else if (type == "plane_strain") {
      const int axis = c.string("axis")[0] - 'x';
      dc.fixed[axis] = true;
      model.constraints.push_back(dc);
      model.ties.push_back(plane_strain_tie(model.mesh, dc.nodes, axis, dc.name));
    } else if (type == "fixed") {
      dc.fixed = components(c);
      model.constraints.push_back(dc);
    } else {
      const auto comps = components(c);
      const auto& values = c.string_list("value");
      if (values.size() != 3) {
        throw Error("expects three formulas (x, y, z)", c.where("value"),
                    "write e.g. [\"0\", \"1e-3*x\", \"0\"]");
      }
      std::vector<Expression> expr;
      for (const auto& v : values) expr.emplace_back(v, c.where("value"));
      const bool uniform = !expr[0].depends_on_position() && !expr[1].depends_on_position() &&
                           !expr[2].depends_on_position();
      if (uniform) {
        // One constraint per component; the formula is its time function.
        for (int d = 0; d < 3; ++d) {
          if (!comps[d]) continue;
          DisplacementConstraint one = dc;
          one.fixed = {d == 0, d == 1, d == 2};
          one.value = Eigen::Vector3d::Unit(d);
          const Expression ed = expr[d];
          one.amplitude = [ed](double t) { return ed(0, 0, 0, t); };
          model.constraints.push_back(one);
        }
      } else {
        // Position-dependent: one constraint per node, amplitude evaluates the formula.
        for (auto n : dc.nodes) {
          const Eigen::Vector3d x = model.mesh.points.col(n);
          for (int d = 0; d < 3; ++d) {
            if (!comps[d]) continue;
            DisplacementConstraint one;
            one.name = dc.name;
            one.nodes = {n};
            one.fixed = {d == 0, d == 1, d == 2};
            one.value = Eigen::Vector3d::Unit(d);
            const Expression ed = expr[d];
            one.amplitude = [ed, x](double t) { return ed(x(0), x(1), x(2), t); };
            model.constraints.push_back(one);
          }
        }
      }
    }
  }

  for (const auto& l : solid.list("loads")) {
    const std::string& type = l.alternative();
    if (type == "nodal_force") {
      NodalForce f;
      f.name = l.string("name");
      f.nodes = find_node_set(model.mesh, l, "nodes");
      f.force = vec3(l.real_vector("force"));
      f.amplitude = amplitude_of(l, dynamic);
      model.nodal_forces.push_back(f);
    } else if (type == "pressure") {
      PressureLoad p;
      p.name = l.string("name");
      p.faces = find_face_set(model.mesh, l, "faces");
      p.value = l.real("value");
      p.follower = l.boolean("follower");
      p.amplitude = amplitude_of(l, dynamic);
      const Expression dist(l.string("distribution"), l.where("distribution"));
      if (dist.depends_on_position())
        p.distribution = [dist](const Eigen::Vector3d& x) { return dist(x(0), x(1), x(2), 0); };
      else
        p.value *= dist(0, 0, 0, 0);
      model.pressures.push_back(p);
    } else if (type == "traction") {
      TractionLoad t;
      t.name = l.string("name");
      t.faces = find_face_set(model.mesh, l, "faces");
      t.traction = vec3(l.real_vector("value"));
      t.amplitude = amplitude_of(l, dynamic);
      model.tractions.push_back(t);
    } else {
      BodyForce b;
      b.name = l.string("name");
      if (l.string("cells") != "all") b.cells = find_cells(model.mesh, l, "cells");
      b.acceleration = vec3(l.real_vector("acceleration"));
      b.amplitude = amplitude_of(l, dynamic);
      model.body_forces.push_back(b);
    }
  }

  const auto out = solid.section("output");
  // Coupled: fields are written with the fluid's (write_pending_fields), not per step count.
  vtu_interval_ = analysis_type_ == "coupled" ? 0 : static_cast<int>(out.integer("interval"));
  for (const auto& p : out.list("probes")) {
    ProbeHistory h;
    h.name = p.string("name");
    h.quantity = p.string("quantity");
    find_node_set(model.mesh, p, "nodes");
    probe_sets_.push_back(p.string("nodes"));
    probes_.push_back(h);
  }
  if (analysis_type_ == "static") report_at_ = analysis.real_vector("report_at");

  try {
    system_ = std::make_unique<SolidSystem>(model);
  } catch (const Error& e) {
    if (model.ties.empty()) throw;
    throw Error(e.problem(), solid.where("constraints"), e.fix());
  }
  if (system_->num_free() == 0) {
    throw Error("every degree of freedom is constrained", solid.where("constraints"),
                "release some components");
  }
  if (analysis_type_ == "static")
    check_rigid_body_modes(model, *system_, solid.where("constraints"));
  state_.resize(model);
  if (dynamic) {
    const auto& v0 = analysis.string_list("initial_velocity");
    if (v0.size() != 3) {
      throw Error("expects three formulas (x, y, z)", analysis.where("initial_velocity"),
                  "write e.g. [\"0\", \"0\", \"0.1*x\"]");
    }
    for (int d = 0; d < 3; ++d) {
      const Expression e(v0[d], analysis.where("initial_velocity"));
      for (std::size_t n = 0; n < model.mesh.num_nodes(); ++n) {
        const Eigen::Vector3d x = model.mesh.points.col(static_cast<Eigen::Index>(n));
        state_.v(3 * n + d) = e(x(0), x(1), x(2), 0);
      }
    }
  }
  if (!options_.output_folder.empty()) {
    output_folder_ = options_.output_folder;
  } else if (!out.string("folder").empty()) {
    output_folder_ = out.string("folder");
    if (output_folder_.is_relative()) output_folder_ = case_file_.parent_path() / output_folder_;
  } else {
    output_folder_ = case_file_.parent_path() / (case_file_.stem().string() + ".results");
  }
  log::info("solid: {} nodes, {} elements, {} free dofs, {} analysis", model.mesh.num_nodes(),
            model.mesh.num_cells(), system_->num_free(), analysis_type_);
}

SolidCase::~SolidCase() = default;

const std::vector<std::int32_t>& SolidCase::node_set(const std::string& name) const {
  const auto it = model_->mesh.node_sets.find(name);
  if (it == model_->mesh.node_sets.end()) throw std::out_of_range("no node set " + name);
  return it->second;
}

Eigen::VectorXd SolidCase::reactions(const SolidState& state, double t) const {
  AssembledForces f;
  system_->assemble(state, t, false, f);
  Eigen::VectorXd r = f.internal - f.external;
  if (analysis_type_ == "dynamic" || analysis_type_ == "coupled") r += system_->mass_times(state.a);
  return r;
}

namespace {

io::UnstructuredGrid field_grid(const SolidModel& model, const SolidState& state) {
  io::UnstructuredGrid g;
  const auto& mesh = model.mesh;
  g.points = mesh.points;
  for (const auto& hex : mesh.hexes) {
    g.add_cell(io::vtk_cell::kHexahedron, std::vector<std::int64_t>(hex.begin(), hex.end()));
  }
  const std::size_t nn = mesh.num_nodes();
  auto nodal = [&](const Eigen::VectorXd& v) {
    return std::vector<double>(v.data(), v.data() + 3 * nn);
  };
  g.add_point_data("displacement", 3, nodal(state.u));
  g.add_point_data("velocity", 3, nodal(state.v));
  g.add_point_data("acceleration", 3, nodal(state.a));
  std::vector<double> cauchy, vm, principal, fibre;
  for (std::size_t e = 0; e < mesh.num_cells(); ++e) {
    const auto gps = element_stresses(model.elements[e], element_coordinates(mesh, e),
                                      element_displacements(mesh, e, state.u), state.alpha[e]);
    Eigen::Matrix3d s = Eigen::Matrix3d::Zero();
    double w = 0;
    for (const auto& gp : gps) {
      s += gp.cauchy * gp.weight;
      w += gp.weight;
    }
    s /= w;
    for (int a = 0; a < 6; ++a) cauchy.push_back(s(kVoigtPairs[a][0], kVoigtPairs[a][1]));
    const double mises = std::sqrt(0.5 * ((s(0, 0) - s(1, 1)) * (s(0, 0) - s(1, 1)) +
                                          (s(1, 1) - s(2, 2)) * (s(1, 1) - s(2, 2)) +
                                          (s(2, 2) - s(0, 0)) * (s(2, 2) - s(0, 0))) +
                                   3 * (s(0, 1) * s(0, 1) + s(0, 2) * s(0, 2) + s(1, 2) * s(1, 2)));
    vm.push_back(mises);
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(s);
    for (int k = 2; k >= 0; --k) principal.push_back(eig.eigenvalues()(k));
    const Eigen::Vector3d f = model.elements[e].frame.col(0);
    fibre.insert(fibre.end(), {f(0), f(1), f(2)});
  }
  // Cauchy stress in ParaView's symmetric-tensor order: xx, yy, zz, xy, yz, xz.
  std::vector<double> paraview(cauchy.size());
  for (std::size_t e = 0; e < mesh.num_cells(); ++e) {
    const double* c = &cauchy[6 * e];
    double* p = &paraview[6 * e];
    p[0] = c[0];
    p[1] = c[1];
    p[2] = c[2];
    p[3] = c[3];
    p[4] = c[5];
    p[5] = c[4];
  }
  g.add_cell_data("cauchy_stress", 6, paraview);
  g.add_cell_data("von_mises", 1, vm);
  g.add_cell_data("principal_stress", 3, principal);
  g.add_cell_data("fibre", 3, fibre);
  g.time = state.time;
  return g;
}

}  // namespace

void SolidCase::record(const SolidState& state, const StepInfo& info, bool force_vtu) {
  // Keep the step summary with only its final iteration.
  StepInfo r = info;
  if (r.history.size() > 1) r.history.erase(r.history.begin(), r.history.end() - 1);
  const double relative_residual = r.history.empty() ? 0.0 : r.history.back().relative_residual;
  steps_.push_back(std::move(r));
  Eigen::VectorXd react;
  std::vector<double> row = {state.time};
  for (std::size_t i = 0; i < probes_.size(); ++i) {
    auto& p = probes_[i];
    const auto& nodes = node_set(probe_sets_[i]);
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    if (p.quantity == "reaction") {
      if (react.size() == 0) react = reactions(state, state.time);
      for (auto n : nodes) v += react.segment<3>(3 * n);
    } else {
      for (auto n : nodes) v += state.u.segment<3>(3 * n);
      v /= static_cast<double>(nodes.size());
      if (p.quantity == "position") {
        Eigen::Vector3d x = Eigen::Vector3d::Zero();
        for (auto n : nodes) x += model_->mesh.points.col(n);
        v += x / static_cast<double>(nodes.size());
      }
    }
    p.time.push_back(state.time);
    p.value.push_back(v);
    row.insert(row.end(), {v(0), v(1), v(2)});
  }
  if (!output_) return;
  output_->probes_csv->row(row);
  output_->convergence_csv->row({static_cast<double>(info.step), info.time,
                                 static_cast<double>(info.iterations),
                                 static_cast<double>(info.cutbacks), relative_residual,
                                 info.strain_energy, info.kinetic_energy, info.external_work});
  bool reported = force_vtu || info.step == 0;
  for (double m : report_at_) reported = reported || std::abs(m - state.time) < 1e-12;
  const bool interval = vtu_interval_ > 0 && info.step % vtu_interval_ == 0;
  if (reported || interval) {
    write_fields(state, info);
  } else {
    pending_ = std::make_unique<SolidState>(state);
    pending_info_ = info;
  }
}

void SolidCase::write_fields(const SolidState& state, const StepInfo& info) {
  pending_.reset();
  if (!output_ || !output_->pvd) return;
  // The .pvd time axis must increase: under displacement control the load factor
  // may fall past a limit point, so the controlled fraction is used there.
  const double t = controlled_ ? info.control_fraction : state.time;
  const auto file = output_->folder / fmt::format("solid_{:06d}.vtu", output_->vtu_count++);
  io::write_vtu(file, field_grid(*model_, state));
  output_->pvd->add(t, file);
}

NewtonSettings SolidCase::newton_settings() const {
  const auto nn = node_.section("analysis").section("newton");
  NewtonSettings newton;
  newton.max_iterations = static_cast<int>(nn.integer("max_iterations"));
  newton.residual_tolerance = nn.real("residual_tolerance");
  newton.energy_tolerance = nn.real("energy_tolerance");
  newton.line_search = nn.boolean("line_search");
  return newton;
}

DynamicSettings SolidCase::dynamic_settings() const {
  const auto analysis = node_.section("analysis");
  DynamicSettings s;
  if (analysis_type_ != "dynamic" && analysis_type_ != "coupled") return s;
  s.scheme = analysis.string("scheme") == "newmark" ? DynamicScheme::kNewmark
                                                    : DynamicScheme::kGeneralizedAlpha;
  s.beta = analysis.real("beta");
  s.gamma = analysis.real("gamma");
  s.rho_inf = analysis.real("rho_inf");
  const std::string& pred = analysis.string("predictor");
  s.predictor = pred == "displacement" ? DynamicPredictor::kDisplacement
                : pred == "velocity"   ? DynamicPredictor::kVelocity
                                       : DynamicPredictor::kAcceleration;
  if (analysis_type_ == "dynamic") {
    s.dt = analysis.real("time_step");
    s.end_time = analysis.real("end_time");
    s.max_cutbacks = static_cast<int>(analysis.integer("max_cutbacks"));
  }
  return s;
}

void SolidCase::open_outputs(double resume_time) {
  const auto out = node_.section("output");
  if (!options_.write_files) return;
  output_ = std::make_unique<Output>();
  output_->folder = output_folder_;
  io::create_folder(output_folder_);
  io::write_text_atomic(output_folder_ / "resolved.yaml",
                        "# resolved solid section (defaults filled in), written by valvesim\n" +
                            config::resolved_yaml(node_));
  if (out.boolean("fields") && analysis_type_ != "modal") {
    const auto pvd = output_folder_ / "solid.pvd";
    // A restart into another folder (no series there yet) starts a new series.
    output_->pvd = std::make_unique<io::PvdWriter>(resume_time >= 0 && std::filesystem::exists(pvd)
                                                       ? io::PvdWriter::resume(pvd, resume_time)
                                                       : io::PvdWriter(pvd));
    output_->vtu_count = static_cast<int>(output_->pvd->entries().size());
  }
  {
    std::vector<std::string> cols = {analysis_type_ == "static" ? "load_factor [-]" : "t [s]"};
    for (const auto& p : probes_) {
      const std::string unit = p.quantity == "reaction" ? "N" : "m";
      for (const char* c : {"x", "y", "z"})
        cols.push_back(p.name + "." + p.quantity + "_" + c + " [" + unit + "]");
    }
    output_->probes_csv = std::make_unique<io::CsvWriter>(output_folder_ / "probes.csv", cols);
    output_->convergence_csv = std::make_unique<io::CsvWriter>(
        output_folder_ / "convergence.csv",
        std::vector<std::string>{"step", "time", "iterations", "cutbacks", "relative_residual",
                                 "strain_energy [J]", "kinetic_energy [J]", "external_work [J]"});
  }
}

void SolidCase::write_pending_fields() {
  if (!pending_) return;
  const std::unique_ptr<SolidState> last = std::move(pending_);
  write_fields(*last, pending_info_);
}

void SolidCase::close_outputs() {
  // The last step is always written, whatever the interval.
  if (pending_) {
    const std::unique_ptr<SolidState> last = std::move(pending_);
    write_fields(*last, pending_info_);
  }
  if (!output_) return;
  output_->probes_csv->close();
  output_->convergence_csv->close();
  if (!probes_.empty()) {
    auto h5 = io::Hdf5File::create(output_folder_ / "probes.h5");
    for (const auto& p : probes_) {
      Eigen::MatrixXd m(static_cast<Eigen::Index>(p.time.size()), 4);
      for (std::size_t i = 0; i < p.time.size(); ++i) {
        m.row(static_cast<Eigen::Index>(i)) << p.time[i], p.value[i](0), p.value[i](1),
            p.value[i](2);
      }
      h5.write("/probes/" + p.name, m);
      h5.write_attribute("/probes/" + p.name, "columns",
                         std::string(analysis_type_ == "static" ? "load_factor" : "t") + ",x,y,z");
      h5.write_attribute("/probes/" + p.name, "quantity", p.quantity);
    }
    h5.close();
  }
}

void SolidCase::run() {
  const auto analysis = node_.section("analysis");
  const auto out = node_.section("output");
  if (analysis_type_ == "coupled") {
    throw Error("a coupled solid analysis runs only in a fluid-structure case",
                analysis.where("type"),
                "add `fluid:` and `coupling:` sections to the case file, or use type: dynamic");
  }
  open_outputs();
  const NewtonSettings newton = newton_settings();
  ConvergenceFailure failure;
  bool ok = true;
  const auto callback = [&](const SolidState& st, const StepInfo& info) {
    record(st, info, false);
    return true;
  };
  if (analysis_type_ == "static") {
    StaticSettings s;
    s.increments = static_cast<int>(analysis.integer("increments"));
    s.max_cutbacks = static_cast<int>(analysis.integer("max_cutbacks"));
    s.report_at = report_at_;
    if (analysis.has("control")) {
      const auto ctl = analysis.section("control");
      DisplacementControl dc;
      const int comp = ctl.string("component")[0] - 'x';
      for (auto n : find_node_set(model_->mesh, ctl, "nodes")) {
        if (system_->equations()[3 * n + comp] < 0) {
          throw Error("the controlled node set has a constrained component", ctl.where("nodes"),
                      "control a free component of a free node set");
        }
        dc.dofs.push_back(3 * n + comp);
      }
      dc.target = ctl.real("displacement");
      for (const auto& l : node_.list("loads")) {
        if (l.has("amplitude")) {
          throw Error(
              "displacement control scales every load with the load factor; this load has its own "
              "amplitude",
              l.where("amplitude"),
              "remove the amplitude of the loads in a displacement-controlled analysis");
        }
      }
      s.control = dc;
      controlled_ = true;
    }
    ok = run_static(*system_, state_, s, newton, callback, &failure);
  } else if (analysis_type_ == "dynamic") {
    const DynamicSettings s = dynamic_settings();
    ok = run_dynamic(*system_, state_, s, newton, callback, &failure);
  } else {
    std::vector<Eigen::VectorXd> modes;
    try {
      frequencies_ =
          natural_frequencies(*system_, static_cast<int>(analysis.integer("modes")), &modes);
    } catch (const std::runtime_error& e) {
      throw Error(e.what(), analysis.where("type"), "use a coarser mesh for the modal analysis");
    }
    for (std::size_t i = 0; i < frequencies_.size(); ++i)
      log::info("  mode {:3d}: {:.6g} Hz", i + 1, frequencies_[i]);
    if (output_) {
      io::CsvWriter csv(output_folder_ / "frequencies.csv", {"mode", "frequency [Hz]"});
      for (std::size_t i = 0; i < frequencies_.size(); ++i)
        csv.row({static_cast<double>(i + 1), frequencies_[i]});
      csv.close();
      if (out.boolean("fields")) {
        io::PvdWriter pvd(output_folder_ / "modes.pvd");
        for (std::size_t i = 0; i < modes.size(); ++i) {
          SolidState st;
          st.resize(*model_);
          st.u = modes[i] / modes[i].cwiseAbs().maxCoeff();
          st.time = static_cast<double>(i + 1);
          const auto file = output_folder_ / fmt::format("mode_{:03d}.vtu", i + 1);
          io::write_vtu(file, field_grid(*model_, st));
          pvd.add(st.time, file);
        }
      }
    }
  }
  close_outputs();
  if (!ok) {
    const std::string what = analysis_type_ == "static" ? "load factor" : "time";
    throw Error(
        fmt::format("the solid solver could not converge at {} {:.6g}: {}", what, failure.time,
                    failure.reason),
        node_.where("analysis"),
        analysis_type_ == "static"
            ? "use more increments, allow more cut-backs, or check constraints (rigid-body modes) "
              "and loads"
            : "use a smaller time_step, allow more cut-backs, or check constraints and loads");
  }
}

}  // namespace valvesim::solid
