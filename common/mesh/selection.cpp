#include "common/mesh/selection.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <map>

#include "common/core/error.hpp"
#include "common/mesh/error_context.hpp"
#include "common/mesh/hex_geometry.hpp"

namespace valvesim::mesh {
namespace {

Eigen::Vector3d unit(const Eigen::Vector3d& v, const char* field) {
  const double len = v.norm();
  if (!(len > 0.0) || !std::isfinite(len)) {
    throw Error("the direction vector has zero or non-finite length", at_field(field),
                "pass a nonzero direction");
  }
  return v / len;
}

std::vector<std::int32_t> select_nodes(const VolumeMesh& mesh,
                                       const std::function<bool(const Eigen::Vector3d&)>& keep) {
  std::vector<std::int32_t> ids;
  for (Eigen::Index n = 0; n < mesh.points.cols(); ++n) {
    if (keep(mesh.points.col(n))) ids.push_back(static_cast<std::int32_t>(n));
  }
  return ids;
}

std::vector<FaceRef> select_boundary_faces(
    const VolumeMesh& mesh, const std::function<bool(const Eigen::Vector3d&)>& keep) {
  std::vector<FaceRef> out;
  for (const FaceRef& f : boundary_faces(mesh)) {
    const auto nodes = face_nodes(mesh, f);
    if (std::all_of(nodes.begin(), nodes.end(),
                    [&](std::int32_t n) { return keep(mesh.points.col(n)); })) {
      out.push_back(f);
    }
  }
  return out;
}

std::function<bool(const Eigen::Vector3d&)> in_box(const Eigen::Vector3d& lo,
                                                   const Eigen::Vector3d& hi, double tol) {
  return [lo, hi, tol](const Eigen::Vector3d& x) {
    return (x.array() >= lo.array() - tol).all() && (x.array() <= hi.array() + tol).all();
  };
}

std::function<bool(const Eigen::Vector3d&)> on_plane(const Eigen::Vector3d& point,
                                                     const Eigen::Vector3d& normal, double tol) {
  const Eigen::Vector3d n = unit(normal, "normal");
  return [point, n, tol](const Eigen::Vector3d& x) { return std::abs((x - point).dot(n)) <= tol; };
}

}  // namespace

std::vector<FaceRef> boundary_faces(const VolumeMesh& mesh) {
  // Sorted node ids of a face -> (count, first face).
  std::map<std::array<std::int32_t, 4>, std::pair<int, FaceRef>> faces;
  for (std::size_t c = 0; c < mesh.num_cells(); ++c) {
    for (std::int8_t f = 0; f < 6; ++f) {
      const FaceRef ref{static_cast<std::int32_t>(c), f};
      auto key = face_nodes(mesh, ref);
      std::sort(key.begin(), key.end());
      auto [it, inserted] = faces.try_emplace(key, 0, ref);
      (void)inserted;
      it->second.first += 1;
    }
  }
  std::vector<FaceRef> out;
  for (const auto& [key, info] : faces) {
    if (info.first == 1) out.push_back(info.second);
  }
  std::sort(out.begin(), out.end(), [](const FaceRef& l, const FaceRef& r) {
    return l.cell != r.cell ? l.cell < r.cell : l.face < r.face;
  });
  return out;
}

std::vector<std::int32_t> nodes_in_box(const VolumeMesh& mesh, const Eigen::Vector3d& lo,
                                       const Eigen::Vector3d& hi, double tol) {
  return select_nodes(mesh, in_box(lo, hi, tol));
}

std::vector<std::int32_t> nodes_on_plane(const VolumeMesh& mesh, const Eigen::Vector3d& point,
                                         const Eigen::Vector3d& normal, double tol) {
  return select_nodes(mesh, on_plane(point, normal, tol));
}

std::vector<std::int32_t> nodes_on_cylinder(const VolumeMesh& mesh,
                                            const Eigen::Vector3d& axis_point,
                                            const Eigen::Vector3d& axis_dir, double radius,
                                            double tol) {
  const Eigen::Vector3d a = unit(axis_dir, "axis_dir");
  return select_nodes(mesh, [&](const Eigen::Vector3d& x) {
    const Eigen::Vector3d r = x - axis_point;
    return std::abs((r - r.dot(a) * a).norm() - radius) <= tol;
  });
}

std::vector<FaceRef> boundary_faces_in_box(const VolumeMesh& mesh, const Eigen::Vector3d& lo,
                                           const Eigen::Vector3d& hi, double tol) {
  return select_boundary_faces(mesh, in_box(lo, hi, tol));
}

std::vector<FaceRef> boundary_faces_on_plane(const VolumeMesh& mesh, const Eigen::Vector3d& point,
                                             const Eigen::Vector3d& normal, double tol) {
  return select_boundary_faces(mesh, on_plane(point, normal, tol));
}

std::vector<std::int32_t> nodes_of_faces(const VolumeMesh& mesh,
                                         const std::vector<FaceRef>& faces) {
  std::vector<std::int32_t> ids;
  ids.reserve(faces.size() * 4);
  for (const FaceRef& f : faces) {
    const auto nodes = face_nodes(mesh, f);
    ids.insert(ids.end(), nodes.begin(), nodes.end());
  }
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  return ids;
}

}  // namespace valvesim::mesh
