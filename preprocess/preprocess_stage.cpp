#include "preprocess/preprocess_stage.hpp"

#include <yaml-cpp/yaml.h>

#include <fmt/format.h>

#include <chrono>
#include <map>
#include <set>

#include "common/core/error.hpp"
#include "common/core/log.hpp"
#include "common/io/atomic_file.hpp"
#include "common/io/hdf5_file.hpp"
#include "common/io/pvd_writer.hpp"
#include "common/mesh/surface_mesh.hpp"
#include "common/mesh/write_mesh.hpp"
#include "preprocess/io/markups_file.hpp"
#include "preprocess/io/point_cloud_file.hpp"
#include "valvesim/version.hpp"

namespace valvesim::preprocess {

namespace {

namespace fs = std::filesystem;

YAML::Node vec(const Eigen::Vector3d& x) { return yaml_vector(x); }

PreprocessResult run_preprocess_steps(const PreprocessInput& input,
                                      const CleaningParameters& cleaning, bool make_meshes);

}  // namespace

PreprocessInput load_patient_input(const PatientFile& patient) {
  PreprocessInput input;
  input.source = (patient.folder / "patient.yaml").string();
  input.id = patient.id;
  input.valve_type = patient.valve_type;
  input.leaflets = patient.leaflets;
  input.mesh = patient.mesh;
  if (patient.landmarks) {
    input.landmarks_source = patient.landmarks->string();
    for (const auto& [label, x] : read_markups(*patient.landmarks)) {
      input.user_landmarks.push_back({label, x});
    }
  }
  std::vector<std::string> order{"root"};
  for (const std::string& l : patient.leaflets) order.push_back("leaflet-" + l);
  std::map<std::string, std::vector<Eigen::Vector3d>> gathered;
  const double scale = patient.unit == "m" ? 1000.0 : 1.0;
  for (const PointCloudInput& c : patient.clouds) {
    const LabelledPointCloud cloud = read_point_cloud(c.file);
    std::map<int, std::string> by_label(c.labels.begin(), c.labels.end());
    if (!c.structure && cloud.labels.empty()) {
      throw Error("has no label property or column, but patient.yaml lists labels for it",
                  file_context(c.file),
                  "add the labels to the file, or give `structure:` instead of `labels:`");
    }
    std::set<int> unknown;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      std::string structure;
      if (c.structure) {
        structure = *c.structure;
      } else {
        const auto it = by_label.find(cloud.labels[i]);
        if (it == by_label.end()) {
          unknown.insert(cloud.labels[i]);
          continue;
        }
        structure = it->second;
      }
      gathered[structure].push_back(scale * cloud.points.col(static_cast<Eigen::Index>(i)));
    }
    if (!unknown.empty()) {
      std::string values;
      for (int v : unknown) values += (values.empty() ? "" : ", ") + std::to_string(v);
      throw Error("holds label values that patient.yaml does not declare: " + values,
                  file_context(c.file),
                  "add them to the file's `labels:` in patient.yaml (or remove those points)");
    }
  }
  for (const std::string& s : order) {
    const auto it = gathered.find(s);
    if (it == gathered.end() || it->second.empty()) {
      throw Error("no points of structure '" + s + "' in the patient's clouds",
                  file_context(patient.folder / "patient.yaml", "pointcloud"),
                  "label the structure's points in a cloud and list the label in patient.yaml");
    }
    StructurePoints sp;
    sp.structure = s;
    sp.points.resize(3, static_cast<Eigen::Index>(it->second.size()));
    for (std::size_t i = 0; i < it->second.size(); ++i) {
      sp.points.col(static_cast<Eigen::Index>(i)) = it->second[i];
    }
    input.structures.push_back(std::move(sp));
  }
  // Scale check: an aortic root is 20-40 mm across.
  const Eigen::Matrix3Xd& root = input.structures.front().points;
  const double extent = (root.rowwise().maxCoeff() - root.rowwise().minCoeff()).maxCoeff();
  if (extent < 2.0 || extent > 500.0) {
    const bool metres = extent < 2.0;
    throw Error("the root's points span " + std::to_string(extent) +
                    " mm, but an aortic root is 20-40 mm across: the coordinates look like " +
                    (metres ? "metres" : "micrometres or mm declared as metres"),
                file_context(patient.folder / "patient.yaml", "patient.unit", patient.unit),
                metres ? "set patient.unit: m (or convert the clouds to mm)"
                       : "check patient.unit and the clouds' unit");
  }
  return input;
}

PreprocessResult run_preprocess(const PreprocessInput& input, const CleaningParameters& cleaning,
                                bool make_meshes) {
  try {
    return run_preprocess_steps(input, cleaning, make_meshes);
  } catch (const Error& e) {
    if (input.source.empty() || !e.where().file.empty()) throw;
    // Name the patient file: the structure (field) comes from its labels.
    throw Error(e.problem(), file_context(input.source, e.where().field, e.where().value), e.fix());
  }
}

namespace {

PreprocessResult run_preprocess_steps(const PreprocessInput& input,
                                      const CleaningParameters& cleaning, bool make_meshes) {
  PreprocessResult result;
  for (const StructurePoints& s : input.structures) {
    CleanedStructure c = clean_structure(s.structure, s.points, cleaning);
    std::string steps;
    for (const CleaningStep& step : c.steps) {
      steps += fmt::format("{}{} {} -> {} ({:.2f} s)", steps.empty() ? "" : ", ", step.name,
                           step.in, step.out, step.seconds);
    }
    log::info("preprocess: {}: spacing {:.3f} mm; {}", s.structure, c.average_spacing, steps);
    result.cleaned.push_back(std::move(c));
  }
  std::vector<LeafletPoints> leaflets;
  for (std::size_t k = 0; k < input.leaflets.size(); ++k) {
    leaflets.push_back({input.leaflets[k], result.cleaned[k + 1].points});
  }
  const auto t0 = std::chrono::steady_clock::now();
  result.frame = find_valve_frame(result.cleaned[0].points, result.cleaned[0].normals, leaflets);
  result.frame_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!input.user_landmarks.empty()) {
    apply_user_landmarks(result.frame, input.user_landmarks, input.landmarks_source);
  }
  const ValveFrame& f = result.frame;
  log::info(
      "preprocess: annulus diameter {:.2f} mm, STJ diameter {:.2f} mm, {} commissures, {} "
      "nadirs ({:.2f} s)",
      f.annulus_diameter, f.stj_diameter, f.commissures.size(), f.nadirs.size(),
      result.frame_seconds);
  const auto t1 = std::chrono::steady_clock::now();
  result.leaflet_fits = fit_leaflet_surfaces(result.frame, leaflets);
  {
    const Eigen::Matrix3Xd& root = result.cleaned[0].points;
    Eigen::Matrix3Xd local(3, root.cols());
    for (Eigen::Index i = 0; i < root.cols(); ++i)
      local.col(i) = result.frame.to_frame(root.col(i));
    result.root_fit.emplace(local);
    log::info(
        "preprocess: root: tubular B-spline, residual RMS {:.3f} mm, max {:.3f} mm, z {:.1f} "
        "to {:.1f} mm",
        result.root_fit->rms_residual(), result.root_fit->max_residual(), result.root_fit->z_min(),
        result.root_fit->z_max());
  }
  result.fit_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  for (const LeafletSurfaceFit& fit : result.leaflet_fits) {
    log::info(
        "preprocess: leaflet-{}: B-spline patch {} x {}, residual RMS {:.3f} mm, max {:.3f} "
        "mm, area {:.1f} mm^2",
        fit.leaflet, fit.surface.nu(), fit.surface.nv(), fit.rms_residual, fit.max_residual,
        surface_area(fit.surface));
    // A leaflet sheet is under a millimetre thick: points far off its patch mean the patch
    // does not follow the leaflet (mislabelled points, or a frame that is off).
    if (fit.rms_residual > 0.5) {
      log::warn(
          "preprocess: leaflet-{}: the fitted patch is {:.2f} mm (RMS) from the leaflet's "
          "points: check the leaflet's label and geometry/frame.yaml",
          fit.leaflet, fit.rms_residual);
    }
  }
  ValveMeshParameters& mp = result.mesh_parameters;
  mp.thickness = input.mesh.thickness;
  if (mp.thickness.empty()) {
    // Built in memory without patient.yaml: its defaults (reference/valve-data.md 1).
    mp.thickness.assign(input.leaflets.size(), default_leaflet_thickness(input.valve_type));
  }
  mp.leaflet_element_size = input.mesh.leaflet_element_size;
  mp.root_element_size = input.mesh.root_element_size;
  mp.inlet_extension = input.mesh.inlet_extension;
  mp.outlet_extension = input.mesh.outlet_extension;
  if (!make_meshes) return result;
  const auto t2 = std::chrono::steady_clock::now();
  result.meshes = mesh_valve(result.frame, result.leaflet_fits, *result.root_fit, mp);
  result.mesh_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t2).count();
  for (const LeafletMeshInfo& m : result.meshes->leaflet_info) {
    log::info(
        "preprocess: leaflet-{}: {} solid-shell hexahedra ({:.2f} mm thick), scaled Jacobian "
        ">= {:.3f}, quad angles {:.0f}-{:.0f} deg, aspect ratio <= {:.2f}{}",
        m.leaflet, m.quality.elements, m.thickness, m.quality.min_scaled_jacobian,
        m.quality.min_angle_deg, m.quality.max_angle_deg, m.quality.max_aspect_ratio,
        m.has_raphe ? ", raphe node set" : "");
  }
  const LumenMeshInfo& lu = result.meshes->lumen_info;
  log::info(
      "preprocess: lumen: {} triangles, watertight, {:.0f} mm^3, smallest angle {:.1f} deg "
      "({:.2f} s for all meshes)",
      lu.triangles, lu.volume, lu.min_angle_deg, result.mesh_seconds);
  return result;
}

}  // namespace

void apply_user_landmarks(ValveFrame& frame, const std::vector<NamedPoint>& user,
                          const std::string& source) {
  std::set<std::string> replaced;
  for (const NamedPoint& u : user) {
    std::vector<NamedPoint>* list = nullptr;
    if (u.name.rfind("commissure-", 0) == 0) list = &frame.commissures;
    if (u.name.rfind("nadir-", 0) == 0) list = &frame.nadirs;
    if (u.name.rfind("fused-commissure-", 0) == 0) list = &frame.fused_commissures;
    if (list == nullptr) {
      throw Error("user landmark '" + u.name + "' is neither a commissure nor a nadir",
                  file_context(source, "label", u.name),
                  "name user landmarks commissure-<A>-<B>, nadir-<leaflet> or "
                  "fused-commissure-<leaflet> (the annulus and STJ are measured from the root)");
    }
    if (list->empty()) continue;
    auto best = list->begin();
    bool exact = false;
    for (auto it = list->begin(); it != list->end(); ++it) {
      if (it->name == u.name) {
        best = it;
        exact = true;
        break;
      }
      if ((it->position - u.position).norm() < (best->position - u.position).norm()) best = it;
    }
    if (!replaced.insert(best->name).second) {
      throw Error("two user landmarks replace the detected " + best->name,
                  file_context(source, "label", u.name),
                  "give each landmark once, named as in geometry/landmarks.mrk.json");
    }
    const double moved = (best->position - u.position).norm();
    if (moved > 3.0) {
      log::warn("preprocess: user landmark {} is {:.1f} mm from the detected {}: check it", u.name,
                moved, best->name);
    }
    log::info("preprocess: user landmark {} replaces the detected {}{} (moved {:.2f} mm)", u.name,
              best->name, exact ? "" : " (nearest)", moved);
    best->position = u.position;
  }
}

namespace {

/// geometry/valve.h5 (layout: docs/patient-folder.md).
void write_valve_h5(const fs::path& path, const PreprocessInput& input,
                    const PreprocessResult& result) {
  io::Hdf5File h5 = io::Hdf5File::create(path);
  h5.write_attribute("/", "format", "valvesim geometry 1");
  h5.write_attribute("/", "software", std::string("valvesim ") + kVersion);
  h5.write_attribute("/", "id", input.id);
  h5.write_attribute("/", "valve_type", input.valve_type);
  h5.write_attribute("/", "unit", "mm");
  const ValveFrame& f = result.frame;
  auto v3 = [](const Eigen::Vector3d& v) { return std::vector<double>{v.x(), v.y(), v.z()}; };
  h5.write("/frame/axis", v3(f.axis));
  h5.write("/frame/x_axis", v3(f.x_axis));
  h5.write("/frame/annulus_centre", v3(f.annulus_centre));
  h5.write("/frame/annulus_normal", v3(f.annulus_normal));
  h5.write("/frame/annulus_diameter", &f.annulus_diameter, {});
  Eigen::Matrix3d to_patient;
  for (int k = 0; k < 3; ++k) {
    to_patient.col(k) =
        f.from_frame(Eigen::Vector3d::Unit(k)) - f.from_frame(Eigen::Vector3d::Zero());
  }
  h5.write("/frame/rotation", Eigen::MatrixXd(to_patient));
  h5.write_attribute("/frame/rotation", "meaning",
                     "x_patient = rotation * x_valve + annulus_centre (valve frame: z = axis)");
  h5.write_attribute("/frame", "stj_found", static_cast<std::int64_t>(f.stj_found ? 1 : 0));
  if (f.stj_found) {
    h5.write("/frame/stj_centre", v3(f.stj_centre));
    h5.write("/frame/stj_diameter", &f.stj_diameter, {});
  }
  for (const NamedPoint& c : f.commissures) h5.write("/landmarks/" + c.name, v3(c.position));
  for (const NamedPoint& n : f.nadirs) h5.write("/landmarks/" + n.name, v3(n.position));
  for (const NamedPoint& n : f.fused_commissures) h5.write("/landmarks/" + n.name, v3(n.position));
  for (const LeafletSurfaceFit& fit : result.leaflet_fits) {
    const BSplineSurface& s = fit.surface;
    const std::string g = "/leaflets/" + fit.leaflet + "/surface";
    std::vector<double> control;
    for (int j = 0; j < s.nv(); ++j) {
      for (int i = 0; i < s.nu(); ++i) {
        const Eigen::Vector3d x = f.from_frame(s.control(i, j));
        control.insert(control.end(), {x.x(), x.y(), x.z()});
      }
    }
    h5.write(g + "/control_points", control,
             {static_cast<std::uint64_t>(s.nv()), static_cast<std::uint64_t>(s.nu()), 3});
    h5.write(g + "/knots_u", s.knots_u());
    h5.write(g + "/knots_v", s.knots_v());
    h5.write_attribute(g, "degree_u", s.degree_u());
    h5.write_attribute(g, "degree_v", s.degree_v());
    h5.write_attribute(g, "residual_rms", fit.rms_residual);
    h5.write_attribute(g, "residual_max", fit.max_residual);
    h5.write_attribute(g, "area", surface_area(s));
    h5.write_attribute(g, "points", static_cast<std::int64_t>(fit.points));
  }
  if (result.root_fit) {
    const RootSurfaceFit& r = *result.root_fit;
    h5.write("/root/surface/radius_coefficients", r.coefficients());
    h5.write("/root/surface/knots_z", r.knots_z());
    h5.write_attribute("/root/surface", "z_min", r.z_min());
    h5.write_attribute("/root/surface", "z_max", r.z_max());
    h5.write_attribute("/root/surface", "residual_rms", r.rms_residual());
    h5.write_attribute("/root/surface", "residual_max", r.max_residual());
    h5.write_attribute("/root/surface", "meaning",
                       "r(theta, z) in the valve frame: periodic uniform cubic B-spline around "
                       "(rows), clamped cubic along z over [z_min, z_max] (columns)");
  }
  if (result.meshes) {
    const mesh::VolumeMesh& m = result.meshes->leaflets;
    h5.write("/mesh/leaflets/points", m.points);
    std::vector<std::int32_t> hexes;
    for (const auto& h : m.hexes) hexes.insert(hexes.end(), h.begin(), h.end());
    h5.write("/mesh/leaflets/hexahedra", hexes, {m.num_cells(), 8});
    std::vector<double> fibres;
    for (const auto& d : m.fibres) fibres.insert(fibres.end(), {d.x(), d.y(), d.z()});
    h5.write("/mesh/leaflets/fibres", fibres, {m.fibres.size(), 3});
    for (const auto& [name, set] : m.node_sets) h5.write("/mesh/leaflets/node_sets/" + name, set);
    for (const auto& [name, set] : m.cell_sets) h5.write("/mesh/leaflets/cell_sets/" + name, set);
    for (const auto& [name, set] : m.face_sets) {
      std::vector<std::int32_t> pairs;
      for (const mesh::FaceRef& r : set) pairs.insert(pairs.end(), {r.cell, r.face});
      h5.write("/mesh/leaflets/face_sets/" + name, pairs, {set.size(), 2});
    }
    const mesh::SurfaceMesh& l = result.meshes->lumen;
    h5.write("/mesh/lumen/points", l.points);
    std::vector<std::int32_t> tris;
    for (const auto& t : l.triangles) tris.insert(tris.end(), t.begin(), t.end());
    h5.write("/mesh/lumen/triangles", tris, {l.num_triangles(), 3});
    h5.write("/mesh/lumen/region", result.meshes->lumen_region);
  }
  h5.close();
}

}  // namespace

void write_geometry(const fs::path& folder, const PreprocessInput& input,
                    const PreprocessResult& result) {
  io::StagedFolder staged(folder / "geometry");
  const fs::path& staging = staged.staging();
  const fs::path& target = staged.target();
  {
    // The cleaned cloud, labelled like the input: root 0, leaflets 1..n.
    LabelledPointCloud cloud;
    std::size_t total = 0;
    for (const CleanedStructure& c : result.cleaned)
      total += static_cast<std::size_t>(c.points.cols());
    cloud.points.resize(3, static_cast<Eigen::Index>(total));
    Eigen::Index at = 0;
    for (std::size_t s = 0; s < result.cleaned.size(); ++s) {
      const auto& p = result.cleaned[s].points;
      cloud.points.middleCols(at, p.cols()) = p;
      at += p.cols();
      cloud.labels.insert(cloud.labels.end(), static_cast<std::size_t>(p.cols()),
                          static_cast<int>(s));
    }
    write_point_cloud(staging / "cleaned.ply", cloud,
                      "valvesim preprocess " + input.id + " (mm); labels: root 0, leaflets 1..");

    const ValveFrame& f = result.frame;
    YAML::Emitter out;
    out.SetDoublePrecision(10);
    out << YAML::Comment("Valve frame and landmarks of " + input.id + ", found by valvesim " +
                         kVersion + " (`valvesim preprocess`). Patient frame, mm.");
    YAML::Node root;
    root["id"] = input.id;
    root["valve_type"] = input.valve_type;
    root["unit"] = "mm";
    root["axis"] = vec(f.axis);
    root["x_axis"] = vec(f.x_axis);
    root["annulus"]["centre"] = vec(f.annulus_centre);
    root["annulus"]["normal"] = vec(f.annulus_normal);
    root["annulus"]["diameter"] = f.annulus_diameter;
    root["stj"]["found"] = f.stj_found;
    if (f.stj_found) {
      root["stj"]["centre"] = vec(f.stj_centre);
      root["stj"]["diameter"] = f.stj_diameter;
    }
    for (const NamedPoint& c : f.commissures) root["landmarks"][c.name] = vec(c.position);
    for (const NamedPoint& n : f.nadirs) root["landmarks"][n.name] = vec(n.position);
    for (const NamedPoint& n : f.fused_commissures) root["landmarks"][n.name] = vec(n.position);
    if (result.root_fit) {
      root["root_fit"]["residual_rms"] = result.root_fit->rms_residual();
      root["root_fit"]["residual_max"] = result.root_fit->max_residual();
      root["root_fit"]["z_range"] =
          std::vector<double>{result.root_fit->z_min(), result.root_fit->z_max()};
    }
    for (const LeafletSurfaceFit& fit : result.leaflet_fits) {
      YAML::Node n;
      n["leaflet"] = fit.leaflet;
      n["control_points"] =
          std::to_string(fit.surface.nu()) + " x " + std::to_string(fit.surface.nv());
      n["points"] = fit.points;
      n["residual_rms"] = fit.rms_residual;
      n["residual_max"] = fit.max_residual;
      n["area"] = surface_area(fit.surface);
      root["leaflet_fits"].push_back(n);
    }
    if (result.meshes) {
      for (const LeafletMeshInfo& m : result.meshes->leaflet_info) {
        YAML::Node n;
        n["leaflet"] = m.leaflet;
        n["thickness"] = m.thickness;
        n["hexahedra"] = m.quality.elements;
        n["nodes"] = m.nodes;
        n["min_scaled_jacobian"] = m.quality.min_scaled_jacobian;
        n["quad_angles_deg"] =
            std::vector<double>{m.quality.min_angle_deg, m.quality.max_angle_deg};
        n["max_aspect_ratio"] = m.quality.max_aspect_ratio;
        n["midsurface_area"] = m.midsurface_area;
        n["raphe"] = m.has_raphe;
        root["leaflet_meshes"].push_back(n);
      }
      const LumenMeshInfo& lu = result.meshes->lumen_info;
      root["lumen_mesh"]["triangles"] = lu.triangles;
      root["lumen_mesh"]["nodes"] = lu.nodes;
      root["lumen_mesh"]["watertight"] = lu.closed;
      root["lumen_mesh"]["volume"] = lu.volume;
      root["lumen_mesh"]["area"] = lu.area;
      root["lumen_mesh"]["min_angle_deg"] = lu.min_angle_deg;
      root["lumen_mesh"]["inlet_centre"] = vec(lu.inlet_centre);
      root["lumen_mesh"]["outlet_centre"] = vec(lu.outlet_centre);
      root["lumen_mesh"]["axis"] = vec(lu.axis);
    }
    for (const CleanedStructure& c : result.cleaned) {
      YAML::Node s;
      s["structure"] = c.structure;
      s["average_spacing"] = c.average_spacing;
      for (const CleaningStep& step : c.steps) {
        YAML::Node st;
        st["step"] = step.name;
        st["in"] = step.in;
        st["out"] = step.out;
        st["seconds"] = step.seconds;
        st.SetStyle(YAML::EmitterStyle::Flow);
        s["steps"].push_back(st);
      }
      root["cleaning"].push_back(s);
    }
    out << root;
    io::write_text_atomic(staging / "frame.yaml", std::string(out.c_str()) + "\n");

    std::vector<std::pair<std::string, Eigen::Vector3d>> points;
    for (const NamedPoint& c : f.commissures) points.emplace_back(c.name, c.position);
    for (const NamedPoint& n : f.nadirs) points.emplace_back(n.name, n.position);
    for (const NamedPoint& n : f.fused_commissures) points.emplace_back(n.name, n.position);
    points.emplace_back("annulus-centre", f.annulus_centre);
    if (f.stj_found) points.emplace_back("stj-centre", f.stj_centre);
    write_markups(staging / "landmarks.mrk.json", points);

    // The fitted leaflet patches for ParaView (patient frame), cell data "label".
    mesh::SurfaceMesh all;
    std::vector<double> label;
    all.source = "fitted leaflets";
    for (std::size_t k = 0; k < result.leaflet_fits.size(); ++k) {
      const mesh::SurfaceMesh m =
          triangulate(result.leaflet_fits[k].surface, 96, 48,
                      [&](const Eigen::Vector3d& x) { return f.from_frame(x); });
      const auto offset = static_cast<std::int32_t>(all.points.cols());
      all.points.conservativeResize(3, offset + m.points.cols());
      all.points.rightCols(m.points.cols()) = m.points;
      for (auto tri : m.triangles) {
        for (auto& v : tri) v += offset;
        all.triangles.push_back(tri);
        label.push_back(static_cast<double>(k + 1));
      }
    }
    if (result.root_fit) {
      mesh::write_surface_vtp((staging / "root.vtp").string(),
                              result.root_fit->triangulate(192, 80, [&](const Eigen::Vector3d& x) {
                                return f.from_frame(x);
                              }));
    }
    if (!all.triangles.empty()) {
      mesh::SurfaceFields fields;
      fields.cell_data["label"] =
          Eigen::Map<Eigen::MatrixXd>(label.data(), 1, static_cast<Eigen::Index>(label.size()));
      mesh::write_surface_vtp((staging / "leaflets.vtp").string(), all, fields);
    }
    std::vector<std::string> parts{"root.vtp", "leaflets.vtp"};
    if (result.meshes) {
      const ValveMeshes& m = *result.meshes;
      mesh::write_vtu_mesh((staging / "leaflets.vtu").string(), m.leaflets);
      mesh::write_gmsh_mesh((staging / "leaflets.msh").string(), m.leaflets);
      mesh::SurfaceFields region;
      region.cell_data["region"] = Eigen::Map<const Eigen::MatrixXd>(
          m.lumen_region.data(), 1, static_cast<Eigen::Index>(m.lumen_region.size()));
      mesh::write_surface_vtp((staging / "lumen.vtp").string(), m.lumen, region);
      write_valve_step(staging / "valve.step", f, result.leaflet_fits, *result.root_fit,
                       result.mesh_parameters);
      parts.insert(parts.end(), {"leaflets.vtu", "lumen.vtp"});
    }
    write_valve_h5(staging / "valve.h5", input, result);
    io::write_parts_pvd(staging / "valve.pvd", parts);
  }
  staged.commit();
  log::info("preprocess: wrote {}", target.string());
}

}  // namespace valvesim::preprocess
