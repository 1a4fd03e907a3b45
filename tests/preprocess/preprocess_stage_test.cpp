// The preprocess stage's input checks and its geometry/ output.
#include "preprocess/preprocess_stage.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <set>

#include "common/core/error.hpp"
#include "common/io/hdf5_file.hpp"
#include "common/mesh/checks.hpp"
#include "common/mesh/hex_geometry.hpp"
#include "common/mesh/readers.hpp"
#include "common/mesh/surface_mesh.hpp"
#include "preprocess/io/markups_file.hpp"
#include "preprocess/io/point_cloud_file.hpp"
#include "preprocess/synth/synth_spec.hpp"
#include "preprocess/synth/synthetic_patient.hpp"
#include "tests/preprocess/synthetic_input.hpp"

namespace valvesim::preprocess {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) { return testing::scratch_path("ps", name); }

fs::path synthetic(const std::string& name, const std::string& spec) {
  const fs::path folder = scratch(name);
  synth::write_synthetic_patient(folder, synth::parse_synth_spec(spec, "spec"), true);
  return folder;
}

TEST(PreprocessStage, WritesGeometry) {
  const fs::path folder = synthetic("tav", "type: tav\nseed: 2\n");
  const PatientFile patient = read_patient_file(folder);
  const PreprocessInput input = load_patient_input(patient);
  ASSERT_EQ(input.structures.size(), 4u);
  EXPECT_EQ(input.structures[3].structure, "leaflet-N");
  const PreprocessResult result = run_preprocess(input);
  write_geometry(folder, input, result);
  EXPECT_TRUE(fs::exists(folder / "geometry/frame.yaml"));
  EXPECT_TRUE(fs::exists(folder / "geometry/landmarks.mrk.json"));
  const LabelledPointCloud cleaned = read_point_cloud(folder / "geometry/cleaned.ply");
  std::size_t total = 0;
  for (const auto& c : result.cleaned) total += static_cast<std::size_t>(c.points.cols());
  EXPECT_EQ(cleaned.size(), total);
  std::ifstream frame(folder / "geometry/frame.yaml");
  const std::string text((std::istreambuf_iterator<char>(frame)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("commissure-"), std::string::npos);
  EXPECT_NE(text.find("outlier removal"), std::string::npos);
  EXPECT_NE(text.find("min_scaled_jacobian"), std::string::npos);

  // The solid-shell meshes read back with the readers the solid solver uses.
  ASSERT_TRUE(result.meshes.has_value());
  const mesh::VolumeMesh& hexes = result.meshes->leaflets;
  const mesh::VolumeMesh msh = mesh::read_gmsh((folder / "geometry/leaflets.msh").string());
  EXPECT_EQ(msh.num_cells(), hexes.num_cells());
  EXPECT_EQ(msh.cell_sets.at("leaflet-N"), hexes.cell_sets.at("leaflet-N"));
  EXPECT_EQ(msh.node_sets.at("attachment-R"), hexes.node_sets.at("attachment-R"));
  EXPECT_EQ(msh.face_sets.at("attachment").size(), hexes.face_sets.at("attachment").size());
  const mesh::VolumeMesh vtu = mesh::read_vtu_mesh((folder / "geometry/leaflets.vtu").string());
  EXPECT_EQ(vtu.fibres.size(), hexes.num_cells());
  EXPECT_EQ(vtu.node_sets.at("free-edge"), hexes.node_sets.at("free-edge"));
  EXPECT_EQ(vtu.node_sets.at("commissures-L").size(), 4u);  // two corners, both faces
  EXPECT_GT(mesh::min_scaled_jacobian(vtu), 0.1);
  // Each leaflet's fibres lie in its mid-surface and run from commissure to commissure.
  for (std::size_t c = 0; c < hexes.num_cells(); ++c) {
    const Eigen::Vector3d n = mesh::hex_midsurface_normal(mesh::cell_coordinates(hexes, c));
    EXPECT_LT(std::abs(hexes.fibres[c].dot(n)), 1e-9);
  }
  // Thickness: the two faces of every hexahedron are the leaflet's thickness apart (synth
  // writes the true thicknesses into patient.yaml's mesh section).
  ASSERT_EQ(patient.mesh.thickness.size(), 3u);
  const auto x = mesh::cell_coordinates(hexes, 0);
  EXPECT_NEAR((x.col(4) - x.col(0)).norm(), patient.mesh.thickness[0], 1e-9);

  // The lumen: closed, outward, with the inlet and outlet extensions and caps.
  const mesh::SurfaceMesh lumen = mesh::read_surface((folder / "geometry/lumen.vtp").string());
  EXPECT_TRUE(mesh::is_closed(lumen));
  EXPECT_GT(mesh::enclosed_volume(lumen), 0.0);
  std::set<double> regions(result.meshes->lumen_region.begin(), result.meshes->lumen_region.end());
  EXPECT_EQ(regions, (std::set<double>{0, 1, 2, 3, 4}));

  // STEP and HDF5.
  std::ifstream step(folder / "geometry/valve.step");
  std::string first;
  std::getline(step, first);
  EXPECT_EQ(first, "ISO-10303-21;");
  const io::Hdf5File h5 = io::Hdf5File::open_read(folder / "geometry/valve.h5");
  for (const char* d : {"/frame/axis", "/leaflets/R/surface/control_points",
                        "/root/surface/knots_z", "/mesh/leaflets/hexahedra",
                        "/mesh/leaflets/node_sets/attachment-N", "/mesh/lumen/triangles"}) {
    EXPECT_TRUE(h5.exists(d)) << d;
  }
  std::vector<std::uint64_t> dims;
  h5.read("/leaflets/R/surface/control_points", &dims);
  EXPECT_EQ(dims, (std::vector<std::uint64_t>{6, 10, 3}));
  EXPECT_EQ(h5.read_points("/mesh/lumen/points").cols(), lumen.points.cols());
  EXPECT_TRUE(fs::exists(folder / "geometry/valve.pvd"));
}

// Coordinates in metres while patient.yaml says mm: the error says so and how to fix it.
TEST(PreprocessStage, MetresDeclaredAsMillimetresIsAnError) {
  const fs::path folder = synthetic("metres", "type: tav\ncloud: {format: csv}\n");
  const fs::path csv = folder / "pointcloud/points.csv";
  LabelledPointCloud cloud = read_point_cloud(csv);
  cloud.points *= 1e-3;
  write_point_cloud(csv, cloud);
  try {
    load_patient_input(read_patient_file(folder));
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("metres"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("patient.unit: m"), std::string::npos);
  }
  // Declared as metres, the same file is read (and scaled to mm).
  std::ifstream in(folder / "patient.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  text.replace(text.find("unit: mm"), 8, "unit: m");
  std::ofstream(folder / "patient.yaml") << text;
  const PreprocessInput input = load_patient_input(read_patient_file(folder));
  EXPECT_GT(input.structures[0].points.cwiseAbs().maxCoeff(), 5.0);
}

TEST(PreprocessStage, UndeclaredLabelsAndMissingStructuresAreErrors) {
  const fs::path folder = synthetic("labels", "type: bhv\ncloud: {format: csv}\n");
  const fs::path csv = folder / "pointcloud/points.csv";
  LabelledPointCloud cloud = read_point_cloud(csv);
  cloud.labels[0] = 7;
  write_point_cloud(csv, cloud);
  try {
    load_patient_input(read_patient_file(folder));
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("does not declare: 7"), std::string::npos);
  }
  for (int& l : cloud.labels) l = l == 7 || l == 3 ? 0 : l;  // no leaflet-N points left
  write_point_cloud(csv, cloud);
  try {
    load_patient_input(read_patient_file(folder));
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("leaflet-N"), std::string::npos);
  }
}

// User landmarks (3D Slicer markups, RAS or LPS) replace detected commissures and nadirs:
// by name, else the nearest; other names and duplicates are errors naming the file.
TEST(PreprocessStage, UserLandmarksReplaceDetectedOnes) {
  const fs::path file = scratch("user.mrk.json");
  std::ofstream(file) << R"({"markups": [
    {"type": "Fiducial", "coordinateSystem": "RAS", "coordinateUnits": "mm",
     "controlPoints": [{"label": "commissure-A-B", "position": [-1.0, -2.0, 3.0]}]},
    {"type": "Fiducial", "controlPoints": [{"label": "nadir-X", "position": [9.5, 0.0, 0.0]}]}]})";
  const auto points = read_markups(file);
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[0].second, Eigen::Vector3d(1.0, 2.0, 3.0));  // RAS -> LPS
  ValveFrame frame;
  frame.commissures = {{"commissure-A-B", Eigen::Vector3d(0.0, 0.0, 0.0)},
                       {"commissure-B-A", Eigen::Vector3d(5.0, 0.0, 0.0)}};
  frame.nadirs = {{"nadir-A", Eigen::Vector3d(0.0, 0.0, -5.0)},
                  {"nadir-B", Eigen::Vector3d(10.0, 0.0, 0.0)}};
  std::vector<NamedPoint> user;
  for (const auto& [label, x] : points) user.push_back({label, x});
  apply_user_landmarks(frame, user, file.string());
  EXPECT_EQ(frame.commissures[0].position, Eigen::Vector3d(1.0, 2.0, 3.0));  // by name
  EXPECT_EQ(frame.commissures[1].position, Eigen::Vector3d(5.0, 0.0, 0.0));
  EXPECT_EQ(frame.nadirs[1].position, Eigen::Vector3d(9.5, 0.0, 0.0));  // the nearest
  EXPECT_EQ(frame.nadirs[0].position, Eigen::Vector3d(0.0, 0.0, -5.0));
  try {
    apply_user_landmarks(frame, {{"annulus-centre", Eigen::Vector3d::Zero()}}, file.string());
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("user.mrk.json"), std::string::npos);
  }
  EXPECT_THROW(
      apply_user_landmarks(
          frame, {{"nadir-1", Eigen::Vector3d(10, 0, 0)}, {"nadir-2", Eigen::Vector3d(10, 0, 0.1)}},
          file.string()),
      Error);
  // Bad files: not JSON (the line is named), no markups, a point without position.
  std::ofstream(file) << "{\n  \"markups\": [\n  oops\n]}";
  try {
    read_markups(file);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.where().line, 3);
  }
  std::ofstream(file) << R"({"markups": []})";
  EXPECT_THROW(read_markups(file), Error);
  std::ofstream(file) << R"({"markups": [{"controlPoints": [{"label": "nadir-A"}]}]})";
  EXPECT_THROW(read_markups(file), Error);
}

}  // namespace
}  // namespace valvesim::preprocess
