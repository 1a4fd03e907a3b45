// valve_mesh: gmsh/OpenCASCADE CAD of the fitted valve, its leaflet solid-shell meshes and
// the watertight lumen (see valve_mesh.hpp).
#include "preprocess/mesh/valve_mesh.hpp"

#include <fmt/format.h>
#include <gmsh.h>

#include <fcntl.h>
#include <unistd.h>
#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <map>
#include <mutex>
#include <numbers>
#include <optional>
#include <set>
#include <unordered_map>

#include "common/core/error.hpp"
#include "common/core/log.hpp"
#include "common/io/atomic_file.hpp"
#include "common/mesh/checks.hpp"
#include "common/mesh/gmsh_session.hpp"
#include "common/mesh/hex_geometry.hpp"

namespace valvesim::preprocess {
namespace {

namespace occ = gmsh::model::occ;
using Vec3 = Eigen::Vector3d;
constexpr double kPi = std::numbers::pi;
constexpr int kGmshTriangle = 2;
constexpr int kGmshQuad = 3;

/// Rotation of the valve frame into the patient frame (from_frame without translation).
Eigen::Matrix3d frame_rotation(const ValveFrame& frame) {
  Eigen::Matrix3d r;
  const Vec3 o = frame.from_frame(Vec3::Zero());
  for (int k = 0; k < 3; ++k) r.col(k) = frame.from_frame(Vec3::Unit(k)) - o;
  return r;
}

/// Distinct values and multiplicities of a knot vector.
void compress_knots(const std::vector<double>& knots, std::vector<double>& values,
                    std::vector<int>& multiplicities) {
  values.clear();
  multiplicities.clear();
  for (double k : knots) {
    if (!values.empty() && std::abs(k - values.back()) < 1e-12) {
      ++multiplicities.back();
    } else {
      values.push_back(k);
      multiplicities.push_back(1);
    }
  }
}

/// The leaflet patch as an OCC B-spline face (patient coordinates). Returns its tag.
int add_leaflet_surface(const ValveFrame& frame, const BSplineSurface& s) {
  std::vector<int> points;
  for (int j = 0; j < s.nv(); ++j) {
    for (int i = 0; i < s.nu(); ++i) {
      const Vec3 x = frame.from_frame(s.control(i, j));
      points.push_back(occ::addPoint(x.x(), x.y(), x.z()));
    }
  }
  std::vector<double> ku, kv;
  std::vector<int> mu, mv;
  compress_knots(s.knots_u(), ku, mu);
  compress_knots(s.knots_v(), kv, mv);
  const int tag =
      occ::addBSplineSurface(points, s.nu(), -1, s.degree_u(), s.degree_v(), {}, ku, kv, mu, mv);
  gmsh::vectorpair control;
  for (int p : points) control.emplace_back(0, p);
  occ::remove(control);
  return tag;
}

struct LumenGeometry {
  int lateral = -1;       ///< the tube's face
  std::vector<int> caps;  ///< the two flat faces
};

/// A closed spline through `n` points of the cross-section r(theta, z_fit) placed at height
/// z_at (frame), as an OCC wire.
int add_ring(const ValveFrame& frame, const RootSurfaceFit& root, double z_fit, double z_at,
             int n) {
  std::vector<int> points;
  for (int i = 0; i < n; ++i) {
    const double t = 2.0 * kPi * i / n;
    const double r = root.radius(t, z_fit);
    const Vec3 x = frame.from_frame(Vec3(r * std::cos(t), r * std::sin(t), z_at));
    points.push_back(occ::addPoint(x.x(), x.y(), x.z()));
  }
  points.push_back(points.front());
  const int curve = occ::addSpline(points);
  return occ::addWire({curve});
}

/// The lumen as one closed solid lofted through cross-sections: the inlet extension's
/// (the fit's lowest cross-section repeated every ~5 mm), the fit's every ~2.5 mm, the
/// outlet extension's; OpenCASCADE closes it with the two flat caps, sharing their edges.
/// Call occ::synchronize after.
LumenGeometry add_lumen(const ValveFrame& frame, const RootSurfaceFit& root,
                        const ValveMeshParameters& p) {
  constexpr int kRingPoints = 64;
  const double z0 = root.z_min(), z1 = root.z_max();
  const int rings = std::max(8, static_cast<int>(std::ceil((z1 - z0) / 2.5)));
  // Extensions: the end cross-section every ~5 mm (none for a zero length).
  const int rings_in = p.inlet_extension > 0.0
                           ? std::max(1, static_cast<int>(std::ceil(p.inlet_extension / 5.0)))
                           : 0;
  const int rings_out = p.outlet_extension > 0.0
                            ? std::max(1, static_cast<int>(std::ceil(p.outlet_extension / 5.0)))
                            : 0;
  std::vector<int> wires;
  for (int k = 0; k < rings_in; ++k) {
    wires.push_back(
        add_ring(frame, root, z0, z0 - p.inlet_extension * (rings_in - k) / rings_in, kRingPoints));
  }
  for (int k = 0; k <= rings; ++k) {
    const double z = z0 + (z1 - z0) * k / rings;
    wires.push_back(add_ring(frame, root, z, z, kRingPoints));
  }
  for (int k = 1; k <= rings_out; ++k) {
    wires.push_back(
        add_ring(frame, root, z1, z1 + p.outlet_extension * k / rings_out, kRingPoints));
  }
  gmsh::vectorpair solid;
  occ::addThruSections(wires, solid, -1, true, false);
  // The rings' through-points and curves are not part of the solid: drop them (the CAD and
  // the mesh would carry thousands of loose vertices).
  gmsh::vectorpair loose;
  occ::getEntities(loose, 0);
  gmsh::vectorpair curves;
  occ::getEntities(curves, 1);
  loose.insert(loose.end(), curves.begin(), curves.end());
  occ::synchronize();
  {
    gmsh::vectorpair keep;
    for (const auto& e : solid) {
      gmsh::vectorpair b;
      gmsh::model::getBoundary({e}, b, false, false, true);
      keep.insert(keep.end(), b.begin(), b.end());
    }
    std::set<std::pair<int, int>> bound(keep.begin(), keep.end());
    gmsh::vectorpair drop;
    for (const auto& e : loose) {
      if (!bound.count(e)) drop.push_back(e);
    }
    occ::remove(drop, false);
  }
  LumenGeometry g;
  for (const auto& e : solid) {
    if (e.first != 3) continue;
    gmsh::vectorpair faces;
    occ::synchronize();
    gmsh::model::getBoundary({e}, faces, false, false, false);
    for (const auto& f : faces) {
      std::string type;
      gmsh::model::getType(2, f.second, type);
      if (type == "Plane") {
        g.caps.push_back(f.second);
      } else {
        g.lateral = f.second;
      }
    }
  }
  if (g.lateral < 0 || g.caps.size() != 2) {
    throw Error(
        "OpenCASCADE did not make a closed lumen (" + std::to_string(g.caps.size()) + " flat caps)",
        {}, "check the root fit in geometry/root.vtp");
  }
  return g;
}

template <class F>
void with_gmsh(const std::string& what, const std::string& fix, F&& f) {
  try {
    f();
  } catch (const Error&) {
    throw;
  } catch (const std::string& msg) {
    throw Error("gmsh failed " + what + ": " + msg, {}, fix);
  } catch (const std::exception& e) {
    throw Error(std::string("gmsh failed ") + what + ": " + e.what(), {}, fix);
  }
}

double angle_deg(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / kPi;
}

/// Frame angle of a point (valve frame), in [0, 2 pi).
double frame_angle(const ValveFrame& frame, const Vec3& x) {
  const Vec3 f = frame.to_frame(x);
  double t = std::atan2(f.y(), f.x());
  return t < 0 ? t + 2.0 * kPi : t;
}

double wrap_distance(double a, double b) {
  double d = std::fmod(std::abs(a - b), 2.0 * kPi);
  return std::min(d, 2.0 * kPi - d);
}

/// The u of the patch's iso-line through the vestigial commissure of a conjoint cusp (the
/// frame's fused commissure, the patch's crease; else the highest attachment sample between
/// its two nadirs), or NaN when the leaflet has neither.
double raphe_parameter(const ValveFrame& frame, const LeafletSurfaceFit& fit) {
  auto nearest_u = [&](const Vec3& target) {
    double best_u = 0.5, best_d = std::numeric_limits<double>::infinity();
    for (int i = 0; i <= 2000; ++i) {
      const double u = i / 2000.0;
      const double d = (fit.surface.point(u, 0.0) - target).norm();
      if (d < best_d) {
        best_d = d;
        best_u = u;
      }
    }
    return best_u;
  };
  for (const NamedPoint& f : frame.fused_commissures) {
    if (f.name == "fused-commissure-" + fit.leaflet) return nearest_u(frame.to_frame(f.position));
  }
  const NamedPoint* n1 = nullptr;
  const NamedPoint* n2 = nullptr;
  for (const NamedPoint& n : frame.nadirs) {
    if (n.name == "nadir-" + fit.leaflet + "-1") n1 = &n;
    if (n.name == "nadir-" + fit.leaflet + "-2") n2 = &n;
  }
  const ValveFrame::Attachment* att = nullptr;
  for (const auto& a : frame.attachment) {
    if (a.leaflet == fit.leaflet) att = &a;
  }
  if (n1 == nullptr || n2 == nullptr || att == nullptr || att->samples.size() < 3) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  auto nearest = [&](const Vec3& x) {
    const double t = frame_angle(frame, x);
    std::size_t best = 0;
    for (std::size_t i = 1; i < att->samples.size(); ++i) {
      if (wrap_distance(att->samples[i].theta, t) < wrap_distance(att->samples[best].theta, t)) {
        best = i;
      }
    }
    return best;
  };
  std::size_t a = nearest(n1->position), b = nearest(n2->position);
  if (a > b) std::swap(a, b);
  std::size_t top = a;
  for (std::size_t i = a; i <= b; ++i) {
    if (att->samples[i].height > att->samples[top].height) top = i;
  }
  const AttachmentSample& s = att->samples[top];
  return nearest_u(Vec3(s.radius * std::cos(s.theta), s.radius * std::sin(s.theta), s.height));
}

struct LeafletMesh {
  mesh::VolumeMesh mesh;  ///< this leaflet alone, with its sets
  LeafletMeshInfo info;
  Vec3 worst_at = Vec3::Zero();       ///< centre of the worst hexahedron
  Eigen::Vector2d worst_uv = {0, 0};  ///< its mid-surface parameters
};

/// Appends one leaflet's mesh to `out`: node and cell ids shifted, sets of the same name
/// joined.
void append_leaflet(mesh::VolumeMesh& out, const mesh::VolumeMesh& m) {
  const auto base = static_cast<std::int32_t>(out.num_nodes());
  const auto cell_base = static_cast<std::int32_t>(out.num_cells());
  out.points.conservativeResize(3, out.points.cols() + m.points.cols());
  out.points.rightCols(m.points.cols()) = m.points;
  for (auto h : m.hexes) {
    for (auto& v : h) v += base;
    out.hexes.push_back(h);
  }
  for (const auto& [name, set] : m.node_sets) {
    auto& to = out.node_sets[name];
    for (auto i : set) to.push_back(base + i);
  }
  for (const auto& [name, set] : m.cell_sets) {
    auto& to = out.cell_sets[name];
    for (auto c : set) to.push_back(cell_base + c);
  }
  for (const auto& [name, set] : m.face_sets) {
    auto& to = out.face_sets[name];
    for (auto f : set) to.push_back({cell_base + f.cell, f.face});
  }
  out.fibres.insert(out.fibres.end(), m.fibres.begin(), m.fibres.end());
}

LeafletMesh extrude_leaflet(const ValveFrame& frame, const Eigen::Matrix3d& rotation,
                            const LeafletSurfaceFit& fit, int tag, double thickness, bool smooth) {
  LeafletMesh result;
  mesh::VolumeMesh& out = result.mesh;

  const std::string& L = fit.leaflet;
  std::vector<std::size_t> qtags, qnodes;
  gmsh::model::mesh::getElementsByType(kGmshQuad, qtags, qnodes, tag);
  std::vector<int> types;
  std::vector<std::vector<std::size_t>> etags, enodes;
  gmsh::model::mesh::getElements(types, etags, enodes, 2, tag);
  for (std::size_t k = 0; k < types.size(); ++k) {
    if (types[k] != kGmshQuad && !etags[k].empty()) {
      throw Error("gmsh left " + std::to_string(etags[k].size()) +
                      " non-quadrangle elements on leaflet " + L,
                  {}, "change mesh.leaflet_element_size in patient.yaml slightly and rerun");
    }
  }
  if (qtags.empty()) {
    throw Error("gmsh produced no quadrangles on leaflet " + L, {},
                "reduce mesh.leaflet_element_size in patient.yaml");
  }
  // Compact node numbering of the mid-surface.
  std::unordered_map<std::size_t, std::int32_t> local;
  std::vector<std::size_t> gmsh_tag;
  for (std::size_t t : qnodes) {
    if (local.emplace(t, static_cast<std::int32_t>(gmsh_tag.size())).second) gmsh_tag.push_back(t);
  }
  const auto n = static_cast<Eigen::Index>(gmsh_tag.size());
  Eigen::Matrix3Xd x(3, n);
  std::vector<double> flat(3 * gmsh_tag.size());
  for (Eigen::Index i = 0; i < n; ++i) {
    std::vector<double> c, pc;
    gmsh::model::mesh::getNode(gmsh_tag[static_cast<std::size_t>(i)], c, pc);
    x.col(i) = Vec3(c[0], c[1], c[2]);
    std::copy(c.begin(), c.begin() + 3, flat.begin() + 3 * i);
  }
  std::vector<double> uv;
  gmsh::model::getParametrization(2, tag, flat, uv);
  auto u_of = [&](Eigen::Index i) { return std::clamp(uv[2 * i], 0.0, 1.0); };
  auto v_of = [&](Eigen::Index i) { return std::clamp(uv[2 * i + 1], 0.0, 1.0); };

  if (smooth) {
    // Laplacian smoothing on the surface itself: each interior node to the mean of its
    // neighbours, put back on the patch (closest point from its own parameters); boundary
    // nodes stay. gmsh smooths in the parameter plane, which the collapsed commissure
    // columns distort (fans of slivers at the tips); this smooths where the elements are.
    std::vector<std::set<std::int32_t>> neighbours(static_cast<std::size_t>(n));
    std::map<std::pair<std::int32_t, std::int32_t>, int> uses;
    for (std::size_t q = 0; q < qtags.size(); ++q) {
      for (int k = 0; k < 4; ++k) {
        const std::int32_t a = local.at(qnodes[4 * q + k]),
                           b = local.at(qnodes[4 * q + (k + 1) % 4]);
        neighbours[static_cast<std::size_t>(a)].insert(b);
        neighbours[static_cast<std::size_t>(b)].insert(a);
        ++uses[{std::min(a, b), std::max(a, b)}];
      }
    }
    std::vector<char> fixed(static_cast<std::size_t>(n), 0);
    for (const auto& [e, count] : uses) {
      if (count == 1)
        fixed[static_cast<std::size_t>(e.first)] = fixed[static_cast<std::size_t>(e.second)] = 1;
    }
    for (int sweep = 0; sweep < 10; ++sweep) {
      for (Eigen::Index i = 0; i < n; ++i) {
        if (fixed[static_cast<std::size_t>(i)]) continue;
        Vec3 mean = Vec3::Zero();
        for (auto j : neighbours[static_cast<std::size_t>(i)]) mean += x.col(j);
        mean /= static_cast<double>(neighbours[static_cast<std::size_t>(i)].size());
        const Eigen::Vector2d q =
            fit.surface.closest(frame.to_frame(mean), Eigen::Vector2d(uv[2 * i], uv[2 * i + 1]));
        uv[2 * i] = q.x();
        uv[2 * i + 1] = q.y();
        x.col(i) = frame.from_frame(fit.surface.point(q.x(), q.y()));
      }
    }
  }

  // Quads oriented along the patch normal S_u x S_v.
  std::vector<std::array<std::int32_t, 4>> quads(qtags.size());
  Eigen::Matrix3Xd normal = Eigen::Matrix3Xd::Zero(3, n);
  for (std::size_t q = 0; q < qtags.size(); ++q) {
    auto& quad = quads[q];
    double uc = 0.0, vc = 0.0;
    for (int k = 0; k < 4; ++k) {
      quad[k] = local.at(qnodes[4 * q + k]);
      uc += 0.25 * u_of(quad[k]);
      vc += 0.25 * v_of(quad[k]);
    }
    std::set<std::int32_t> distinct(quad.begin(), quad.end());
    if (distinct.size() != 4) {
      throw Error("gmsh made a collapsed quadrangle on leaflet " + L, {},
                  "change mesh.leaflet_element_size in patient.yaml slightly and rerun");
    }
    Vec3 s, su, sv;
    fit.surface.derivatives(uc, vc, s, su, sv);
    const Vec3 patch_normal = rotation * su.cross(sv);
    const Vec3 area =
        0.5 * (x.col(quad[2]) - x.col(quad[0])).cross(x.col(quad[3]) - x.col(quad[1]));
    if (area.dot(patch_normal) < 0.0) std::swap(quad[1], quad[3]);
    const Vec3 a = area.dot(patch_normal) < 0.0 ? Vec3(-area) : area;
    for (int k = 0; k < 4; ++k) normal.col(quad[k]) += a;
  }
  for (Eigen::Index i = 0; i < n; ++i) normal.col(i).normalize();

  // This leaflet's hexahedra, then appended to `out`.
  mesh::VolumeMesh m;
  m.points.resize(3, 2 * n);
  m.points.leftCols(n) = x - 0.5 * thickness * normal;
  m.points.rightCols(n) = x + 0.5 * thickness * normal;
  const auto top = static_cast<std::int32_t>(n);
  for (const auto& q : quads) {
    m.hexes.push_back({q[0], q[1], q[2], q[3], q[0] + top, q[1] + top, q[2] + top, q[3] + top});
  }
  LeafletMeshInfo info;
  info.leaflet = L;
  info.thickness = thickness;
  info.nodes = m.num_nodes();
  info.quality.elements = m.num_cells();
  info.quality.min_angle_deg = 180.0;
  info.quality.max_angle_deg = 0.0;
  for (const auto& q : quads) {
    double shortest = std::numeric_limits<double>::infinity(), longest = 0.0;
    for (int k = 0; k < 4; ++k) {
      const Vec3 e1 = x.col(q[(k + 1) % 4]) - x.col(q[k]);
      const Vec3 e2 = x.col(q[(k + 3) % 4]) - x.col(q[k]);
      const double ang = angle_deg(e1, e2);
      info.quality.min_angle_deg = std::min(info.quality.min_angle_deg, ang);
      info.quality.max_angle_deg = std::max(info.quality.max_angle_deg, ang);
      shortest = std::min(shortest, e1.norm());
      longest = std::max(longest, e1.norm());
    }
    info.quality.max_aspect_ratio = std::max(info.quality.max_aspect_ratio, longest / shortest);
    info.midsurface_area +=
        0.5 * (x.col(q[2]) - x.col(q[0])).cross(x.col(q[3]) - x.col(q[1])).norm();
  }
  // The worst hexahedron: the quality figure, and where it is for the caller's message.
  {
    double worst = std::numeric_limits<double>::infinity();
    std::size_t worst_cell = 0;
    for (std::size_t c = 0; c < m.num_cells(); ++c) {
      const double q = mesh::cell_scaled_jacobian(m, c);
      if (q < worst) {
        worst = q;
        worst_cell = c;
      }
    }
    info.quality.min_scaled_jacobian = worst;
    result.worst_at = mesh::hex_centroid(mesh::cell_coordinates(m, worst_cell));
    for (int k = 0; k < 4; ++k) {
      result.worst_uv +=
          0.25 * Eigen::Vector2d(u_of(quads[worst_cell][k]), v_of(quads[worst_cell][k]));
    }
  }
  // The mean edge length of the quadrangles (the raphe set's half-width is half of it).
  double edge_sum = 0.0;
  for (const auto& q : quads) {
    for (int k = 0; k < 4; ++k) edge_sum += (x.col(q[(k + 1) % 4]) - x.col(q[k])).norm();
  }
  const double mean_edge = edge_sum / (4.0 * static_cast<double>(quads.size()));

  // Sets.
  const auto base = static_cast<std::int32_t>(out.num_nodes());
  const auto cell_base = static_cast<std::int32_t>(out.num_cells());
  const double tip_tol = 1e-6 * (1.0 + x.cwiseAbs().maxCoeff());
  const Vec3 c1 = frame.from_frame(fit.surface.point(0.0, 0.5));
  const Vec3 c2 = frame.from_frame(fit.surface.point(1.0, 0.5));
  std::vector<std::int32_t> attachment, free_edge, commissures, raphe;
  const double u_raphe = raphe_parameter(frame, fit);
  std::vector<Vec3> raphe_line;
  if (std::isfinite(u_raphe)) {
    for (int k = 0; k <= 400; ++k)
      raphe_line.push_back(frame.from_frame(fit.surface.point(u_raphe, k / 400.0)));
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto id = static_cast<std::int32_t>(i);
    const bool tip = (x.col(i) - c1).norm() < tip_tol || (x.col(i) - c2).norm() < tip_tol;
    if (tip) commissures.push_back(id);
    if (v_of(i) < 1e-7 || tip) attachment.push_back(id);
    if (v_of(i) > 1.0 - 1e-7 || tip) free_edge.push_back(id);
    if (!raphe_line.empty()) {
      double d = std::numeric_limits<double>::infinity();
      for (const Vec3& r : raphe_line) d = std::min(d, (x.col(i) - r).norm());
      if (d <= 0.5 * mean_edge) raphe.push_back(id);
    }
  }
  auto both_faces = [&](const std::vector<std::int32_t>& mid) {
    std::vector<std::int32_t> ids;
    for (auto i : mid) ids.push_back(base + i);
    for (auto i : mid) ids.push_back(base + i + top);
    std::sort(ids.begin(), ids.end());
    return ids;
  };
  auto add_node_set = [&](const std::string& name, const std::vector<std::int32_t>& mid) {
    auto ids = both_faces(mid);
    out.node_sets[name + "-" + L] = ids;
    auto& joined = out.node_sets[name];
    joined.insert(joined.end(), ids.begin(), ids.end());
    std::sort(joined.begin(), joined.end());
  };
  if (commissures.size() != 2) {
    throw Error("leaflet " + L + ": found " + std::to_string(commissures.size()) +
                    " commissure corners in its mesh instead of 2",
                {},
                "check the leaflet fit in geometry/leaflets.vtp; this is a valvesim bug if the fit "
                "looks right");
  }
  add_node_set("attachment", attachment);
  add_node_set("free-edge", free_edge);
  add_node_set("commissures", commissures);
  if (!raphe.empty()) {
    out.node_sets["raphe-" + L] = both_faces(raphe);
    info.has_raphe = true;
  }
  // Attachment side faces: boundary edges of the quad mesh with both ends on the
  // attachment line (a commissure tip counts as on it, but not an edge joining both tips).
  std::vector<char> tip_node(static_cast<std::size_t>(n), 0),
      wall_node(static_cast<std::size_t>(n), 0);
  for (auto i : commissures) tip_node[static_cast<std::size_t>(i)] = 1;
  for (auto i : attachment) wall_node[static_cast<std::size_t>(i)] = 1;
  std::map<std::pair<std::int32_t, std::int32_t>, int> edge_use;
  auto edge_key = [](std::int32_t a, std::int32_t b) {
    return std::make_pair(std::min(a, b), std::max(a, b));
  };
  for (const auto& q : quads) {
    for (int k = 0; k < 4; ++k) ++edge_use[edge_key(q[k], q[(k + 1) % 4])];
  }
  std::set<std::int32_t> on_raphe(raphe.begin(), raphe.end());
  std::vector<mesh::FaceRef> wall_faces;
  std::vector<std::int32_t> raphe_cells;
  for (std::size_t c = 0; c < quads.size(); ++c) {
    const auto& q = quads[c];
    bool touches_raphe = false;
    for (int k = 0; k < 4; ++k) {
      const std::int32_t a = q[k], b = q[(k + 1) % 4];
      const auto ua = static_cast<std::size_t>(a), ub = static_cast<std::size_t>(b);
      // Side face of the hexahedron over quad edge (k, k+1): local faces 2, 3, 4, 5.
      if (edge_use[edge_key(a, b)] == 1 && wall_node[ua] && wall_node[ub] &&
          !(tip_node[ua] && tip_node[ub])) {
        wall_faces.push_back(
            {cell_base + static_cast<std::int32_t>(c), static_cast<std::int8_t>(2 + k)});
      }
      if (on_raphe.count(a)) touches_raphe = true;
    }
    if (touches_raphe) raphe_cells.push_back(cell_base + static_cast<std::int32_t>(c));
  }
  out.face_sets["attachment-" + L] = wall_faces;
  auto& wall_all = out.face_sets["attachment"];
  wall_all.insert(wall_all.end(), wall_faces.begin(), wall_faces.end());
  if (!raphe_cells.empty()) out.cell_sets["raphe-" + L] = raphe_cells;
  std::vector<std::int32_t> cells(m.num_cells());
  for (std::size_t c = 0; c < cells.size(); ++c)
    cells[c] = cell_base + static_cast<std::int32_t>(c);
  out.cell_sets["leaflet-" + L] = cells;
  auto& all = out.cell_sets["leaflets"];
  all.insert(all.end(), cells.begin(), cells.end());

  // Fibres: S_u at each cell's centre, on the cell's mid-surface.
  for (std::size_t c = 0; c < quads.size(); ++c) {
    double uc = 0.0, vc = 0.0;
    for (int k = 0; k < 4; ++k) {
      uc += 0.25 * u_of(quads[c][k]);
      vc += 0.25 * v_of(quads[c][k]);
    }
    Vec3 s, su, sv;
    fit.surface.derivatives(uc, vc, s, su, sv);
    const Vec3 nrm = mesh::hex_midsurface_normal(mesh::cell_coordinates(m, c));
    Vec3 f = rotation * su;
    f -= f.dot(nrm) * nrm;
    if (f.norm() < 1e-12) {
      throw Error("leaflet " + L + ": the circumferential direction is normal to cell " +
                      std::to_string(cell_base + static_cast<std::int64_t>(c)),
                  {}, "check the leaflet fit in geometry/leaflets.vtp for folds");
    }
    out.fibres.push_back(f.normalized());
  }
  // Into the result (empty so far: ids unchanged).
  out.points = m.points;
  out.hexes = m.hexes;
  result.info = info;
  return result;
}

/// The lumen's triangulation: the tube structured in (theta, z) on the fitted r(theta, z)
/// (straight in the extensions; every other ring turned by half a step, so the triangles
/// are near equilateral), closed by flat caps that gmsh triangulates inside the end rings'
/// own vertices. (gmsh's surface meshers, given the OpenCASCADE loft of the same tube, can
/// stall on its periodic parametrisation; the structured tube cannot.)
void mesh_lumen(const ValveFrame& frame, const RootSurfaceFit& root, const ValveMeshParameters& p,
                ValveMeshes& out) {
  const double h = p.root_element_size;
  const double z0 = root.z_min(), z1 = root.z_max();
  const double z_in = z0 - p.inlet_extension, z_out = z1 + p.outlet_extension;
  double perimeter = 0.0;
  for (int j = 0; j <= 20; ++j) {
    const double z = z0 + (z1 - z0) * j / 20.0;
    double per = 0.0;
    for (int i = 0; i < 360; ++i) per += root.radius(2.0 * kPi * i / 360.0, z) * 2.0 * kPi / 360.0;
    perimeter = std::max(perimeter, per);
  }
  const int n_theta = std::max(12, static_cast<int>(std::ceil(perimeter / h)));
  const double row = h * std::sqrt(3.0) / 2.0;  // ring spacing of equilateral triangles
  std::vector<double> zs;
  auto add_levels = [&](double a, double b, bool include_a) {
    const int n = std::max(1, static_cast<int>(std::ceil((b - a) / row)));
    for (int k = include_a ? 0 : 1; k <= n; ++k) zs.push_back(a + (b - a) * k / n);
  };
  if (z_in < z0) add_levels(z_in, z0, true);
  add_levels(z0, z1, zs.empty());
  if (z_out > z1) add_levels(z1, z_out, false);
  const auto rings = static_cast<int>(zs.size());
  auto id = [&](int ring, int i) {
    return static_cast<std::int32_t>(ring * n_theta + ((i % n_theta) + n_theta) % n_theta);
  };
  out.lumen.points.resize(3, static_cast<Eigen::Index>(rings) * n_theta);
  for (int k = 0; k < rings; ++k) {
    const double zf = std::clamp(zs[static_cast<std::size_t>(k)], z0, z1);
    for (int i = 0; i < n_theta; ++i) {
      const double t = 2.0 * kPi * (i + 0.5 * (k % 2)) / n_theta;
      const double r = root.radius(t, zf);
      out.lumen.points.col(id(k, i)) =
          frame.from_frame(Vec3(r * std::cos(t), r * std::sin(t), zs[static_cast<std::size_t>(k)]));
    }
  }
  // Ring k+1 is turned by +half a step when k is even, by -half when k is odd; both
  // triangles per quad keep theta increasing then z increasing: outward (S_theta x S_z).
  for (int k = 0; k + 1 < rings; ++k) {
    const double zm = 0.5 * (zs[static_cast<std::size_t>(k)] + zs[static_cast<std::size_t>(k + 1)]);
    const double region = zm < z0 ? 1.0 : (zm > z1 ? 2.0 : 0.0);
    for (int i = 0; i < n_theta; ++i) {
      if (k % 2 == 0) {
        out.lumen.triangles.push_back({id(k, i), id(k, i + 1), id(k + 1, i)});
        out.lumen.triangles.push_back({id(k, i + 1), id(k + 1, i + 1), id(k + 1, i)});
      } else {
        out.lumen.triangles.push_back({id(k, i), id(k, i + 1), id(k + 1, i + 1)});
        out.lumen.triangles.push_back({id(k, i), id(k + 1, i + 1), id(k + 1, i)});
      }
      out.lumen_region.push_back(region);
      out.lumen_region.push_back(region);
    }
  }
  // Caps: gmsh triangulates each end ring's polygon, keeping its vertices.
  const Vec3 axis = frame.axis.normalized();
  for (int cap = 0; cap < 2; ++cap) {
    const int ring = cap == 0 ? 0 : rings - 1;
    with_gmsh(
        "triangulating the lumen's caps", "change mesh.root_element_size in patient.yaml", [&] {
          gmsh::model::add("cap");
          std::vector<int> pts, lines;
          for (int i = 0; i < n_theta; ++i) {
            const Vec3 x = out.lumen.points.col(id(ring, i));
            pts.push_back(gmsh::model::geo::addPoint(x.x(), x.y(), x.z(), h));
          }
          for (int i = 0; i < n_theta; ++i) {
            lines.push_back(gmsh::model::geo::addLine(pts[i], pts[(i + 1) % n_theta]));
          }
          const int loop = gmsh::model::geo::addCurveLoop(lines);
          const int surface = gmsh::model::geo::addPlaneSurface({loop});
          gmsh::model::geo::synchronize();
          for (int l : lines) gmsh::model::mesh::setTransfiniteCurve(l, 2);
          gmsh::option::setNumber("Mesh.MeshSizeMin", h);
          gmsh::option::setNumber("Mesh.MeshSizeMax", h);
          gmsh::option::setNumber("Mesh.MeshSizeFromPoints", 1);
          gmsh::option::setNumber("Mesh.Algorithm", 6);
          gmsh::option::setNumber("Mesh.RecombineAll", 0);
          gmsh::option::setNumber("Mesh.SubdivisionAlgorithm", 0);
          gmsh::option::setNumber("Mesh.Smoothing", 1);
          gmsh::model::mesh::generate(2);
          // gmsh node -> lumen vertex: the ring's own vertices by their point entity.
          std::unordered_map<std::size_t, std::int32_t> vertex;
          for (int i = 0; i < n_theta; ++i) {
            std::vector<std::size_t> tags;
            std::vector<double> c, pc;
            gmsh::model::mesh::getNodes(tags, c, pc, 0, pts[i]);
            for (auto t : tags) vertex[t] = id(ring, i);
          }
          std::vector<std::size_t> et, en;
          gmsh::model::mesh::getElementsByType(kGmshTriangle, et, en, surface);
          auto lumen_vertex = [&](std::size_t tag) {
            auto it = vertex.find(tag);
            if (it != vertex.end()) return it->second;
            std::vector<double> c, pc;
            gmsh::model::mesh::getNode(tag, c, pc);
            const auto n = static_cast<std::int32_t>(out.lumen.points.cols());
            out.lumen.points.conservativeResize(3, n + 1);
            out.lumen.points.col(n) = Vec3(c[0], c[1], c[2]);
            vertex[tag] = n;
            return n;
          };
          const Vec3 outward = cap == 0 ? Vec3(-axis) : axis;
          for (std::size_t t = 0; t < et.size(); ++t) {
            std::array<std::int32_t, 3> tri{lumen_vertex(en[3 * t]), lumen_vertex(en[3 * t + 1]),
                                            lumen_vertex(en[3 * t + 2])};
            const Vec3 a = out.lumen.points.col(tri[0]);
            const Vec3 nt =
                (out.lumen.points.col(tri[1]) - a).cross(out.lumen.points.col(tri[2]) - a);
            if (nt.dot(outward) < 0.0) std::swap(tri[1], tri[2]);
            out.lumen.triangles.push_back(tri);
            out.lumen_region.push_back(cap == 0 ? 3.0 : 4.0);
          }
          gmsh::model::remove();
        });
  }
  out.lumen_info.axis = axis;
  out.lumen_info.inlet_centre = frame.from_frame(Vec3(0, 0, zs.front()));
  out.lumen_info.outlet_centre = frame.from_frame(Vec3(0, 0, zs.back()));
}

}  // namespace

ValveMeshes mesh_valve(const ValveFrame& frame, const std::vector<LeafletSurfaceFit>& leaflets,
                       const RootSurfaceFit& root, const ValveMeshParameters& p) {
  if (p.thickness.size() != leaflets.size()) {
    throw Error("mesh_valve: " + std::to_string(p.thickness.size()) + " thicknesses for " +
                    std::to_string(leaflets.size()) + " leaflets",
                {}, "give one thickness per leaflet");
  }
  const Eigen::Matrix3d rotation = frame_rotation(frame);
  ValveMeshes out;
  std::lock_guard<std::mutex> lock(mesh::detail::gmsh_mutex());
  mesh::detail::GmshSession session;

  // Leaflets: each in its own model, all-quad mid-surfaces. Triangles of twice the size,
  // recombined (Blossom) and every element split into quadrangles (all-quad by construction;
  // the split halves the edge length), smoothed. Blossom's own full-quad mode left
  // triangles near the degenerate commissure edges. The surface mesher and size are chosen
  // per leaflet: the first of MeshAdapt, Frontal-Delaunay, Delaunay at the element size, then
  // at 0.9 and 1.1 times it, whose hexahedra all have a scaled Jacobian of 0.3 or more, else
  // the best of them (Mesh.Algorithm 8 segfaults in gmsh 4.8).
  for (std::size_t k = 0; k < leaflets.size(); ++k) {
    const std::string& L = leaflets[k].leaflet;
    with_gmsh("meshing leaflet " + L, "change mesh.leaflet_element_size in patient.yaml", [&] {
      auto mesh_with = [&](int algorithm, double size) {
        gmsh::model::add("leaflet");
        const int tag = add_leaflet_surface(frame, leaflets[k].surface);
        occ::synchronize();
        gmsh::option::setNumber("Mesh.MeshSizeMin", 2.0 * size);
        gmsh::option::setNumber("Mesh.MeshSizeMax", 2.0 * size);
        gmsh::option::setNumber("Mesh.MeshSizeFromPoints", 0);
        gmsh::option::setNumber("Mesh.Algorithm", algorithm);
        gmsh::option::setNumber("Mesh.RecombineAll", 1);
        gmsh::option::setNumber("Mesh.RecombinationAlgorithm", 1);  // Blossom
        gmsh::option::setNumber("Mesh.SubdivisionAlgorithm", 1);    // all quadrangles
        gmsh::option::setNumber("Mesh.Smoothing", 30);
        gmsh::model::mesh::generate(2);
        return tag;
      };
      // Tries: each mesher at the element size, then at 0.9 and 1.1 times it; each is
      // extruded and judged by its hexahedra.
      struct Try {
        int algorithm;
        double size;
      };
      std::vector<Try> tries;
      for (double f : {1.0, 0.9, 1.1}) {
        for (int a : {1, 6, 5}) tries.push_back({a, f * p.leaflet_element_size});
      }
      std::optional<LeafletMesh> best;
      std::string last_error;
      for (const auto& t : tries) {
        const int tag = mesh_with(t.algorithm, t.size);
        for (bool smooth : {true, false}) {
          try {
            LeafletMesh trial =
                extrude_leaflet(frame, rotation, leaflets[k], tag, p.thickness[k], smooth);
            log::debug(
                "preprocess: leaflet-{}: gmsh algorithm {}, size {:.2f} mm{}: hexahedra scaled "
                "Jacobian >= {:.3f}",
                L, t.algorithm, t.size, smooth ? ", smoothed on the patch" : "",
                trial.info.quality.min_scaled_jacobian);
            if (!best ||
                trial.info.quality.min_scaled_jacobian > best->info.quality.min_scaled_jacobian) {
              best = std::move(trial);
            }
          } catch (const Error& e) {
            last_error = e.problem();
            log::debug("preprocess: leaflet-{}: gmsh algorithm {}, size {:.2f} mm: {}", L,
                       t.algorithm, t.size, e.problem());
          }
        }
        gmsh::model::remove();
        if (best && best->info.quality.min_scaled_jacobian >= 0.3) break;
      }
      if (!best) {
        throw Error(
            "no quadrangle mesh of leaflet " + L + " could be extruded (" + last_error + ")", {},
            "check the leaflet fit in geometry/leaflets.vtp");
      }
      if (!(best->info.quality.min_scaled_jacobian >= p.min_scaled_jacobian)) {
        throw Error("leaflet " + L + " has a hexahedron of scaled Jacobian " +
                        fmt::format("{:.3f} (below {:.2f}) at ({:.2f}, {:.2f}, {:.2f}) mm, "
                                    "patch (u, v) = ({:.3f}, {:.3f})",
                                    best->info.quality.min_scaled_jacobian, p.min_scaled_jacobian,
                                    best->worst_at.x(), best->worst_at.y(), best->worst_at.z(),
                                    best->worst_uv.x(), best->worst_uv.y()),
                    {},
                    "make mesh.leaflet_element_size in patient.yaml smaller (or larger than the "
                    "thickness if it is far below it), or check the leaflet fit in "
                    "geometry/leaflets.vtp for folds");
      }
      append_leaflet(out.leaflets, best->mesh);
      out.leaflet_info.push_back(best->info);
    });
  }
  for (auto& [name, set] : out.leaflets.node_sets) {
    std::sort(set.begin(), set.end());
    set.erase(std::unique(set.begin(), set.end()), set.end());
  }
  mesh::check_mesh(out.leaflets, "the leaflet meshes");

  // Lumen: closed triangulated surface.
  mesh_lumen(frame, root, p, out);
  out.lumen.source = "the root lumen mesh";
  mesh::check_surface(out.lumen, out.lumen.source);
  LumenMeshInfo& li = out.lumen_info;
  li.nodes = out.lumen.num_points();
  li.triangles = out.lumen.num_triangles();
  li.closed = mesh::is_closed(out.lumen);
  if (!li.closed) {
    throw Error("the root lumen mesh is not watertight (an edge is not shared by two triangles)",
                {},
                "change mesh.root_element_size in patient.yaml; if it persists, check the root "
                "fit in geometry/root.vtp");
  }
  mesh::SurfaceMesh oriented = out.lumen;
  mesh::orient_outward(oriented);  // throws if the triangles are not consistently oriented
  li.volume = mesh::enclosed_volume(out.lumen);
  if (!(li.volume > 0.0)) {
    throw Error("the root lumen mesh points inward", {},
                "this is a valvesim bug: please report it");
  }
  li.area = mesh::surface_area(out.lumen);
  li.min_angle_deg = 180.0;
  for (const auto& t : out.lumen.triangles) {
    for (int k = 0; k < 3; ++k) {
      const Vec3 a = out.lumen.points.col(t[(k + 1) % 3]) - out.lumen.points.col(t[k]);
      const Vec3 b = out.lumen.points.col(t[(k + 2) % 3]) - out.lumen.points.col(t[k]);
      li.min_angle_deg = std::min(li.min_angle_deg, angle_deg(a, b));
    }
  }
  return out;
}

void write_valve_step(const std::filesystem::path& path, const ValveFrame& frame,
                      const std::vector<LeafletSurfaceFit>& leaflets, const RootSurfaceFit& root,
                      const ValveMeshParameters& p) {
  io::AtomicFile file(path);
  // gmsh picks the format by extension: keep ".step" last in the temporary name.
  const std::filesystem::path temp = file.temp_path().string() + ".step";
  {
    std::lock_guard<std::mutex> lock(mesh::detail::gmsh_mutex());
    mesh::detail::GmshSession session;
    try {
      with_gmsh("writing the STEP file", "check that the folder is writable", [&] {
        gmsh::model::add("valve");
        for (const auto& fit : leaflets) add_leaflet_surface(frame, fit.surface);
        add_lumen(frame, root, p);
        occ::synchronize();
        // OpenCASCADE's STEP writer prints transfer statistics on stdout: keep them out of
        // the user's terminal and of piped output.
        std::fflush(stdout);
        std::cout.flush();
        const int saved = ::dup(1);
        const int null = ::open("/dev/null", O_WRONLY);
        if (saved >= 0 && null >= 0) ::dup2(null, 1);
        try {
          gmsh::write(temp.string());
        } catch (...) {
          std::fflush(stdout);
          if (saved >= 0) ::dup2(saved, 1);
          if (saved >= 0) ::close(saved);
          if (null >= 0) ::close(null);
          throw;
        }
        std::fflush(stdout);
        if (saved >= 0) ::dup2(saved, 1);
        if (saved >= 0) ::close(saved);
        if (null >= 0) ::close(null);
      });
    } catch (const Error& e) {
      std::filesystem::remove(temp);
      throw Error(e.problem(), file_context(path), e.fix());
    }
  }
  file.commit_from(temp);
}

}  // namespace valvesim::preprocess
