// Benchmark: regenerating the level set of an immersed surface on a MAC grid, the work an
// FSI step repeats after the solid moves (solver/ib/level_set.hpp).
//
// Case: an icosphere of radius 0.3 (5 subdivisions: 20480 triangles) centred in the unit
// box; an N^3-cell grid (h = 1/N) and its four staggered node sets: cell centres
// ((i + 1/2) h, (j + 1/2) h, (k + 1/2) h) and the x-, y- and z-faces (x-faces at
// (i h, (j + 1/2) h, (k + 1/2) h), i = 0..N, and so on); band 3 h; kind kSolid.
//
// Measured (medians of --repeat runs, one core, no MPI):
//   - tree build: the SurfaceDistance constructor (copy and checks of the surface, edge
//     topology, pseudo-normals, AABB tree and its k-d tree of hints), and update_points()
//     alone (pseudo-normals and both trees for moved vertices);
//   - evaluate_level_set on each node set: time, band nodes, band nodes per second;
//   - raw closest() queries at the band nodes of the cell-centre set: in node order (each
//     query hinted by the previous one, as in evaluate_level_set) and in a shuffled order
//     (hints from the k-d tree), queries per second;
//   - regeneration: update_points() after a move plus the four evaluations.
// Validation: the largest |phi - (|x - c| - R)| over the band nodes of every set against
// the icosphere's chord error (R minus the smallest distance from the centre to a face
// plane), which bounds it. Usage, see bench/README.md:
//   valvesim_bench_ib [--n N] [--repeat N] [--json FILE]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <exception>
#include <fstream>
#include <numeric>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "common/core/error.hpp"
#include "common/mesh/surface_mesh.hpp"
#include "solver/ib/level_set.hpp"

using namespace valvesim;

namespace {

constexpr double kRadius = 0.3;
constexpr int kSubdivisions = 5;  // 20480 triangles
constexpr double kBandCells = 3;

struct Options {
  int n = 128;
  int repeat = 3;
  std::string json;
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

template <class F>
double timed(F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Share of the wall time since construction this process spent on a CPU. Well below 1
// means other programs took the core, so the times are not the machine's.
class CpuShare {
 public:
  CpuShare() : cpu0_(std::clock()), wall0_(std::chrono::steady_clock::now()) {}
  double value() const {
    const double cpu = static_cast<double>(std::clock() - cpu0_) / CLOCKS_PER_SEC;
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count();
    return cpu / std::max(wall, 1e-9);
  }

 private:
  std::clock_t cpu0_;
  std::chrono::steady_clock::time_point wall0_;
};
constexpr double kBusyShare = 0.9;

// Coordinates of N cells of width h: centres (staggered) or the N + 1 faces.
std::vector<double> coordinates(int n, bool faces) {
  std::vector<double> c;
  const double h = 1.0 / n;
  for (int i = 0; i < n + (faces ? 1 : 0); ++i) c.push_back((i + (faces ? 0.0 : 0.5)) * h);
  return c;
}

struct NodeSet {
  const char* name;
  ib::NodeBlock nodes;
};

std::vector<NodeSet> mac_node_sets(int n) {
  const auto centres = coordinates(n, false), faces = coordinates(n, true);
  return {{"cell_centres", {centres, centres, centres}},
          {"x_faces", {faces, centres, centres}},
          {"y_faces", {centres, faces, centres}},
          {"z_faces", {centres, centres, faces}}};
}

Eigen::Vector3d node_point(const ib::NodeBlock& b, std::size_t n) {
  const std::size_t nx = b.x.size(), ny = b.y.size();
  return {b.x[n % nx], b.y[(n / nx) % ny], b.z[n / (nx * ny)]};
}

struct SetResult {
  std::size_t nodes = 0;
  std::size_t band_nodes = 0;
  std::vector<double> evaluate_s;
  double max_error = 0;  // |phi - exact| over the band nodes
};

int usage(const char* prog, const std::string& problem) {
  std::fprintf(stderr, "%s\nusage: %s [--n N] [--repeat N] [--json FILE]\n", problem.c_str(), prog);
  return 2;
}

int run(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool known = a == "--n" || a == "--repeat" || a == "--json";
    if (!known) return usage(argv[0], "unknown option '" + a + "'");
    const char* value = i + 1 < argc ? argv[++i] : "";
    char* end = nullptr;
    bool ok = *value != '\0';
    auto int_value = [&](int min, int max, int& out) {
      const long v = std::strtol(value, &end, 10);
      ok = ok && *end == '\0' && v >= min && v <= max;
      out = static_cast<int>(v);
    };
    if (a == "--n") {
      int_value(8, 1024, o.n);
    } else if (a == "--repeat") {
      int_value(1, 1000, o.repeat);
    } else {
      o.json = value;
    }
    if (!ok) {
      return usage(argv[0], "option '" + a +
                                "' needs a valid value (8 <= --n <= 1024, --repeat >= 1, a "
                                "file name)");
    }
  }

  double load_at_start = -1;
  getloadavg(&load_at_start, 1);
  const Eigen::Vector3d centre(0.5, 0.5, 0.5);
  const double h = 1.0 / o.n, band = kBandCells * h;
  const ib::LevelSetSpec spec{ib::SurfaceKind::kSolid, 0, band};
  const mesh::SurfaceMesh sphere = mesh::make_sphere_surface(centre, kRadius, kSubdivisions);
  double nearest_plane = kRadius;
  for (std::size_t t = 0; t < sphere.num_triangles(); ++t) {
    const Eigen::Vector3d a = sphere.points.col(sphere.triangles[t][0]);
    nearest_plane =
        std::min(nearest_plane, std::abs((a - centre).dot(mesh::triangle_normal(sphere, t))));
  }
  const double chord_error = kRadius - nearest_plane;
  std::vector<NodeSet> sets = mac_node_sets(o.n);

  const CpuShare share;
  // (1) Tree build.
  std::vector<double> build_s, update_s;
  std::optional<ib::SurfaceDistance> distance;
  for (int r = 0; r < o.repeat; ++r) {
    distance.reset();
    build_s.push_back(timed([&] { distance.emplace(sphere); }));
  }
  Eigen::Matrix3Xd shifted = sphere.points;
  shifted.row(0).array() += 0.25 * h;
  for (int r = 0; r < o.repeat; ++r) {
    update_s.push_back(timed([&] { distance->update_points(r % 2 ? sphere.points : shifted); }));
  }
  distance->update_points(sphere.points);

  // (2) Evaluation per node set, with the validation against the exact sphere.
  std::vector<SetResult> results(sets.size());
  ib::LevelSet centres_level_set;
  for (std::size_t s = 0; s < sets.size(); ++s) {
    SetResult& res = results[s];
    res.nodes = sets[s].nodes.size();
    for (int r = 0; r < o.repeat; ++r) {
      ib::LevelSet ls;
      res.evaluate_s.push_back(
          timed([&] { ls = ib::evaluate_level_set(*distance, spec, sets[s].nodes); }));
      res.band_nodes = ls.band.size();
      if (r == 0) {
        for (const ib::BandPoint& p : ls.band) {
          const Eigen::Vector3d x = node_point(sets[s].nodes, static_cast<std::size_t>(p.node));
          res.max_error =
              std::max(res.max_error, std::abs(p.phi - ((x - centre).norm() - kRadius)));
        }
      }
      if (s == 0) centres_level_set = std::move(ls);
    }
  }

  // (3) Raw closest() queries at the cell-centre band nodes, in node and shuffled order.
  std::vector<Eigen::Vector3d> queries;
  for (const ib::BandPoint& p : centres_level_set.band)
    queries.push_back(node_point(sets[0].nodes, static_cast<std::size_t>(p.node)));
  std::vector<Eigen::Vector3d> shuffled = queries;
  std::shuffle(shuffled.begin(), shuffled.end(), std::mt19937(12345));
  double checksum = 0;  // keeps the queries from being optimised away
  std::vector<double> ordered_s, shuffled_s;
  for (int r = 0; r < o.repeat; ++r) {
    ordered_s.push_back(timed([&] {
      for (const auto& x : queries) checksum += distance->closest(x).distance;
    }));
    shuffled_s.push_back(timed([&] {
      for (const auto& x : shuffled) checksum += distance->closest(x).distance;
    }));
  }

  // (4) Regeneration: the surface moves, then the tree and all four level sets are redone.
  std::vector<double> regenerate_s;
  for (int r = 0; r < o.repeat; ++r) {
    regenerate_s.push_back(timed([&] {
      distance->update_points(r % 2 ? sphere.points : shifted);
      for (const NodeSet& set : sets) {
        const ib::LevelSet ls = ib::evaluate_level_set(*distance, spec, set.nodes);
        checksum += ls.phi.front();
      }
    }));
  }
  const double cpu_share = share.value();

  const double build = median(build_s), update = median(update_s);
  const double ordered = median(ordered_s), random_order = median(shuffled_s);
  const double regenerate = median(regenerate_s);
  double evaluate_total = 0;
  std::size_t band_total = 0, nodes_total = 0;
  double max_error = 0;
  for (const SetResult& r : results) {
    evaluate_total += median(r.evaluate_s);
    band_total += r.band_nodes;
    nodes_total += r.nodes;
    max_error = std::max(max_error, r.max_error);
  }
  const double tolerance = chord_error * (1 + 1e-9) + 1e-12;
  const bool valid = max_error <= tolerance;
  const double qps_ordered = static_cast<double>(queries.size()) / ordered;
  const double qps_random = static_cast<double>(queries.size()) / random_order;

  std::printf(
      "immersed-surface level set, %d^3 cells (h = 1/%d), 4 MAC node sets, band %.0f h, "
      "median of %d\n",
      o.n, o.n, kBandCells, o.repeat);
  std::printf(
      "surface: icosphere R %.2f in the unit box, %zu triangles, %zu vertices, chord "
      "error %.3e\n\n",
      kRadius, sphere.num_triangles(), sphere.num_points(), chord_error);
  std::printf("tree build\n");
  std::printf("  %-46s %12.4g\n", "SurfaceDistance constructor [s]", build);
  std::printf("  %-46s %12.4g\n", "update_points (moved vertices) [s]", update);
  std::printf("evaluate_level_set per node set\n");
  std::printf("  %-14s %10s %10s %12s %14s %12s\n", "set", "nodes", "band", "time [s]",
              "band nodes/s", "max error");
  for (std::size_t s = 0; s < sets.size(); ++s) {
    const SetResult& r = results[s];
    const double t = median(r.evaluate_s);
    std::printf("  %-14s %10zu %10zu %12.4g %14.4g %12.3e\n", sets[s].name, r.nodes, r.band_nodes,
                t, static_cast<double>(r.band_nodes) / t, r.max_error);
  }
  std::printf("  %-46s %12.4g\n", "four sets, total [s]", evaluate_total);
  std::printf("closest() at the %zu cell-centre band nodes\n", queries.size());
  std::printf("  %-46s %12.4g\n", "node order, previous point as hint [queries/s]", qps_ordered);
  std::printf("  %-46s %12.4g\n", "shuffled, k-d tree hint [queries/s]", qps_random);
  std::printf("regeneration (update_points + 4 evaluations)\n");
  std::printf("  %-46s %12.4g\n", "total [s]", regenerate);
  std::printf("  %-46s %12.4g\n", "per band node [us]",
              1e6 * regenerate / static_cast<double>(band_total));
  std::printf("validation: max |phi - (|x - c| - R)| %.3e, chord-error bound %.3e: %s\n", max_error,
              tolerance, valid ? "ok" : "FAILED");
  std::printf("machine: load average %.2f at the start; CPU share of the run %.3f\n", load_at_start,
              cpu_share);
  if (cpu_share < kBusyShare) {
    std::printf(
        "  warning: other programs used the core during the run (CPU share below "
        "%.2f): these times are not the machine's; rerun when it is idle\n",
        kBusyShare);
  }
  if (checksum == -1) std::printf("(checksum %g)\n", checksum);

  if (!o.json.empty()) {
    std::ostringstream out;
    out.precision(6);
    out << "{\n  \"benchmark\": \"ib_level_set\",\n  \"n\": " << o.n
        << ",\n  \"repeat\": " << o.repeat << ",\n  \"band_cells\": " << kBandCells
        << ",\n  \"case\": \"icosphere R 0.3 centred in the unit box, kSolid, 4 MAC node sets\""
        << ",\n  \"surface\": {\"triangles\": " << sphere.num_triangles()
        << ", \"vertices\": " << sphere.num_points() << ", \"chord_error\": " << chord_error << "}"
        << ",\n  \"tree\": {\"build_s\": " << build << ", \"update_points_s\": " << update << "}"
        << ",\n  \"evaluate\": {";
    for (std::size_t s = 0; s < sets.size(); ++s) {
      const SetResult& r = results[s];
      const double t = median(r.evaluate_s);
      out << (s ? ", " : "") << "\"" << sets[s].name << "\": {\"nodes\": " << r.nodes
          << ", \"band_nodes\": " << r.band_nodes << ", \"median_s\": " << t
          << ", \"band_nodes_per_s\": " << static_cast<double>(r.band_nodes) / t
          << ", \"max_error\": " << r.max_error << "}";
    }
    out << ", \"total_s\": " << evaluate_total << ", \"nodes\": " << nodes_total
        << ", \"band_nodes\": " << band_total << "}"
        << ",\n  \"queries\": {\"count\": " << queries.size()
        << ", \"node_order_per_s\": " << qps_ordered << ", \"shuffled_per_s\": " << qps_random
        << "}"
        << ",\n  \"regeneration\": {\"total_s\": " << regenerate
        << ", \"us_per_band_node\": " << 1e6 * regenerate / static_cast<double>(band_total) << "}"
        << ",\n  \"validation\": {\"max_error\": " << max_error << ", \"tolerance\": " << tolerance
        << ", \"ok\": " << (valid ? "true" : "false") << "}"
        << ",\n  \"machine\": {\"load_average_at_start\": " << load_at_start
        << ", \"cpu_share\": " << cpu_share << "}\n}\n";
    std::ofstream f(o.json);
    f << out.str();
    if (!f) throw Error("cannot write the JSON file", {o.json, 0, "", ""}, "check the folder");
  }
  return valid ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const Error& e) {
    std::fprintf(stderr, "%s\n", format_error(e.problem(), e.where(), e.fix()).c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
  }
  return 1;
}
