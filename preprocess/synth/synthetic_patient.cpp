#include "preprocess/synth/synthetic_patient.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <numbers>

#include "common/core/error.hpp"
#include "common/core/log.hpp"
#include "common/io/atomic_file.hpp"
#include "common/io/pvd_writer.hpp"
#include "common/io/unstructured_grid.hpp"
#include "common/io/vtu_writer.hpp"
#include "common/mesh/surface_mesh.hpp"
#include "preprocess/io/markups_file.hpp"
#include "preprocess/io/point_cloud_file.hpp"
#include "valvesim/version.hpp"

namespace valvesim::synth {

namespace {

namespace fs = std::filesystem;

YAML::Node vec(const Eigen::Vector3d& x) { return preprocess::yaml_vector(x); }

mesh::SurfaceMesh posed(const mesh::SurfaceMesh& surface, const Pose& pose) {
  mesh::SurfaceMesh out = surface;
  for (Eigen::Index i = 0; i < out.points.cols(); ++i) {
    out.points.col(i) = pose.apply(surface.points.col(i));
  }
  return out;
}

void write_truth_yaml(const fs::path& path, const SynthSpec& spec, const ValveAnatomy& anatomy,
                      const SyntheticCloud& cloud, const std::vector<LeafletTruth>& leaflets) {
  YAML::Emitter out;
  out.SetDoublePrecision(10);
  out << YAML::Comment("Ground truth of synthetic patient " + spec.id + ", written by valvesim " +
                       kVersion +
                       ".\nLengths in mm. Patient frame: x = rotation * x_valve + "
                       "translation, where the valve frame has\nthe annulus centre at the origin "
                       "and the flow axis (ventricle -> aorta) along z.");
  YAML::Node root;
  root["id"] = spec.id;
  root["valve_type"] = valve_type_name(anatomy.parameters().type);
  root["unit"] = "mm";
  YAML::Node rotation(YAML::NodeType::Sequence);
  for (int i = 0; i < 3; ++i) {
    rotation.push_back(vec(cloud.pose.rotation.row(i).transpose()));
  }
  root["pose"]["rotation"] = rotation;
  root["pose"]["translation"] = vec(cloud.pose.translation);
  root["axis"] = vec(cloud.pose.rotation.col(2));
  root["annulus_centre"] = vec(cloud.pose.apply(Eigen::Vector3d::Zero()));
  root["annulus_diameter"] = 2.0 * anatomy.annulus_radius();
  root["stj_diameter"] = 2.0 * anatomy.stj_radius();
  root["commissure_height"] = anatomy.commissure_height();
  root["coaptation_height"] = anatomy.coaptation_height();
  for (const LeafletTruth& l : leaflets) {
    YAML::Node n;
    n["name"] = l.name;
    n["label"] = l.label;
    n["area"] = l.area;
    n["free_edge_length"] = l.free_edge_length;
    n["thickness"] = l.thickness;
    n["span_deg"] = l.span_deg;
    root["leaflets"].push_back(n);
  }
  for (const Landmark& l : anatomy.landmarks()) {
    root["landmarks"][l.name] = vec(cloud.pose.apply(l.position));
  }
  root["cloud"]["points"] = cloud.size();
  root["cloud"]["outliers"] = cloud.outliers.size();
  root["cloud"]["removed_by_missing_patches"] = cloud.removed_by_patches;
  for (const Eigen::Vector3d& c : cloud.patch_centres) {
    root["cloud"]["missing_patch_centres"].push_back(vec(c));
  }
  root["cloud"]["missing_patch_radius"] = spec.cloud.missing_patch_radius;
  YAML::Node outliers(YAML::NodeType::Sequence);
  for (std::int64_t i : cloud.outliers) outliers.push_back(i);
  outliers.SetStyle(YAML::EmitterStyle::Flow);
  root["outliers"] = outliers;
  out << root;
  io::write_text_atomic(path, std::string(out.c_str()) + "\n");
}

void write_landmarks_json(const fs::path& path, const ValveAnatomy& anatomy, const Pose& pose) {
  std::vector<std::pair<std::string, Eigen::Vector3d>> points;
  for (const Landmark& l : anatomy.landmarks()) points.emplace_back(l.name, pose.apply(l.position));
  preprocess::write_markups(path, points);
}

void write_patient_yaml(const fs::path& path, const SynthSpec& spec, const ValveAnatomy& anatomy,
                        const SyntheticCloud& cloud, const std::string& cloud_file) {
  YAML::Emitter out;
  out << YAML::Comment("Synthetic patient written by valvesim " + std::string(kVersion) +
                       " (`valvesim synth`, seed " + std::to_string(spec.cloud.seed) +
                       "); its ground truth is in truth/.");
  YAML::Node root;
  root["patient"]["id"] = spec.id;
  root["patient"]["valve_type"] = valve_type_name(anatomy.parameters().type);
  root["patient"]["unit"] = "mm";
  YAML::Node names(YAML::NodeType::Sequence);
  for (int k = 0; k < anatomy.num_leaflets(); ++k) names.push_back(anatomy.leaflet_name(k));
  names.SetStyle(YAML::EmitterStyle::Flow);
  root["patient"]["leaflets"] = names;
  YAML::Node entry;
  entry["file"] = cloud_file;
  for (std::size_t i = 0; i < cloud.label_names.size(); ++i) {
    YAML::Node label;
    label["value"] = static_cast<int>(i);
    label["structure"] = cloud.label_names[i];
    label.SetStyle(YAML::EmitterStyle::Flow);
    entry["labels"].push_back(label);
  }
  root["pointcloud"].push_back(entry);
  // The leaflets' true thicknesses (imaging cannot resolve 0.4 mm; a user gives them).
  YAML::Node thickness(YAML::NodeType::Sequence);
  for (int k = 0; k < anatomy.num_leaflets(); ++k) {
    thickness.push_back(fmt::format("{:g} mm", anatomy.leaflet_thickness(k)));
  }
  thickness.SetStyle(YAML::EmitterStyle::Flow);
  root["mesh"]["leaflet_thicknesses"] = thickness;
  out << root;
  io::write_text_atomic(path, std::string(out.c_str()) + "\n");
}

void write_cloud_vtu(const fs::path& path, const SyntheticCloud& cloud) {
  io::UnstructuredGrid grid;
  grid.points = cloud.points;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    grid.add_cell(io::vtk_cell::kVertex, {static_cast<std::int64_t>(i)});
  }
  std::vector<double> label(cloud.size()), outlier(cloud.size(), 0.0);
  for (std::size_t i = 0; i < cloud.size(); ++i) label[i] = cloud.labels[i];
  for (std::int64_t i : cloud.outliers) outlier[static_cast<std::size_t>(i)] = 1.0;
  grid.add_point_data("label", 1, std::move(label));
  grid.add_point_data("outlier", 1, std::move(outlier));
  io::write_vtu(path, grid);
}

}  // namespace

std::vector<LeafletTruth> measure_leaflets(const ValveAnatomy& anatomy) {
  std::vector<LeafletTruth> out;
  for (int k = 0; k < anatomy.num_leaflets(); ++k) {
    LeafletTruth t;
    t.name = anatomy.leaflet_name(k);
    t.label = k + 1;
    t.area = mesh::surface_area(anatomy.leaflet_mesh(k, 400, 200).surface);
    t.free_edge_length = anatomy.free_edge_length(k);
    t.thickness = anatomy.leaflet_thickness(k);
    t.span_deg = (anatomy.leaflet_theta2(k) - anatomy.leaflet_theta1(k)) * 180.0 / std::numbers::pi;
    out.push_back(t);
  }
  return out;
}

SyntheticPatientSummary write_synthetic_patient(const fs::path& folder, const SynthSpec& spec,
                                                bool replace) {
  if (fs::exists(folder.lexically_normal()) && !replace) {
    throw Error("the patient folder already exists", file_context(folder),
                "choose a new folder, or pass --force to replace it");
  }
  const ValveAnatomy anatomy(spec.anatomy);
  log::info(
      "synth: {} valve, {} leaflets ({}), annulus {:.2f} mm, commissures at {:.2f} mm",
      valve_type_name(spec.anatomy.type), anatomy.num_leaflets(),
      [&] {
        std::string names;
        for (int k = 0; k < anatomy.num_leaflets(); ++k) {
          names += (k ? ", " : "") + anatomy.leaflet_name(k);
        }
        return names;
      }(),
      2 * anatomy.annulus_radius(), anatomy.commissure_height());
  const SyntheticCloud cloud = make_synthetic_cloud(anatomy, spec.cloud);
  log::info(
      "synth: {} points ({} outliers, {} removed by {} missing patch(es)), noise sigma "
      "{} mm, spacing {} mm",
      cloud.size(), cloud.outliers.size(), cloud.removed_by_patches, cloud.patch_centres.size(),
      spec.cloud.noise_sigma, spec.cloud.spacing);
  const std::vector<LeafletTruth> leaflets = measure_leaflets(anatomy);

  io::StagedFolder staged(folder);
  const fs::path& staging = staged.staging();
  std::error_code ec;  // the writers below create their folders and report failures
  fs::create_directories(staging / "pointcloud", ec);
  fs::create_directories(staging / "truth", ec);
  {
    const std::string cloud_file = "pointcloud/points." + spec.cloud_format;
    preprocess::LabelledPointCloud labelled{cloud.points, cloud.labels};
    write_point_cloud(staging / cloud_file, labelled,
                      "valvesim synth " + spec.id + " (mm); labels in patient.yaml");
    write_patient_yaml(staging / "patient.yaml", spec, anatomy, cloud, cloud_file);
    write_truth_yaml(staging / "truth" / "truth.yaml", spec, anatomy, cloud, leaflets);
    write_landmarks_json(staging / "truth" / "landmarks.mrk.json", anatomy, cloud.pose);
    io::write_text_atomic(staging / "truth" / "synth.yaml", spec.resolved_yaml);

    const RootMesh root = anatomy.root_mesh(192, 80);
    mesh::SurfaceFields root_fields;
    root_fields.point_data["theta"] = root.theta_z.row(0);
    root_fields.point_data["z_valve"] = root.theta_z.row(1);
    mesh::write_surface_vtp((staging / "truth" / "root.vtp").string(),
                            posed(root.surface, cloud.pose), root_fields);

    mesh::SurfaceMesh all;
    std::vector<double> label, thickness;
    Eigen::Matrix2Xd uv(2, 0);
    all.source = "synthetic leaflets";
    for (int k = 0; k < anatomy.num_leaflets(); ++k) {
      const LeafletMesh m = anatomy.leaflet_mesh(k, 96, 48);
      const auto offset = static_cast<std::int32_t>(all.points.cols());
      all.points.conservativeResize(3, offset + m.surface.points.cols());
      all.points.rightCols(m.surface.points.cols()) = m.surface.points;
      uv.conservativeResize(2, offset + m.uv.cols());
      uv.rightCols(m.uv.cols()) = m.uv;
      for (Eigen::Index i = 0; i < m.uv.cols(); ++i) {
        thickness.push_back(anatomy.thickness_at(k, m.uv(0, i), m.uv(1, i)));
      }
      for (auto tri : m.surface.triangles) {
        for (auto& v : tri) v += offset;
        all.triangles.push_back(tri);
        label.push_back(k + 1);
      }
    }
    mesh::SurfaceFields fields;
    fields.cell_data["label"] =
        Eigen::Map<Eigen::MatrixXd>(label.data(), 1, static_cast<Eigen::Index>(label.size()));
    fields.point_data["thickness"] = Eigen::Map<Eigen::MatrixXd>(
        thickness.data(), 1, static_cast<Eigen::Index>(thickness.size()));
    fields.point_data["u"] = uv.row(0);
    fields.point_data["v"] = uv.row(1);
    mesh::write_surface_vtp((staging / "truth" / "leaflets.vtp").string(), posed(all, cloud.pose),
                            fields);
    write_cloud_vtu(staging / "truth" / "cloud.vtu", cloud);
    io::write_parts_pvd(staging / "view.pvd",
                        {"truth/root.vtp", "truth/leaflets.vtp", "truth/cloud.vtu"});
  }
  staged.commit();

  SyntheticPatientSummary summary;
  summary.folder = folder;
  summary.points = cloud.size();
  summary.outliers = cloud.outliers.size();
  summary.removed_by_patches = cloud.removed_by_patches;
  summary.leaflets = leaflets;
  summary.annulus_diameter = 2 * anatomy.annulus_radius();
  for (const LeafletTruth& l : leaflets) {
    log::info(
        "synth: leaflet {} (label {}): area {:.1f} mm^2, free edge {:.2f} mm, span {:.1f} deg",
        l.name, l.label, l.area, l.free_edge_length, l.span_deg);
  }
  log::info("synth: wrote {}", folder.string());
  return summary;
}

}  // namespace valvesim::synth
