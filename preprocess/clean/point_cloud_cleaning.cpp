#include "preprocess/clean/point_cloud_cleaning.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/compute_average_spacing.h>
#include <CGAL/grid_simplify_point_set.h>
#include <CGAL/jet_estimate_normals.h>
#include <CGAL/jet_smooth_point_set.h>
#include <CGAL/mst_orient_normals.h>
#include <CGAL/property_map.h>
#include <CGAL/remove_outliers.h>

#include <algorithm>
#include <chrono>
#include <tuple>

#include "common/core/error.hpp"

namespace valvesim::preprocess {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Vector = Kernel::Vector_3;
using Item = std::tuple<Point, Vector, std::int64_t>;
using PointMap = CGAL::Nth_of_tuple_property_map<0, Item>;
using NormalMap = CGAL::Nth_of_tuple_property_map<1, Item>;

void require(const std::string& structure, const std::string& step, std::size_t count,
             std::size_t minimum) {
  if (count >= minimum) return;
  ErrorContext where;
  where.field = structure;
  throw Error("has " + std::to_string(count) + " points left after " + step + ", fewer than the " +
                  std::to_string(minimum) + " a surface fit needs",
              where,
              "check the structure's label in patient.yaml and that its points are not mostly "
              "noise; a leaflet at 0.5 mm spacing has 1000-1600 points");
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

double average_spacing(const Eigen::Matrix3Xd& points, int k) {
  std::vector<Point> p;
  p.reserve(static_cast<std::size_t>(points.cols()));
  for (Eigen::Index i = 0; i < points.cols(); ++i)
    p.emplace_back(points(0, i), points(1, i), points(2, i));
  return CGAL::compute_average_spacing<CGAL::Sequential_tag>(p, static_cast<unsigned>(k));
}

CleanedStructure clean_structure(const std::string& structure, const Eigen::Matrix3Xd& points,
                                 const CleaningParameters& p, std::size_t minimum_points) {
  CleanedStructure out;
  out.structure = structure;
  std::vector<Item> items;
  items.reserve(static_cast<std::size_t>(points.cols()));
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    items.emplace_back(Point(points(0, i), points(1, i), points(2, i)), Vector(0, 0, 0), i);
  }
  require(structure, "reading", items.size(), minimum_points);
  const auto pmap = CGAL::parameters::point_map(PointMap());

  // Two passes: outliers inflate the first spacing estimate (a few per cent of points
  // tens of mm away), so the second pass, with the spacing of what is left, is the strict one.
  auto t0 = std::chrono::steady_clock::now();
  out.average_spacing = CGAL::compute_average_spacing<CGAL::Sequential_tag>(
      items, static_cast<unsigned>(p.outlier_neighbours), pmap);
  {
    const std::size_t in = items.size();
    double spacing = out.average_spacing;
    for (int pass = 0; pass < 2; ++pass) {
      auto first_removed = CGAL::remove_outliers<CGAL::Sequential_tag>(
          items, static_cast<unsigned>(p.outlier_neighbours),
          pmap.threshold_percent(100.0).threshold_distance(p.outlier_factor * spacing));
      items.erase(first_removed, items.end());
      require(structure, "outlier removal", items.size(), minimum_points);
      spacing = CGAL::compute_average_spacing<CGAL::Sequential_tag>(
          items, static_cast<unsigned>(p.outlier_neighbours), pmap);
    }
    out.steps.push_back({"outlier removal", in, items.size(), seconds_since(t0)});
  }
  if (p.smooth) {
    t0 = std::chrono::steady_clock::now();
    // A small structure is smoothed over all its points.
    const std::size_t k =
        std::min(static_cast<std::size_t>(std::max(p.smoothing_neighbours, 6)), items.size() - 1);
    CGAL::jet_smooth_point_set<CGAL::Sequential_tag>(items, static_cast<unsigned>(k), pmap);
    out.steps.push_back({"jet smoothing", items.size(), items.size(), seconds_since(t0)});
  }
  if (p.simplify_cell > 0.0) {
    t0 = std::chrono::steady_clock::now();
    const std::size_t in = items.size();
    auto first_removed = CGAL::grid_simplify_point_set(items, p.simplify_cell, pmap);
    items.erase(first_removed, items.end());
    out.steps.push_back({"grid simplification", in, items.size(), seconds_since(t0)});
    require(structure, "grid simplification", items.size(), minimum_points);
  }
  {
    t0 = std::chrono::steady_clock::now();
    const std::size_t in = items.size();
    const auto maps = CGAL::parameters::point_map(PointMap()).normal_map(NormalMap());
    CGAL::jet_estimate_normals<CGAL::Sequential_tag>(
        items, static_cast<unsigned>(p.normal_neighbours), maps);
    auto unoriented =
        CGAL::mst_orient_normals(items, static_cast<unsigned>(p.normal_neighbours), maps);
    items.erase(unoriented, items.end());
    out.steps.push_back({"normals", in, items.size(), seconds_since(t0)});
    require(structure, "normal orientation", items.size(), minimum_points);
  }
  out.points.resize(3, static_cast<Eigen::Index>(items.size()));
  out.normals.resize(3, static_cast<Eigen::Index>(items.size()));
  out.source_index.reserve(items.size());
  for (std::size_t i = 0; i < items.size(); ++i) {
    const auto c = static_cast<Eigen::Index>(i);
    const Point& x = std::get<0>(items[i]);
    const Vector& n = std::get<1>(items[i]);
    out.points.col(c) = Eigen::Vector3d(x.x(), x.y(), x.z());
    Eigen::Vector3d normal(n.x(), n.y(), n.z());
    const double length = normal.norm();
    out.normals.col(c) = length > 0 ? Eigen::Vector3d(normal / length) : Eigen::Vector3d::Zero();
    out.source_index.push_back(std::get<2>(items[i]));
  }
  return out;
}

}  // namespace valvesim::preprocess
