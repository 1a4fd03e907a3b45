#pragma once
// valvesim::preprocess — patient.yaml, the description of a patient folder
// (docs/patient-folder.md):
//
//   patient:
//     id: synthetic-bav-3
//     valve_type: bav          # tav, bav or bhv
//     unit: mm                 # unit of every coordinate in the input files
//     leaflets: [N, RL]        # leaflet names, in label order
//   pointcloud:
//     - file: pointcloud/points.ply
//       labels:                # label value -> structure (root, leaflet-<name>)
//         - {value: 0, structure: root}
//         - {value: 1, structure: leaflet-N}
//   landmarks: landmarks.mrk.json   # reserved: user landmarks (not used yet: an error)
//
// A file holding one structure only names it with `structure:` instead of `labels:`.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "common/config/schema.hpp"

namespace valvesim::preprocess {

struct PointCloudInput {
  std::filesystem::path file;  ///< the patient folder / the file as written
  std::optional<std::string> structure;
  std::vector<std::pair<int, std::string>> labels;
};

struct PatientFile {
  std::filesystem::path folder;
  std::string id;
  std::string valve_type;
  std::string unit;  ///< "mm" or "m"
  std::vector<std::string> leaflets;
  std::vector<PointCloudInput> clouds;
};

const config::Schema& patient_schema();

/// Reads PATIENT_DIR/patient.yaml. Errors name the file, line and key: unknown keys, a
/// valve type whose leaflet count does not match (tav/bhv 3, bav 2), a structure that is
/// neither `root` nor `leaflet-<one of the leaflets>`, a label value given twice, a cloud
/// with neither `structure` nor `labels`, missing files, and (for now) a `landmarks` key.
PatientFile read_patient_file(const std::filesystem::path& patient_folder);

}  // namespace valvesim::preprocess
