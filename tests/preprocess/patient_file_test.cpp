// patient.yaml and the synthetic-patient folder: what synth writes, preprocess reads.
#include "preprocess/patient_file.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>

#include "common/core/error.hpp"
#include "common/mesh/surface_mesh.hpp"
#include "preprocess/io/point_cloud_file.hpp"
#include "preprocess/synth/synth_spec.hpp"
#include "preprocess/synth/synthetic_patient.hpp"
#include "tests/preprocess/synthetic_input.hpp"

namespace valvesim::preprocess {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) { return testing::scratch_path("pf", name); }

TEST(SyntheticPatient, FolderIsCompleteAndReadable) {
  const fs::path folder = scratch("bav");
  const synth::SynthSpec spec =
      synth::parse_synth_spec("type: bav\nseed: 4\ncloud: {format: csv}\n", "spec.yaml");
  const auto summary = synth::write_synthetic_patient(folder, spec, false);
  EXPECT_FALSE(fs::exists(fs::path(folder.string() + ".tmp-" + std::to_string(::getpid()))));
  const PatientFile patient = read_patient_file(folder);
  EXPECT_EQ(patient.id, "synthetic-bav-4");
  EXPECT_EQ(patient.valve_type, "bav");
  EXPECT_EQ(patient.unit, "mm");
  ASSERT_EQ(patient.leaflets.size(), 2u);
  ASSERT_EQ(patient.clouds.size(), 1u);
  const LabelledPointCloud cloud = read_point_cloud(patient.clouds[0].file);
  EXPECT_EQ(cloud.size(), summary.points);
  ASSERT_EQ(patient.clouds[0].labels.size(), 3u);
  EXPECT_EQ(patient.clouds[0].labels[2].second, "leaflet-RL");
  for (const char* f : {"truth/truth.yaml", "truth/landmarks.mrk.json", "truth/synth.yaml",
                        "truth/cloud.vtu", "view.pvd"}) {
    EXPECT_TRUE(fs::exists(folder / f)) << f;
  }
  const mesh::SurfaceMesh root = mesh::read_surface((folder / "truth/root.vtp").string());
  const mesh::SurfaceMesh leaflets = mesh::read_surface((folder / "truth/leaflets.vtp").string());
  EXPECT_GT(root.num_triangles(), 10000u);
  EXPECT_NEAR(mesh::surface_area(leaflets) / (summary.leaflets[0].area + summary.leaflets[1].area),
              1.0, 2e-3);
  // An existing folder is not replaced without being asked to.
  EXPECT_THROW(synth::write_synthetic_patient(folder, spec, false), Error);
  EXPECT_NO_THROW(synth::write_synthetic_patient(folder, spec, true));
}

// A folder given with a trailing slash is the folder itself.
TEST(SyntheticPatient, TrailingSlashNamesTheFolder) {
  const fs::path folder = scratch("slash");
  const synth::SynthSpec spec = synth::parse_synth_spec("type: tav\n", "spec.yaml");
  synth::write_synthetic_patient(folder.string() + "/", spec, true);
  EXPECT_TRUE(fs::exists(folder / "patient.yaml"));
  synth::write_synthetic_patient(folder.string() + "/", spec, true);  // replaced in place
  EXPECT_TRUE(fs::exists(folder / "truth/truth.yaml"));
  EXPECT_FALSE(fs::exists(folder.string() + ".tmp-" + std::to_string(::getpid())));
}

// Combinations the schema cannot check are reported at the key's line.
TEST(SynthSpec, AnatomyErrorsNameTheLine) {
  try {
    synth::parse_synth_spec("type: tav\nleaflets:\n  cusp_angles: [120 deg, 120 deg, 100 deg]\n",
                            "spec.yaml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.where().file, "spec.yaml");
    EXPECT_EQ(e.where().line, 3);
    EXPECT_NE(std::string(e.what()).find("360"), std::string::npos);
  }
  try {
    synth::parse_synth_spec("type: bav\ncloud:\n  missing_patches: 4\n", "spec.yaml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.where().line, 3);
    EXPECT_NE(std::string(e.what()).find("give at most 3"), std::string::npos);
  }
  // A bare number is metres: 25 (m) for the annulus is out of range, with the fix in mm.
  EXPECT_THROW(synth::parse_synth_spec("root: {annulus_diameter: 25}\n", "spec.yaml"), Error);
}

TEST(SynthSpec, OverridesAndErrors) {
  const synth::SynthSpec spec =
      synth::parse_synth_spec("type: tav\nroot: {annulus_diameter: 23 mm}\n", "spec.yaml",
                              {{"type", "bhv"}, {"seed", "9"}});
  EXPECT_EQ(spec.anatomy.type, synth::ValveType::bhv);
  EXPECT_EQ(spec.cloud.seed, 9u);
  EXPECT_EQ(spec.id, "synthetic-bhv-9");
  EXPECT_NEAR(spec.anatomy.root.annulus_radius, 11.5, 1e-12);
  try {
    synth::parse_synth_spec("root:\n  anulus_diameter: 23 mm\n", "spec.yaml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("annulus_diameter"), std::string::npos);
    EXPECT_EQ(e.where().line, 2);
  }
  EXPECT_THROW(synth::parse_synth_spec("leaflets: {bav: {commissural_angle: 100 deg}}\n", "s"),
               Error);
}

TEST(PatientFile, LeafletCountMustMatchTheValveType) {
  const fs::path folder = scratch("count");
  fs::create_directories(folder);
  std::ofstream(folder / "c.csv") << "1,2,3,0\n";
  std::ofstream(folder / "patient.yaml")
      << "patient: {id: p, valve_type: bav, leaflets: [A, B, C]}\n"
         "pointcloud:\n  - {file: c.csv, structure: root}\n";
  try {
    read_patient_file(folder);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("2 leaflets"), std::string::npos);
  }
  std::ofstream(folder / "patient.yaml")
      << "patient: {id: p, valve_type: bav, leaflets: [A, B]}\n"
         "pointcloud:\n  - {file: c.csv, structure: leaflet-C}\n";
  EXPECT_THROW(read_patient_file(folder), Error);
  std::ofstream(folder / "patient.yaml")
      << "patient: {id: p, valve_type: bav, leaflets: [A, B]}\n"
         "pointcloud:\n  - {file: missing.csv, structure: root}\n";
  EXPECT_THROW(read_patient_file(folder), Error);
  // User landmarks: the file must exist.
  std::ofstream(folder / "patient.yaml")
      << "patient: {id: p, valve_type: bav, leaflets: [A, B]}\n"
         "pointcloud:\n  - {file: c.csv, structure: root}\nlandmarks: l.mrk.json\n";
  try {
    read_patient_file(folder);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("l.mrk.json"), std::string::npos);
    EXPECT_EQ(e.where().line, 4);
  }
  std::ofstream(folder / "l.mrk.json") << "{}";
  EXPECT_EQ(read_patient_file(folder).landmarks.value(), folder / "l.mrk.json");
}

// The mesh section: lengths with units, defaults by valve type (reference/valve-data.md 1),
// per-leaflet thicknesses, and errors naming the key.
TEST(PatientFile, MeshSection) {
  const fs::path folder = scratch("mesh");
  fs::create_directories(folder);
  std::ofstream(folder / "c.csv") << "1,2,3,0\n";
  const std::string head =
      "patient: {id: p, valve_type: bav, leaflets: [A, B]}\n"
      "pointcloud:\n  - {file: c.csv, structure: root}\n";
  std::ofstream(folder / "patient.yaml") << head;
  PatientFile p = read_patient_file(folder);
  ASSERT_EQ(p.mesh.thickness.size(), 2u);
  EXPECT_DOUBLE_EQ(p.mesh.thickness[0], 0.41);  // native, valve-data.md 1
  EXPECT_DOUBLE_EQ(p.mesh.leaflet_element_size, 0.8);
  std::ofstream(folder / "patient.yaml")
      << head
      << "mesh: {leaflet_thicknesses: [0.4 mm, 0.6 mm], leaflet_element_size: 0.5 mm, "
         "root_element_size: 1.5 mm, inlet_extension: 1 cm, outlet_extension: 0 mm}\n";
  p = read_patient_file(folder);
  EXPECT_NEAR(p.mesh.thickness[1], 0.6, 1e-12);
  EXPECT_NEAR(p.mesh.leaflet_element_size, 0.5, 1e-12);
  EXPECT_NEAR(p.mesh.root_element_size, 1.5, 1e-12);
  EXPECT_NEAR(p.mesh.inlet_extension, 10.0, 1e-12);
  EXPECT_NEAR(p.mesh.outlet_extension, 0.0, 1e-12);
  auto error_of = [&](const std::string& mesh) {
    std::ofstream(folder / "patient.yaml") << head << mesh;
    try {
      read_patient_file(folder);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  // A bare number is metres: 0.4 m is out of range, and the message names the key.
  EXPECT_NE(error_of("mesh: {leaflet_thickness: 0.4}\n").find("leaflet_thickness"),
            std::string::npos);
  EXPECT_NE(error_of("mesh: {leaflet_thicknesses: [0.4 mm]}\n").find("1 values for 2 leaflets"),
            std::string::npos);
  EXPECT_NE(error_of("mesh: {leaflet_thickness: 0.4 mm, leaflet_thicknesses: [0.4 mm, 0.4 mm]}\n")
                .find("keep one"),
            std::string::npos);
  EXPECT_NE(error_of("mesh: {leaflet_size: 0.4 mm}\n").find("leaflet_size"), std::string::npos);
}

}  // namespace
}  // namespace valvesim::preprocess
