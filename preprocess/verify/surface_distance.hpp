#pragma once
// valvesim::preprocess — distances from points to a triangulated surface (CGAL AABB tree of
// its triangles), for comparing fitted surfaces with the truth. No CGAL header here.
#include <Eigen/Core>
#include <memory>

#include "common/mesh/surface_mesh.hpp"

namespace valvesim::preprocess {

class SurfaceDistance {
 public:
  explicit SurfaceDistance(const mesh::SurfaceMesh& surface);
  ~SurfaceDistance();
  SurfaceDistance(const SurfaceDistance&) = delete;
  SurfaceDistance& operator=(const SurfaceDistance&) = delete;

  /// Distance from x to the nearest point of the surface.
  double operator()(const Eigen::Vector3d& x) const;
  /// The nearest point of the surface.
  Eigen::Vector3d closest(const Eigen::Vector3d& x) const;

 private:
  struct Tree;
  std::unique_ptr<Tree> tree_;
};

}  // namespace valvesim::preprocess
