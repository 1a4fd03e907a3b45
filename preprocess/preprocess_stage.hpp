#pragma once
// valvesim::preprocess — the preprocess stage (`valvesim preprocess PATIENT_DIR`), so far:
// read the patient's clouds, check them, clean each structure, find the valve frame and
// landmarks, and write PATIENT_DIR/geometry/ (docs/patient-folder.md). The leaflet and root
// fits and meshes come next (issue 6).
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "preprocess/clean/point_cloud_cleaning.hpp"
#include "preprocess/fit/leaflet_fit.hpp"
#include "preprocess/fit/root_fit.hpp"
#include "preprocess/frame/valve_frame.hpp"
#include "preprocess/patient_file.hpp"

namespace valvesim::preprocess {

struct StructurePoints {
  std::string structure;    ///< "root" or "leaflet-<name>"
  Eigen::Matrix3Xd points;  ///< mm
};

struct PreprocessInput {
  std::string source;  ///< the patient file, for messages ("" when built in memory)
  std::string id;
  std::string valve_type;
  std::vector<std::string> leaflets;
  std::vector<StructurePoints> structures;  ///< root first, then the leaflets in order
};

struct PreprocessResult {
  std::vector<CleanedStructure> cleaned;  ///< same order as the input structures
  ValveFrame frame;
  double frame_seconds = 0.0;                   ///< wall time of find_valve_frame
  std::vector<LeafletSurfaceFit> leaflet_fits;  ///< in the order of input.leaflets
  std::optional<RootSurfaceFit> root_fit;       ///< the lumen (valve frame)
  double fit_seconds = 0.0;                     ///< leaflet and root fits
};

/// Reads the clouds of a patient file into structures, in mm. Errors name the file: label
/// values patient.yaml does not declare, a declared structure without points, coordinates
/// whose size says metres while mm is declared (or the reverse).
PreprocessInput load_patient_input(const PatientFile& patient);

/// Cleans every structure and finds the frame. Errors name input.source and the structure.
PreprocessResult run_preprocess(const PreprocessInput& input,
                                const CleaningParameters& cleaning = {});

/// Writes geometry/ of the patient folder (cleaned.ply, landmarks.mrk.json, frame.yaml),
/// atomically as a whole.
void write_geometry(const std::filesystem::path& patient_folder, const PreprocessInput& input,
                    const PreprocessResult& result);

}  // namespace valvesim::preprocess
