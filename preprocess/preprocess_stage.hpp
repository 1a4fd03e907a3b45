#pragma once
// valvesim::preprocess — the preprocess stage (`valvesim preprocess PATIENT_DIR`): read the
// patient's clouds, check them, clean each structure, find the valve frame and landmarks,
// fit the leaflet and root B-spline surfaces, make the CAD and meshes with gmsh, and write
// PATIENT_DIR/geometry/ (docs/patient-folder.md, docs/preprocess.md).
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "preprocess/clean/point_cloud_cleaning.hpp"
#include "preprocess/fit/leaflet_fit.hpp"
#include "preprocess/fit/root_fit.hpp"
#include "preprocess/frame/valve_frame.hpp"
#include "preprocess/mesh/valve_mesh.hpp"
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
  MeshSettings mesh;                        ///< patient.yaml `mesh:` (mm)
  /// User landmarks (patient.yaml `landmarks:`; patient frame, mm) and their file.
  std::vector<NamedPoint> user_landmarks;
  std::string landmarks_source;
};

struct PreprocessResult {
  std::vector<CleanedStructure> cleaned;  ///< same order as the input structures
  ValveFrame frame;
  double frame_seconds = 0.0;                   ///< wall time of find_valve_frame
  std::vector<LeafletSurfaceFit> leaflet_fits;  ///< in the order of input.leaflets
  std::optional<RootSurfaceFit> root_fit;       ///< the lumen (valve frame)
  double fit_seconds = 0.0;                     ///< leaflet and root fits
  ValveMeshParameters mesh_parameters;          ///< as used for meshes and the STEP file
  std::optional<ValveMeshes> meshes;            ///< leaflet hexahedra and the lumen
  double mesh_seconds = 0.0;                    ///< gmsh meshing and extrusion
};

/// Reads the clouds of a patient file into structures, in mm. Errors name the file: label
/// values patient.yaml does not declare, a declared structure without points, coordinates
/// whose size says metres while mm is declared (or the reverse).
PreprocessInput load_patient_input(const PatientFile& patient);

/// Cleans every structure, finds the frame (user landmarks replace detected ones: see
/// apply_user_landmarks), fits the surfaces and (with make_meshes) makes the meshes. Errors
/// name input.source and the structure.
PreprocessResult run_preprocess(const PreprocessInput& input,
                                const CleaningParameters& cleaning = {}, bool make_meshes = true);

/// Replaces detected landmarks by the user's: a `commissure-...` point replaces the detected
/// commissure of the same name, else the nearest detected commissure; a `nadir-...` point
/// likewise among the nadirs. Each replacement is logged with the distance moved (a warning
/// above 3 mm). The annulus and STJ stay as measured from the root. Throws Error naming
/// `source` and the label for any other name, or for two user points on one landmark.
void apply_user_landmarks(ValveFrame& frame, const std::vector<NamedPoint>& user,
                          const std::string& source);

/// Writes geometry/ of the patient folder atomically as a whole: cleaned.ply, frame.yaml,
/// landmarks.mrk.json, leaflets.vtp and root.vtp (the fitted surfaces), valve.step,
/// leaflets.msh and leaflets.vtu (solid-shell meshes), lumen.vtp (closed lumen), valve.h5
/// (everything, docs/patient-folder.md) and valve.pvd (the ParaView collection).
void write_geometry(const std::filesystem::path& patient_folder, const PreprocessInput& input,
                    const PreprocessResult& result);

}  // namespace valvesim::preprocess
