// The preprocess stage's input checks and its geometry/ output.
#include "preprocess/preprocess_stage.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>

#include "common/core/error.hpp"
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

}  // namespace
}  // namespace valvesim::preprocess
