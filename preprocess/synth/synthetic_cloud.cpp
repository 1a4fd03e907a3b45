#include "preprocess/synth/synthetic_cloud.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <unordered_map>

#include "common/core/error.hpp"

namespace valvesim::synth {

namespace {

// Uniform and normal draws built on mt19937_64's raw output (which the C++ standard fixes),
// not on the library's distributions (whose output it does not): the same seed gives the
// same cloud with any standard library.
class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}
  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Standard normal (Box-Muller, both values used).
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u1 = 0.0;
    do {
      u1 = uniform();
    } while (u1 <= 0.0);
    const double u2 = uniform();
    const double radius = std::sqrt(-2.0 * std::log(u1));
    spare_ = radius * std::sin(2.0 * std::numbers::pi * u2);
    has_spare_ = true;
    return radius * std::cos(2.0 * std::numbers::pi * u2);
  }
  /// Uniform integer in [0, n).
  std::size_t index(std::size_t n) {
    return std::min(static_cast<std::size_t>(uniform() * static_cast<double>(n)), n - 1);
  }

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

Error parameter_error(const std::string& field, double value, const std::string& problem,
                      const std::string& fix) {
  ErrorContext where;
  where.field = field;
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", value);
  where.value = buffer;
  return Error(problem, where, fix);
}

// Blue-noise acceptance: a hash grid of cell size `radius`; a candidate is kept when no
// kept point lies within `radius`.
class DiskGrid {
 public:
  explicit DiskGrid(double radius) : radius_(radius) {}
  bool try_insert(const Eigen::Vector3d& x) {
    const std::array<long, 3> c = cell(x);
    for (long i = -1; i <= 1; ++i) {
      for (long j = -1; j <= 1; ++j) {
        for (long k = -1; k <= 1; ++k) {
          const auto it = cells_.find(key({c[0] + i, c[1] + j, c[2] + k}));
          if (it == cells_.end()) continue;
          for (const Eigen::Vector3d& y : it->second) {
            if ((x - y).squaredNorm() < radius_ * radius_) return false;
          }
        }
      }
    }
    cells_[key(c)].push_back(x);
    return true;
  }

 private:
  std::array<long, 3> cell(const Eigen::Vector3d& x) const {
    return {static_cast<long>(std::floor(x.x() / radius_)),
            static_cast<long>(std::floor(x.y() / radius_)),
            static_cast<long>(std::floor(x.z() / radius_))};
  }
  static std::uint64_t key(const std::array<long, 3>& c) {
    const auto part = [](long v) { return static_cast<std::uint64_t>(v + (1L << 20)) & 0x1fffff; };
    return part(c[0]) | (part(c[1]) << 21) | (part(c[2]) << 42);
  }
  double radius_;
  std::unordered_map<std::uint64_t, std::vector<Eigen::Vector3d>> cells_;
};

// `period` > 0: the first parameter is periodic with that period (the root's angle), so a
// triangle across the seam is interpolated the short way round.
// Area-uniform candidates on a parametric surface: a triangle of `mesh` drawn by area, a
// uniform point of it in parameters, mapped through `evaluate` (exact surface point).
template <class Evaluate>
void sample_surface(const mesh::SurfaceMesh& mesh, const Eigen::Matrix2Xd& params, double spacing,
                    double period, Random& random, const Evaluate& evaluate,
                    std::vector<Eigen::Vector3d>& out) {
  std::vector<double> cumulative(mesh.triangles.size());
  double area = 0.0;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    const Eigen::Vector3d a = mesh.points.col(tri[0]), b = mesh.points.col(tri[1]),
                          c = mesh.points.col(tri[2]);
    area += 0.5 * (b - a).cross(c - a).norm();
    cumulative[t] = area;
  }
  const double wanted = area / (spacing * spacing);
  if (wanted > 5e6) {
    throw parameter_error("cloud.spacing", spacing,
                          "asks for " + std::to_string(static_cast<long long>(wanted)) +
                              " points on one structure (more than 5 million)",
                          "use a larger spacing (imaging voxels are 0.3-1 mm)");
  }
  const std::size_t target = static_cast<std::size_t>(std::llround(wanted));
  DiskGrid grid(0.7 * spacing);
  std::size_t kept = 0;
  for (std::size_t attempt = 0; attempt < 40 * target && kept < target; ++attempt) {
    const double pick = random.uniform() * area;
    const std::size_t t = static_cast<std::size_t>(
        std::lower_bound(cumulative.begin(), cumulative.end(), pick) - cumulative.begin());
    const auto& tri = mesh.triangles[std::min(t, mesh.triangles.size() - 1)];
    double s = random.uniform(), r = random.uniform();
    if (s + r > 1.0) {
      s = 1.0 - s;
      r = 1.0 - r;
    }
    const Eigen::Vector2d p0 = params.col(tri[0]);
    Eigen::Vector2d p1 = params.col(tri[1]), p2 = params.col(tri[2]);
    if (period > 0.0) {
      for (Eigen::Vector2d* q : {&p1, &p2}) {
        if (q->x() - p0.x() > 0.5 * period) q->x() -= period;
        if (p0.x() - q->x() > 0.5 * period) q->x() += period;
      }
    }
    const Eigen::Vector2d uv = (1.0 - s - r) * p0 + s * p1 + r * p2;
    const Eigen::Vector3d x = evaluate(uv, random);
    if (grid.try_insert(x)) {
      out.push_back(x);
      ++kept;
    }
  }
}

}  // namespace

Eigen::Matrix4d Pose::matrix() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = rotation;
  m.topRightCorner<3, 1>() = translation;
  return m;
}

Pose make_pose(const CloudParameters& parameters) {
  Pose pose;
  switch (parameters.pose) {
    case PoseMode::identity:
      return pose;
    case PoseMode::given: {
      if (!(parameters.axis.norm() > 0.0)) {
        throw parameter_error("cloud.pose.axis", 0.0, "the rotation axis has zero length",
                              "give a non-zero axis, e.g. [0, 0, 1]");
      }
      pose.rotation = Eigen::AngleAxisd(parameters.angle_deg * std::numbers::pi / 180.0,
                                        parameters.axis.normalized())
                          .toRotationMatrix();
      pose.translation = parameters.translation;
      return pose;
    }
    case PoseMode::random: {
      // A uniformly random rotation: a unit quaternion from four normal draws.
      Random random(parameters.seed ^ 0x9e3779b97f4a7c15ULL);
      Eigen::Quaterniond q(random.normal(), random.normal(), random.normal(), random.normal());
      q.normalize();
      pose.rotation = q.toRotationMatrix();
      for (int i = 0; i < 3; ++i) {
        pose.translation[i] =
            random.uniform(-parameters.max_translation, parameters.max_translation);
      }
      return pose;
    }
  }
  return pose;
}

SyntheticCloud make_synthetic_cloud(const ValveAnatomy& anatomy, const CloudParameters& p) {
  if (!(p.spacing > 0.0)) {
    throw parameter_error("cloud.spacing", p.spacing, "must be positive",
                          "give the point spacing in mm, e.g. 0.5 mm (about one voxel)");
  }
  if (!(p.noise_sigma >= 0.0)) {
    throw parameter_error("cloud.noise_sigma", p.noise_sigma, "must not be negative",
                          "give the noise standard deviation in mm, e.g. 0.3 mm");
  }
  if (!(p.outlier_fraction >= 0.0 && p.outlier_fraction < 0.5)) {
    throw parameter_error("cloud.outlier_fraction", p.outlier_fraction, "must lie in [0, 0.5)",
                          "give the fraction of outliers, e.g. 0.02");
  }
  if (p.missing_patches < 0) {
    throw parameter_error("cloud.missing_patches", p.missing_patches, "must not be negative",
                          "give the number of missing patches, e.g. 1");
  }
  if (!(p.missing_patch_radius >= 0.0)) {
    throw parameter_error("cloud.missing_patch_radius", p.missing_patch_radius,
                          "must not be negative", "give the patch radius in mm, e.g. 2.5 mm");
  }
  Random random(p.seed);
  SyntheticCloud cloud;
  cloud.pose = make_pose(p);

  // 1. Samples of the true surfaces (valve frame), structure by structure.
  std::vector<std::vector<Eigen::Vector3d>> samples(1 + anatomy.num_leaflets());
  cloud.label_names.push_back("root");
  {
    const double mean_radius = anatomy.stj_radius();
    const int n_theta = std::max(64, static_cast<int>(2 * std::numbers::pi * mean_radius / 0.25));
    const int n_z =
        std::max(16, static_cast<int>((anatomy.root_z_max() - anatomy.root_z_min()) / 0.25));
    const RootMesh root = anatomy.root_mesh(n_theta, n_z);
    sample_surface(
        root.surface, root.theta_z, p.spacing, 2.0 * std::numbers::pi, random,
        [&](const Eigen::Vector2d& tz, Random&) { return anatomy.root_point(tz.x(), tz.y()); },
        samples[0]);
  }
  for (int k = 0; k < anatomy.num_leaflets(); ++k) {
    cloud.label_names.push_back("leaflet-" + anatomy.leaflet_name(k));
    const LeafletMesh leaflet = anatomy.leaflet_mesh(k, 160, 64);
    sample_surface(
        leaflet.surface, leaflet.uv, p.spacing, 0.0, random,
        [&](const Eigen::Vector2d& uv, Random& rng) {
          const double t = anatomy.thickness_at(k, uv.x(), uv.y());
          return Eigen::Vector3d(anatomy.leaflet_point(k, uv.x(), uv.y()) +
                                 rng.uniform(-0.5 * t, 0.5 * t) *
                                     anatomy.leaflet_normal(k, uv.x(), uv.y()));
        },
        samples[1 + k]);
  }

  // 2. Missing patches, centred on commissures or the coaptation point.
  std::vector<Eigen::Vector3d> candidates;
  for (const Landmark& l : anatomy.landmarks()) {
    if (l.name.rfind("commissure-", 0) == 0 || l.name == "coaptation") {
      candidates.push_back(l.position);
    }
  }
  if (static_cast<std::size_t>(p.missing_patches) > candidates.size()) {
    throw parameter_error("cloud.missing_patches", p.missing_patches,
                          "exceeds the number of places a patch can be put (the commissures and "
                          "the coaptation point: " +
                              std::to_string(candidates.size()) + ")",
                          "give at most " + std::to_string(candidates.size()) + " patches");
  }
  std::vector<Eigen::Vector3d> centres;
  for (int i = 0; i < p.missing_patches; ++i) {
    const std::size_t pick = random.index(candidates.size());
    centres.push_back(candidates[pick]);
    candidates.erase(candidates.begin() + static_cast<std::ptrdiff_t>(pick));
  }
  std::vector<Eigen::Vector3d> points;
  std::vector<int> labels;
  for (std::size_t s = 0; s < samples.size(); ++s) {
    for (const Eigen::Vector3d& x : samples[s]) {
      const bool removed = std::any_of(centres.begin(), centres.end(), [&](const auto& c) {
        return (x - c).norm() < p.missing_patch_radius;
      });
      if (removed) {
        ++cloud.removed_by_patches;
        continue;
      }
      points.push_back(x);
      labels.push_back(static_cast<int>(s));
    }
  }
  if (points.empty()) {
    throw parameter_error("cloud.spacing", p.spacing, "leaves no points in the cloud",
                          "use a smaller spacing or smaller missing patches");
  }

  // 3. Noise.
  for (Eigen::Vector3d& x : points) {
    for (int i = 0; i < 3; ++i) x[i] += p.noise_sigma * random.normal();
  }

  // 4. Outliers: a fraction of the final cloud, uniform in the grown bounding box.
  Eigen::Vector3d lo = points.front(), hi = points.front();
  for (const Eigen::Vector3d& x : points) {
    lo = lo.cwiseMin(x);
    hi = hi.cwiseMax(x);
  }
  lo.array() -= 3.0;
  hi.array() += 3.0;
  const std::size_t n_outliers = static_cast<std::size_t>(std::llround(
      p.outlier_fraction / (1.0 - p.outlier_fraction) * static_cast<double>(points.size())));
  std::vector<char> is_outlier(points.size(), 0);
  for (std::size_t i = 0; i < n_outliers; ++i) {
    Eigen::Vector3d x;
    for (int d = 0; d < 3; ++d) x[d] = random.uniform(lo[d], hi[d]);
    points.push_back(x);
    labels.push_back(static_cast<int>(random.index(samples.size())));
    is_outlier.push_back(1);
  }

  // Shuffle, so that the order of the points tells nothing (Fisher-Yates).
  for (std::size_t i = points.size() - 1; i > 0; --i) {
    const std::size_t j = random.index(i + 1);
    std::swap(points[i], points[j]);
    std::swap(labels[i], labels[j]);
    std::swap(is_outlier[i], is_outlier[j]);
  }

  // 5. Pose.
  cloud.points.resize(3, static_cast<Eigen::Index>(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) {
    cloud.points.col(static_cast<Eigen::Index>(i)) = cloud.pose.apply(points[i]);
    if (is_outlier[i]) cloud.outliers.push_back(static_cast<std::int64_t>(i));
  }
  cloud.labels = std::move(labels);
  for (const Eigen::Vector3d& c : centres) cloud.patch_centres.push_back(cloud.pose.apply(c));
  return cloud;
}

}  // namespace valvesim::synth
