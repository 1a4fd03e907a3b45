#include "common/mesh/generators.hpp"
#include "common/mesh/trig.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <utility>

#include "common/core/error.hpp"
#include "common/mesh/error_context.hpp"
#include "common/mesh/hex_geometry.hpp"

namespace valvesim::mesh {
namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;

std::string to_text(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

void require(bool ok, const std::string& field, double value, const std::string& problem,
             const std::string& fix) {
  if (!ok) throw Error(problem, at_field(field, to_text(value)), fix);
}

void require_positive(double v, const std::string& field) {
  require(std::isfinite(v) && v > 0.0, field, v, "must be a positive length",
          "give a value > 0 in metres");
}

void require_count(int n, const std::string& field) {
  require(n >= 1, field, n, "must be at least 1 element", "give a positive number of elements");
}

using detail::cos_sin;

bool is_full_circle(double span) { return std::abs(span - kTwoPi) <= 1e-12 * kTwoPi; }

void check_span(double theta0, double theta1, const std::string& prefix) {
  const double span = theta1 - theta0;
  require(std::isfinite(span) && span > 0.0 && (span <= kTwoPi || is_full_circle(span)),
          prefix + "1", theta1,
          "the angular range " + prefix + "1 - " + prefix + "0 = " + to_text(span) +
              " rad is not in (0, 2 pi]",
          "give " + prefix + "1 > " + prefix + "0 with a span of at most 2 pi (angles in radians)");
}

/// Each element must span less than pi, or its straight edges collapse it.
void check_division(double span, int n, const std::string& field) {
  require(span / n < std::numbers::pi * (1.0 - 1e-9), field, n,
          "each element would span " + to_text(span / n) +
              " rad; straight-edged elements need less than pi",
          "use at least " +
              std::to_string(static_cast<int>(std::floor(span / std::numbers::pi)) + 1) +
              " elements around (more for accuracy)");
}

/// A logically rectangular shell mid-surface x(u, v), u, v in [0, 1], with unit
/// normal n(u, v) (du x dv must point along n), extruded through the thickness.
struct ShellGrid {
  int nu = 1;
  int nv = 1;
  int nz = 1;
  bool periodic_u = false;
  bool periodic_v = false;
  double thickness = 0.0;
  std::function<Eigen::Vector3d(double, double)> position;
  std::function<Eigen::Vector3d(double, double)> normal;
  std::string umin, umax, vmin, vmax, bottom, top;
};

void sort_unique(std::vector<std::int32_t>& ids) {
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
}

VolumeMesh build_shell(const ShellGrid& g) {
  const int niu = g.periodic_u ? g.nu : g.nu + 1;
  const int niv = g.periodic_v ? g.nv : g.nv + 1;
  const int nlayer = g.nz + 1;
  auto node = [&](int i, int j, int k) {
    if (g.periodic_u) i %= g.nu;
    if (g.periodic_v) j %= g.nv;
    return static_cast<std::int32_t>((k * niv + j) * niu + i);
  };
  auto cell = [&](int i, int j, int k) {
    return static_cast<std::int32_t>((k * g.nv + j) * g.nu + i);
  };

  VolumeMesh mesh;
  mesh.points.resize(3, static_cast<Eigen::Index>(niu) * niv * nlayer);
  for (int j = 0; j < niv; ++j) {
    for (int i = 0; i < niu; ++i) {
      const double u = static_cast<double>(i) / g.nu;
      const double v = static_cast<double>(j) / g.nv;
      const Eigen::Vector3d x = g.position(u, v);
      const Eigen::Vector3d n = g.normal(u, v);
      for (int k = 0; k < nlayer; ++k) {
        const double offset = g.thickness * (-0.5 + static_cast<double>(k) / g.nz);
        mesh.points.col(node(i, j, k)) = x + offset * n;
      }
    }
  }

  mesh.hexes.resize(static_cast<std::size_t>(g.nu) * g.nv * g.nz);
  for (int k = 0; k < g.nz; ++k) {
    for (int j = 0; j < g.nv; ++j) {
      for (int i = 0; i < g.nu; ++i) {
        mesh.hexes[static_cast<std::size_t>(cell(i, j, k))] = {node(i, j, k),
                                                               node(i + 1, j, k),
                                                               node(i + 1, j + 1, k),
                                                               node(i, j + 1, k),
                                                               node(i, j, k + 1),
                                                               node(i + 1, j, k + 1),
                                                               node(i + 1, j + 1, k + 1),
                                                               node(i, j + 1, k + 1)};
      }
    }
  }

  // Sides in u (xi = -1 / +1: faces 5 / 3) and v (eta = -1 / +1: faces 2 / 4).
  auto add_u_side = [&](const std::string& name, int inode, int icell, std::int8_t face) {
    auto& nodes = mesh.node_sets[name];
    auto& faces = mesh.face_sets[name];
    for (int k = 0; k < nlayer; ++k)
      for (int j = 0; j < niv; ++j) nodes.push_back(node(inode, j, k));
    for (int k = 0; k < g.nz; ++k)
      for (int j = 0; j < g.nv; ++j) faces.push_back({cell(icell, j, k), face});
    sort_unique(nodes);
  };
  auto add_v_side = [&](const std::string& name, int jnode, int jcell, std::int8_t face) {
    auto& nodes = mesh.node_sets[name];
    auto& faces = mesh.face_sets[name];
    for (int k = 0; k < nlayer; ++k)
      for (int i = 0; i < niu; ++i) nodes.push_back(node(i, jnode, k));
    for (int k = 0; k < g.nz; ++k)
      for (int i = 0; i < g.nu; ++i) faces.push_back({cell(i, jcell, k), face});
    sort_unique(nodes);
  };
  auto add_surface = [&](const std::string& name, int knode, int kcell, std::int8_t face) {
    auto& nodes = mesh.node_sets[name];
    auto& faces = mesh.face_sets[name];
    for (int j = 0; j < niv; ++j)
      for (int i = 0; i < niu; ++i) nodes.push_back(node(i, j, knode));
    for (int j = 0; j < g.nv; ++j)
      for (int i = 0; i < g.nu; ++i) faces.push_back({cell(i, j, kcell), face});
    sort_unique(nodes);
  };
  if (!g.periodic_u) {
    add_u_side(g.umin, 0, 0, 5);
    add_u_side(g.umax, g.nu, g.nu - 1, 3);
  }
  if (!g.periodic_v) {
    add_v_side(g.vmin, 0, 0, 2);
    add_v_side(g.vmax, g.nv, g.nv - 1, 4);
  }
  add_surface(g.bottom, 0, 0, 0);
  add_surface(g.top, g.nz, g.nz - 1, 1);

  auto& all = mesh.cell_sets["all"];
  all.resize(mesh.hexes.size());
  for (std::size_t c = 0; c < all.size(); ++c) all[c] = static_cast<std::int32_t>(c);
  return mesh;
}

}  // namespace

VolumeMesh make_plate(const PlateSpec& spec) {
  require_positive(spec.Lx, "PlateSpec.Lx");
  require_positive(spec.Ly, "PlateSpec.Ly");
  require_positive(spec.thickness, "PlateSpec.thickness");
  require_count(spec.nx, "PlateSpec.nx");
  require_count(spec.ny, "PlateSpec.ny");
  require_count(spec.nz, "PlateSpec.nz");
  ShellGrid g;
  g.nu = spec.nx;
  g.nv = spec.ny;
  g.nz = spec.nz;
  g.thickness = spec.thickness;
  const Eigen::Vector3d origin = spec.origin;
  const double lx = spec.Lx;
  const double ly = spec.Ly;
  g.position = [origin, lx, ly](double u, double v) {
    return Eigen::Vector3d(origin + Eigen::Vector3d(u * lx, v * ly, 0.0));
  };
  g.normal = [](double, double) { return Eigen::Vector3d(Eigen::Vector3d::UnitZ()); };
  g.umin = "xmin";
  g.umax = "xmax";
  g.vmin = "ymin";
  g.vmax = "ymax";
  g.bottom = "bottom";
  g.top = "top";
  return build_shell(g);
}

VolumeMesh make_annular_plate(const AnnularSpec& spec) {
  require_positive(spec.r_inner, "AnnularSpec.r_inner");
  require_positive(spec.r_outer, "AnnularSpec.r_outer");
  require(spec.r_outer > spec.r_inner, "AnnularSpec.r_outer", spec.r_outer,
          "the outer radius must exceed the inner radius " + to_text(spec.r_inner),
          "give r_outer > r_inner");
  require_positive(spec.thickness, "AnnularSpec.thickness");
  require_count(spec.nr, "AnnularSpec.nr");
  require_count(spec.ntheta, "AnnularSpec.ntheta");
  require_count(spec.nz, "AnnularSpec.nz");
  check_span(spec.theta0, spec.theta1, "AnnularSpec.theta");
  const double span = spec.theta1 - spec.theta0;
  if (spec.closed && !is_full_circle(span)) {
    throw Error("a closed annulus needs theta1 - theta0 = 2 pi, not " + to_text(span),
                at_field("AnnularSpec.closed", "true"),
                "set closed = false for a sector, or span the full circle");
  }
  check_division(span, spec.ntheta, "AnnularSpec.ntheta");
  ShellGrid g;
  g.nu = spec.nr;
  g.nv = spec.ntheta;
  g.nz = spec.nz;
  g.periodic_v = spec.closed;
  g.thickness = spec.thickness;
  const double ri = spec.r_inner;
  const double dr = spec.r_outer - spec.r_inner;
  const double t0 = spec.theta0;
  g.position = [=](double u, double v) {
    const auto [c, s] = cos_sin(t0 + v * span);
    const double r = ri + u * dr;
    return Eigen::Vector3d(r * c, r * s, 0.0);
  };
  g.normal = [](double, double) { return Eigen::Vector3d(Eigen::Vector3d::UnitZ()); };
  g.umin = "inner";
  g.umax = "outer";
  g.vmin = "theta0";
  g.vmax = "theta1";
  g.bottom = "bottom";
  g.top = "top";
  return build_shell(g);
}

VolumeMesh make_cylinder_segment(const CylinderSpec& spec) {
  require_positive(spec.radius, "CylinderSpec.radius");
  require_positive(spec.length, "CylinderSpec.length");
  require_positive(spec.thickness, "CylinderSpec.thickness");
  require(spec.thickness < 2 * spec.radius, "CylinderSpec.thickness", spec.thickness,
          "the thickness must be below twice the mid-surface radius " + to_text(spec.radius),
          "reduce the thickness or increase the radius");
  require_count(spec.ncirc, "CylinderSpec.ncirc");
  require_count(spec.naxial, "CylinderSpec.naxial");
  require_count(spec.nz, "CylinderSpec.nz");
  check_span(spec.theta0, spec.theta1, "CylinderSpec.theta");
  const double span = spec.theta1 - spec.theta0;
  const bool full = is_full_circle(span);
  check_division(span, spec.ncirc, "CylinderSpec.ncirc");
  ShellGrid g;
  g.nu = spec.ncirc;
  g.nv = spec.naxial;
  g.nz = spec.nz;
  g.periodic_u = full;
  g.thickness = spec.thickness;
  const double r = spec.radius;
  const double len = spec.length;
  const double t0 = spec.theta0;
  g.position = [=](double u, double v) {
    const auto [c, s] = cos_sin(t0 + u * span);
    return Eigen::Vector3d(r * c, r * s, v * len);
  };
  g.normal = [=](double u, double) {
    const auto [c, s] = cos_sin(t0 + u * span);
    return Eigen::Vector3d(c, s, 0.0);
  };
  g.umin = "theta0";
  g.umax = "theta1";
  g.vmin = "z0";
  g.vmax = "z1";
  g.bottom = "inner";
  g.top = "outer";
  return build_shell(g);
}

VolumeMesh make_hemisphere(const HemisphereSpec& spec) {
  require_positive(spec.radius, "HemisphereSpec.radius");
  require_positive(spec.thickness, "HemisphereSpec.thickness");
  require(spec.thickness < 2 * spec.radius, "HemisphereSpec.thickness", spec.thickness,
          "the thickness must be below twice the mid-surface radius " + to_text(spec.radius),
          "reduce the thickness or increase the radius");
  require(spec.hole_angle > 0.0 && spec.hole_angle < std::numbers::pi / 2,
          "HemisphereSpec.hole_angle", spec.hole_angle,
          "the polar half-angle of the hole must lie in (0, pi/2) rad (a closed pole would "
          "collapse the elements there)",
          "give e.g. 18 deg = 0.314159 rad");
  require_count(spec.nmerid, "HemisphereSpec.nmerid");
  require_count(spec.ncirc, "HemisphereSpec.ncirc");
  require_count(spec.nz, "HemisphereSpec.nz");
  check_span(spec.phi0, spec.phi1, "HemisphereSpec.phi");
  const double span = spec.phi1 - spec.phi0;
  const bool full = is_full_circle(span);
  check_division(span, spec.ncirc, "HemisphereSpec.ncirc");
  ShellGrid g;
  g.nu = spec.nmerid;
  g.nv = spec.ncirc;
  g.nz = spec.nz;
  g.periodic_v = full;
  g.thickness = spec.thickness;
  const double r = spec.radius;
  const double hole = spec.hole_angle;
  const double p0 = spec.phi0;
  auto direction = [=](double u, double v) {
    // Polar angle from the hole edge (u = 0) to the equator (u = 1).
    const auto [cp, sp] = cos_sin(hole + u * (std::numbers::pi / 2 - hole));
    const auto [ca, sa] = cos_sin(p0 + v * span);
    return Eigen::Vector3d(sp * ca, sp * sa, cp);
  };
  g.position = [=](double u, double v) { return Eigen::Vector3d(r * direction(u, v)); };
  g.normal = direction;
  g.umin = "hole";
  g.umax = "equator";
  g.vmin = "phi0";
  g.vmax = "phi1";
  g.bottom = "inner";
  g.top = "outer";
  VolumeMesh mesh = build_shell(g);

  // Load points of the pinched hemisphere: equator nodes on the +x / +y axes.
  const double tol = 1e-9 * r;
  std::vector<std::int32_t> on_x, on_y;
  for (std::int32_t n : mesh.node_sets.at("equator")) {
    const Eigen::Vector3d x = mesh.points.col(n);
    if (std::abs(x.y()) <= tol && x.x() > 0.0) on_x.push_back(n);
    if (std::abs(x.x()) <= tol && x.y() > 0.0) on_y.push_back(n);
  }
  if (!on_x.empty()) mesh.node_sets["load_x"] = std::move(on_x);
  if (!on_y.empty()) mesh.node_sets["load_y"] = std::move(on_y);
  return mesh;
}

VolumeMesh make_extruded_quads(const Eigen::Matrix2Xd& points2d,
                               const std::vector<std::array<int, 4>>& quads, double thickness,
                               int nz) {
  require_positive(thickness, "thickness");
  require_count(nz, "nz");
  const auto npts = static_cast<int>(points2d.cols());
  if (quads.empty()) {
    throw Error("the 2D quad mesh has no quads", at_field("quads"),
                "pass at least one quad (4 point indices, counter-clockwise)");
  }
  std::vector<char> used(static_cast<std::size_t>(npts), 0);
  // Undirected edge -> number of quads using it, and the first (quad, local edge).
  std::map<std::pair<int, int>, std::pair<int, std::pair<int, int>>> edges;
  for (std::size_t q = 0; q < quads.size(); ++q) {
    const auto& quad = quads[q];
    const std::string where = "quads[" + std::to_string(q) + "]";
    for (int a = 0; a < 4; ++a) {
      if (quad[a] < 0 || quad[a] >= npts) {
        throw Error("point index " + std::to_string(quad[a]) + " is out of range [0, " +
                        std::to_string(npts) + ")",
                    at_field(where), "use 0-based indices into points2d");
      }
      used[static_cast<std::size_t>(quad[a])] = 1;
    }
    // Signed area (shoelace); positive for counter-clockwise.
    double area = 0.0;
    for (int a = 0; a < 4; ++a) {
      const Eigen::Vector2d p = points2d.col(quad[a]);
      const Eigen::Vector2d r = points2d.col(quad[(a + 1) % 4]);
      area += p.x() * r.y() - r.x() * p.y();
    }
    area *= 0.5;
    // Convexity / orientation at each corner: every corner must turn left.
    bool left_turns = true;
    for (int a = 0; a < 4; ++a) {
      const Eigen::Vector2d p = points2d.col(quad[a]);
      const Eigen::Vector2d r = points2d.col(quad[(a + 1) % 4]);
      const Eigen::Vector2d s = points2d.col(quad[(a + 3) % 4]);
      const Eigen::Vector2d e1 = r - p;
      const Eigen::Vector2d e2 = s - p;
      if (e1.x() * e2.y() - e1.y() * e2.x() <= 0.0) left_turns = false;
    }
    if (!(area > 0.0) || !left_turns) {
      throw Error(
          "the quad is clockwise, degenerate or not convex (signed area " + to_text(area) + ")",
          at_field(where),
          "list the 4 points counter-clockwise seen from +z and avoid reflex corners");
    }
    for (int a = 0; a < 4; ++a) {
      int p = quad[a];
      int r = quad[(a + 1) % 4];
      auto key = std::minmax(p, r);
      auto [it, inserted] =
          edges.try_emplace({key.first, key.second}, 0, std::pair{static_cast<int>(q), a});
      it->second.first += 1;
      (void)inserted;
    }
  }
  for (int p = 0; p < npts; ++p) {
    if (!used[static_cast<std::size_t>(p)]) {
      throw Error("point " + std::to_string(p) + " is used by no quad", at_field("points2d"),
                  "remove unused points (they would be free nodes with no stiffness)");
    }
  }

  VolumeMesh mesh;
  const int nlayer = nz + 1;
  mesh.points.resize(3, static_cast<Eigen::Index>(npts) * nlayer);
  for (int k = 0; k < nlayer; ++k) {
    const double z = thickness * (-0.5 + static_cast<double>(k) / nz);
    for (int p = 0; p < npts; ++p) {
      mesh.points.col(static_cast<Eigen::Index>(k) * npts + p) =
          Eigen::Vector3d(points2d(0, p), points2d(1, p), z);
    }
  }
  const auto nq = static_cast<int>(quads.size());
  auto node = [&](int p, int k) { return static_cast<std::int32_t>(k * npts + p); };
  auto cell = [&](int q, int k) { return static_cast<std::int32_t>(k * nq + q); };
  mesh.hexes.resize(static_cast<std::size_t>(nq) * nz);
  for (int k = 0; k < nz; ++k) {
    for (int q = 0; q < nq; ++q) {
      const auto& quad = quads[static_cast<std::size_t>(q)];
      mesh.hexes[static_cast<std::size_t>(cell(q, k))] = {
          node(quad[0], k),     node(quad[1], k),     node(quad[2], k),     node(quad[3], k),
          node(quad[0], k + 1), node(quad[1], k + 1), node(quad[2], k + 1), node(quad[3], k + 1)};
    }
  }

  auto& bottom_nodes = mesh.node_sets["bottom"];
  auto& top_nodes = mesh.node_sets["top"];
  for (int p = 0; p < npts; ++p) {
    bottom_nodes.push_back(node(p, 0));
    top_nodes.push_back(node(p, nz));
  }
  auto& bottom_faces = mesh.face_sets["bottom"];
  auto& top_faces = mesh.face_sets["top"];
  for (int q = 0; q < nq; ++q) {
    bottom_faces.push_back({cell(q, 0), 0});
    top_faces.push_back({cell(q, nz - 1), 1});
  }
  // Local quad edge a (points a, a+1) is hex face 2 + a (see kHexFaceNodes).
  auto& side_faces = mesh.face_sets["boundary_sides"];
  auto& side_nodes = mesh.node_sets["boundary"];
  for (const auto& [key, info] : edges) {
    if (info.first != 1) continue;
    const auto [q, a] = info.second;
    for (int k = 0; k < nz; ++k)
      side_faces.push_back({cell(q, k), static_cast<std::int8_t>(2 + a)});
    for (int k = 0; k < nlayer; ++k) {
      side_nodes.push_back(node(key.first, k));
      side_nodes.push_back(node(key.second, k));
    }
  }
  std::sort(side_faces.begin(), side_faces.end(), [](const FaceRef& l, const FaceRef& r) {
    return l.cell != r.cell ? l.cell < r.cell : l.face < r.face;
  });
  sort_unique(side_nodes);

  auto& all = mesh.cell_sets["all"];
  all.resize(mesh.hexes.size());
  for (std::size_t c = 0; c < all.size(); ++c) all[c] = static_cast<std::int32_t>(c);
  return mesh;
}

void add_fibres_circumferential(VolumeMesh& mesh, const Eigen::Vector3d& axis_point,
                                const Eigen::Vector3d& axis_dir) {
  const double alen = axis_dir.norm();
  if (!(alen > 0.0) || !std::isfinite(alen)) {
    throw Error("the fibre axis direction has zero length", at_field("axis_dir"),
                "pass a nonzero axis direction");
  }
  const Eigen::Vector3d a = axis_dir / alen;
  std::vector<Eigen::Vector3d> fibres(mesh.num_cells());
  for (std::size_t c = 0; c < mesh.num_cells(); ++c) {
    const HexCoords x = cell_coordinates(mesh, c);
    const Eigen::Vector3d r = hex_centroid(x) - axis_point;
    const Eigen::Vector3d radial = r - r.dot(a) * a;
    const double scale = std::max(r.norm(), (x.col(6) - x.col(0)).norm());
    if (radial.norm() <= 1e-12 * scale) {
      throw Error("the centroid of cell " + std::to_string(c) +
                      " lies on the fibre axis, where the circumferential direction is undefined",
                  at_field("axis_point"), "choose an axis that does not pass through the mesh");
    }
    Eigen::Vector3d f = a.cross(radial).normalized();
    const Eigen::Vector3d n = hex_midsurface_normal(x);
    f -= f.dot(n) * n;
    if (f.norm() <= 1e-8) {
      throw Error("the circumferential direction at cell " + std::to_string(c) +
                      " is normal to the cell's mid-surface, so it has no in-plane part",
                  at_field("axis_dir"),
                  "choose an axis about which the surface wraps (e.g. the valve axis)");
    }
    fibres[c] = f.normalized();
  }
  mesh.fibres = std::move(fibres);
}

void add_fibres_constant(VolumeMesh& mesh, const Eigen::Vector3d& dir) {
  const double len = dir.norm();
  if (!(len > 0.0) || !std::isfinite(len)) {
    throw Error("the fibre direction has zero length", at_field("dir"), "pass a nonzero direction");
  }
  mesh.fibres.assign(mesh.num_cells(), dir / len);
}

}  // namespace valvesim::mesh
