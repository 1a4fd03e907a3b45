#include "preprocess/verify/surface_distance.hpp"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <cmath>
#include <vector>

namespace valvesim::preprocess {

namespace {
using Kernel = CGAL::Simple_cartesian<double>;
using Triangle = Kernel::Triangle_3;
using Iterator = std::vector<Triangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, Iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;
}  // namespace

struct SurfaceDistance::Tree {
  std::vector<Triangle> triangles;
  ::valvesim::preprocess::Tree tree;
};

SurfaceDistance::SurfaceDistance(const mesh::SurfaceMesh& surface)
    : tree_(std::make_unique<Tree>()) {
  auto point = [&](std::int32_t i) {
    return Kernel::Point_3(surface.points(0, i), surface.points(1, i), surface.points(2, i));
  };
  tree_->triangles.reserve(surface.triangles.size());
  for (const auto& t : surface.triangles) {
    tree_->triangles.emplace_back(point(t[0]), point(t[1]), point(t[2]));
  }
  tree_->tree.insert(tree_->triangles.begin(), tree_->triangles.end());
  tree_->tree.accelerate_distance_queries();
}

SurfaceDistance::~SurfaceDistance() = default;

double SurfaceDistance::operator()(const Eigen::Vector3d& x) const {
  return std::sqrt(tree_->tree.squared_distance(Kernel::Point_3(x.x(), x.y(), x.z())));
}

Eigen::Vector3d SurfaceDistance::closest(const Eigen::Vector3d& x) const {
  const auto c = tree_->tree.closest_point(Kernel::Point_3(x.x(), x.y(), x.z()));
  return {c.x(), c.y(), c.z()};
}

}  // namespace valvesim::preprocess
