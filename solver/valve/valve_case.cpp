#include "solver/valve/valve_case.hpp"

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "common/core/error.hpp"
#include "common/io/atomic_file.hpp"
#include "common/mesh/readers.hpp"
#include "common/mesh/write_mesh.hpp"
#include "solver/grid/axis.hpp"

namespace valvesim::valve {

namespace fs = std::filesystem;

namespace {

constexpr double kMm = 1e-3;

// The presets (docs/solve.md). The preview grid resolves the root with ~25 cells across an
// adult annulus (23-25 mm) and a leaflet's 2-cell numerical thickness as ~2 mm; standard
// and fine halve and third it. The coupling tolerances follow the FSI benchmarks' settings
// (1e-4 and below for converged subiterations, docs/fsi-coupling.md); the preview accepts
// 1e-3, enough for the opening's shape and timing at a fraction of the subiterations.
const std::vector<Fidelity>& presets() {
  static const std::vector<Fidelity> table = {
      {"preview", 1.0 * kMm, 1.08, 3.0 * kMm, 5e-4, 1e-3},
      {"standard", 0.5 * kMm, 1.05, 2.0 * kMm, 2.5e-4, 1e-4},
      {"fine", 0.33 * kMm, 1.04, 1.5 * kMm, 1.5e-4, 1e-4},
  };
  return table;
}

Eigen::Vector3d read_vector(const YAML::Node& node, const fs::path& file, const std::string& key) {
  if (!node || !node.IsSequence() || node.size() != 3) {
    throw Error("has no 3-vector `" + key + "`", file_context(file, key),
                "rerun `valvesim preprocess` on the patient folder to rewrite it");
  }
  try {
    return {node[0].as<double>(), node[1].as<double>(), node[2].as<double>()};
  } catch (const YAML::Exception&) {
    throw Error("`" + key + "` is not a vector of 3 numbers", file_context(file, key),
                "rerun `valvesim preprocess` on the patient folder to rewrite it");
  }
}

void require_file(const fs::path& file) {
  if (!fs::exists(file)) {
    throw Error("the preprocess stage's output " + file.string() + " does not exist",
                file_context(file),
                "run `valvesim preprocess PATIENT_DIR` first (it writes geometry/)");
  }
}

std::string number(double v) { return fmt::format("{:.10g}", v); }

}  // namespace

Fidelity fidelity_preset(const std::string& name) {
  for (const Fidelity& f : presets()) {
    if (f.name == name) return f;
  }
  std::string names;
  for (const Fidelity& f : presets()) names += (names.empty() ? "" : ", ") + f.name;
  throw Error("unknown fidelity '" + name + "'", {.field = "fidelity", .value = name},
              "use one of " + names);
}

std::vector<std::string> fidelity_names() {
  std::vector<std::string> out;
  for (const Fidelity& f : presets()) out.push_back(f.name);
  return out;
}

ValveGeometry read_valve_geometry(const fs::path& geometry_folder) {
  const fs::path frame_file = geometry_folder / "frame.yaml";
  const fs::path lumen_file = geometry_folder / "lumen.vtp";
  const fs::path leaflet_file = geometry_folder / "leaflets.vtu";
  for (const fs::path& f : {frame_file, lumen_file, leaflet_file}) require_file(f);

  ValveGeometry g;
  YAML::Node frame;
  try {
    frame = YAML::LoadFile(frame_file.string());
  } catch (const YAML::Exception& e) {
    throw Error("cannot be read as YAML: " + std::string(e.what()),
                file_context(frame_file, "", "", e.mark.line >= 0 ? e.mark.line + 1 : 0),
                "rerun `valvesim preprocess` on the patient folder to rewrite it");
  }
  if (frame["unit"] && frame["unit"].as<std::string>("") != "mm") {
    throw Error("unit is not mm", file_context(frame_file, "unit"),
                "rerun `valvesim preprocess` (geometry/ is always written in mm)");
  }
  g.id = frame["id"].as<std::string>("");
  g.valve_type = frame["valve_type"].as<std::string>("");
  const Eigen::Vector3d axis = read_vector(frame["axis"], frame_file, "axis").normalized();
  Eigen::Vector3d x_axis = read_vector(frame["x_axis"], frame_file, "x_axis");
  x_axis = (x_axis - x_axis.dot(axis) * axis).normalized();
  g.annulus_centre = read_vector(frame["annulus"]["centre"], frame_file, "annulus.centre");
  try {
    g.annulus_diameter = frame["annulus"]["diameter"].as<double>() * kMm;
  } catch (const YAML::Exception&) {
    throw Error("has no number `annulus.diameter`", file_context(frame_file, "annulus.diameter"),
                "rerun `valvesim preprocess` on the patient folder to rewrite it");
  }
  g.rotation.col(0) = x_axis;
  g.rotation.col(1) = axis.cross(x_axis);
  g.rotation.col(2) = axis;
  const Eigen::Matrix3d to_valve = g.rotation.transpose();

  g.lumen = mesh::read_surface(lumen_file.string());
  if (!mesh::is_closed(g.lumen)) {
    throw Error("the lumen is not a closed surface", file_context(lumen_file),
                "rerun `valvesim preprocess` (it checks the lumen is watertight)");
  }
  for (Eigen::Index k = 0; k < g.lumen.points.cols(); ++k) {
    g.lumen.points.col(k) = to_valve * (g.lumen.points.col(k) - g.annulus_centre) * kMm;
  }
  mesh::orient_outward(g.lumen);
  g.lumen.source = lumen_file.string() + " (valve frame, m)";

  g.leaflets = mesh::read_vtu_mesh(leaflet_file.string());
  if (!g.leaflets.node_sets.count("attachment")) {
    throw Error("the leaflet mesh has no node set `attachment` (point array set:attachment)",
                file_context(leaflet_file),
                "rerun `valvesim preprocess` (it writes the attachment set)");
  }
  for (Eigen::Index k = 0; k < g.leaflets.points.cols(); ++k) {
    g.leaflets.points.col(k) = to_valve * (g.leaflets.points.col(k) - g.annulus_centre) * kMm;
  }
  for (Eigen::Vector3d& f : g.leaflets.fibres) f = to_valve * f;
  return g;
}

int open_free_edges(mesh::VolumeMesh& m, double gap) {
  std::vector<std::string> names;
  for (const auto& [name, cells] : m.cell_sets) {
    if (name.rfind("leaflet-", 0) == 0 && !cells.empty()) names.push_back(name.substr(8));
  }
  if (names.size() < 2 || gap <= 0) return 0;
  const Eigen::Index n = m.points.cols();
  Eigen::Matrix3Xd moved = m.points;
  for (const std::string& L : names) {
    const auto att = m.node_sets.find("attachment-" + L);
    if (att == m.node_sets.end() || att->second.empty()) {
      throw Error("leaflet " + L + " has no node set attachment-" + L,
                  {.field = "set:attachment-" + L},
                  "rerun `valvesim preprocess` (it writes one attachment set per leaflet), or "
                  "set solve.initial_gap: 0");
    }
    // The direction the leaflet opens in (top view): from the axis to its attachment.
    Eigen::Vector2d dir = Eigen::Vector2d::Zero();
    for (std::int32_t a : att->second) dir += m.points.col(a).head<2>();
    dir /= static_cast<double>(att->second.size());
    double spread = 0;
    for (std::int32_t a : att->second) spread = std::max(spread, m.points.col(a).head<2>().norm());
    if (dir.norm() < 0.05 * spread) {
      throw Error("leaflet " + L +
                      "'s attachment surrounds the valve axis: no direction to "
                      "open its free edge in",
                  {.field = "set:attachment-" + L}, "set solve.initial_gap: 0");
    }
    dir.normalize();
    std::vector<char> in_leaflet(static_cast<std::size_t>(n), 0);
    for (std::int32_t c : m.cell_sets.at("leaflet-" + L)) {
      for (std::int32_t v : m.hexes[static_cast<std::size_t>(c)]) {
        in_leaflet[static_cast<std::size_t>(v)] = 1;
      }
    }
    std::vector<double> d(static_cast<std::size_t>(n), 0.0);
    double d_max = 0;
    for (Eigen::Index k = 0; k < n; ++k) {
      if (!in_leaflet[static_cast<std::size_t>(k)]) continue;
      double best = std::numeric_limits<double>::infinity();
      for (std::int32_t a : att->second)
        best = std::min(best, (m.points.col(k) - m.points.col(a)).norm());
      d[static_cast<std::size_t>(k)] = best;
      d_max = std::max(d_max, best);
    }
    if (d_max <= 0) continue;
    for (Eigen::Index k = 0; k < n; ++k) {
      if (!in_leaflet[static_cast<std::size_t>(k)]) continue;
      const double w = d[static_cast<std::size_t>(k)] / d_max;
      moved.col(k).head<2>() = m.points.col(k).head<2>() + gap * w * dir;
    }
  }
  m.points = moved;
  // Fibres stay in each cell's mid-plane: the bottom face (nodes 0-3) to the top (4-7) is
  // the thickness direction of a solid-shell hexahedron.
  if (m.fibres.size() == m.hexes.size()) {
    for (std::size_t c = 0; c < m.hexes.size(); ++c) {
      Eigen::Vector3d t = Eigen::Vector3d::Zero();
      for (int k = 0; k < 4; ++k)
        t += m.points.col(m.hexes[c][k + 4]) - m.points.col(m.hexes[c][k]);
      if (t.norm() == 0) continue;
      t.normalize();
      const Eigen::Vector3d f = m.fibres[c] - m.fibres[c].dot(t) * t;
      if (f.norm() > 1e-12) m.fibres[c] = f.normalized();
    }
  }
  return static_cast<int>(names.size());
}

namespace {

// The top-view distance from the valve axis to the nearest leaflet node.
double axis_clearance(const mesh::VolumeMesh& m) {
  double r = std::numeric_limits<double>::infinity();
  for (Eigen::Index k = 0; k < m.points.cols(); ++k)
    r = std::min(r, m.points.col(k).head<2>().norm());
  return r;
}

}  // namespace

ValveCase make_valve_case(const ValveGeometry& g, const ValveCaseSettings& s) {
  const Fidelity& fid = s.fidelity;
  const double h = fid.spacing;
  ValveCase out;
  ValveCaseSummary& sum = out.summary;
  sum.solid_nodes = g.leaflets.num_nodes();
  sum.solid_cells = g.leaflets.num_cells();
  out.leaflets = g.leaflets;
  sum.axis_clearance_before = axis_clearance(out.leaflets);
  if (open_free_edges(out.leaflets, s.initial_gap) > 0) sum.initial_gap = s.initial_gap;
  sum.axis_clearance = axis_clearance(out.leaflets);

  const Eigen::Vector3d lumen_lo = g.lumen.points.rowwise().minCoeff();
  const Eigen::Vector3d lumen_hi = g.lumen.points.rowwise().maxCoeff();
  sum.leaflet_z_min = out.leaflets.points.row(2).minCoeff();
  sum.leaflet_z_max = out.leaflets.points.row(2).maxCoeff();

  // Along the axis: the box's z faces cut the lumen 3 cells inside its end caps, in the
  // straight extensions; the leaflets need the grid on both sides.
  const double margin = 3 * h;
  sum.z = {lumen_lo.z() + margin, lumen_hi.z() - margin};
  if (sum.z[0] > sum.leaflet_z_min - 4 * h || sum.z[1] < sum.leaflet_z_max + 4 * h) {
    throw Error(fmt::format("the lumen ends too close to the leaflets for the grid (lumen z "
                            "{:.1f} .. {:.1f} mm, leaflets {:.1f} .. {:.1f} mm, cells {:.2f} mm)",
                            lumen_lo.z() / kMm, lumen_hi.z() / kMm, sum.leaflet_z_min / kMm,
                            sum.leaflet_z_max / kMm, h / kMm),
                {.field = "mesh.inlet_extension"},
                "give the lumen straight extensions (patient.yaml mesh.inlet_extension and "
                "outlet_extension, default 25 and 50 mm) and rerun `valvesim preprocess`");
  }
  // Across: the lumen's extent inside the box, plus 3 cells of excluded cells around it.
  Eigen::Vector2d lo(std::numeric_limits<double>::max(), std::numeric_limits<double>::max());
  Eigen::Vector2d hi = -lo;
  for (Eigen::Index k = 0; k < g.lumen.points.cols(); ++k) {
    const Eigen::Vector3d p = g.lumen.points.col(k);
    if (p.z() < sum.z[0] - h || p.z() > sum.z[1] + h) continue;
    lo = lo.cwiseMin(p.head<2>());
    hi = hi.cwiseMax(p.head<2>());
    sum.lumen_max_radius = std::max(sum.lumen_max_radius, p.head<2>().norm());
  }
  int n_xy[2];
  for (int d = 0; d < 2; ++d) {
    const double centre = 0.5 * (lo[d] + hi[d]);
    n_xy[d] = static_cast<int>(std::ceil((hi[d] - lo[d] + 2 * margin) / h - 1e-9));
    const std::array<double, 2> range = {centre - 0.5 * n_xy[d] * h, centre + 0.5 * n_xy[d] * h};
    (d == 0 ? sum.x : sum.y) = range;
  }
  // Uniform cells from 2 mm below the leaflets' lowest point to half an annulus diameter
  // above their highest (the free edges move up and out as the valve opens; the jet leaves
  // through the sinotubular junction), stretched beyond.
  sum.core_z = {std::max(sum.z[0], sum.leaflet_z_min - 2 * kMm),
                std::min(sum.z[1], sum.leaflet_z_max + 0.5 * g.annulus_diameter)};
  grid::AxisSpec zs;
  zs.lo = sum.z[0];
  zs.hi = sum.z[1];
  zs.core_lo = sum.core_z[0];
  zs.core_hi = sum.core_z[1];
  zs.core_spacing = h;
  zs.growth_ratio = fid.growth;
  zs.max_spacing = fid.max_spacing;
  const grid::Axis z_axis = grid::make_axis(zs, {.field = "solve (fluid grid along the axis)"});
  sum.cells = {n_xy[0], n_xy[1], z_axis.cells()};

  // The driving pressure (inlet minus outlet), a formula of t for the case file: the
  // inertance of the lumen's column between the z faces from its cross-sections, in 1 mm
  // slices (mean radius of the lumen's vertices about their centroid), and the Bernoulli
  // loss of the flow through an orifice of the annulus' area.
  {
    const double slice = 1e-3;
    const int n = std::max(1, static_cast<int>(std::ceil((sum.z[1] - sum.z[0]) / slice)));
    std::vector<Eigen::Vector2d> centre(n, Eigen::Vector2d::Zero());
    std::vector<int> count(n, 0);
    auto bin = [&](double z) {
      return std::clamp(static_cast<int>((z - sum.z[0]) / slice), 0, n - 1);
    };
    for (Eigen::Index k = 0; k < g.lumen.points.cols(); ++k) {
      const Eigen::Vector3d p = g.lumen.points.col(k);
      if (p.z() < sum.z[0] || p.z() > sum.z[1]) continue;
      centre[bin(p.z())] += p.head<2>();
      ++count[bin(p.z())];
    }
    std::vector<double> radius(n, 0.0);
    for (int b = 0; b < n; ++b) {
      if (count[b] > 0) centre[b] /= count[b];
    }
    for (Eigen::Index k = 0; k < g.lumen.points.cols(); ++k) {
      const Eigen::Vector3d p = g.lumen.points.col(k);
      if (p.z() < sum.z[0] || p.z() > sum.z[1]) continue;
      radius[bin(p.z())] += (p.head<2>() - centre[bin(p.z())]).norm();
    }
    double last = 0;
    for (int b = 0; b < n; ++b) {
      if (count[b] >= 3) last = radius[b] / count[b];
      radius[b] = last;  // an empty slice takes the one below
    }
    for (int b = n - 1; b >= 0; --b) {
      if (radius[b] == 0.0 && b + 1 < n) radius[b] = radius[b + 1];
    }
    double integral = 0;
    for (int b = 0; b < n; ++b) {
      const double dz = std::min(sum.z[1], sum.z[0] + (b + 1) * slice) - (sum.z[0] + b * slice);
      if (radius[b] <= 0) {
        throw Error("the lumen has no vertices between the box's z faces", {.file = g.lumen.source},
                    "rerun `valvesim preprocess`");
      }
      integral += dz / (std::numbers::pi * radius[b] * radius[b]);
    }
    sum.inertance = s.blood_density * integral;
  }
  sum.annulus_area = std::numbers::pi * 0.25 * g.annulus_diameter * g.annulus_diameter;
  const std::string ramp = fmt::format("sin(pi*min(t, {0})/(2*{0}))^2", number(s.ramp_time));
  const double w = std::numbers::pi / s.ejection_time;
  sum.inlet_pressure =
      !s.inlet_pressure.empty()
          ? s.inlet_pressure
          : fmt::format("{ramp}*({a}*cos({w}*t) + {b}*sin({w}*t)^2)", fmt::arg("ramp", ramp),
                        fmt::arg("a", number(sum.inertance * s.peak_flow * w)),
                        fmt::arg("w", number(w)),
                        fmt::arg("b", number(0.5 * s.blood_density *
                                             std::pow(s.peak_flow / sum.annulus_area, 2))));
  const std::string& p_in = sum.inlet_pressure;

  std::string material;
  const LeafletMaterial& m = s.material;
  if (m.type == "neo_hooke") {
    material = fmt::format(
        "    - {{name: leaflet, type: neo_hooke, youngs_modulus: {}, poisson_ratio: {}, "
        "density: {}}}\n",
        number(m.youngs_modulus), number(m.poisson_ratio), number(m.density));
  } else if (m.type == "fung") {
    material = fmt::format(
        "    - name: leaflet\n      type: fung\n      density: {}\n      c: {}\n"
        "      bulk_modulus: {}\n",
        number(m.density), number(m.c), number(m.bulk_modulus));
    for (const auto& [key, value] : m.fung_coefficients) {
      material += fmt::format("      {}: {}\n", key, number(value));
    }
  } else {
    throw Error("unknown leaflet material '" + m.type + "'", {.field = "solve.material.type"},
                "use neo_hooke or fung");
  }
  const std::string fibre = m.type == "fung" ? ", fibre: {rule: mesh}" : "";

  std::string& t = out.text;
  t += fmt::format(
      "# Valve opening of {id} ({type}), {fid} fidelity: written by `valvesim solve` from\n"
      "# geometry/ (docs/solve.md). Valve frame, metres: origin at the annulus centre, z along\n"
      "# the valve axis (ventricle -> aorta), x along geometry/frame.yaml's x_axis. Run it\n"
      "# again, or edited, with `valvesim case case.yaml --output ../results`.\n"
      "title: Valve opening of {id} ({type}), {fid} fidelity\n",
      fmt::arg("id", g.id), fmt::arg("type", g.valve_type), fmt::arg("fid", fid.name));
  t += "fluid:\n  grid:\n";
  t += fmt::format("    x: {{range: [{}, {}], cells: {}}}\n", number(sum.x[0]), number(sum.x[1]),
                   sum.cells[0]);
  t += fmt::format("    y: {{range: [{}, {}], cells: {}}}\n", number(sum.y[0]), number(sum.y[1]),
                   sum.cells[1]);
  t += fmt::format(
      "    z: {{range: [{}, {}], core: [{}, {}], spacing: {}, growth: {}, max_spacing: {}}}\n",
      number(sum.z[0]), number(sum.z[1]), number(sum.core_z[0]), number(sum.core_z[1]), number(h),
      number(fid.growth), number(fid.max_spacing));
  t += fmt::format("  fluid: {{density: {}, viscosity: {}}}\n", number(s.blood_density),
                   number(s.blood_viscosity));
  t += "  boundaries:\n";
  for (const char* face : {"xmin", "xmax", "ymin", "ymax"}) {
    t += fmt::format("    {}: {{type: wall}}     # outside the lumen: excluded cells\n", face);
  }
  t += fmt::format(
      "    # ventricular side [Pa] (docs/solve.md, \"Driving pressure\")\n"
      "    zmin: {{type: pressure, pressure: \"{}\"}}\n"
      "    zmax: {{type: pressure, pressure: \"0\"}}     # aortic side\n",
      p_in);
  t += "  bodies:\n"
       "    - name: root\n"
       "      kind: lumen                  # the fluid domain: inside the lumen, cut by zmin/zmax\n"
       "      surface: {type: file, path: lumen.vtp}\n"
       "      output: {surfaces: false, loads: false}\n"
       "    - name: leaflets\n"
       "      kind: thin                   # fluid on both sides; numerical thickness 2 cells\n"
       "      surface: {type: solid}       # the leaflets' mid-surface, moved by the coupling\n";
  // `valvesim solve --resume` sets the parameter to the last checkpoint.
  t += "  restart_from: \"${restart_from:}\"   # a checkpoint to continue from\n";
  t += fmt::format(
      "  time: {{end_time: {}, cfl: 0.5, initial_time_step: 1e-5, max_time_step: {}}}\n",
      number(s.end_time), number(fid.max_time_step));
  // Gaps of up to two cells between the leaflets, or a leaflet and the wall, are closed
  // (coaptation within the numerical thickness; docs/solve.md, "Status"). The cut cells
  // around coapting leaflets make the Poisson problem stiffer: 300-550 CG iterations were
  // measured from t = 20 ms on at preview, so its limit is raised from 500.
  t += "  solver:\n"
       "    poisson: {preconditioner: boomeramg, max_iterations: 2000}\n"
       "    immersed: {close_gaps: 2}   # unresolved gaps between leaflets closed (cells)\n";
  // Probes on the axis: the ventricular outflow tract (1 annulus radius below the leaflets),
  // the annulus plane, the leaflets' top and one annulus diameter downstream (the
  // pressure drop and the jet's history at a glance; the report samples whole planes).
  const double r = 0.5 * g.annulus_diameter;
  t += fmt::format(
      "  output:\n    interval: {0}\n    checkpoint_interval: {0}   # resumable (docs/solve.md)\n"
      "    log_interval: 5\n    probes:\n"
      "      - {{name: ventricle, point: [0, 0, {1}]}}\n"
      "      - {{name: annulus, point: [0, 0, 0]}}\n"
      "      - {{name: leaflet_tips, point: [0, 0, {2}]}}\n"
      "      - {{name: aorta, point: [0, 0, {3}]}}\n",
      number(s.output_interval), number(std::max(sum.z[0] + h, sum.leaflet_z_min - r)),
      number(sum.leaflet_z_max), number(std::min(sum.z[1] - h, sum.leaflet_z_max + 2 * r)));
  t += "solid:\n";
  if (sum.initial_gap > 0) {
    t += fmt::format(
        "  # leaflets.vtu: the free edges moved back from the axis by {:.3g} mm at their centre\n"
        "  # (solve.initial_gap; docs/solve.md)\n",
        sum.initial_gap / kMm);
  }
  t += "  mesh: {type: file, path: leaflets.vtu, length_unit: m}\n  materials:\n";
  t += material;
  t += fmt::format("  sections:\n    - {{material: leaflet, element: solid_shell{}}}\n", fibre);
  t += "  constraints:\n"
       "    - {name: attachment, nodes: attachment, type: fixed}   # sewn to the root\n"
       "  analysis: {type: coupled}\n";
  t += fmt::format(
      "coupling:\n"
      "  body: leaflets\n"
      "  interface: {{type: mid-surface, cells: all}}\n"
      "  accelerator: {{method: {}}}\n"
      "  tolerance: {}\n"
      "  # converged also when the interface's RMS residual is below 1e-4 of a cell\n"
      "  absolute_tolerance: {}\n"
      "  max_subiterations: {}\n"
      "  # interface added mass of the fluid layer of the leaflets' numerical thickness\n"
      "  # (2 cells): subiterations converge through the opening (docs/fsi-coupling.md)\n"
      "  added_mass_length: {}\n"
      "  # the pressure fits without the wall momentum condition: in the narrow gaps between\n"
      "  # leaflets it carried the subiterations' leaflet accelerations into the tractions\n"
      "  # (docs/solve.md, \"Status\")\n"
      "  traction: {{wall_pressure_gradient: false}}\n",
      s.accelerator, number(fid.tolerance), number(1e-4 * h), s.max_subiterations, number(2 * h));
  return out;
}

fs::path write_valve_case(const fs::path& folder, const ValveGeometry& g, const ValveCase& c) {
  fs::create_directories(folder);
  mesh::write_surface_vtp((folder / "lumen.vtp").string(), g.lumen);
  mesh::write_vtu_mesh((folder / "leaflets.vtu").string(), c.leaflets);
  const fs::path file = folder / "case.yaml";
  io::write_text_atomic(file, c.text);
  return file;
}

}  // namespace valvesim::valve
