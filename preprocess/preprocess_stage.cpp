#include "preprocess/preprocess_stage.hpp"

#include <yaml-cpp/yaml.h>

#include <fmt/format.h>

#include <chrono>
#include <map>
#include <set>

#include "common/core/error.hpp"
#include "common/core/log.hpp"
#include "common/io/atomic_file.hpp"
#include "common/mesh/surface_mesh.hpp"
#include "preprocess/io/markups_file.hpp"
#include "preprocess/io/point_cloud_file.hpp"
#include "valvesim/version.hpp"

namespace valvesim::preprocess {

namespace {

namespace fs = std::filesystem;

YAML::Node vec(const Eigen::Vector3d& x) { return yaml_vector(x); }

PreprocessResult run_preprocess_steps(const PreprocessInput& input,
                                      const CleaningParameters& cleaning);

}  // namespace

PreprocessInput load_patient_input(const PatientFile& patient) {
  PreprocessInput input;
  input.source = (patient.folder / "patient.yaml").string();
  input.id = patient.id;
  input.valve_type = patient.valve_type;
  input.leaflets = patient.leaflets;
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

PreprocessResult run_preprocess(const PreprocessInput& input, const CleaningParameters& cleaning) {
  try {
    return run_preprocess_steps(input, cleaning);
  } catch (const Error& e) {
    if (input.source.empty() || !e.where().file.empty()) throw;
    // Name the patient file: the structure (field) comes from its labels.
    throw Error(e.problem(), file_context(input.source, e.where().field, e.where().value), e.fix());
  }
}

namespace {

PreprocessResult run_preprocess_steps(const PreprocessInput& input,
                                      const CleaningParameters& cleaning) {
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
  return result;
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
  }
  staged.commit();
  log::info("preprocess: wrote {}", target.string());
}

}  // namespace valvesim::preprocess
