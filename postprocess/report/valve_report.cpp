#include "postprocess/report/valve_report.hpp"

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>

#include "common/core/error.hpp"
#include "common/core/log.hpp"
#include "common/io/atomic_file.hpp"
#include "common/io/hdf5_file.hpp"
#include "common/io/vtk_points.hpp"
#include "common/io/xml_escape.hpp"
#include "common/mesh/readers.hpp"
#include "postprocess/metrics/flow_metrics.hpp"
#include "postprocess/metrics/jet.hpp"
#include "postprocess/metrics/leaflet_stress.hpp"
#include "postprocess/metrics/orifice.hpp"
#include "postprocess/metrics/time_series.hpp"
#include "postprocess/report/images.hpp"
#include "postprocess/report/svg_plot.hpp"
#include "valvesim/version.hpp"

namespace valvesim::postprocess {

namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void require(const fs::path& file, const std::string& writer) {
  if (!fs::exists(file)) {
    throw Error("the report needs " + file.string() + ", which does not exist", file_context(file),
                "run `" + writer + "` first");
  }
}

// A .pvd collection: (timestep, file) in order.
std::vector<std::pair<double, fs::path>> read_pvd(const fs::path& pvd) {
  std::ifstream in(pvd);
  std::stringstream text;
  text << in.rdbuf();
  const std::string s = text.str();
  const std::regex entry(R"re(<DataSet\s+timestep="([^"]+)"[^>]*file="([^"]+)")re");
  std::vector<std::pair<double, fs::path>> out;
  for (auto it = std::sregex_iterator(s.begin(), s.end(), entry); it != std::sregex_iterator();
       ++it) {
    out.emplace_back(std::stod((*it)[1].str()), pvd.parent_path() / (*it)[2].str());
  }
  if (out.empty()) {
    throw Error("lists no data sets", file_context(pvd),
                "rerun `valvesim solve` (the run wrote no solid results)");
  }
  return out;
}

// A CSV table with a header: column name -> values.
std::map<std::string, std::vector<double>> read_csv(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  std::map<std::string, std::vector<double>> out;
  if (!std::getline(in, line)) return out;
  std::vector<std::string> names;
  {
    std::stringstream ss(line);
    std::string name;
    while (std::getline(ss, name, ',')) names.push_back(name);
  }
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string cell;
    for (std::size_t c = 0; c < names.size() && std::getline(ss, cell, ','); ++c) {
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      out[names[c]].push_back(end == cell.c_str() ? kNaN : v);
    }
  }
  return out;
}

std::string leaflet_name(const std::string& cell_set) { return cell_set.substr(8); }

// The angle of a point about the z axis in [0, 2 pi).
double angle_of(const Eigen::Vector3d& p) {
  const double a = std::atan2(p.y(), p.x());
  return a < 0 ? a + 2 * std::numbers::pi : a;
}

// The fluid's cell layer containing z, the samples of its fluid cells (level set > 0).
struct FieldFile {
  double time = 0;
  std::vector<double> x, y, z;  // faces
  std::vector<double> velocity, level_set;
};

FieldFile read_fields(const fs::path& file) {
  const io::Hdf5File h5 = io::Hdf5File::open_read(file);
  FieldFile f;
  f.x = h5.read("/grid/x");
  f.y = h5.read("/grid/y");
  f.z = h5.read("/grid/z");
  f.velocity = h5.read("/fields/velocity");
  if (!h5.exists("/fields/level_set")) {
    throw Error("has no /fields/level_set", file_context(file),
                "the report needs a case with immersed bodies (`valvesim solve`)");
  }
  f.level_set = h5.read("/fields/level_set");
  return f;
}

PlaneSamples plane_samples(const FieldFile& f, double z0) {
  const std::size_t nx = f.x.size() - 1, ny = f.y.size() - 1, nz = f.z.size() - 1;
  PlaneSamples out;
  if (z0 < f.z.front() || z0 >= f.z.back()) return out;
  const std::size_t k =
      static_cast<std::size_t>(std::upper_bound(f.z.begin(), f.z.end(), z0) - f.z.begin()) - 1;
  if (k >= nz) return out;
  std::vector<Eigen::Vector3d> p, u;
  for (std::size_t j = 0; j < ny; ++j) {
    for (std::size_t i = 0; i < nx; ++i) {
      const std::size_t c = (k * ny + j) * nx + i;
      if (!(f.level_set[c] > 0)) continue;
      p.emplace_back(0.5 * (f.x[i] + f.x[i + 1]), 0.5 * (f.y[j] + f.y[j + 1]), z0);
      u.emplace_back(f.velocity[3 * c], f.velocity[3 * c + 1], f.velocity[3 * c + 2]);
      out.area.push_back((f.x[i + 1] - f.x[i]) * (f.y[j + 1] - f.y[j]));
    }
  }
  out.points.resize(3, static_cast<Eigen::Index>(p.size()));
  out.velocity.resize(3, static_cast<Eigen::Index>(p.size()));
  for (std::size_t n = 0; n < p.size(); ++n) {
    out.points.col(static_cast<Eigen::Index>(n)) = p[n];
    out.velocity.col(static_cast<Eigen::Index>(n)) = u[n];
  }
  return out;
}

// The cell of coordinate v along an axis with these faces; -1 outside.
int cell_index(const std::vector<double>& faces, double v) {
  if (faces.size() < 2 || v < faces.front() || v >= faces.back()) return -1;
  return static_cast<int>(std::upper_bound(faces.begin(), faces.end(), v) - faces.begin()) - 1;
}

double min_width(const std::vector<double>& faces) {
  double h = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < faces.size(); ++i) h = std::min(h, faces[i + 1] - faces[i]);
  return h;
}

// The axial velocity of the cell holding (x, y, z), NaN outside the fluid.
double axial_velocity_at(const FieldFile& f, double x, double y, double z) {
  const int i = cell_index(f.x, x), j = cell_index(f.y, y), k = cell_index(f.z, z);
  if (i < 0 || j < 0 || k < 0) return std::numeric_limits<double>::quiet_NaN();
  const std::size_t nx = f.x.size() - 1, ny = f.y.size() - 1;
  const std::size_t c = (static_cast<std::size_t>(k) * ny + static_cast<std::size_t>(j)) * nx +
                        static_cast<std::size_t>(i);
  return f.level_set[c] > 0 ? f.velocity[3 * c + 2] : std::numeric_limits<double>::quiet_NaN();
}

// Pixels of the size of the smallest cell across, over the box's x and (rows from the top)
// z in [z0, z1] on the plane y = 0, or over x and y (rows from the top: high y) at height z.
// At most this many pixels along a side (a fine grid is shown coarser).
constexpr int kMaxPixels = 2000;

ScalarImage mid_plane_image(const FieldFile& f, double z0, double z1) {
  const double h = std::max(min_width(f.x), (f.x.back() - f.x.front()) / kMaxPixels);
  if (!(h > 0)) throw std::invalid_argument("the field file's grid has no extent");
  ScalarImage im;
  im.width = std::max(1, static_cast<int>(std::floor((f.x.back() - f.x.front()) / h)));
  im.height = std::max(1, static_cast<int>(std::floor((z1 - z0) / h)));
  for (int r = 0; r < im.height; ++r)
    for (int c = 0; c < im.width; ++c)
      im.values.push_back(
          axial_velocity_at(f, f.x.front() + (c + 0.5) * h, 0.0, z1 - (r + 0.5) * h));
  return im;
}

ScalarImage cross_section_image(const FieldFile& f, double z) {
  const double h =
      std::max({std::min(min_width(f.x), min_width(f.y)), (f.x.back() - f.x.front()) / kMaxPixels,
                (f.y.back() - f.y.front()) / kMaxPixels});
  if (!(h > 0)) throw std::invalid_argument("the field file's grid has no extent");
  ScalarImage im;
  im.width = std::max(1, static_cast<int>(std::floor((f.x.back() - f.x.front()) / h)));
  im.height = std::max(1, static_cast<int>(std::floor((f.y.back() - f.y.front()) / h)));
  for (int r = 0; r < im.height; ++r)
    for (int c = 0; c < im.width; ++c)
      im.values.push_back(
          axial_velocity_at(f, f.x.front() + (c + 0.5) * h, f.y.back() - (r + 0.5) * h, z));
  return im;
}

std::string hex(const std::array<unsigned char, 3>& c) {
  return fmt::format("#{:02x}{:02x}{:02x}", c[0], c[1], c[2]);
}

// A horizontal colour bar with its end and middle values.
template <class Colour>
std::string colour_bar(Colour colour, double lo, double hi, const std::string& unit) {
  std::string stops;
  for (int k = 0; k <= 10; ++k) {
    const double v = lo + (hi - lo) * k / 10.0;
    stops += fmt::format("<stop offset=\"{}%\" stop-color=\"{}\"/>", 10 * k, hex(colour(v)));
  }
  static int id = 0;
  const std::string name = fmt::format("bar{}", id++);
  return fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"260\" height=\"34\">"
      "<defs><linearGradient id=\"{0}\">{1}</linearGradient></defs>"
      "<rect x=\"10\" y=\"2\" width=\"240\" height=\"12\" fill=\"url(#{0})\" "
      "stroke=\"#888\"/>"
      "<text x=\"10\" y=\"28\" font-size=\"11\">{2:.3g}</text>"
      "<text x=\"130\" y=\"28\" font-size=\"11\" text-anchor=\"middle\">{3:.3g} {5}</text>"
      "<text x=\"250\" y=\"28\" font-size=\"11\" text-anchor=\"end\">{4:.3g}</text></svg>",
      name, stops, lo, 0.5 * (lo + hi), hi, io::xml_escape(unit));
}

// The sinotubular junction's height above the annulus along the axis [m], from
// geometry/frame.yaml (mm); NaN when the frame has no STJ.
double stj_height(const fs::path& frame_yaml) {
  constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
  if (!fs::exists(frame_yaml)) return kNone;
  try {
    const YAML::Node n = YAML::LoadFile(frame_yaml.string());
    if (!n["stj"] || !n["stj"]["found"].as<bool>(false) || !n["annulus"]) return kNone;
    const auto v = [](const YAML::Node& a) {
      return Eigen::Vector3d(a[0].as<double>(), a[1].as<double>(), a[2].as<double>());
    };
    // The solve stage's valve frame: z along `axis`, origin at the annulus centre.
    const Eigen::Vector3d axis = v(n["axis"]).normalized();
    return (v(n["stj"]["centre"]) - v(n["annulus"]["centre"])).dot(axis) * 1e-3;
  } catch (const YAML::Exception&) {
    return kNone;  // the caller notes the missing plane
  }
}

double max_of(const std::vector<double>& v) {
  double m = kNaN;
  for (double x : v) {
    if (std::isfinite(x) && !(x <= m)) m = x;
  }
  return m;
}

std::size_t argmax(const std::vector<double>& v) {
  std::size_t best = 0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (std::isfinite(v[i]) && (!std::isfinite(v[best]) || v[i] > v[best])) best = i;
  }
  return best;
}

double interpolate(const std::vector<double>& t, const std::vector<double>& y, double at) {
  if (t.empty()) return kNaN;
  if (at <= t.front()) return y.front();
  if (at >= t.back()) return y.back();
  const auto it = std::upper_bound(t.begin(), t.end(), at);
  const std::size_t i = static_cast<std::size_t>(it - t.begin());
  const double w = (at - t[i - 1]) / (t[i] - t[i - 1]);
  return (1 - w) * y[i - 1] + w * y[i];
}

MetricSeries& series(std::vector<MetricSeries>& list, const std::string& name,
                     const std::string& unit, const std::string& description) {
  for (MetricSeries& s : list) {
    if (s.name == name) return s;
  }
  list.push_back({name, unit, description, {}});
  return list.back();
}

}  // namespace

std::vector<std::array<std::int32_t, 2>> ordered_free_edge(const mesh::VolumeMesh& mesh,
                                                           const std::string& leaflet) {
  const auto cells = mesh.cell_sets.find("leaflet-" + leaflet);
  const auto edge = mesh.node_sets.find("free-edge-" + leaflet);
  const auto tips = mesh.node_sets.find("commissures-" + leaflet);
  if (cells == mesh.cell_sets.end() || edge == mesh.node_sets.end() ||
      tips == mesh.node_sets.end()) {
    throw std::invalid_argument("leaflet " + leaflet + ": the mesh lacks its cell set leaflet-" +
                                leaflet + " or node sets free-edge-" + leaflet + ", commissures-" +
                                leaflet);
  }
  const std::set<std::int32_t> on_edge(edge->second.begin(), edge->second.end());
  // Bottom-face edges (nodes 0-3) used by one cell only: the boundary of the mid-surface's
  // quadrangles; those with both ends on the free edge form the chain. top[] pairs each
  // bottom node with its node through the thickness.
  std::map<std::pair<std::int32_t, std::int32_t>, int> use;
  std::map<std::int32_t, std::int32_t> top;
  for (std::int32_t c : cells->second) {
    const auto& h = mesh.hexes[static_cast<std::size_t>(c)];
    for (int k = 0; k < 4; ++k) {
      top[h[k]] = h[k + 4];
      const std::int32_t a = h[k], b = h[(k + 1) % 4];
      ++use[{std::min(a, b), std::max(a, b)}];
    }
  }
  std::map<std::int32_t, std::vector<std::int32_t>> next;
  for (const auto& [e, n] : use) {
    if (n == 1 && on_edge.count(e.first) && on_edge.count(e.second)) {
      next[e.first].push_back(e.second);
      next[e.second].push_back(e.first);
    }
  }
  std::int32_t start = -1;
  for (std::int32_t t : tips->second) {
    if (top.count(t) && next.count(t) && next[t].size() == 1) start = t;
  }
  if (start < 0) {
    throw std::invalid_argument("leaflet " + leaflet +
                                ": no commissure tip ends its free edge in the mesh");
  }
  std::vector<std::array<std::int32_t, 2>> chain;
  std::int32_t prev = -1, at = start;
  while (true) {
    chain.push_back({at, top[at]});
    std::int32_t step = -1;
    for (std::int32_t n : next[at]) {
      if (n != prev) step = n;
    }
    if (step < 0 || chain.size() > next.size()) break;
    prev = at;
    at = step;
  }
  if (chain.size() != next.size()) {
    throw std::invalid_argument("leaflet " + leaflet + ": its free edge is not one chain (" +
                                std::to_string(chain.size()) + " of " +
                                std::to_string(next.size()) + " nodes reached)");
  }
  return chain;
}

namespace {

// The images at opening (GOA at 50 % of its largest), full opening and peak flow: the axial
// velocity of the nearest field output on the mid-plane y = 0 and on the plane of the
// sinotubular junction, and the nearest leaflet result for `valvesim render-leaflets`.
void add_images(ValveReport& r, const fs::path& folder,
                const std::vector<std::pair<double, fs::path>>& solid_frames,
                const std::vector<std::pair<double, fs::path>>& field_files, double t_opening,
                double t_full, double z_tips) {
  std::vector<std::pair<std::string, double>> events;
  if (std::isfinite(t_opening)) events.emplace_back("opening", t_opening);
  if (std::isfinite(t_full)) events.emplace_back("full opening", t_full);
  for (const MetricSeries& s : r.fluid) {
    if (s.name == "flow_rate" && !s.values.empty()) {
      events.emplace_back("peak flow", r.fluid_time[argmax(s.values)]);
    }
  }
  auto nearest = [](const std::vector<std::pair<double, fs::path>>& list, double t) {
    std::size_t best = 0;
    for (std::size_t i = 1; i < list.size(); ++i) {
      if (std::abs(list[i].first - t) < std::abs(list[best].first - t)) best = i;
    }
    return best;
  };
  const double z_stj = stj_height(folder / "geometry" / "frame.yaml");
  if (!std::isfinite(z_stj)) {
    r.notes.push_back(
        "geometry/frame.yaml gives no sinotubular junction: no velocity image on its plane.");
  }
  std::set<std::size_t> done;
  for (const auto& [event, t] : events) {
    if (field_files.empty()) break;
    const std::size_t i = nearest(field_files, t);
    if (!done.insert(i).second) continue;  // the same output as an earlier event
    try {
      FieldFile f = read_fields(field_files[i].second);
      const double time = field_files[i].first;
      // From 10 mm below the annulus to 10 mm above the STJ (the leaflets' top without one).
      const double top = (std::isfinite(z_stj) ? z_stj : z_tips) + 0.01;
      const ScalarImage mid =
          mid_plane_image(f, std::max(f.z.front(), -0.01), std::min(f.z.back(), top));
      std::vector<std::pair<std::string, ScalarImage>> planes = {
          {"axial velocity, mid-plane y = 0 (aorta up)", mid}};
      if (std::isfinite(z_stj)) {
        planes.emplace_back(
            fmt::format("axial velocity at the sinotubular junction, z = {:.1f} mm", z_stj * 1e3),
            cross_section_image(f, z_stj));
      }
      double limit = 0;
      for (const auto& [title, im] : planes) {
        for (double v : im.values) {
          if (std::isfinite(v)) limit = std::max(limit, std::abs(v));
        }
      }
      limit = std::max(limit, 1e-3);
      for (const auto& [title, im] : planes) {
        ReportImage out;
        out.title = title;
        out.event = event;
        out.time = time;
        const int zoom = std::max(1, 320 / std::max(im.width, 1));
        out.png = png_of_signed_field(im, limit, zoom);
        out.legend = colour_bar([&](double v) { return signed_field_colour(v, limit); }, -limit,
                                limit, "m/s");
        r.images.push_back(std::move(out));
      }
    } catch (const std::exception& e) {  // the images are optional; the report goes on
      r.notes.push_back(fmt::format("No velocity images at {} (t = {:.4g} s): {}", event,
                                    field_files[i].first, e.what()));
    }
  }
  // Leaflets: one colour scale, the largest von Mises stress of the frames shown.
  std::set<std::size_t> shown;
  for (const auto& [event, t] : events) {
    if (solid_frames.empty()) break;
    const std::size_t i = nearest(solid_frames, t);
    if (!shown.insert(i).second) continue;
    r.leaflet_frames.push_back({event, solid_frames[i].first, solid_frames[i].second, 0.0});
  }
  double vm_max = 0;
  for (const MetricSeries& s : r.solid) {
    if (s.name.rfind("von_mises_max_", 0) != 0 || s.name.size() < 4 ||
        s.name.substr(s.name.size() - 4) != "_all") {
      continue;
    }
    for (std::size_t i : shown) {
      if (i < s.values.size() && std::isfinite(s.values[i])) vm_max = std::max(vm_max, s.values[i]);
    }
  }
  for (LeafletFrame& lf : r.leaflet_frames) lf.vm_max = std::max(vm_max, 1e-3) * 1e3;  // kPa -> Pa
}

}  // namespace

std::string stress_legend(double vm_max_kpa) {
  return colour_bar([&](double v) { return stress_colour(v, vm_max_kpa); }, 0.0, vm_max_kpa,
                    "kPa (von Mises)");
}

ValveReport compute_valve_report(const fs::path& folder) {
  const fs::path solve = folder / "solve", results = folder / "results";
  require(solve / "case.yaml", "valvesim solve PATIENT_DIR");
  require(solve / "leaflets.vtu", "valvesim solve PATIENT_DIR");
  require(results / "solid" / "solid.pvd", "valvesim solve PATIENT_DIR");

  ValveReport r;
  r.software = std::string("valvesim ") + kVersion;
  const YAML::Node kase = YAML::LoadFile((solve / "case.yaml").string());
  const double rho = kase["fluid"]["fluid"]["density"].as<double>(1060.0);
  const double mu = kase["fluid"]["fluid"]["viscosity"].as<double>(3.5e-3);
  {
    const std::string title = kase["title"].as<std::string>("");
    const std::regex of(R"(Valve opening of (\S+) \((\w+)\))");
    std::smatch m;
    if (std::regex_search(title, m, of)) {
      r.patient_id = m[1].str();
      r.valve_type = m[2].str();
    }
  }

  const mesh::VolumeMesh mesh = mesh::read_vtu_mesh((solve / "leaflets.vtu").string());
  for (const auto& [name, ids] : mesh.cell_sets) {
    if (name.rfind("leaflet-", 0) == 0) r.leaflets.push_back(leaflet_name(name));
  }
  if (r.leaflets.empty()) {
    throw Error("the leaflet mesh has no cell sets leaflet-<name>",
                file_context(solve / "leaflets.vtu"), "rerun `valvesim solve`");
  }
  // Free edges, oriented counter-clockwise about the axis and sorted by their start.
  struct Edge {
    std::string leaflet;
    std::vector<std::array<std::int32_t, 2>> nodes;
    double start_angle = 0;
  };
  std::vector<Edge> edges;
  for (const std::string& L : r.leaflets) {
    Edge e{L, ordered_free_edge(mesh, L), 0};
    Eigen::Vector3d belly = Eigen::Vector3d::Zero();
    for (std::int32_t c : mesh.cell_sets.at("leaflet-" + L)) {
      for (std::int32_t n : mesh.hexes[static_cast<std::size_t>(c)]) belly += mesh.points.col(n);
    }
    belly /= 8.0 * static_cast<double>(mesh.cell_sets.at("leaflet-" + L).size());
    const double a0 = angle_of(mesh.points.col(e.nodes.front()[0]));
    const double a1 = angle_of(mesh.points.col(e.nodes.back()[0]));
    const double am = angle_of(belly);
    auto ccw = [](double from, double to) {
      const double d = std::fmod(to - from + 4 * std::numbers::pi, 2 * std::numbers::pi);
      return d;
    };
    if (ccw(a0, am) > ccw(a0, a1)) {
      std::reverse(e.nodes.begin(), e.nodes.end());
      e.start_angle = a1;
    } else {
      e.start_angle = a0;
    }
    edges.push_back(std::move(e));
  }
  std::sort(edges.begin(), edges.end(),
            [](const Edge& a, const Edge& b) { return a.start_angle < b.start_angle; });

  // --- the solid's series: orifice and stresses ---------------------------------------
  const auto frames = read_pvd(results / "solid" / "solid.pvd");
  const StressRegionParameters regions{3e-3, 1e-3};                 // mm of docs/metrics.md, in m
  std::vector<std::vector<ValveReport::StressLocation>> locations;  // per frame
  for (const auto& [t, file] : frames) {
    const io::VtkPointsFile f = io::read_vtk_points(file);
    const auto u = f.point_data.find("displacement");
    const auto vm = f.cell_data.find("von_mises");
    const auto ps = f.cell_data.find("principal_stress");
    if (u == f.point_data.end() || vm == f.cell_data.end() ||
        u->second.cols() != mesh.points.cols() ||
        vm->second.cols() != static_cast<Eigen::Index>(mesh.num_cells())) {
      throw Error("is not a result of solve/leaflets.vtu (no displacement / von_mises of its size)",
                  file_context(file), "rerun `valvesim solve`");
    }
    const Eigen::Matrix3Xd x = mesh.points + u->second;
    std::vector<Eigen::Matrix3Xd> free_edges;
    for (const Edge& e : edges) {
      Eigen::Matrix3Xd m(3, static_cast<Eigen::Index>(e.nodes.size()));
      for (std::size_t i = 0; i < e.nodes.size(); ++i) {
        m.col(static_cast<Eigen::Index>(i)) = 0.5 * (x.col(e.nodes[i][0]) + x.col(e.nodes[i][1]));
      }
      free_edges.push_back(m);
    }
    const std::vector<Eigen::Vector2d> loop =
        orifice_loop(free_edges, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ());
    const double goa = std::abs(signed_area(loop));
    double aspect = kNaN, eccentricity = kNaN, orientation = kNaN;
    if (goa > 1e-8) {  // 0.01 mm^2: below it the loop is a closed valve's
      const EquivalentEllipse e = equivalent_ellipse(loop);
      aspect = e.aspect_ratio();
      eccentricity = e.eccentricity();
      orientation = major_axis_angle(e, Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX());
    }
    r.solid_time.push_back(t);
    series(r.solid, "goa", "cm^2", "geometric orifice area (free edges along the axis)")
        .values.push_back(goa * 1e4);
    series(r.solid, "aspect_ratio", "", "orifice's equivalent-ellipse aspect ratio")
        .values.push_back(aspect);
    series(r.solid, "eccentricity", "", "orifice's equivalent-ellipse eccentricity")
        .values.push_back(eccentricity);
    series(r.solid, "orientation", "deg",
           "angle of the equivalent ellipse's major axis from the valve frame's x axis")
        .values.push_back(orientation);
    const std::vector<double> values(vm->second.data(), vm->second.data() + vm->second.cols());
    std::vector<double> principal(values.size(), kNaN);
    if (ps != f.cell_data.end() && ps->second.cols() == vm->second.cols()) {
      for (std::size_t c = 0; c < principal.size(); ++c) {
        principal[c] = ps->second(0, static_cast<Eigen::Index>(c));
      }
    }
    locations.emplace_back();
    for (const LeafletStress& ls : leaflet_stress_statistics(mesh, values, regions)) {
      // The region holding the largest value: the one whose maximum is the leaflet's.
      const RegionStress& all = ls.regions.front();
      std::string where = "belly";
      for (std::size_t k = 1; k < ls.regions.size(); ++k) {
        if (ls.regions[k].max == all.max && ls.regions[k].max_at == all.max_at) {
          where = ls.regions[k].region;
        }
      }
      locations.back().push_back({ls.leaflet, where, all.max_at, all.max * 1e-3});
      for (const RegionStress& rs : ls.regions) {
        series(r.solid, "von_mises_max_" + ls.leaflet + "_" + rs.region, "kPa",
               "largest cell von Mises stress of leaflet " + ls.leaflet + ", " + rs.region)
            .values.push_back(rs.max * 1e-3);
        if (rs.region == "all") {
          series(r.solid, "von_mises_p95_" + ls.leaflet, "kPa",
                 "95th percentile of the cell von Mises stress of leaflet " + ls.leaflet)
              .values.push_back(rs.p95 * 1e-3);
        }
      }
    }
    for (const LeafletStress& ls : leaflet_stress_statistics(mesh, principal, regions)) {
      series(r.solid, "principal_max_" + ls.leaflet, "kPa",
             "largest cell maximum principal stress of leaflet " + ls.leaflet)
          .values.push_back(ls.regions.front().max * 1e-3);
    }
  }
  // Series of regions that appear in some frames only are padded with NaN.
  for (MetricSeries& s : r.solid) s.values.resize(r.solid_time.size(), kNaN);

  // --- the fluid's series: flow through the annulus plane, the jet above the leaflets --
  const double z_tips = mesh.points.row(2).maxCoeff();
  // The field files and their times, in the order of fluid.xdmf.
  std::vector<std::pair<double, fs::path>> field_files;
  if (fs::exists(results / "fluid.xdmf")) {
    std::ifstream in(results / "fluid.xdmf");
    std::stringstream text;
    text << in.rdbuf();
    const std::string xdmf = text.str();
    const std::regex step(R"re(<Time Value="([^"]+)"/>[^]*?>([^<>:]+\.h5):/grid/x<)re");
    for (auto it = std::sregex_iterator(xdmf.begin(), xdmf.end(), step);
         it != std::sregex_iterator(); ++it) {
      field_files.emplace_back(std::stod((*it)[1].str()), results / (*it)[2].str());
    }
  }
  for (const auto& [time, file] : field_files) {
    FieldFile f = read_fields(file);
    f.time = time;
    r.fluid_time.push_back(f.time);
    const PlaneSamples annulus = plane_samples(f, 0.0);
    double q = 0;
    for (Eigen::Index n = 0; n < annulus.points.cols(); ++n) {
      q += annulus.velocity(2, n) * annulus.area[static_cast<std::size_t>(n)];
    }
    series(r.fluid, "flow_rate", "ml/s", "flow rate through the annulus plane z = 0")
        .values.push_back(q * 1e6);
    const PlaneSamples tips = plane_samples(f, z_tips);
    JetMetrics jet;
    bool has_jet = false;
    try {
      jet = jet_metrics(tips, Eigen::Vector3d(0, 0, z_tips), Eigen::Vector3d::UnitZ());
      has_jet = true;
    } catch (const std::invalid_argument&) {
    }
    series(r.fluid, "jet_peak_velocity", "m/s",
           "largest axial velocity in the plane of the leaflets' highest point")
        .values.push_back(has_jet ? jet.peak_velocity : kNaN);
    series(r.fluid, "jet_offset", "mm", "flow-weighted jet centroid's distance to the axis")
        .values.push_back(has_jet ? jet.centroid_offset * 1e3 : kNaN);
    series(r.fluid, "jet_angle", "deg", "angle between the axis and the jet core's velocity")
        .values.push_back(has_jet ? jet.angle_deg : kNaN);
  }

  // --- every step: subiterations, pressure drop between the axis probes ----------------
  if (fs::exists(results / "coupling.csv")) {
    auto c = read_csv(results / "coupling.csv");
    r.step_time = c["t [s]"];
    series(r.steps, "subiterations", "", "coupling subiterations of the step").values =
        c["subiterations"];
  }
  if (fs::exists(results / "probes.csv")) {
    auto p = read_csv(results / "probes.csv");
    const auto& tv = p["t [s]"];
    const auto& pv = p["ventricle p [Pa]"];
    const auto& pa = p["aorta p [Pa]"];
    if (!tv.empty() && pv.size() == tv.size() && pa.size() == tv.size()) {
      MetricSeries& dp = series(r.steps, "pressure_drop", "mmHg",
                                "pressure at the ventricle probe minus the aorta probe (axis)");
      std::vector<double> values;
      for (double t : r.step_time) {
        values.push_back((interpolate(tv, pv, t) - interpolate(tv, pa, t)) / 133.322387415);
      }
      dp.values = values;
    }
  }
  for (MetricSeries& s : r.steps) s.values.resize(r.step_time.size(), kNaN);

  // --- summary ------------------------------------------------------------------------
  auto add = [&](const std::string& name, double value, const std::string& unit,
                 const std::string& definition) {
    r.summary[name] = value;
    r.summary_text.push_back(
        {name, std::isfinite(value) ? fmt::format("{:.4g} {}", value, unit) : "-", definition});
  };
  const auto& goa = series(r.solid, "goa", "", "").values;
  const std::size_t i_open = argmax(goa);
  const double goa_max = max_of(goa);
  add("goa_max", goa_max, "cm^2", "largest geometric orifice area");
  const auto t90 = time_to_fraction_of_max(r.solid_time, goa, 0.9);
  const auto t50 = time_to_fraction_of_max(r.solid_time, goa, 0.5);
  add("opening_time_90", t90 ? *t90 * 1e3 : kNaN, "ms",
      "first time the GOA reaches 90 % of its maximum (linear between outputs)");
  add("opening_time_50", t50 ? *t50 * 1e3 : kNaN, "ms", "the same at 50 %");
  const double t_open = r.solid_time.empty() ? kNaN : r.solid_time[i_open];
  add("full_opening_time", t_open * 1e3, "ms", "output time of the largest GOA");
  if (goa.size() >= 2 && i_open + 1 == goa.size() && goa[i_open] > goa[i_open - 1]) {
    r.notes.push_back(fmt::format(
        "The GOA was still growing at the last output (t = {:.4g} ms): the results end before "
        "the valve opened fully, so the values \"at full opening\" are those of that output.",
        t_open * 1e3));
  }
  add("aspect_ratio_at_full_opening", series(r.solid, "aspect_ratio", "", "").values[i_open], "",
      "equivalent-ellipse aspect ratio of the orifice at the largest GOA");
  add("eccentricity_at_full_opening", series(r.solid, "eccentricity", "", "").values[i_open], "",
      "its eccentricity sqrt(1 - b^2 / a^2)");
  add("orientation_at_full_opening", series(r.solid, "orientation", "", "").values[i_open], "deg",
      "its major axis's angle from the valve frame's x axis (geometry/frame.yaml x_axis)");
  for (const std::string& L : r.leaflets) {
    add("von_mises_max_" + L + "_at_full_opening",
        series(r.solid, "von_mises_max_" + L + "_all", "", "").values[i_open], "kPa",
        "largest von Mises stress of leaflet " + L + " at the largest GOA");
    for (const char* region : {"commissures", "belly", "free-edge", "raphe"}) {
      const std::string key = "von_mises_max_" + L + "_" + region;
      for (const MetricSeries& s : r.solid) {
        if (s.name == key) {
          add(key + "_at_full_opening", s.values[i_open], "kPa",
              std::string("the same in the region ") + region);
        }
      }
    }
  }
  if (i_open < locations.size()) {
    r.stress_locations = locations[i_open];
    for (const auto& l : r.stress_locations) {
      r.summary_text.push_back(
          {"von_mises_max_" + l.leaflet + "_location",
           fmt::format("{} at ({:.1f}, {:.1f}, {:.1f}) mm", l.region, l.position[0] * 1e3,
                       l.position[1] * 1e3, l.position[2] * 1e3),
           "region and reference position (valve frame) of that largest stress at full "
           "opening"});
    }
  }
  if (!r.fluid_time.empty()) {
    const auto& v = series(r.fluid, "jet_peak_velocity", "", "").values;
    const auto& q = series(r.fluid, "flow_rate", "", "").values;
    const std::size_t i_jet = argmax(v);
    const double v_peak = max_of(v);
    add("peak_jet_velocity", v_peak, "m/s", "largest axial velocity above the leaflets");
    add("peak_jet_time", r.fluid_time[i_jet] * 1e3, "ms", "when it occurred");
    add("peak_flow_rate", max_of(q), "ml/s", "largest flow rate through the annulus plane");
    // At the largest GOA: the Reynolds numbers with the orifice's equivalent diameter.
    const double goa_m2 = goa_max * 1e-4;
    const double q_open = interpolate(r.fluid_time, q, t_open) * 1e-6;
    const double v_open = interpolate(r.fluid_time, v, t_open);
    if (goa_m2 > 0 && std::isfinite(q_open)) {
      const double d = equivalent_diameter(goa_m2);
      add("reynolds_bulk_at_full_opening", reynolds_number(rho, q_open / goa_m2, d, mu), "",
          "rho (Q / GOA) D / mu at the largest GOA, D = sqrt(4 GOA / pi)");
      if (std::isfinite(v_open)) {
        add("reynolds_jet_at_full_opening", reynolds_number(rho, v_open, d, mu), "",
            "rho v_peak D / mu at the largest GOA (same D)");
        add("eoa_continuity_at_full_opening",
            v_open > 0 ? eoa_continuity(q_open, v_open) * 1e4 : kNaN, "cm^2",
            "Q / v_peak at the largest GOA");
      }
    } else {
      r.notes.push_back("The valve did not open (GOA 0): no Reynolds numbers or EOA.");
    }
  }
  // ISO 5840 EOA over the simulated forward flow: q_RMS of the annulus flow and the mean
  // pressure drop between the axis probes over the field times with forward flow.
  if (!r.fluid_time.empty() && !r.step_time.empty()) {
    const auto& q = series(r.fluid, "flow_rate", "", "").values;
    const MetricSeries* dp = nullptr;
    for (const MetricSeries& s : r.steps) {
      if (s.name == "pressure_drop") dp = &s;
    }
    const double q_rms = forward_flow_rms(r.fluid_time, q);
    double dp_sum = 0;
    int dp_n = 0;
    for (std::size_t i = 0; dp != nullptr && i < r.fluid_time.size(); ++i) {
      if (!(q[i] > 0)) continue;
      dp_sum += interpolate(r.step_time, dp->values, r.fluid_time[i]);
      ++dp_n;
    }
    const double dp_mean = dp_n > 0 ? dp_sum / dp_n : kNaN;
    add("eoa_iso", q_rms > 0 && dp_mean > 0 ? eoa_iso_cm2(q_rms, dp_mean, rho * 1e-3) : kNaN,
        "cm^2",
        "ISO 5840: q_RMS / (51.6 sqrt(dp / rho)) over the simulated forward flow (q through "
        "z = 0 in ml/s, dp the mean ventricle - aorta probe drop in mmHg, rho in g/cm^3)");
  }
  if (!r.step_time.empty()) {
    const auto& s = series(r.steps, "subiterations", "", "").values;
    double sum = 0;
    for (double v : s) sum += v;
    add("mean_subiterations", sum / static_cast<double>(s.size()), "",
        "coupling subiterations per step, mean over the run");
    add("max_subiterations", max_of(s), "", "the largest");
    add("simulated_time", r.step_time.back() * 1e3, "ms", "end of the run");
  }
  add_images(r, folder, frames, field_files, t50 ? *t50 : kNaN, t_open, z_tips);
  return r;
}

namespace {

std::string html_table(const ValveReport& r) {
  std::string t = "<table><tr><th>metric</th><th>value</th><th>definition</th></tr>\n";
  for (const auto& row : r.summary_text) {
    t += "<tr><td>" + io::xml_escape(row[0]) + "</td><td>" + io::xml_escape(row[1]) + "</td><td>" +
         io::xml_escape(row[2]) + "</td></tr>\n";
  }
  return t + "</table>\n";
}

std::string plot(const std::string& title, const std::string& y_label, const std::vector<double>& t,
                 const std::vector<const MetricSeries*>& list) {
  static const char* colours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"};
  PlotSpec spec;
  spec.title = title;
  spec.x_label = "time [ms]";
  spec.y_label = y_label;
  std::vector<double> ms;
  for (double v : t) ms.push_back(v * 1e3);
  int k = 0;
  for (const MetricSeries* s : list) {
    spec.series.push_back({s->name, ms, s->values, colours[k++ % 6]});
  }
  try {
    return svg_line_plot(spec);
  } catch (const std::invalid_argument&) {
    return "<p>" + io::xml_escape(title) + ": no finite values.</p>";
  }
}

}  // namespace

void write_valve_report(const fs::path& folder, const ValveReport& r) {
  io::StagedFolder staged(folder / "report");
  const fs::path& out = staged.staging();

  nlohmann::ordered_json j;
  j["format"] = "valvesim report 1";
  j["software"] = r.software;
  j["patient"] = {{"id", r.patient_id}, {"valve_type", r.valve_type}, {"leaflets", r.leaflets}};
  for (const auto& [name, value] : r.summary) {
    j["summary"][name] = std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
  }
  auto put = [&](const std::string& group, const std::vector<double>& t,
                 const std::vector<MetricSeries>& list) {
    j["series"][group]["time_s"] = t;
    for (const MetricSeries& s : list) {
      nlohmann::json values = nlohmann::json::array();
      for (double v : s.values) values.push_back(std::isfinite(v) ? nlohmann::json(v) : nullptr);
      j["series"][group][s.name] = {
          {"unit", s.unit}, {"description", s.description}, {"values", values}};
    }
  };
  put("solid", r.solid_time, r.solid);
  put("fluid", r.fluid_time, r.fluid);
  put("steps", r.step_time, r.steps);
  for (const auto& l : r.stress_locations) {
    j["stress_locations"][l.leaflet] = {
        {"region", l.region},
        {"position_mm", {l.position[0] * 1e3, l.position[1] * 1e3, l.position[2] * 1e3}},
        {"von_mises_kpa", l.value}};
  }
  j["notes"] = r.notes;
  io::write_text_atomic(out / "metrics.json", j.dump(1) + "\n");

  {
    io::Hdf5File h5 = io::Hdf5File::create(out / "metrics.h5");
    h5.write_attribute("/", "format", "valvesim report 1");
    h5.write_attribute("/", "software", r.software);
    h5.write_attribute("/", "id", r.patient_id);
    h5.write_attribute("/", "valve_type", r.valve_type);
    h5.create_group("/summary");
    for (const auto& [name, value] : r.summary) h5.write_attribute("/summary", name, value);
    auto put_h5 = [&](const std::string& group, const std::vector<double>& t,
                      const std::vector<MetricSeries>& list) {
      h5.write("/" + group + "/time", t);
      h5.write_attribute("/" + group + "/time", "unit", "s");
      for (const MetricSeries& s : list) {
        h5.write("/" + group + "/" + s.name, s.values);
        h5.write_attribute("/" + group + "/" + s.name, "unit", s.unit);
        h5.write_attribute("/" + group + "/" + s.name, "description", s.description);
      }
    };
    put_h5("solid", r.solid_time, r.solid);
    put_h5("fluid", r.fluid_time, r.fluid);
    put_h5("steps", r.step_time, r.steps);
    h5.close();
  }

  auto find = [](const std::vector<MetricSeries>& list, const std::string& name) {
    for (const MetricSeries& s : list) {
      if (s.name == name) return &s;
    }
    return static_cast<const MetricSeries*>(nullptr);
  };
  std::string html =
      "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>valvesim report " +
      io::xml_escape(r.patient_id) +
      "</title><style>body{font-family:sans-serif;max-width:980px;margin:auto}"
      "table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:3px 8px;"
      "text-align:left}</style></head><body>\n";
  html += "<h1>Valve opening: " + io::xml_escape(r.patient_id) + " (" +
          io::xml_escape(r.valve_type) + ")</h1>\n<p>" + io::xml_escape(r.software) +
          "; leaflets " + io::xml_escape(fmt::format("{}", fmt::join(r.leaflets, ", "))) +
          ". Definitions: docs/metrics.md; inputs: solve/case.yaml (below).</p>\n";
  html += "<h2>Summary</h2>\n" + html_table(r);
  for (const std::string& n : r.notes) html += "<p><em>" + io::xml_escape(n) + "</em></p>\n";
  if (!r.images.empty()) {
    html += "<h2>Images</h2>\n";
    std::string event;
    for (const ReportImage& im : r.images) {
      if (im.event != event) {
        event = im.event;
        html += fmt::format("<h3>{}: t = {:.1f} ms</h3>\n", io::xml_escape(event), im.time * 1e3);
      }
      html += "<figure style=\"display:inline-block;margin:6px;vertical-align:top\">";
      if (!im.png.empty()) {
        html += "<img alt=\"" + io::xml_escape(im.title) + "\" src=\"data:image/png;base64," +
                base64(im.png) + "\"><br>" + im.legend;
      } else {
        html += "<p>" + io::xml_escape(im.skipped) + "</p>";
      }
      html += "<figcaption>" + io::xml_escape(im.title) + "</figcaption></figure>\n";
    }
  }
  html += "<h2>Time series</h2>\n";
  if (const MetricSeries* s = find(r.solid, "goa")) {
    html += plot("Geometric orifice area", "GOA [cm^2]", r.solid_time, {s});
  }
  if (const MetricSeries* s = find(r.fluid, "flow_rate")) {
    html += plot("Flow rate through the annulus", "Q [ml/s]", r.fluid_time, {s});
  }
  if (const MetricSeries* s = find(r.fluid, "jet_peak_velocity")) {
    html += plot("Peak jet velocity above the leaflets", "velocity [m/s]", r.fluid_time, {s});
  }
  {
    std::vector<const MetricSeries*> vm;
    for (const std::string& L : r.leaflets) {
      if (const MetricSeries* s = find(r.solid, "von_mises_max_" + L + "_all")) vm.push_back(s);
    }
    if (!vm.empty()) {
      html += plot("Largest von Mises stress per leaflet", "stress [kPa]", r.solid_time, vm);
    }
  }
  if (const MetricSeries* s = find(r.steps, "pressure_drop")) {
    html += plot("Pressure drop, ventricle to aorta probe", "dp [mmHg]", r.step_time, {s});
  }
  if (const MetricSeries* s = find(r.steps, "subiterations")) {
    html += plot("Coupling subiterations per step", "subiterations", r.step_time, {s});
  }
  std::ifstream in(folder / "solve" / "case.yaml");
  std::stringstream text;
  text << in.rdbuf();
  html += "<h2>Inputs: solve/case.yaml</h2>\n<pre>" + io::xml_escape(text.str()) +
          "</pre>\n</body></html>\n";
  io::write_text_atomic(out / "report.html", html);
  staged.commit();
  log::info("report: wrote {} (report.html, metrics.json, metrics.h5)",
            (folder / "report").string());
}

}  // namespace valvesim::postprocess
