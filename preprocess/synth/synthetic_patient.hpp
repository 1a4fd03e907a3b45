#pragma once
// valvesim::synth — writes a synthetic patient folder (docs/patient-folder.md):
//
//   FOLDER/patient.yaml              what preprocess reads (id, valve type, unit mm, clouds)
//   FOLDER/pointcloud/points.ply     the labelled imaging-like cloud (or points.csv)
//   FOLDER/truth/truth.yaml          pose, measures (annulus and STJ diameters, leaflet
//                                    areas, free-edge lengths), landmarks, outlier indexes
//   FOLDER/truth/landmarks.mrk.json  the landmarks as 3D Slicer markups (patient frame, mm)
//   FOLDER/truth/root.vtp            true root lumen (patient frame)
//   FOLDER/truth/leaflets.vtp        true leaflet mid-surfaces, cell data "label"
//   FOLDER/truth/cloud.vtu           the cloud for ParaView (label, outlier)
//   FOLDER/truth/synth.yaml          the resolved specification
//   FOLDER/view.pvd                  opens truth and cloud together in ParaView
//
// Everything is written into FOLDER.tmp-<pid> and renamed onto FOLDER at the end, so an
// interrupted run never leaves a folder that looks complete.
#include <filesystem>
#include <string>
#include <vector>

#include "preprocess/synth/synth_spec.hpp"

namespace valvesim::synth {

struct LeafletTruth {
  std::string name;
  int label = 0;
  double area = 0.0;              ///< mid-surface area [mm^2]
  double free_edge_length = 0.0;  ///< [mm]
  double thickness = 0.0;         ///< [mm]
  double span_deg = 0.0;          ///< angle between its commissures
};

struct SyntheticPatientSummary {
  std::filesystem::path folder;
  std::size_t points = 0, outliers = 0, removed_by_patches = 0;
  std::vector<LeafletTruth> leaflets;
  double annulus_diameter = 0.0;
};

/// Measures of the anatomy's leaflets (areas from a fine triangulation, rel. error < 1e-4).
std::vector<LeafletTruth> measure_leaflets(const ValveAnatomy& anatomy);

/// Builds the anatomy and cloud of `spec` and writes the folder. An existing folder is an
/// error unless `replace`; then it is replaced only once the new one is complete.
SyntheticPatientSummary write_synthetic_patient(const std::filesystem::path& folder,
                                                const SynthSpec& spec, bool replace);

}  // namespace valvesim::synth
